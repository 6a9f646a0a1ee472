//! The top-level GNC loop the runner calls at the GNC rate: sensors -> navigation, wind and
//! density estimators -> planner (only while homing: on a clock, on arrival at the terminal
//! entry distance, and on wind-estimate or tracking errors while the loiter decision is close)
//! -> phase logic (the excess glide distance on its schedule) -> guidance laws (at the
//! guidance rate, extrapolated in between) -> heading controller (every tick). Guidance sees
//! only estimates; the truth handed in feeds the sensors and the telemetry's "true" columns,
//! nothing else.
//!
//! Per tick the loop does not allocate, except when it replans (and then only while the plan's
//! waypoint buffer grows beyond its largest size so far).

use nalgebra::Vector3;
use parafoil_dyn::point_mass::{PointMassParams, spherical_gravity_m_s2};
use rand::Rng;
use titan_env::constants::MEAN_RADIUS_M;

use crate::angles::{bearing_rad, norm2, wind_corrected_heading, wrap_pi};
use crate::calibration::{GlideCalibration, GlideCalibrationConfig};
use crate::controller::{ControllerConfig, HeadingController};
use crate::density_estimator::{DensityEstimator, DensityEstimatorConfig};
use crate::error::{GncError, in_range};
use crate::guidance::{
    GuidanceConfig, Loiter, Phase, PlanningModel, PlanningWind, Weave, WeaveOffset,
};
use crate::navigation::{NavConfig, NavFilter};
use crate::planner::{EnergyPattern, Plan, PlanStart, Planner, Waypoint};
use crate::sensors::{Measurements, SensorConfig, SensorRngs, Sensors, TruthSample};
use crate::wind_estimator::{WindEstimator, WindEstimatorConfig};

/// Guided flight, or fixed controls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GncMode {
    /// Full guidance and control.
    Guided,
    /// "GNC off": hold these controls (fractions of full deflection); the sensors and
    /// estimators still run for the telemetry.
    Off {
        /// Asymmetric brake, -1..1 (positive turns right).
        delta_a: f64,
        /// Symmetric brake, 0..1.
        delta_s: f64,
    },
}

/// Complete GNC configuration; every part has documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct GncConfig {
    /// Guided or fixed controls (default guided).
    pub mode: GncMode,
    /// Rate at which the runner calls [`Gnc::tick`], Hz (default 10). The wind estimator takes
    /// one sample per tick.
    pub rate_hz: f64,
    /// Point-mass model of the vehicle used for planning (default: approximate trim of the
    /// paper vehicle; replace with the 6-DOF trim's C_L, C_D).
    pub vehicle: PointMassParams,
    /// Sensors.
    pub sensors: SensorConfig,
    /// Navigation filter.
    pub navigation: NavConfig,
    /// Wind estimator.
    pub wind: WindEstimatorConfig,
    /// Density estimator (and the onboard density model the planner uses).
    pub density: DensityEstimatorConfig,
    /// Guidance and planning.
    pub guidance: GuidanceConfig,
    /// Heading controller.
    pub control: ControllerConfig,
    /// In-flight calibration of the planning model's glide ratio and force coefficient.
    pub calibration: GlideCalibrationConfig,
}

impl Default for GncConfig {
    fn default() -> Self {
        Self {
            mode: GncMode::Guided,
            rate_hz: 10.0,
            vehicle: PointMassParams::default(),
            sensors: SensorConfig::default(),
            navigation: NavConfig::default(),
            wind: WindEstimatorConfig::default(),
            density: DensityEstimatorConfig::default(),
            guidance: GuidanceConfig::default(),
            control: ControllerConfig::default(),
            calibration: GlideCalibrationConfig::default(),
        }
    }
}

