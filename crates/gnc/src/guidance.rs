//! Guidance (paper section 10): the configuration, the flight phases, the planning model (the
//! point mass with the *estimated* wind and the onboard density model) and the guidance laws
//! shared by the planner's simulation and the real-time loop, so that what the planner predicts
//! is what the vehicle will try to do.
//!
//! # Phases
//!
//! * **Homing**: fly toward the energy-management area (or the target): the ground course is
//!   steered to the bearing of the aim point, the air heading corrected for the estimated wind
//!   (pursuit). The paper's eq. 13 arc shaping is not used: with a heading response of a few
//!   seconds the vehicle is on the bearing within a minute either way, while a shaped path,
//!   planned on a wind estimate that is wrong by metres per second aloft, has to be re-planned
//!   to be followed. High up, where every turn costs altitude (the 6-DOF's glide ratio halves in
//!   a moderate turn at 40 km), the vehicle flies straight.
//! * **Energy management**: the planner chooses, from the excess glide distance
//!   `E = G - d - turn allowance` (G: glide distance toward the target with the planning wind):
//!   none (`E` within the terminal margin), S-turns (`E` within what the terminal weave can burn,
//!   and only within the terminal-entry distance of the target: far out the excess is not known
//!   well enough to be burnt) or a loiter on a ground-fixed circle (radius scheduled with
//!   altitude, so a slow spiral) placed downwind of the target, so that the final leg is flown
//!   into the wind. Far from the target with a modest excess the vehicle simply homes on the
//!   target and decides when it gets there. The excess is burnt where the winds are weakest and
//!   best known: over the target, low down.
//! * **Terminal approach**: the weave law: fly at an offset `theta` from the bearing to the target
//!   with `cos(theta) = D' / (D' + E)` (excess `E = G - d`), which burns the excess over the
//!   distance `D'`: the whole way `D = d - d_s` to the end of the weave (the final straight plus
//!   two turn radii to line up) when far, a fraction f of it within the burn horizon, so that the
//!   weave fades out before `d_s`; re-evaluated continuously. The offset
//!   alternates sides to stay within a corridor around the approach line that narrows toward
//!   `d_s` (S-turns).
//! * **Flare**: symmetric `delta_s` below the flare altitude, the course held.
//!
//! # Cost
//!
//! The excess needs a glide-distance integral (a few to 17 evaluations of the steady glide and
//! the planned wind). It is evaluated on a schedule rather than every tick: the excess cannot
//! fall faster than ~4 ground speeds per second, so the next check that could cross the margin
//! is `(E - margin) / (4 v_g)` away ([`GuidanceConfig::energy_recheck_s`]).

use std::f64::consts::FRAC_PI_2;

use parafoil_dyn::point_mass::{PointMassParams, SteadyGlide, spherical_gravity_m_s2};
use titan_env::LogisticZonal;
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::fastmath as fm;

use crate::angles::{bearing_rad, norm2, wind_corrected_heading, wrap_pi};
use crate::density_estimator::DensityModel;
use crate::error::{GncError, in_range, non_negative, positive};
use crate::quasi_steady::QuasiSteadyState;

/// Flight phase, in the order they are flown (the real-time phase only moves forward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Phase {
    /// GNC off: fixed controls.
    Unguided,
    /// Flying toward the energy-management area or the target.
    Homing,
    /// Burning excess altitude on a loiter circle.
    EnergyManagement,
    /// Final approach with S-turns toward the target.
    TerminalApproach,
    /// Flare: symmetric brakes near the ground.
    Flare,
}

/// A-priori shape of the wind profile used for planning below (and above) the current altitude:
/// part of the GNC's configuration (the nominal design), never the run's wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindPrior {
    /// The current estimate at every altitude.
    Constant,
    /// titan-env's logistic mean profile `W(h) = w300 / (1 + exp((z0 - h) / L))`
    /// ([`LogisticZonal`]) turned to blow toward `toward_azimuth_rad`, corrected near the current
    /// altitude by the difference between estimate and profile (see [`PlanningWind`]). Default:
    /// [`LogisticZonal::default`] (the PHYSICS.md fit to the Huygens winds, 46.5 m/s, 45.2 km,
    /// 10.7 km), eastward.
    Logistic {
        /// The profile's speed along its direction.
        profile: LogisticZonal,
        /// Direction the wind blows toward, rad from north toward east (pi/2 = eastward).
        toward_azimuth_rad: f64,
    },
}

