//! The quasi-steady point mass the planner flies: at every step the vehicle is in the steady
//! glide or turn of the point-mass model ([`PlanningModel::turn_speeds`]: the C_L, C_D, mass,
//! buoyancy, onboard density model and spherical gravity of `parafoil_dyn::point_mass`) at the
//! bank its heading law asks for, and only the position and the heading are integrated. The
//! dynamic model's airspeed and flight-path transients (the phugoid, tens of seconds) decay long
//! before they matter to a plan, and without them a step of seconds is accurate to second order
//! (midpoint rule).
//!
//! Position is kept in the target NED frame with the exact spherical kinematics: with
//! `n = r sin(lat)` and `e = r cos(lat) sin(lon)` (r from Titan's centre),
//! `dn/dt = v_n cos(lat) + r' sin(lat)` and
//! `de/dt = -v_n sin(lat) sin(lon) + v_e cos(lon) + r' cos(lat) sin(lon)`; a vertical descent from
//! 40 km, 30 km from the target, moves ~470 m in NED north.

use titan_env::constants::MEAN_RADIUS_M;

use crate::angles::wrap_pi;
use crate::guidance::{AirSample, PlanningModel};

/// State of the quasi-steady point mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuasiSteadyState {
    /// North, m (target NED).
    pub north_m: f64,
    /// East, m (target NED).
    pub east_m: f64,
    /// Spherical altitude, m.
    pub altitude_m: f64,
    /// Air-relative heading, rad from north toward east.
    pub heading_rad: f64,
}

impl QuasiSteadyState {
    /// Ground course, rad, of the steady straight glide at this state in the planned wind.
    pub fn ground_course_rad(&self, model: &PlanningModel<'_>) -> f64 {
        self.ground_course_in(&model.air(self.altitude_m))
    }

    /// [`QuasiSteadyState::ground_course_rad`] with the glide and wind at this altitude already
    /// evaluated.
    #[inline]
    pub fn ground_course_in(&self, air: &AirSample) -> f64 {
        let vh = air.speeds.horizontal_m_s;
        let w = air.wind_ne_m_s;
        let (s, c) = titan_env::fastmath::sin_cos(self.heading_rad);
        titan_env::fastmath::atan2(vh * s + w[1], vh * c + w[0])
    }

    /// The state after `dt_s` (s) flying toward the desired air heading `desired_heading_rad`
    /// (rad): heading rate `wrap(desired - heading) / heading_time_constant_s`, limited by the
    /// turn-rate and bank limits of [`PlanningModel::max_turn_rate_rad_s`]; the steady turn at
    /// that bank; the planned wind at the mid-step altitude. Returns the new state and
    /// `tan(bank)` of the step (positive right).
    #[inline]
    pub fn step(
        &self,
        model: &PlanningModel<'_>,
        desired_heading_rad: f64,
        dt_s: f64,
    ) -> (Self, f64) {
        self.step_in(
            model,
            &model.air(self.altitude_m),
            desired_heading_rad,
            dt_s,
        )
    }

    /// [`QuasiSteadyState::step`] with the glide and wind at the current altitude already
    /// evaluated (`air`, from [`PlanningModel::air`] at this state's altitude); the mid-step wind
    /// comes from its gradient.
    #[inline]
    pub fn step_in(
        &self,
        model: &PlanningModel<'_>,
        air: &AirSample,
        desired_heading_rad: f64,
        dt_s: f64,
    ) -> (Self, f64) {
        let cfg = model.config;
        let h = self.altitude_m;
        let straight = air.speeds;
        let max_rate = model.max_turn_rate_from(&straight);
        let rate_des = (wrap_pi(desired_heading_rad - self.heading_rad)
            / cfg.heading_time_constant_s)
            .clamp(-max_rate, max_rate);
        let tan_phi = straight.airspeed_m_s * rate_des / straight.g_eff_m_s2;
        let sp = if tan_phi == 0.0 {
            straight
        } else {
            straight.banked(model.params, 1.0 / (1.0 + tan_phi * tan_phi).sqrt())
        };
        let rate = sp.g_eff_m_s2 * tan_phi / sp.airspeed_m_s;
        let chi_mid = self.heading_rad + 0.5 * rate * dt_s;
        let dh_mid = -0.5 * sp.sink_m_s * dt_s;
        let h_mid = h + dh_mid;
        let (w0, dw) = (air.wind_ne_m_s, air.wind_gradient_ne);
        let w = [w0[0] + dw[0] * dh_mid, w0[1] + dw[1] * dh_mid];
        let (sc, cc) = titan_env::fastmath::sin_cos(chi_mid);
        let vn = sp.horizontal_m_s * cc + w[0];
        let ve = sp.horizontal_m_s * sc + w[1];
        let r = MEAN_RADIUS_M + h_mid;
        let n_mid = self.north_m + 0.5 * dt_s * vn;
        let e_mid = self.east_m + 0.5 * dt_s * ve;
        let inv_r = 1.0 / r;
        let sl = (n_mid * inv_r).clamp(-1.0, 1.0);
        let cl = (1.0 - sl * sl).sqrt();
        let er = e_mid * inv_r;
        let so = (er / cl).clamp(-1.0, 1.0);
        let co = (1.0 - so * so).sqrt();
        let dn = vn * cl - sp.sink_m_s * sl;
        let de = -vn * sl * so + ve * co - sp.sink_m_s * er;
        (
            Self {
                north_m: self.north_m + dn * dt_s,
                east_m: self.east_m + de * dt_s,
                altitude_m: h - sp.sink_m_s * dt_s,
                heading_rad: wrap_pi(self.heading_rad + rate * dt_s),
            },
            tan_phi,
        )
    }
}
