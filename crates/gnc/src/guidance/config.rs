//! Guidance settings: planner, phase logic, guidance laws and replanning, with their
//! validation and the margins derived from them.

use titan_env::fastmath as fm;

use super::wind::WindPrior;
use crate::error::{GncError, in_range, non_negative, positive};

/// Guidance settings (planner, phase logic, replanning). Defaults are documented per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceConfig {
    /// Bank-angle limit of planned paths, rad (default 0.35, 20 deg: gentle enough for the 6-DOF
    /// to follow; the paper's figures use up to 0.7).
    pub max_bank_rad: f64,
    /// Turn-rate limit of planned paths, rad/s (default 0.045, 2.6 deg/s): what the vehicle
    /// turns at under the heading controller's airspeed-scheduled authority, at any altitude
    /// (its steady heading rate per unit delta_a grows with airspeed as the authority shrinks).
    /// The lower of this and the bank limit's `g' tan(phi_max) / V` applies.
    pub max_turn_rate_rad_s: f64,
    /// Time constant of the planner's heading-tracking law, s (default 6: the closed-loop heading
    /// response of the controller on the paper's vehicle; a 20 deg step settles in ~15-20 s).
    pub heading_time_constant_s: f64,
    /// Integration step of the planning simulation, s (default 4; the quasi-steady point mass
    /// has no fast mode, and the guidance laws vary on tens of seconds).
    pub plan_step_s: f64,
    /// Integration step of the planning simulation in the terminal approach and flare, s
    /// (default 1: the S-turn reversals and the last line-up decide the landing point).
    pub terminal_plan_step_s: f64,
    /// Plan time between waypoints, s (default 8).
    pub waypoint_interval_s: f64,
    /// Longest simulated flight of one plan, s (default 20000; bounds every planning loop).
    pub max_plan_duration_s: f64,
    /// Loiter-circle radius factor over the ground turn radius at the bank limit (default 1.5).
    pub loiter_radius_factor: f64,
    /// Smallest loiter radius, m (default 150).
    pub loiter_min_radius_m: f64,
    /// Energy management starts within this multiple of the loiter radius of its centre
    /// (default 1.3).
    pub loiter_capture_factor: f64,
    /// Distance of the loiter centre from the target (downwind), m (default 1000).
    pub loiter_centre_distance_m: f64,
    /// S-turns are chosen only within this distance of the target, and without a loiter the
    /// terminal approach starts there, m (default 5000).
    pub terminal_entry_distance_m: f64,
    /// Terminal margin: excess glide distance left to the S-turns when leaving the loiter,
    /// fraction of the distance to go (default 0.2) ...
    pub terminal_margin_fraction: f64,
    /// ... plus this constant, m (default 150). The margin covers the error of the predicted
    /// glide over the approach (the wind below the vehicle, turbulence, turns), since S-turns
    /// can burn excess but never make up a deficit. In the perturbed 6-DOF descents the excess
    /// predicted at the loiter exit (~1 km out) is off by ~100 m (1 sigma; up to ~300 m when the
    /// low-level wind shifts by 1-2 m/s during the approach).
    pub terminal_margin_m: f64,
    /// Largest S-turn offset from the bearing to the target, rad (default 70 deg).
    pub weave_max_angle_rad: f64,
    /// Half-width of the S-turn corridor around the approach line, m (default 400; narrowed
    /// to 0.3 times the distance to the end of the weave, but never below one turn diameter).
    pub weave_corridor_m: f64,
    /// Fraction of the weave's theoretical capacity `d (1/cos(theta_max) - 1)` the planner
    /// counts on when choosing S-turns over a loiter (default 0.5: turns cost height too).
    pub weave_capacity_fraction: f64,
    /// Within [`GuidanceConfig::weave_burn_horizon_m`] of the end of the weave, the S-turns aim to
    /// burn the excess over this fraction of the remaining distance, 0.05..1 (default 0.6; 1
    /// burns it just in time, smaller earlier).
    pub weave_burn_fraction: f64,
    /// Distance before the end of the weave over which the burn fraction applies, m
    /// (default 1000).
    pub weave_burn_horizon_m: f64,
    /// Final straight leg flown without S-turns, m (default 0); the weave stops
    /// [`GuidanceConfig::weave_end_turn_radii`] turn radii before it. Every metre flown without
    /// S-turns is flown without correction: in the perturbed 6-DOF descents a 150 m straight
    /// doubled the 90th-percentile miss.
    pub final_straight_m: f64,
    /// Turn radii between the end of the weave and the final straight (default 1.5): room to
    /// roll out of the last reversal and line up on the target.
    pub weave_end_turn_radii: f64,
    /// Interval at which the real-time loop re-evaluates the weave offset, s (default 0.5).
    pub weave_update_interval_s: f64,
    /// Interval at which the real-time loop recomputes the course and heading commands, s
    /// (default 0.5); in between they are extrapolated at their last rate of change. The
    /// heading controller still runs at every tick.
    pub guidance_update_interval_s: f64,
    /// Shortest interval between two evaluations of the excess glide distance for the phase
    /// logic, s (default 1).
    pub energy_check_min_interval_s: f64,
    /// Longest interval between two such evaluations, s (default 120).
    pub energy_check_max_interval_s: f64,
    /// Below this ground wind the loiter is placed on the vehicle's side of the target rather
    /// than downwind, m/s (default 0.5).
    pub into_wind_min_m_s: f64,
    /// Flare height, m above the ground (default 25: the brakes take ~1.5 s to come on and the
    /// sink ~4 s to settle at the flared 3.9 m/s; at 10 m the vehicle touched down at 4.1 m/s,
    /// at 25 m at 3.8). The real-time loop measures it above the onboard map's terrain under
    /// the navigation's position, the planner above the target's ground.
    pub flare_altitude_m: f64,
    /// Symmetric brake commanded in the flare, fraction of full deflection (default 1).
    pub flare_delta_s: f64,
    /// Replanning interval while homing, s (default 600). Plans are made only while homing: later
    /// phases fly real-time laws on the current estimates.
    pub replan_interval_s: f64,
    /// Threshold-triggered replans (wind, cross-track, altitude) are skipped while the current
    /// plan reaches the target with a loiter whose excess clears the loiter-or-not decision by
    /// more than this, m (default 2000): no new estimate could change what the vehicle does.
    pub replan_excess_band_m: f64,
    /// Least time between threshold-triggered replans, s (default 10).
    pub min_replan_interval_s: f64,
    /// Cross-track error from the plan that triggers a replan, m (default 500).
    pub replan_cross_track_m: f64,
    /// Altitude error against the plan that triggers a replan, m (default 300).
    pub replan_altitude_error_m: f64,
    /// Difference between the wind estimate and the plan's wind at the current altitude that
    /// triggers a replan, m/s (default 1.5: the large-scale perturbations are ~2 m/s aloft).
    pub replan_wind_error_m_s: f64,
    /// A plan landing farther than this from the target declares it unreachable, m
    /// (default 1000).
    pub unreachable_miss_m: f64,
    /// Largest number of Simpson intervals of the glide-distance integral (even, default 16).
    pub glide_integration_steps: usize,
    /// Target width of one Simpson interval, m (default 2500): low glides need few intervals.
    pub glide_integration_spacing_m: f64,
    /// Wind-profile prior for planning (default: logistic Huygens fit).
    pub wind_prior: WindPrior,
    /// Altitude correlation length of the estimate-minus-prior wind offset, m (default 3000, the
    /// correlation length of Titan's large-scale perturbations, docs/physics.md section 6).
    pub wind_correlation_length_m: f64,
    /// The course law of the guided phases (default [`GuidanceLaw::Planner`]).
    pub law: GuidanceLaw,
}