impl Default for WindPrior {
    fn default() -> Self {
        Self::Logistic {
            profile: LogisticZonal::default(),
            toward_azimuth_rad: FRAC_PI_2,
        }
    }
}

impl WindPrior {
    /// Prior wind speed along its direction, m/s, and its altitude derivative, 1/s, at altitude
    /// `altitude_m` (m): one exponential.
    ///
    /// The logistic is evaluated here in its direct form rather than by
    /// [`LogisticZonal::eastward_and_gradient`], whose overflow-safe form (the sigmoid from
    /// `exp(-|x|)`) rounds differently: the planner's decisions, and so every guided run,
    /// depend on these bits. Its exponential overflows only ~7500 km below the surface.
    #[inline]
    fn speed(&self, altitude_m: f64) -> (f64, f64) {
        match *self {
            Self::Constant => (0.0, 0.0),
            Self::Logistic {
                profile:
                    LogisticZonal {
                        w300_m_s,
                        z0_m,
                        scale_length_m,
                    },
                ..
            } => {
                let x = fm::exp((z0_m - altitude_m) / scale_length_m);
                let w = w300_m_s / (1.0 + x);
                (w, w * x / (scale_length_m * (1.0 + x)))
            }
        }
    }

    /// Unit vector (north, east) the prior wind blows toward.
    fn direction(&self) -> [f64; 2] {
        match *self {
            Self::Constant => [0.0, 0.0],
            Self::Logistic {
                toward_azimuth_rad, ..
            } => {
                let (s, c) = titan_env::fastmath::sin_cos(toward_azimuth_rad);
                [c, s]
            }
        }
    }
}

/// The horizontal wind assumed by the planner at every altitude: the prior profile plus the
/// difference between the current estimate and the prior at the current altitude, that
/// difference fading with altitude separation over the correlation length (PHYSICS.md section 6:
/// perturbations are altitude-correlated over a few km). With [`WindPrior::Constant`] it is
/// the estimate everywhere. Vertical wind is not planned for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanningWind {
    prior: WindPrior,
    direction: [f64; 2],
    offset: [f64; 2],
    reference_altitude_m: f64,
    inverse_correlation_length: f64,
}

impl PlanningWind {
    /// Planning wind from the prior `prior`, the estimate (north, east) `estimate_ne_m_s` (m/s)
    /// at altitude `altitude_m` (m) and the correlation length `correlation_length_m` (m).
    pub fn new(
        prior: WindPrior,
        estimate_ne_m_s: [f64; 2],
        altitude_m: f64,
        correlation_length_m: f64,
    ) -> Self {
        let direction = prior.direction();
        let (w, _) = prior.speed(altitude_m);
        Self {
            prior,
            direction,
            offset: [
                estimate_ne_m_s[0] - w * direction[0],
                estimate_ne_m_s[1] - w * direction[1],
            ],
            reference_altitude_m: altitude_m,
            inverse_correlation_length: 1.0 / correlation_length_m,
        }
    }

    /// The same prior and correlation length with a new estimate `estimate_ne_m_s` (m/s) at
    /// altitude `altitude_m` (m): [`PlanningWind::new`] without re-deriving the prior's direction.
    #[inline]
    pub fn rebased(&self, estimate_ne_m_s: [f64; 2], altitude_m: f64) -> Self {
        let (w, _) = self.prior.speed(altitude_m);
        let d = self.direction;
        Self {
            offset: [estimate_ne_m_s[0] - w * d[0], estimate_ne_m_s[1] - w * d[1]],
            reference_altitude_m: altitude_m,
            ..*self
        }
    }

    /// Planned wind (north, east), m/s, and its altitude derivative (north, east), 1/s, at
    /// altitude `altitude_m` (m).
    #[inline]
    pub fn wind_and_gradient_ne(&self, altitude_m: f64) -> ([f64; 2], [f64; 2]) {
        if matches!(self.prior, WindPrior::Constant) {
            return (self.offset, [0.0; 2]);
        }
        let (w, dw) = self.prior.speed(altitude_m);
        let dz = altitude_m - self.reference_altitude_m;
        let f = fm::exp(-dz.abs() * self.inverse_correlation_length);
        let df = -dz.signum() * f * self.inverse_correlation_length;
        let d = self.direction;
        (
            [w * d[0] + f * self.offset[0], w * d[1] + f * self.offset[1]],
            [
                dw * d[0] + df * self.offset[0],
                dw * d[1] + df * self.offset[1],
            ],
        )
    }