impl GncConfig {
    /// Checks every part; the error names the offending field by its dotted path.
    pub fn validate(&self) -> Result<(), GncError> {
        in_range(
            "rate_hz",
            self.rate_hz,
            0.1,
            1000.0,
            "must be in [0.1, 1000] Hz",
        )?;
        if let GncMode::Off { delta_a, delta_s } = self.mode {
            in_range("mode.delta_a", delta_a, -1.0, 1.0, "must be in [-1, 1]")?;
            in_range("mode.delta_s", delta_s, 0.0, 1.0, "must be in [0, 1]")?;
        }
        self.vehicle.validate()?;
        self.sensors.validate()?;
        self.navigation.validate()?;
        self.wind.validate()?;
        self.density.validate()?;
        self.guidance.validate()?;
        self.control.validate()?;
        self.calibration.validate()?;
        // The planning model must glide at the densest air it can meet.
        let rho = self.density.model.density_kg_m3(-1000.0);
        self.vehicle
            .steady_glide(rho, spherical_gravity_m_s2(MEAN_RADIUS_M))?;
        Ok(())
    }
}

/// Why a plan was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplanReason {
    /// First guided tick.
    Initial,
    /// The replanning interval elapsed.
    Interval,
    /// Cross-track error from the plan exceeded its threshold.
    CrossTrack,
    /// Altitude error against the plan exceeded its threshold.
    AltitudeError,
    /// The wind estimate departed from the plan's wind at the current altitude by more than
    /// its threshold.
    WindMismatch,
    /// Homing without a loiter reached the terminal-entry distance: choose the energy
    /// management on arrival.
    TerminalEntry,
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GncEventKind {
    /// The phase changed.
    PhaseChange {
        /// Previous phase.
        from: Phase,
        /// New phase.
        to: Phase,
    },
    /// A new plan was made.
    Replan {
        /// Why.
        reason: ReplanReason,
        /// Its predicted miss distance, m.
        predicted_miss_m: f64,
    },
    /// The target was found out of reach: flying to the closest reachable point.
    Unreachable {
        /// Predicted miss distance, m.
        predicted_miss_m: f64,
    },
    /// A later plan found the target reachable again.
    Reachable {
        /// Predicted miss distance, m.
        predicted_miss_m: f64,
    },
    /// The radar altimeter acquired (true) or lost (false) lock.
    AltimeterLock {
        /// Lock state after the event.
        locked: bool,
    },
    /// TRN fixes stopped arriving (true) or resumed (false).
    NavFixOutage {
        /// Outage state after the event.
        active: bool,
    },
}

/// An event with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GncEvent {
    /// Time, s.
    pub time_s: f64,
    /// What happened.
    pub kind: GncEventKind,
}

/// Commands of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GncOutput {
    /// Asymmetric brake command, fraction of full deflection in [-1, 1]; positive turns right.
    pub delta_a: f64,
    /// Symmetric brake command, fraction of full deflection in [0, 1].
    pub delta_s: f64,
    /// Current phase.
    pub phase: Phase,
    /// Whether the current plan finds the target out of reach.
    pub unreachable: bool,
}