/// The course law the guided phases (homing, energy management, terminal approach) fly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum GuidanceLaw {
    /// Each phase's own law: pursuit of the aim point, the loiter circle, the S-turn weave
    /// (module docs of [`crate::guidance`]). The default.
    #[default]
    Planner,
    /// The paper's line-of-sight law (section 10): toward the nearest waypoint of the plan
    /// below the current altitude (the target when none is), the course turning at
    /// `chi_dot = 2 V cos(gamma) sin(chi_d - chi) / L` with `L = k d` (`d` the distance to the
    /// waypoint, m), the bank `atan(V chi_dot / g')` limited to `bank_max_rad`
    /// ([`crate::guidance::los`]).
    LineOfSight {
        /// Look-ahead gain k, dimensionless, > 0 (the paper: 1).
        k: f64,
        /// Bank limit, rad, in (0, 1.2] (the paper: 0.7).
        bank_max_rad: f64,
    },
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self {
            max_bank_rad: 0.35,
            max_turn_rate_rad_s: 0.045,
            heading_time_constant_s: 6.0,
            plan_step_s: 4.0,
            terminal_plan_step_s: 1.0,
            waypoint_interval_s: 8.0,
            max_plan_duration_s: 20_000.0,
            loiter_radius_factor: 1.5,
            loiter_min_radius_m: 150.0,
            loiter_capture_factor: 1.3,
            loiter_centre_distance_m: 1000.0,
            terminal_entry_distance_m: 5000.0,
            terminal_margin_fraction: 0.2,
            terminal_margin_m: 150.0,
            weave_max_angle_rad: 70f64.to_radians(),
            weave_corridor_m: 400.0,
            weave_capacity_fraction: 0.5,
            weave_burn_fraction: 0.6,
            weave_burn_horizon_m: 1000.0,
            final_straight_m: 0.0,
            weave_end_turn_radii: 1.5,
            weave_update_interval_s: 0.5,
            guidance_update_interval_s: 0.5,
            energy_check_min_interval_s: 1.0,
            energy_check_max_interval_s: 120.0,
            into_wind_min_m_s: 0.5,
            flare_altitude_m: 25.0,
            flare_delta_s: 1.0,
            replan_interval_s: 600.0,
            replan_excess_band_m: 2000.0,
            min_replan_interval_s: 10.0,
            replan_cross_track_m: 500.0,
            replan_altitude_error_m: 300.0,
            replan_wind_error_m_s: 1.5,
            unreachable_miss_m: 1000.0,
            glide_integration_steps: 16,
            glide_integration_spacing_m: 2500.0,
            wind_prior: WindPrior::default(),
            wind_correlation_length_m: 3000.0,
            law: GuidanceLaw::Planner,
        }
    }
}