    /// Planned wind (north, east), m/s, at altitude `altitude_m` (m).
    #[inline]
    pub fn wind_ne(&self, altitude_m: f64) -> [f64; 2] {
        self.wind_and_gradient_ne(altitude_m).0
    }

    /// Altitude derivative of the planned wind (north, east), 1/s, at `altitude_m` (m).
    #[inline]
    pub fn wind_gradient_ne(&self, altitude_m: f64) -> [f64; 2] {
        self.wind_and_gradient_ne(altitude_m).1
    }
}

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
    /// Flare altitude, m (default 25: the brakes take ~1.5 s to come on and the sink ~4 s to
    /// settle at the flared 3.9 m/s; at 10 m the vehicle touched down at 4.1 m/s, at 25 m at 3.8).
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
    /// correlation length of Titan's large-scale perturbations, PHYSICS.md section 6).
    pub wind_correlation_length_m: f64,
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
        }
    }
}

impl GuidanceConfig {
    /// Checks every field; the error names the first bad one by its path under `guidance.`.
    pub fn validate(&self) -> Result<(), GncError> {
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

/// Turns onto the bearing larger than this are simulated by [`PlanningModel::energy_excess_m`],
/// rad (10 deg).
pub const TURN_SIMULATION_MIN_RAD: f64 = 0.175;
/// Step of that simulation, s.
const TURN_SIMULATION_STEP_S: f64 = 3.0;
/// Bound on its steps (a half turn at 0.045 rad/s takes ~25).
const TURN_SIMULATION_MAX_STEPS: usize = 200;

/// The planning model: point-mass vehicle, onboard density model, planned wind, Titan's
/// spherical gravity and the guidance settings. Borrowed, cheap to build every tick.
#[derive(Debug, Clone, Copy)]
pub struct PlanningModel<'a> {
    /// Point-mass parameters (approximate trim of the vehicle).
    pub params: &'a PointMassParams,
    /// Onboard density model.
    pub density: &'a DensityModel,
    /// Planned wind profile.
    pub wind: PlanningWind,
    /// Guidance settings.
    pub config: &'a GuidanceConfig,
}

/// Speeds of a steady glide or turn: airspeed, its horizontal part and the sink rate, m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlideSpeeds {
    /// Airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Horizontal component of the airspeed, m/s.
    pub horizontal_m_s: f64,
    /// Sink rate, m/s (positive down).
    pub sink_m_s: f64,
    /// Effective gravity g' (weight less buoyancy, per unit mass), m/s^2.
    pub g_eff_m_s2: f64,
}

/// What the planning model says about one altitude: the straight glide and the planned wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirSample {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Steady straight glide.
    pub speeds: GlideSpeeds,
    /// Planned wind (north, east), m/s.
    pub wind_ne_m_s: [f64; 2],
    /// Its altitude derivative (north, east), 1/s.
    pub wind_gradient_ne: [f64; 2],
}

impl GlideSpeeds {
    /// The steady turn of the vehicle `params` at the altitude of this straight glide, at a bank
    /// of cosine `cos_bank`: `V^2` scales with `cos(gamma_turn) / (cos(gamma) cos(phi))`
    /// ([`PlanningModel::turn_speeds`] without re-evaluating the density).
    #[inline]
    pub fn banked(&self, params: &PointMassParams, cos_bank: f64) -> GlideSpeeds {
        let k = params.cd / params.cl;
        let cos_g0 = 1.0 / (1.0 + k * k).sqrt();
        let tan_g = k / cos_bank;
        let cos_g = 1.0 / (1.0 + tan_g * tan_g).sqrt();
        let v = self.airspeed_m_s * (cos_g / (cos_g0 * cos_bank)).sqrt();
        GlideSpeeds {
            airspeed_m_s: v,
            horizontal_m_s: v * cos_g,
            sink_m_s: v * cos_g * tan_g,
            g_eff_m_s2: self.g_eff_m_s2,
        }
    }
}

