//! Energy: the glide distance left and the excess glide distance over the distance to the
//! target, on which the phase logic and the planner choose the energy-management pattern.

use titan_env::fastmath as fm;

use super::model::{GlideSpeeds, PlanningModel};
use crate::angles::{bearing_rad, norm2, wind_corrected_heading, wrap_pi};
use crate::quasi_steady::QuasiSteadyState;

/// Turns onto the bearing larger than this are simulated by [`PlanningModel::energy_excess_m`],
/// rad (10 deg).
pub const TURN_SIMULATION_MIN_RAD: f64 = 0.175;
/// Step of that simulation, s.
const TURN_SIMULATION_STEP_S: f64 = 3.0;
/// Bound on its steps (a half turn at 0.045 rad/s takes ~25).
const TURN_SIMULATION_MAX_STEPS: usize = 200;

impl PlanningModel<'_> {
    /// Ground distance, m, covered when gliding straight along `course_rad` (rad) from altitude
    /// `altitude_m` (m) to the ground at the target ([`PlanningModel::ground_altitude_m`]) in
    /// the planned wind: Simpson's rule on `dG/dh = ground speed / sink rate` (ground speed
    /// along the course with the crab angle) over the height above that ground, with intervals
    /// of about `glide_integration_spacing_m`, at most `glide_integration_steps`; 0 at or
    /// below the ground.
    pub fn glide_distance_m(&self, altitude_m: f64, course_rad: f64) -> f64 {
        let top = self.glide_speeds(altitude_m);
        self.glide_distance_from(altitude_m, course_rad, &top, self.wind.wind_ne(altitude_m))
    }

    /// [`PlanningModel::glide_distance_m`] for a caller that already has the glide speeds
    /// `top` and the planned wind `top_wind_ne` (north, east, m/s) at `altitude_m` (m): the
    /// integrand's top node takes them instead of evaluating them again.
    pub(super) fn glide_distance_from(
        &self,
        altitude_m: f64,
        course_rad: f64,
        top: &GlideSpeeds,
        top_wind_ne: [f64; 2],
    ) -> f64 {
        // The nodes are at the ground plus multiples of the step: on a flat map (ground 0)
        // the very altitudes, and so the bits, of an integral from the sphere.
        let ground = self.ground_altitude_m;
        let height = altitude_m - ground;
        if height.is_nan() || height <= 0.0 {
            return 0.0;
        }
        let cfg = self.config;
        let want = (height / cfg.glide_integration_spacing_m).ceil() as usize;
        let n = (want + want % 2).clamp(2, cfg.glide_integration_steps);
        let dh = height / n as f64;
        let (sc, cc) = titan_env::fastmath::sin_cos(course_rad);
        let integrand = |s: GlideSpeeds, w: [f64; 2]| {
            let w_cross = -w[0] * sc + w[1] * cc;
            let w_along = w[0] * cc + w[1] * sc;
            let vg = (s.horizontal_m_s * s.horizontal_m_s - w_cross * w_cross)
                .max(0.0)
                .sqrt()
                + w_along;
            vg.max(0.0) / s.sink_m_s
        };
        let f = |h: f64| integrand(self.glide_speeds(h), self.wind.wind_ne(h));
        let mut sum = f(ground) + integrand(*top, top_wind_ne);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * f(ground + i as f64 * dh);
        }
        sum * dh / 3.0
    }

    /// Excess glide distance, m, of a vehicle at (`north_m`, `east_m`) (m, target NED) and
    /// altitude `altitude_m` (m) moving along the ground course `course_rad` (rad): the glide
    /// distance toward the target (down to its ground) less the distance, once the vehicle has
    /// turned onto the bearing. A turn of more than [`TURN_SIMULATION_MIN_RAD`] is flown with
    /// the planner's quasi-steady point mass (heading law, turn-rate limit, the sink of the
    /// turn and the wind drift while turning: a half turn back toward the target at 1.2 km
    /// costs ~450 m of glide distance, against the 280 m of the geometric
    /// `R (dpsi - sin dpsi)` at the bank-limited radius); a smaller one is charged the
    /// geometric allowance at the turn-rate limit.
    pub fn energy_excess_m(
        &self,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
        course_rad: f64,
    ) -> f64 {
        let d = norm2(north_m, east_m);
        let b = bearing_rad(north_m, east_m, 0.0, 0.0);
        let dpsi = wrap_pi(b - course_rad).abs();
        let ground = self.ground_altitude_m;
        if dpsi <= TURN_SIMULATION_MIN_RAD || d < 1.0 || altitude_m.is_nan() || altitude_m <= ground
        {
            return self.glide_distance_m(altitude_m, b)
                - d
                - self.turn_radius_m(altitude_m) * (dpsi - fm::sin_cos(dpsi).0);
        }
        let w = self.wind.wind_ne(altitude_m);
        let vh = self.glide_speeds(altitude_m).horizontal_m_s;
        let mut s = QuasiSteadyState {
            north_m,
            east_m,
            altitude_m,
            heading_rad: wind_corrected_heading(course_rad, vh, w[0], w[1]),
        };
        let dt = TURN_SIMULATION_STEP_S;
        for _ in 0..TURN_SIMULATION_MAX_STEPS {
            let b = bearing_rad(s.north_m, s.east_m, 0.0, 0.0);
            let w = self.wind.wind_ne(s.altitude_m);
            let vh = self.glide_speeds(s.altitude_m).horizontal_m_s;
            let chi = wind_corrected_heading(b, vh, w[0], w[1]);
            if wrap_pi(chi - s.heading_rad).abs() <= TURN_SIMULATION_MIN_RAD {
                break;
            }
            let (next, _) = s.step(self, chi, dt);
            if next.altitude_m.is_nan() || next.altitude_m <= ground {
                // Still turning at the ground: what is left is the distance.
                return -norm2(next.north_m, next.east_m);
            }
            s = next;
        }
        let d = norm2(s.north_m, s.east_m);
        let b = bearing_rad(s.north_m, s.east_m, 0.0, 0.0);
        let dpsi = wrap_pi(b - s.ground_course_rad(self)).abs();
        self.glide_distance_m(s.altitude_m, b)
            - d
            - self.turn_radius_m(s.altitude_m) * (dpsi - fm::sin_cos(dpsi).0)
    }

    /// A lower bound of [`PlanningModel::energy_excess_m`], m, without simulating the turn: the
    /// glide distance less the distance, less a turn of `dpsi` at the highest heading rate
    /// charged in full (its air path `R dpsi`, the wind drift while turning `|W| dpsi / omega`,
    /// twice over, and one turn diameter). When this already clears a threshold the exact
    /// value is not needed.
    pub fn energy_excess_lower_bound_m(
        &self,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
        course_rad: f64,
    ) -> f64 {
        let d = norm2(north_m, east_m);
        let b = bearing_rad(north_m, east_m, 0.0, 0.0);
        let dpsi = wrap_pi(b - course_rad).abs();
        let air = self.air(altitude_m);
        let omega = self.max_turn_rate_from(&air.speeds);
        let r = air.speeds.horizontal_m_s / omega;
        let drift = norm2(air.wind_ne_m_s[0], air.wind_ne_m_s[1]) / omega;
        self.glide_distance_from(altitude_m, b, &air.speeds, air.wind_ne_m_s)
            - d
            - 2.0 * (r + drift) * dpsi
            - 2.0 * r
    }

    /// The excess glide distance where it matters for a comparison with `threshold_m` (m):
    /// [`PlanningModel::energy_excess_lower_bound_m`] when that exceeds the threshold (the
    /// exact value is then larger still), else [`PlanningModel::energy_excess_m`].
    pub fn energy_excess_against_m(
        &self,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
        course_rad: f64,
        threshold_m: f64,
    ) -> f64 {
        let lb = self.energy_excess_lower_bound_m(north_m, east_m, altitude_m, course_rad);
        if lb > threshold_m {
            lb
        } else {
            self.energy_excess_m(north_m, east_m, altitude_m, course_rad)
        }
    }

    /// An upper bound of the ground speed at altitude `altitude_m` (m), m/s: horizontal airspeed
    /// plus the planned wind speed (for [`super::GuidanceConfig::energy_recheck_s`]).
    #[inline]
    pub fn ground_speed_bound_m_s(&self, altitude_m: f64) -> f64 {
        let w = self.wind.wind_ne(altitude_m);
        self.glide_speeds(altitude_m).horizontal_m_s + norm2(w[0], w[1])
    }
}