impl GuidanceConfig {
    /// Checks every field; the error names the first bad one by its path under `guidance.`.
    pub fn validate(&self) -> Result<(), GncError> {
        if let GuidanceLaw::LineOfSight { k, bank_max_rad } = self.law {
            positive("guidance.law.k", k)?;
            in_range(
                "guidance.law.bank_max_rad",
                bank_max_rad,
                1e-3,
                1.2,
                "must be in (0, 1.2] rad",
            )?;
        }
        in_range(
            "guidance.max_bank_rad",
            self.max_bank_rad,
            0.01,
            1.2,
            "must be in [0.01, 1.2] rad",
        )?;
        positive("guidance.max_turn_rate_rad_s", self.max_turn_rate_rad_s)?;
        positive(
            "guidance.heading_time_constant_s",
            self.heading_time_constant_s,
        )?;
        in_range(
            "guidance.plan_step_s",
            self.plan_step_s,
            0.01,
            10.0,
            "must be in [0.01, 10] s",
        )?;
        in_range(
            "guidance.terminal_plan_step_s",
            self.terminal_plan_step_s,
            0.01,
            10.0,
            "must be in [0.01, 10] s",
        )?;
        positive("guidance.waypoint_interval_s", self.waypoint_interval_s)?;
        in_range(
            "guidance.max_plan_duration_s",
            self.max_plan_duration_s,
            1.0,
            1e6,
            "must be in [1, 1e6] s",
        )?;
        in_range(
            "guidance.loiter_radius_factor",
            self.loiter_radius_factor,
            1.0,
            100.0,
            "must be in [1, 100]",
        )?;
        positive("guidance.loiter_min_radius_m", self.loiter_min_radius_m)?;
        in_range(
            "guidance.loiter_capture_factor",
            self.loiter_capture_factor,
            1.0,
            100.0,
            "must be in [1, 100]",
        )?;
        non_negative(
            "guidance.loiter_centre_distance_m",
            self.loiter_centre_distance_m,
        )?;
        non_negative(
            "guidance.terminal_entry_distance_m",
            self.terminal_entry_distance_m,
        )?;
        in_range(
            "guidance.terminal_margin_fraction",
            self.terminal_margin_fraction,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        non_negative("guidance.terminal_margin_m", self.terminal_margin_m)?;
        in_range(
            "guidance.weave_max_angle_rad",
            self.weave_max_angle_rad,
            0.0,
            1.4,
            "must be in [0, 1.4] rad",
        )?;
        positive("guidance.weave_corridor_m", self.weave_corridor_m)?;
        in_range(
            "guidance.weave_capacity_fraction",
            self.weave_capacity_fraction,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        in_range(
            "guidance.weave_burn_fraction",
            self.weave_burn_fraction,
            0.05,
            1.0,
            "must be in [0.05, 1]",
        )?;
        non_negative("guidance.weave_burn_horizon_m", self.weave_burn_horizon_m)?;
        non_negative("guidance.final_straight_m", self.final_straight_m)?;
        in_range(
            "guidance.weave_end_turn_radii",
            self.weave_end_turn_radii,
            0.0,
            10.0,
            "must be in [0, 10]",
        )?;
        in_range(
            "guidance.weave_update_interval_s",
            self.weave_update_interval_s,
            0.0,
            60.0,
            "must be in [0, 60] s",
        )?;
        in_range(
            "guidance.guidance_update_interval_s",
            self.guidance_update_interval_s,
            0.0,
            10.0,
            "must be in [0, 10] s",
        )?;
        in_range(
            "guidance.energy_check_min_interval_s",
            self.energy_check_min_interval_s,
            0.0,
            60.0,
            "must be in [0, 60] s",
        )?;
        in_range(
            "guidance.energy_check_max_interval_s",
            self.energy_check_max_interval_s,
            self.energy_check_min_interval_s,
            600.0,
            "must be in [energy_check_min_interval_s, 600] s",
        )?;
        non_negative("guidance.into_wind_min_m_s", self.into_wind_min_m_s)?;
        non_negative("guidance.flare_altitude_m", self.flare_altitude_m)?;
        in_range(
            "guidance.flare_delta_s",
            self.flare_delta_s,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        positive("guidance.replan_interval_s", self.replan_interval_s)?;
        non_negative("guidance.replan_excess_band_m", self.replan_excess_band_m)?;
        non_negative("guidance.min_replan_interval_s", self.min_replan_interval_s)?;
        positive("guidance.replan_cross_track_m", self.replan_cross_track_m)?;
        positive(
            "guidance.replan_altitude_error_m",
            self.replan_altitude_error_m,
        )?;
        positive("guidance.replan_wind_error_m_s", self.replan_wind_error_m_s)?;
        positive("guidance.unreachable_miss_m", self.unreachable_miss_m)?;
        if self.glide_integration_steps < 2
            || !self.glide_integration_steps.is_multiple_of(2)
            || self.glide_integration_steps > 10_000
        {
            return Err(GncError::InvalidConfig {
                field: "guidance.glide_integration_steps",
                value: self.glide_integration_steps as f64,
                reason: "must be even and in 2..=10000",
            });
        }
        positive(
            "guidance.glide_integration_spacing_m",
            self.glide_integration_spacing_m,
        )?;
        if let WindPrior::Logistic {
            profile,
            toward_azimuth_rad,
        } = self.wind_prior
        {
            // Stricter than `LogisticZonal::new`: a prior blows one way and stays finite.
            non_negative("guidance.wind_prior.profile.w300_m_s", profile.w300_m_s)?;
            in_range(
                "guidance.wind_prior.profile.z0_m",
                profile.z0_m,
                -1e6,
                1e6,
                "must be finite (|z0| <= 1e6 m)",
            )?;
            positive(
                "guidance.wind_prior.profile.scale_length_m",
                profile.scale_length_m,
            )?;
            in_range(
                "guidance.wind_prior.toward_azimuth_rad",
                toward_azimuth_rad,
                -10.0,
                10.0,
                "must be finite (|azimuth| <= 10 rad)",
            )?;
        }
        positive(
            "guidance.wind_correlation_length_m",
            self.wind_correlation_length_m,
        )
    }

    /// Excess glide distance kept for the S-turns when leaving the loiter, m, at distance
    /// `distance_m` (m) from the target.
    #[inline]
    pub fn terminal_margin(&self, distance_m: f64) -> f64 {
        self.terminal_margin_m + self.terminal_margin_fraction * distance_m
    }

    /// Excess glide distance the S-turns are trusted to burn over `distance_m` (m), m.
    #[inline]
    pub fn weave_capacity(&self, distance_m: f64) -> f64 {
        let d = (distance_m - self.final_straight_m).max(0.0);
        self.weave_capacity_fraction * d * (1.0 / fm::sin_cos(self.weave_max_angle_rad).1 - 1.0)
    }

    /// Time, s, after which the excess glide distance `excess_m` (m) must be evaluated again so
    /// that its fall to `margin_m` (m) is caught in time, for a ground speed bounded by
    /// `ground_speed_m_s` (m/s): the excess can fall by at most ~4 ground speeds per second
    /// (glide distance and distance each by one, the turn allowance by two), clamped to
    /// [`GuidanceConfig::energy_check_min_interval_s`,
    /// `energy_check_max_interval_s`].
    #[inline]
    pub fn energy_recheck_s(&self, excess_m: f64, margin_m: f64, ground_speed_m_s: f64) -> f64 {
        let rate = 4.0 * ground_speed_m_s.max(0.1);
        let t = (excess_m - margin_m) / rate;
        if t.is_finite() {
            t.clamp(
                self.energy_check_min_interval_s,
                self.energy_check_max_interval_s,
            )
        } else {
            self.energy_check_min_interval_s
        }
    }
}