impl PlanningModel<'_> {
    /// The straight glide and the planned wind at altitude `altitude_m` (m), evaluated once for
    /// the several laws that need them.
    #[inline]
    pub fn air(&self, altitude_m: f64) -> AirSample {
        let (w, dw) = self.wind.wind_and_gradient_ne(altitude_m);
        AirSample {
            altitude_m,
            speeds: self.glide_speeds(altitude_m),
            wind_ne_m_s: w,
            wind_gradient_ne: dw,
        }
    }

    /// Gravity at altitude `altitude_m` (m), m/s^2 (spherical Titan).
    #[inline]
    pub fn gravity_m_s2(&self, altitude_m: f64) -> f64 {
        spherical_gravity_m_s2(MEAN_RADIUS_M + altitude_m)
    }

    /// Speeds of the steady turn at altitude `altitude_m` (m) and bank of cosine `cos_bank`
    /// (1 for straight flight): `tan(-gamma) = C_D / (C_L cos phi)`,
    /// `V^2 = 2 m g' cos(gamma) / (rho S C_L cos phi)` (the point mass of
    /// [`PointMassParams::steady_turn`], without its trigonometry: this is the planner's inner
    /// loop). Non-finite only for a model that [`crate::Gnc::new`] would have rejected.
    #[inline]
    pub fn turn_speeds(&self, altitude_m: f64, cos_bank: f64) -> GlideSpeeds {
        let p = self.params;
        let rho = self.density.density_kg_m3(altitude_m);
        let g_eff = p.effective_gravity_m_s2(rho, self.gravity_m_s2(altitude_m));
        let tan_g = p.cd / (p.cl * cos_bank);
        let cos_g = 1.0 / (1.0 + tan_g * tan_g).sqrt();
        let v = (2.0 * p.mass_kg * g_eff * cos_g / (rho * p.area_m2 * p.cl * cos_bank)).sqrt();
        GlideSpeeds {
            airspeed_m_s: v,
            horizontal_m_s: v * cos_g,
            sink_m_s: v * cos_g * tan_g,
            g_eff_m_s2: g_eff,
        }
    }

    /// Speeds of the steady straight glide at altitude `altitude_m` (m).
    #[inline]
    pub fn glide_speeds(&self, altitude_m: f64) -> GlideSpeeds {
        self.turn_speeds(altitude_m, 1.0)
    }

    /// Steady straight glide at altitude `altitude_m` (m). Non-finite only for a model that
    /// [`crate::Gnc::new`] would have rejected.
    #[inline]
    pub fn steady(&self, altitude_m: f64) -> SteadyGlide {
        let s = self.glide_speeds(altitude_m);
        SteadyGlide {
            airspeed_m_s: s.airspeed_m_s,
            flight_path_angle_rad: -fm::atan(self.params.cd / self.params.cl),
            sink_rate_m_s: s.sink_m_s,
            horizontal_speed_m_s: s.horizontal_m_s,
            glide_ratio: self.params.cl / self.params.cd,
        }
    }

    /// Highest heading rate, rad/s, of a vehicle gliding at `speeds`: the turn-rate limit, or
    /// the bank limit's `g' tan(phi_max) / V` if lower.
    #[inline]
    pub fn max_turn_rate_from(&self, speeds: &GlideSpeeds) -> f64 {
        let c = self.config;
        let (sin_bank, cos_bank) = fm::sin_cos(c.max_bank_rad);
        (speeds.g_eff_m_s2 * sin_bank / (cos_bank * speeds.airspeed_m_s)).min(c.max_turn_rate_rad_s)
    }

    /// Highest heading rate, rad/s, at altitude `altitude_m` (m)
    /// ([`PlanningModel::max_turn_rate_from`]).
    #[inline]
    pub fn max_turn_rate_rad_s(&self, altitude_m: f64) -> f64 {
        self.max_turn_rate_from(&self.glide_speeds(altitude_m))
    }

    /// Air-relative turn radius at the highest heading rate, m, at altitude `altitude_m` (m).
    #[inline]
    pub fn turn_radius_m(&self, altitude_m: f64) -> f64 {
        let s = self.glide_speeds(altitude_m);
        s.horizontal_m_s / self.max_turn_rate_from(&s)
    }

    /// Loiter radius at altitude `altitude_m` (m): the factor times the *ground* turn radius on
    /// the downwind side at the highest heading rate, `(V_h + |W|)^2 / (V_h omega_max)`, and at
    /// least the minimum radius.
    pub fn loiter_radius_m(&self, altitude_m: f64) -> f64 {
        self.loiter_radius_from(&self.air(altitude_m))
    }

    /// [`PlanningModel::loiter_radius_m`] from an [`AirSample`].
    #[inline]
    pub fn loiter_radius_from(&self, air: &AirSample) -> f64 {
        let s = &air.speeds;
        let w = air.wind_ne_m_s;
        let vg = s.horizontal_m_s + norm2(w[0], w[1]);
        let r = vg * vg / (s.horizontal_m_s * self.max_turn_rate_from(s));
        (self.config.loiter_radius_factor * r).max(self.config.loiter_min_radius_m)
    }

    /// Ground distance, m, covered when gliding straight along `course_rad` (rad) from altitude
    /// `altitude_m` (m) to the ground in the planned wind: Simpson's rule on
    /// `dG/dh = ground speed / sink rate` (ground speed along the course with the crab angle),
    /// with intervals of about `glide_integration_spacing_m`, at most
    /// `glide_integration_steps`.
    pub fn glide_distance_m(&self, altitude_m: f64, course_rad: f64) -> f64 {
        let top = self.glide_speeds(altitude_m);
        self.glide_distance_from(altitude_m, course_rad, &top, self.wind.wind_ne(altitude_m))
    }

    /// [`PlanningModel::glide_distance_m`] for a caller that already has the glide speeds
    /// `top` and the planned wind `top_wind_ne` (north, east, m/s) at `altitude_m` (m): the
    /// integrand's top node takes them instead of evaluating them again.
    fn glide_distance_from(
        &self,
        altitude_m: f64,
        course_rad: f64,
        top: &GlideSpeeds,
        top_wind_ne: [f64; 2],
    ) -> f64 {
        if altitude_m.is_nan() || altitude_m <= 0.0 {
            return 0.0;
        }
        let cfg = self.config;
        let want = (altitude_m / cfg.glide_integration_spacing_m).ceil() as usize;
        let n = (want + want % 2).clamp(2, cfg.glide_integration_steps);
        let dh = altitude_m / n as f64;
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
        let mut sum = f(0.0) + integrand(*top, top_wind_ne);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * f(i as f64 * dh);
        }
        sum * dh / 3.0
    }

    /// Excess glide distance, m, of a vehicle at (`north_m`, `east_m`) (m, target NED) and
    /// altitude `altitude_m` (m) moving along the ground course `course_rad` (rad): the glide
    /// distance toward the target less the distance, once the vehicle has turned onto the
    /// bearing. A turn of more than [`TURN_SIMULATION_MIN_RAD`] is flown with the planner's
    /// quasi-steady point mass (heading law, turn-rate limit, the sink of the turn and the wind
    /// drift while turning: a half turn back toward the target at 1.2 km costs ~450 m of glide
    /// distance, against the 280 m of the geometric `R (dpsi - sin dpsi)` at the bank-limited
    /// radius); a smaller one is charged the geometric allowance at the turn-rate limit.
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
        if dpsi <= TURN_SIMULATION_MIN_RAD || d < 1.0 || altitude_m.is_nan() || altitude_m <= 0.0 {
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
            if next.altitude_m.is_nan() || next.altitude_m <= 0.0 {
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
    /// plus the planned wind speed (for [`GuidanceConfig::energy_recheck_s`]).
    #[inline]
    pub fn ground_speed_bound_m_s(&self, altitude_m: f64) -> f64 {
        let w = self.wind.wind_ne(altitude_m);
        self.glide_speeds(altitude_m).horizontal_m_s + norm2(w[0], w[1])
    }
}

/// A ground-fixed loiter circle (its radius follows the altitude, see
/// [`PlanningModel::loiter_radius_m`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loiter {
    /// Centre north, m (target NED).
    pub centre_north_m: f64,
    /// Centre east, m (target NED).
    pub centre_east_m: f64,
    /// Turning right (heading increasing) when true.
    pub clockwise: bool,
}