/// Estimates next to their truths, and the guidance internals, for logging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry {
    /// Time, s.
    pub time_s: f64,
    /// Phase.
    pub phase: Phase,
    /// Estimated position, m (target NED).
    pub position_est_ned_m: Vector3<f64>,
    /// True position, m (target NED).
    pub position_true_ned_m: Vector3<f64>,
    /// Estimated altitude, m.
    pub altitude_est_m: f64,
    /// True altitude, m.
    pub altitude_true_m: f64,
    /// 1-sigma of the navigation estimate (north, east, altitude), m.
    pub nav_sigma_m: [f64; 3],
    /// Measured ground velocity, m/s NED.
    pub velocity_meas_ned_m_s: Vector3<f64>,
    /// Latest raw eq. 9 wind sample, m/s NED.
    pub wind_sample_ned_m_s: Vector3<f64>,
    /// Wind estimate, m/s NED.
    pub wind_est_ned_m_s: Vector3<f64>,
    /// True wind, m/s NED.
    pub wind_true_ned_m_s: Vector3<f64>,
    /// Density estimate, kg/m^3.
    pub density_est_kg_m3: f64,
    /// True density, kg/m^3 (as handed in; NaN if unknown).
    pub density_true_kg_m3: f64,
    /// Commanded air heading, rad.
    pub heading_cmd_rad: f64,
    /// Measured air heading, rad.
    pub heading_meas_rad: f64,
    /// True air heading, rad.
    pub heading_true_rad: f64,
    /// Commanded ground course, rad.
    pub course_cmd_rad: f64,
    /// Estimated distance to the target, m.
    pub distance_est_m: f64,
    /// True distance to the target, m.
    pub distance_true_m: f64,
    /// Excess glide distance from the estimates, m: the latest evaluation, made on its schedule
    /// (while homing or loitering a lower bound as long as that clears the loiter-exit margin;
    /// in the terminal approach the weave's straight-line excess, NaN where the weave has ended).
    pub energy_excess_m: f64,
    /// The point the controller homes on while homing (loiter centre or target; altitude: the
    /// current one), else None.
    pub carrot: Option<Waypoint>,
    /// Whether the altimeter had lock this tick.
    pub altimeter_locked: bool,
    /// Whether a TRN fix arrived this tick.
    pub nav_fix_received: bool,
    /// Plans made so far.
    pub plan_count: u32,
    /// Glide ratio the planner uses (calibrated when enabled).
    pub planning_glide_ratio: f64,
    /// Straight-flight samples accepted by the glide calibration.
    pub calibration_samples: u64,
    /// Commanded asymmetric brake.
    pub delta_a: f64,
    /// Commanded symmetric brake.
    pub delta_s: f64,
}

impl Default for Telemetry {
    fn default() -> Self {
        let nan3 = Vector3::from_element(f64::NAN);
        Self {
            time_s: f64::NAN,
            phase: Phase::Unguided,
            position_est_ned_m: nan3,
            position_true_ned_m: nan3,
            altitude_est_m: f64::NAN,
            altitude_true_m: f64::NAN,
            nav_sigma_m: [f64::NAN; 3],
            velocity_meas_ned_m_s: nan3,
            wind_sample_ned_m_s: nan3,
            wind_est_ned_m_s: nan3,
            wind_true_ned_m_s: nan3,
            density_est_kg_m3: f64::NAN,
            density_true_kg_m3: f64::NAN,
            heading_cmd_rad: f64::NAN,
            heading_meas_rad: f64::NAN,
            heading_true_rad: f64::NAN,
            course_cmd_rad: f64::NAN,
            distance_est_m: f64::NAN,
            distance_true_m: f64::NAN,
            energy_excess_m: f64::NAN,
            carrot: None,
            altimeter_locked: false,
            nav_fix_received: false,
            plan_count: 0,
            planning_glide_ratio: f64::NAN,
            calibration_samples: 0,
            delta_a: 0.0,
            delta_s: 0.0,
        }
    }
}

/// The GNC system of one run.
#[derive(Debug, Clone)]
pub struct Gnc {
    config: GncConfig,
    sensors: Sensors,
    nav: NavFilter,
    wind: WindEstimator,
    density: DensityEstimator,
    planner: Planner,
    plan: Plan,
    controller: HeadingController,
    calibration: GlideCalibration,
    planning_params: PointMassParams,
    last_delta_a: f64,
    phase: Phase,
    loiter: Option<Loiter>,
    pattern: EnergyPattern,
    weave: Option<Weave>,
    flare_course_rad: f64,
    last_time_s: Option<f64>,
    last_plan_time_s: f64,
    planned: bool,
    plan_wind: Option<PlanningWind>,
    base_wind: PlanningWind,
    loiter_radius_m: f64,
    next_loiter_radius_s: f64,
    plan_distance_m: f64,
    next_energy_check_s: f64,
    excess_m: f64,
    weave_offset: Option<WeaveOffset>,
    next_weave_update_s: f64,
    carrot: Option<Waypoint>,
    next_guidance_s: f64,
    last_guidance_s: Option<f64>,
    held_course_cmd_rad: f64,
    held_heading_cmd_rad: f64,
    guidance_rate_rad_s: f64,
    track_index: usize,
    unreachable: bool,
    altimeter_locked: bool,
    last_fix_time_s: Option<f64>,
    fix_outage: bool,
    events: Vec<GncEvent>,
    telemetry: Telemetry,
}

