//! The top-level GNC loop the runner calls at the GNC rate: sensors -> navigation, wind and
//! density estimators -> planner (only while homing: on a clock, on arrival at the terminal
//! entry distance, and on wind-estimate or tracking errors while the loiter decision is close)
//! -> phase logic (the excess glide distance on its schedule) -> guidance laws (at the
//! guidance rate, extrapolated in between) -> heading controller (every tick). The GNC sees
//! only measurements and its own configuration: the nominal design, the sensor models it
//! assumes, its priors. The truth stays with the runner, which measures it with the run's
//! [`crate::Sensors`].
//!
//! Per tick the loop does not allocate, except when it replans (and then only while the plan's
//! waypoint buffer grows beyond its largest size so far).
//!
//! The parts: [`config`] (the complete configuration), [`events`] (what a tick reports),
//! [`telemetry`] (the commands and the logged estimates), and the loop's stages as `impl Gnc`
//! blocks: replanning (`replan.rs`) and phase logic with the guidance laws (`guide.rs`).

pub mod config;
pub mod events;
mod guide;
mod replan;
pub mod screen;
pub mod telemetry;

use parafoil_dyn::point_mass::PointMassParams;

pub use config::{GncConfig, GncMode};
pub use events::{GncEvent, GncEventKind, ReplanReason};
pub use screen::{FROZEN_REPEATS, SensorChannel, SensorFaultKind};
pub use telemetry::{GncOutput, Telemetry};

use crate::calibration::GlideCalibration;
use crate::controller::{ControllerConfig, HeadingController};
use crate::density_estimator::{DensityEstimator, DensityEstimatorConfig};
use crate::error::GncError;
use crate::guidance::{Loiter, Phase, PlanningWind, Weave, WeaveOffset};
use crate::navigation::NavFilter;
use crate::planner::{EnergyPattern, Plan, Planner, Waypoint};
use crate::rate;
use crate::sensors::Measurements;
use crate::wind_estimator::{WindEstimator, WindEstimatorConfig};

/// The GNC system of one run.
#[derive(Debug, Clone)]
pub struct Gnc {
    config: GncConfig,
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
    screen: screen::Screen,
    events: Vec<GncEvent>,
    telemetry: Telemetry,
}

impl Gnc {
    /// A GNC system with a validated configuration.
    pub fn new(config: GncConfig) -> Result<Self, GncError> {
        config.validate()?;
        let nav = NavFilter::new(config.navigation, &config.sensors)?;
        // The per-sample filters keep their designed time behaviour at this tick rate.
        let rate = config.rate_hz;
        let wind = WindEstimator::new(WindEstimatorConfig {
            window_samples: rate::window_samples_at(config.wind.window_samples, rate),
        })?;
        let density = DensityEstimator::new(DensityEstimatorConfig {
            beta: rate::fading_memory_at(config.density.beta, rate),
            ..config.density.clone()
        })?;
        let (heading_filter_alpha, heading_filter_beta) = rate::alpha_beta_at(
            config.control.heading_filter_alpha,
            config.control.heading_filter_beta,
            rate,
        );
        let controller = HeadingController::new(ControllerConfig {
            heading_filter_alpha,
            heading_filter_beta,
            ..config.control
        })?;
        let calibration = GlideCalibration::new(
            config.calibration,
            config.vehicle,
            config.density.model.clone(),
        )?;
        let planning_params = calibration.params();
        let screen = screen::Screen::new(&config.sensors);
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
            screen,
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

    /// The current plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Plans made so far (the current plan is the latest; 0 before the first).
    pub fn plan_count(&self) -> u32 {
        self.telemetry.plan_count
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

    /// One GNC cycle on the measurements `m` of this tick: update the estimators, replan if
    /// due, and return the commands. Call at [`Gnc::period_s`] intervals (the loop adapts to the
    /// actual time step); the first measurements must carry the navigation hand-over.
    pub fn tick(&mut self, m: &Measurements) -> GncOutput {
        self.events.clear();
        let mut m = *m;
        let t = m.time_s;
        let dt = self.last_time_s.map_or(0.0, |t0| (t - t0).max(0.0));
        self.last_time_s = Some(t);

        let events = &mut self.events;
        self.screen.screen(
            &mut m,
            self.wind.estimate(),
            self.nav.altitude_m(),
            self.nav.sigma_m()[2],
            |c| {
                events.push(GncEvent {
                    time_s: t,
                    kind: GncEventKind::SensorFault {
                        channel: c.channel,
                        fault: c.fault,
                        active: c.active,
                    },
                })
            },
        );
        let substituted = self.screen.substituted();

        self.nav.update(&m);
        let air = m.air_kinematics();
        // The wind estimate and the glide calibration learn from the difference of the two
        // velocity sources: a substituted one would teach them their own estimate.
        if !substituted {
            self.wind
                .add_sample(m.velocity_ned_m_s - air.velocity_ned_m_s);
        }
        self.density
            .update(m.altimeter_m.unwrap_or_else(|| self.nav.altitude_m()));
        self.sensor_events(&m);
        let h_est = self.nav.altitude_m();
        let climb = titan_env::frame::climb_rate_m_s(&self.nav.position_ned(), &m.velocity_ned_m_s);
        if !substituted {
            self.calibration
                .update(&m, &air, self.last_delta_a, h_est, climb, dt);
        }
        self.planning_params = self.calibration.params();

        let (mut delta_a, delta_s, course_cmd, heading_cmd, excess) = match self.config.mode {
            GncMode::Off { delta_a, delta_s } => (delta_a, delta_s, f64::NAN, f64::NAN, f64::NAN),
            GncMode::Guided => self.guide(&m, air.sin_cos_gamma.1, dt),
        };
        if self.screen.blind() && self.config.mode == GncMode::Guided {
            // Without a velocity source the heading is unknown: fly straight on the heading
            // of the last good data rather than steer on stale values (the brakes, flare
            // included, still follow the altitude).
            delta_a = 0.0;
        }

        self.last_delta_a = delta_a;
        self.fill_telemetry(&m, delta_a, delta_s, course_cmd, heading_cmd, excess);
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
}