impl Loiter {
    /// The loiter for a vehicle at (`north_m`, `east_m`) (m) on ground course `course_rad`
    /// (rad): centred `loiter_centre_distance_m` downwind of the target (wind at the ground from
    /// the planning wind) or, in near calm, on the vehicle's side; turning toward the centre
    /// (clockwise when the centre lies to the right of the course).
    pub fn choose(model: &PlanningModel<'_>, north_m: f64, east_m: f64, course_rad: f64) -> Self {
        let cfg = model.config;
        let w = model.wind.wind_ne(0.0);
        let wn = norm2(w[0], w[1]);
        let (un, ue) = if wn >= cfg.into_wind_min_m_s {
            (w[0] / wn, w[1] / wn)
        } else {
            let d = norm2(north_m, east_m);
            if d > 1.0 {
                (north_m / d, east_m / d)
            } else {
                (1.0, 0.0)
            }
        };
        let (cn, ce) = (
            un * cfg.loiter_centre_distance_m,
            ue * cfg.loiter_centre_distance_m,
        );
        let (sc, cc) = titan_env::fastmath::sin_cos(course_rad);
        let cross = cc * (ce - east_m) - sc * (cn - north_m);
        Self {
            centre_north_m: cn,
            centre_east_m: ce,
            clockwise: cross >= 0.0,
        }
    }