impl Gnc {
    /// A GNC system with a validated configuration.
    pub fn new(config: GncConfig) -> Result<Self, GncError> {
        config.validate()?;
        let sensors = Sensors::new(config.sensors)?;
        let nav = NavFilter::new(
            config.navigation,
            config.sensors.velocity_sigma_m_s,
            config.sensors.nav_fix.sigma_m,
        )?;
        let wind = WindEstimator::new(config.wind)?;
        let density = DensityEstimator::new(config.density.clone())?;
        let controller = HeadingController::new(config.control)?;
        let calibration = GlideCalibration::new(
            config.calibration,
            config.vehicle,
            config.density.model.clone(),
        )?;
        let planning_params = calibration.params();
        let base_wind = PlanningWind::new(
            config.guidance.wind_prior,
            [0.0; 2],
            0.0,
            config.guidance.wind_correlation_length_m,
        );
        let phase = match config.mode {
            GncMode::Guided => Phase::Homing,
            GncMode::Off { .. } => Phase::Unguided,
        };
        Ok(Self {
            config,
            sensors,
            nav,
            wind,
            density,
            planner: Planner::new(),
            plan: Plan::default(),
            controller,
            calibration,
            planning_params,
            last_delta_a: 0.0,
            phase,
            loiter: None,
            pattern: EnergyPattern::None,
            weave: None,
            flare_course_rad: 0.0,
            last_time_s: None,
            last_plan_time_s: f64::NEG_INFINITY,
            planned: false,
            plan_wind: None,
            base_wind,
            loiter_radius_m: f64::NAN,
            next_loiter_radius_s: f64::NEG_INFINITY,
            plan_distance_m: f64::INFINITY,
            next_energy_check_s: f64::NEG_INFINITY,
            excess_m: f64::NAN,
            weave_offset: None,
            next_weave_update_s: f64::NEG_INFINITY,
            carrot: None,
            next_guidance_s: f64::NEG_INFINITY,
            last_guidance_s: None,
            held_course_cmd_rad: 0.0,
            held_heading_cmd_rad: 0.0,
            guidance_rate_rad_s: 0.0,
            track_index: 0,
            unreachable: false,
            altimeter_locked: false,
            last_fix_time_s: None,
            fix_outage: false,
            events: Vec::with_capacity(16),
            telemetry: Telemetry::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &GncConfig {
        &self.config
    }

    /// Period between ticks, s (1 / rate_hz).
    pub fn period_s(&self) -> f64 {
        1.0 / self.config.rate_hz
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Events of the latest tick, in order.
    pub fn events(&self) -> &[GncEvent] {
        &self.events
    }

    /// Telemetry of the latest tick (all defaults before the first). The estimator-derived
    /// fields are computed here, from the estimators' state after that tick (unchanged until
    /// the next), so that a loop nobody records does not pay their square roots every tick.
    pub fn telemetry(&self) -> Telemetry {
        let mut tel = self.telemetry;
        if self.last_time_s.is_none() {
            return tel;
        }
        let pe = self.nav.position_ned();
        tel.position_est_ned_m = pe;
        tel.altitude_est_m = self.nav.altitude_m();
        tel.nav_sigma_m = self.nav.sigma_m();
        tel.wind_sample_ned_m_s = self.wind.last_sample();
        tel.wind_est_ned_m_s = self.wind.estimate();
        tel.density_est_kg_m3 = self.density.density_kg_m3();
        tel.distance_est_m = norm2(pe.x, pe.y);
        tel.distance_true_m = norm2(tel.position_true_ned_m.x, tel.position_true_ned_m.y);
        tel.planning_glide_ratio = self.planning_params.cl / self.planning_params.cd;
        tel.calibration_samples = self.calibration.samples();
        tel
    }

    /// The current plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Waypoints of the current plan.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.plan.waypoints
    }

    /// The loiter being flown or planned, if any.
    pub fn loiter(&self) -> Option<&Loiter> {
        self.loiter.as_ref()
    }

    fn push(&mut self, time_s: f64, kind: GncEventKind) {
        self.events.push(GncEvent { time_s, kind });
    }

    /// One GNC cycle: measure `truth` with noise from `rngs`, update the estimators, replan if
    /// due, and return the commands. Call at [`Gnc::period_s`] intervals (the loop adapts to the
    /// actual time step).
    pub fn tick<R: Rng>(&mut self, truth: &TruthSample, rngs: &mut SensorRngs<R>) -> GncOutput {
        self.events.clear();
        let t = truth.time_s;
        let dt = self.last_time_s.map_or(0.0, |t0| (t - t0).max(0.0));
        self.last_time_s = Some(t);

        let m = self.sensors.measure(truth, rngs);
        self.nav
            .update(&m, &truth.position_ned_m, &mut rngs.nav_fix);
        self.wind.update(&m);
        self.density
            .update(m.altimeter_m.unwrap_or_else(|| self.nav.altitude_m()));
        self.sensor_events(&m);
        let h_est = self.nav.altitude_m();
        let climb = titan_env::frame::climb_rate_m_s(&self.nav.position_ned(), &m.velocity_ned_m_s);
        self.calibration
            .update(&m, self.last_delta_a, h_est, climb, dt);
        self.planning_params = self.calibration.params();

        let (delta_a, delta_s, course_cmd, heading_cmd, excess) = match self.config.mode {
            GncMode::Off { delta_a, delta_s } => (delta_a, delta_s, f64::NAN, f64::NAN, f64::NAN),
            GncMode::Guided => self.guide(&m, dt),
        };

        self.last_delta_a = delta_a;
        self.fill_telemetry(truth, &m, delta_a, delta_s, course_cmd, heading_cmd, excess);
        GncOutput {
            delta_a,
            delta_s,
            phase: self.phase,
            unreachable: self.unreachable,
        }
    }

    fn sensor_events(&mut self, m: &Measurements) {
        let t = m.time_s;
        let locked = m.altimeter_m.is_some();
        if locked != self.altimeter_locked {
            self.altimeter_locked = locked;
            self.push(t, GncEventKind::AltimeterLock { locked });
        }
        let period = 1.0 / self.config.sensors.nav_fix.rate_hz;
        if m.nav_fix_ned_m.is_some() {
            self.last_fix_time_s = Some(t);
            if self.fix_outage {
                self.fix_outage = false;
                self.push(t, GncEventKind::NavFixOutage { active: false });
            }
        } else if !self.fix_outage {
            let since = self.last_fix_time_s.map_or(f64::INFINITY, |tf| t - tf);
            if since > 1.5 * period + 1e-9 {
                self.fix_outage = true;
                self.push(t, GncEventKind::NavFixOutage { active: true });
            }
        }
    }

    /// Planned horizontal position at altitude `h` and the errors against it:
    /// (cross-track m, altitude error m), or None outside the plan's altitude span.
    fn tracking_errors(&mut self, n: f64, e: f64, h: f64) -> Option<(f64, f64)> {
        let w = &self.plan.waypoints;
        if w.len() < 2 {
            return None;
        }
        let mut i = self.track_index.min(w.len() - 2);
        while i + 2 < w.len() && w[i + 1].altitude_m > h {
            i += 1;
        }
        self.track_index = i;
        let (a, b) = (&w[i], &w[i + 1]);
        if !(a.altitude_m >= h && h >= b.altitude_m) || a.altitude_m <= b.altitude_m {
            return None;
        }
        let f = (a.altitude_m - h) / (a.altitude_m - b.altitude_m);
        let (pn, pe) = (
            a.north_m + f * (b.north_m - a.north_m),
            a.east_m + f * (b.east_m - a.east_m),
        );
        let (sn, se) = (b.north_m - a.north_m, b.east_m - a.east_m);
        let len = norm2(sn, se);
        let (en, ee) = (n - pn, e - pe);
        if len < 1e-6 {
            return Some((norm2(en, ee), 0.0));
        }
        let (un, ue) = (sn / len, se / len);
        let along = en * un + ee * ue;
        let cross = (en * ue - ee * un).abs();
        let slope = (a.altitude_m - b.altitude_m) / len;
        Some((cross, (along * slope).abs()))
    }

    fn replan_reason(&mut self, t: f64, n: f64, e: f64, h: f64) -> Option<ReplanReason> {
        let g = &self.config.guidance;
        if !self.planned {
            return Some(ReplanReason::Initial);
        }
        // Plans decide the energy-management pattern and reachability; once the vehicle is
        // over the target area the real-time laws take the current estimates directly.
        if self.phase != Phase::Homing {
            return None;
        }
        let d = norm2(n, e);
        if self.loiter.is_none()
            && d <= g.terminal_entry_distance_m
            && self.plan_distance_m > g.terminal_entry_distance_m
        {
            return Some(ReplanReason::TerminalEntry);
        }
        let since = t - self.last_plan_time_s;
        if since >= g.replan_interval_s {
            return Some(ReplanReason::Interval);
        }
        let p = &self.plan;
        let d0 = self.plan_distance_m;
        let settled = p.reachable
            && p.pattern == EnergyPattern::Loiter
            && p.initial_excess_m
                - g.terminal_margin(d0)
                - g.weave_capacity(d0.min(g.terminal_entry_distance_m))
                > g.replan_excess_band_m;
        if since >= g.min_replan_interval_s && !settled {
            if let Some(pw) = &self.plan_wind {
                let planned = pw.wind_ne(h);
                let w = self.wind.estimate();
                if norm2(w.x - planned[0], w.y - planned[1]) > g.replan_wind_error_m_s {
                    return Some(ReplanReason::WindMismatch);
                }
            }
            let (xt_thr, alt_thr) = (g.replan_cross_track_m, g.replan_altitude_error_m);
            if let Some((xt, dh)) = self.tracking_errors(n, e, h) {
                if xt > xt_thr {
                    return Some(ReplanReason::CrossTrack);
                }
                if dh > alt_thr {
                    return Some(ReplanReason::AltitudeError);
                }
            }
        }
        None
    }

    fn replan(&mut self, reason: ReplanReason, m: &Measurements, n: f64, e: f64, h: f64) {
        let t = m.time_s;
        let g = &self.config.guidance;
        let w = self.wind.estimate();
        let wind = self.base_wind.rebased([w.x, w.y], h);
        let model = PlanningModel {
            params: &self.planning_params,
            density: self.density.model(),
            wind,
            config: g,
        };
        let start = PlanStart {
            time_s: t,
            north_m: n,
            east_m: e,
            altitude_m: h,
            heading_rad: m.heading_rad,
            phase: self.phase,
            loiter: self.loiter,
            weave: self.weave,
        };
        self.planner.plan(&model, &start, &mut self.plan);
        if self.phase <= Phase::Homing {
            self.loiter = self.plan.loiter;
            self.pattern = self.plan.pattern;
        }
        self.plan_wind = Some(wind);
        self.plan_distance_m = norm2(n, e);
        self.planned = true;
        self.last_plan_time_s = t;
        self.track_index = 0;
        // A new loiter (or none) changes what the excess is compared with: check it now.
        self.next_energy_check_s = t;
        self.telemetry.plan_count += 1;
        let miss = self.plan.miss_m;
        self.push(
            t,
            GncEventKind::Replan {
                reason,
                predicted_miss_m: miss,
            },
        );
        if !self.plan.reachable && !self.unreachable {
            self.unreachable = true;
            self.push(
                t,
                GncEventKind::Unreachable {
                    predicted_miss_m: miss,
                },
            );
        } else if self.plan.reachable && self.unreachable {
            self.unreachable = false;
            self.push(
                t,
                GncEventKind::Reachable {
                    predicted_miss_m: miss,
                },
            );
        }
    }

    /// Guidance and control; returns (delta_a, delta_s, course, heading command, excess).
    fn guide(&mut self, m: &Measurements, dt: f64) -> (f64, f64, f64, f64, f64) {
        let t = m.time_s;
        let (n, e, h) = (self.nav.north_m(), self.nav.east_m(), self.nav.altitude_m());
        let w = self.wind.estimate();
        let v = m.velocity_ned_m_s;
        let course = titan_env::fastmath::atan2(v.y, v.x);
        let d = norm2(n, e);

        if let Some(reason) = self.replan_reason(t, n, e, h) {
            self.replan(reason, m, n, e, h);
        }

        let g = &self.config.guidance;
        // Built only where a scheduled law needs it: most ticks need none, and rebasing the
        // wind costs an exponential.
        let model = || PlanningModel {
            params: &self.planning_params,
            density: self.density.model(),
            wind: self.base_wind.rebased([w.x, w.y], h),
            config: g,
        };
        // The loiter radius follows the altitude slowly: refreshed once a second.
        if t + 1e-9 >= self.next_loiter_radius_s {
            self.loiter_radius_m = model().loiter_radius_m(h);
            self.next_loiter_radius_s = t + 1.0;
        }
        let loiter_radius = self.loiter_radius_m;

        // Phase logic: the planner's rules, on the estimates. The excess glide distance is
        // evaluated on its schedule (see `GuidanceConfig::energy_recheck_s`).
        let excess_below_margin = |excess: &mut f64, next: &mut f64| {
            if t + 1e-9 < *next {
                return false;
            }
            let margin = g.terminal_margin(d);
            let model = model();
            *excess = model.energy_excess_against_m(n, e, h, course, margin);
            *next = t + g.energy_recheck_s(*excess, margin, model.ground_speed_bound_m_s(h));
            *excess <= margin
        };
        let mut next_phase = self.phase;
        if h <= g.flare_altitude_m && self.phase < Phase::Flare {
            // Flare near the ground whatever the phase (also short of an unreachable target).
            next_phase = Phase::Flare;
            self.flare_course_rad = course;
        } else {
            match self.phase {
                Phase::Homing | Phase::Unguided => match self.loiter {
                    Some(l) => {
                        if excess_below_margin(&mut self.excess_m, &mut self.next_energy_check_s) {
                            // Not enough energy left for the loiter: far out, home on the
                            // target (and choose again at the terminal entry); close in, begin
                            // the approach.
                            if d > g.terminal_entry_distance_m {
                                self.loiter = None;
                                self.pattern = EnergyPattern::None;
                            } else {
                                next_phase = Phase::TerminalApproach;
                            }
                        } else if l.distance_m(n, e) <= g.loiter_capture_factor * loiter_radius {
                            next_phase = Phase::EnergyManagement;
                        }
                    }
                    None => {
                        if d <= g.terminal_entry_distance_m || self.pattern == EnergyPattern::STurns
                        {
                            next_phase = Phase::TerminalApproach;
                        }
                    }
                },
                Phase::EnergyManagement => {
                    if excess_below_margin(&mut self.excess_m, &mut self.next_energy_check_s) {
                        next_phase = Phase::TerminalApproach;
                    }
                }
                Phase::TerminalApproach | Phase::Flare => {}
            }
        }
        if next_phase == Phase::TerminalApproach && self.phase < Phase::TerminalApproach {
            self.weave = Some(Weave::start(n, e, course));
            self.next_weave_update_s = t;
        }
        let phase_changed = next_phase != self.phase;
        if phase_changed {
            let from = self.phase;
            self.phase = next_phase;
            self.events.push(GncEvent {
                time_s: t,
                kind: GncEventKind::PhaseChange {
                    from,
                    to: next_phase,
                },
            });
        }

        // The course command is recomputed at the guidance rate and extrapolated at its last
        // rate in between (a loiter turns the command steadily; the controller sees a ramp).
        let (course_cmd, heading_cmd) = if phase_changed
            || t + 1e-9 >= self.next_guidance_s
            || self.last_guidance_s.is_none()
        {
            self.carrot = None;
            let course_cmd = match self.phase {
                Phase::Homing | Phase::Unguided => {
                    let (an, ae) = self
                        .loiter
                        .map_or((0.0, 0.0), |l| (l.centre_north_m, l.centre_east_m));
                    self.carrot = Some(Waypoint {
                        north_m: an,
                        east_m: ae,
                        altitude_m: h,
                        time_s: t,
                        phase: self.phase,
                        bank_rad: 0.0,
                    });
                    bearing_rad(n, e, an, ae)
                }
                Phase::EnergyManagement => {
                    let l = *self
                        .loiter
                        .get_or_insert_with(|| Loiter::choose(&model(), n, e, course));
                    l.course_rad(n, e, loiter_radius)
                }
                Phase::TerminalApproach => {
                    if t + 1e-9 >= self.next_weave_update_s || self.weave_offset.is_none() {
                        let off = Weave::offset(&model(), n, e, h);
                        // The excess the weave works on, for the telemetry.
                        self.excess_m = off.excess_m;
                        self.weave_offset = Some(off);
                        self.next_weave_update_s = t + g.weave_update_interval_s;
                    }
                    let off = self.weave_offset.expect("set above");
                    let weave = self.weave.get_or_insert_with(|| Weave::start(n, e, course));
                    weave.steer(g, n, e, &off)
                }
                Phase::Flare => self.flare_course_rad,
            };
            let vh = m.airspeed_m_s * titan_env::fastmath::sin_cos(m.flight_path_angle_rad).1;
            let heading_cmd = wind_corrected_heading(course_cmd, vh, w.x, w.y);
            let max_rate = self.config.control.max_desired_rate_rad_s;
            self.guidance_rate_rad_s = match self.last_guidance_s {
                Some(t0) if !phase_changed && t > t0 => {
                    (wrap_pi(heading_cmd - self.held_heading_cmd_rad) / (t - t0))
                        .clamp(-max_rate, max_rate)
                }
                _ => 0.0,
            };
            self.held_course_cmd_rad = course_cmd;
            self.held_heading_cmd_rad = heading_cmd;
            self.last_guidance_s = Some(t);
            self.next_guidance_s = t + g.guidance_update_interval_s;
            (course_cmd, heading_cmd)
        } else {
            let ahead = self.guidance_rate_rad_s * (t - self.last_guidance_s.unwrap_or(t));
            (
                wrap_pi(self.held_course_cmd_rad + ahead),
                wrap_pi(self.held_heading_cmd_rad + ahead),
            )
        };
        let delta_a = self
            .controller
            .command_at(heading_cmd, m.heading_rad, m.airspeed_m_s, dt);
        let delta_s = if self.phase == Phase::Flare {
            g.flare_delta_s
        } else {
            0.0
        };
        (delta_a, delta_s, course_cmd, heading_cmd, self.excess_m)
    }

    /// Records what [`Gnc::telemetry`] needs of this tick's inputs (the rest it derives from
    /// the estimators when asked).
    #[allow(clippy::too_many_arguments)]
    fn fill_telemetry(
        &mut self,
        truth: &TruthSample,
        m: &Measurements,
        delta_a: f64,
        delta_s: f64,
        course_cmd: f64,
        heading_cmd: f64,
        excess: f64,
    ) {
        let tel = &mut self.telemetry;
        tel.time_s = truth.time_s;
        tel.phase = self.phase;
        tel.position_true_ned_m = truth.position_ned_m;
        tel.altitude_true_m = truth.altitude_m;
        tel.velocity_meas_ned_m_s = m.velocity_ned_m_s;
        tel.wind_true_ned_m_s = truth.wind_ned();
        tel.density_true_kg_m3 = truth.density_kg_m3;
        tel.heading_cmd_rad = heading_cmd;
        tel.heading_meas_rad = m.heading_rad;
        tel.heading_true_rad = truth.heading_rad;
        tel.course_cmd_rad = course_cmd;
        tel.energy_excess_m = excess;
        tel.carrot = self.carrot;
        tel.altimeter_locked = m.altimeter_m.is_some();
        tel.nav_fix_received = m.nav_fix_ned_m.is_some();
        tel.delta_a = delta_a;
        tel.delta_s = delta_s;
    }
}