    /// Distance from (`north_m`, `east_m`) (m) to the centre, m.
    #[inline]
    pub fn distance_m(&self, north_m: f64, east_m: f64) -> f64 {
        norm2(north_m - self.centre_north_m, east_m - self.centre_east_m)
    }

    /// Desired ground course, rad, on the circle of radius `radius_m` (m) for a vehicle at
    /// (`north_m`, `east_m`) (m): the tangent, turned toward the circle by
    /// `atan((rho - R) / R)` (a vector field converging on the circle from inside and outside).
    pub fn course_rad(&self, north_m: f64, east_m: f64, radius_m: f64) -> f64 {
        let (dn, de) = (north_m - self.centre_north_m, east_m - self.centre_east_m);
        let rho = norm2(dn, de);
        let theta = titan_env::fastmath::atan2(de, dn);
        let s = if self.clockwise { 1.0 } else { -1.0 };
        let alpha = fm::atan((rho - radius_m) / radius_m);
        wrap_pi(theta + s * (FRAC_PI_2 + alpha))
    }
}

/// S-turn state of the terminal approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weave {
    /// Ground course of the approach line through the target, rad (the bearing to the target
    /// when the approach began).
    pub approach_course_rad: f64,
    /// +1: offset to the right of the bearing; -1: to the left.
    pub side: f64,
}

/// The weave offset at one point: the expensive part of the weave law (a glide-distance
/// integral), evaluated at a lower rate than the steering in the real-time loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeaveOffset {
    /// Offset from the bearing to the target, rad, >= 0.
    pub theta_rad: f64,
    /// Distance from the target at which the weave ends, m (final straight plus two turn radii).
    pub end_distance_m: f64,
    /// Excess glide distance `G - d` straight along the bearing, m (NaN within the end
    /// distance, where it is not evaluated).
    pub excess_m: f64,
}

impl Weave {
    /// Weave starting at (`north_m`, `east_m`) (m) on ground course `course_rad` (rad): the
    /// approach line is the current bearing to the target, the first offset on the side the
    /// vehicle already points to.
    pub fn start(north_m: f64, east_m: f64, course_rad: f64) -> Self {
        let b = bearing_rad(north_m, east_m, 0.0, 0.0);
        Self {
            approach_course_rad: b,
            side: if wrap_pi(course_rad - b) >= 0.0 {
                1.0
            } else {
                -1.0
            },
        }
    }

    /// The offset of the weave law for a vehicle at (`north_m`, `east_m`) (m) and altitude
    /// `altitude_m` (m).
    pub fn offset(
        model: &PlanningModel<'_>,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
    ) -> WeaveOffset {
        let cfg = model.config;
        let d = norm2(north_m, east_m);
        // The weave ends two turn radii before the final straight: room to roll out of the
        // last reversal and line up on the target.
        // The glide speeds and wind here serve the turn radius, the glide distance's top node and
        // the turn-rate bound: evaluated once (this runs at every planner step of an approach).
        let top = model.glide_speeds(altitude_m);
        let max_turn_rate = model.max_turn_rate_from(&top);
        let turn_radius = top.horizontal_m_s / max_turn_rate;
        let ds = cfg.final_straight_m + cfg.weave_end_turn_radii * turn_radius;
        let mut theta = 0.0;
        let mut excess = f64::NAN;
        if d > ds {
            let b = bearing_rad(north_m, east_m, 0.0, 0.0);
            let w = model.wind.wind_ne(altitude_m);
            let g = model.glide_distance_from(altitude_m, b, &top, w);
            excess = g - d;
            if g > d {
                // Burning the excess E = G - d over the distance D' needs
                // cos(theta) = D' / (D' + E). Far out D' ~ D = d - d_s (the burn is spread, so
                // errors of the long-range prediction are corrected as it goes); within the burn
                // horizon D' = f D: E then shrinks faster than D, so the weave dies out before
                // d_s instead of peaking there.
                let dd = d - ds;
                let f_d = dd - (1.0 - cfg.weave_burn_fraction) * dd.min(cfg.weave_burn_horizon_m);
                let ratio = (f_d / (f_d + (g - d))).clamp(0.0, 1.0);
                theta = ratio.acos().min(cfg.weave_max_angle_rad);
                // Holding the offset turns the line of sight at v sin(theta) / d: keep that
                // within half the turn capability so the law stays flyable near the target.
                let vg = top.horizontal_m_s + norm2(w[0], w[1]);
                let sin_max = 0.5 * max_turn_rate * d / vg;
                if sin_max < 1.0 {
                    theta = theta.min(titan_env::fastmath::asin(sin_max));
                }
            }
        }
        WeaveOffset {
            theta_rad: theta,
            end_distance_m: ds,
            excess_m: excess,
        }
    }

    /// Desired ground course, rad, for a vehicle at (`north_m`, `east_m`) (m) flying the offset
    /// `offset` (from [`Weave::offset`], possibly evaluated a little earlier); switches sides when
    /// the cross-track from the approach line leaves the corridor.
    pub fn steer(
        &mut self,
        config: &GuidanceConfig,
        north_m: f64,
        east_m: f64,
        offset: &WeaveOffset,
    ) -> f64 {
        let d = norm2(north_m, east_m);
        if d < 1.0 {
            return self.approach_course_rad;
        }
        let b = bearing_rad(north_m, east_m, 0.0, 0.0);
        let theta = if d > offset.end_distance_m {
            offset.theta_rad
        } else {
            0.0
        };
        if theta > 0.0 {
            let (sa, ca) = titan_env::fastmath::sin_cos(self.approach_course_rad);
            let y = -north_m * sa + east_m * ca;
            // The corridor narrows toward the final straight so the vehicle arrives there near
            // the approach line, but never below one turn diameter (two turn radii): a reversal
            // of 2 theta takes tens of seconds, and a corridor it cannot complete turns the
            // weave into continuous turning that burns little.
            let diameter = (offset.end_distance_m - config.final_straight_m).max(5.0);
            let corridor = config
                .weave_corridor_m
                .min(0.3 * (d - offset.end_distance_m))
                .max(diameter);
            if self.side > 0.0 && y > corridor {
                self.side = -1.0;
            } else if self.side < 0.0 && y < -corridor {
                self.side = 1.0;
            }
        }
        wrap_pi(b + self.side * theta)
    }

    /// Desired ground course, rad, of the terminal weave law for a vehicle at (`north_m`,
    /// `east_m`) (m) and altitude `altitude_m` (m): [`Weave::offset`] then [`Weave::steer`].
    pub fn course_rad(
        &mut self,
        model: &PlanningModel<'_>,
        north_m: f64,
        east_m: f64,
        altitude_m: f64,
    ) -> f64 {
        let off = Self::offset(model, north_m, east_m, altitude_m);
        self.steer(model.config, north_m, east_m, &off)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logistic_prior_is_titan_envs_profile() {
        // The same function as titan-env's `LogisticZonal`, rounded its own way: far from the
        // reference altitude (the offset faded to nothing) the planned wind is the profile.
        let prior = WindPrior::default();
        let profile = LogisticZonal::default();
        let wind = PlanningWind::new(prior, [0.0, 0.0], 200_000.0, 1.0);
        for i in 0..=60 {
            let h = 1000.0 * f64::from(i);
            let (w, dw) = wind.wind_and_gradient_ne(h);
            let (e, de) = profile.eastward_and_gradient(h);
            assert!((w[1] / e - 1.0).abs() < 1e-14, "{h} m: {} vs {e}", w[1]);
            assert!((dw[1] / de - 1.0).abs() < 1e-13, "{h} m: {} vs {de}", dw[1]);
            assert!(w[0].abs() < 1e-15 * e && dw[0].abs() < 1e-15 * de);
        }
    }
}
