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

use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::point_mass::PointMassParams;

pub use config::{GncConfig, GncMode};
pub use events::{GncEvent, GncEventKind, ReplanReason};
pub use screen::{FROZEN_REPEATS, SensorChannel, SensorFaultKind};
pub use telemetry::{GncOutput, Telemetry};

use crate::brake_monitor::{BrakeLine, BrakeMonitor, BrakeVerdict, recovery_command};
use crate::calibration::GlideCalibration;
use crate::controller::{ControllerConfig, HeadingController};
use crate::density_estimator::{DensityEstimator, DensityEstimatorConfig};
use crate::error::GncError;
use crate::guidance::{Loiter, Phase, PlanningWind, Weave, WeaveOffset};
use crate::navigation::NavFilter;
use crate::planner::{EnergyPattern, Plan, Planner, Waypoint};
use crate::rate;
use crate::sensors::{FlatTextured, Measurements, NavHandover, SurfaceView};
use crate::wind_estimator::{WindEstimator, WindEstimatorConfig};

/// A failed line holding less than this pull (fraction of full deflection) leaves no turn to its
/// side: the controller turns the other way only.
const ONE_WAY_BELOW_PULL: f64 = 0.05;

/// The GNC system of one run.
#[derive(Debug, Clone)]
pub struct Gnc {
    config: GncConfig,
    surface: Arc<dyn SurfaceView>,
    nav: NavFilter,
    wind: WindEstimator,
    density: DensityEstimator,
    planner: Planner,
    plan: Plan,
    controller: HeadingController,
    calibration: GlideCalibration,
    planning_params: PointMassParams,
    last_delta_a: f64,
    last_delta_s: f64,
    brakes: BrakeMonitor,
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
    last_airspeed_m_s: f64,
    /// The onboard map's elevation under the navigation's position at its latest update, m
    /// above the reference sphere: what the altimeter's range is measured from.
    terrain_m: f64,
    /// The onboard map's elevation at the target, m above the reference sphere: the ground
    /// the planner and the energy management land on
    /// ([`crate::guidance::PlanningModel::ground_altitude_m`]).
    target_ground_m: f64,
    screen: screen::Screen,
    events: Vec<GncEvent>,
    telemetry: Telemetry,
}

impl Gnc {
    /// A GNC system with a validated configuration, whose onboard map is flat textured
    /// ground.
    pub fn new(config: GncConfig) -> Result<Self, GncError> {
        Self::with_surface(config, Arc::new(FlatTextured))
    }

    /// A GNC system with a validated configuration and the onboard surface map `surface`
    /// (the terrain the altimeter ranges to, where the camera can match images, and the
    /// ground the guidance lands on: its elevation at the target, and under the vehicle for
    /// the flare).
    pub fn with_surface(
        config: GncConfig,
        surface: Arc<dyn SurfaceView>,
    ) -> Result<Self, GncError> {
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
        let brakes = BrakeMonitor::new(config.fault_detection)?;
        let screen = screen::Screen::new(&config.sensors);
        let base_wind = PlanningWind::new(
            config.guidance.wind_prior,
            [0.0; 2],
            0.0,
            config.guidance.wind_correlation_length_m,
        );
        // The target is the origin of the target NED frame.
        let target_ground_m = surface.elevation_m(0.0, 0.0);
        let phase = match config.mode {
            GncMode::Guided => Phase::Homing,
            GncMode::Off { .. } => Phase::Unguided,
        };
        Ok(Self {
            config,
            surface,
            nav,
            wind,
            density,
            planner: Planner::new(),
            plan: Plan::default(),
            controller,
            calibration,
            planning_params,
            last_delta_a: 0.0,
            last_delta_s: 0.0,
            brakes,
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
            last_airspeed_m_s: f64::NAN,
            terrain_m: 0.0,
            target_ground_m,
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

    /// The navigation filter.
    pub fn navigation(&self) -> &NavFilter {
        &self.nav
    }

    /// One GNC cycle on the measurements `m` of this tick: screen them, run the navigation
    /// filter and the estimators on them, replan if due, and return the commands. Call at
    /// [`Gnc::period_s`] intervals (the loop adapts to the actual time step); the first
    /// measurements should carry the navigation hand-over.
    pub fn tick(&mut self, m: &Measurements) -> GncOutput {
        self.events.clear();
        let mut m = *m;
        let t = m.time_s;
        let dt = self.last_time_s.map_or(0.0, |t0| (t - t0).max(0.0));
        self.last_time_s = Some(t);

        let events = &mut self.events;
        let nav_range = self.nav.altitude_m() - self.terrain_m;
        let accepted = self
            .screen
            .screen(&mut m, nav_range, self.nav.sigma_m()[2], |c| {
                events.push(GncEvent {
                    time_s: t,
                    kind: GncEventKind::SensorFault {
                        channel: c.channel,
                        fault: c.fault,
                        active: c.active,
                    },
                })
            });
        let substituted = !(accepted.imu && accepted.air);
        self.navigate(&m, accepted.imu, accepted.air);
        let airspeed = if accepted.air {
            m.airspeed_m_s
        } else {
            // Without air data: the navigation's velocity less the wind estimate.
            (self.nav.velocity_ned() - self.wind.estimate()).norm()
        };
        self.last_airspeed_m_s = airspeed;
        let obs = self
            .nav
            .observe(t, airspeed, m.altimeter_m, m.nav_fix_ne_m.is_some());
        let air = obs.air_kinematics();
        // The wind estimate and the glide calibration learn from the difference of the
        // inertial and the air-relative velocity: a substituted one would teach them their
        // own estimate.
        if !substituted {
            self.wind
                .add_sample(obs.velocity_ned_m_s - air.velocity_ned_m_s);
        }
        let h_est = self.nav.altitude_m();
        // Eq. 12 on the altimeter's range, calibrated by the filter's estimate of its bias.
        let k_alt = 1.0 + self.nav.altimeter_bias();
        self.density.update(
            obs.altimeter_m
                .map_or(h_est, |range| range / k_alt + self.terrain_m),
        );
        self.sensor_events(&m, h_est);
        let climb =
            titan_env::frame::climb_rate_m_s(&self.nav.position_ned(), &obs.velocity_ned_m_s);
        if !substituted {
            self.calibration
                .update(&obs, &air, self.last_delta_a, h_est, climb, dt);
        }
        self.planning_params = self.calibration.params();

        // The flare's deep symmetric pull is outside the turn model the monitor fits.
        if accepted.imu && self.config.mode == GncMode::Guided && self.phase < Phase::Flare {
            self.monitor_brakes(&m, airspeed);
        }

        let (mut delta_a, mut delta_s, course_cmd, heading_cmd, excess) = match self.config.mode {
            GncMode::Off { delta_a, delta_s } => (delta_a, delta_s, f64::NAN, f64::NAN, f64::NAN),
            GncMode::Guided => self.guide(&obs, air.sin_cos_gamma.1, dt),
        };
        if !accepted.imu && self.config.mode == GncMode::Guided {
            // Without the IMU the attitude, and so the heading, is unknown: fly straight
            // rather than steer on a stale heading (the brakes, flare included, still follow
            // the altitude).
            delta_a = 0.0;
        }

        self.last_delta_a = delta_a;
        self.last_delta_s = delta_s;
        if let Some(v) = self.brakes.verdict() {
            // The controller's delta_a is the turn it wants; the healthy line alone gives it.
            (delta_a, delta_s) = recovery_command(v.line, v.held_pull, delta_a);
        }
        self.fill_telemetry(&obs, delta_a, delta_s, course_cmd, heading_cmd, excess);
        GncOutput {
            delta_a,
            delta_s,
            phase: self.phase,
            unreachable: self.unreachable,
        }
    }

    /// The brake monitor's tick on the IMU's rates about the local vertical (less the filter's
    /// gyro bias) and the airspeed `airspeed` (m/s), against the pulls commanded last tick; on a
    /// verdict, an event, and a one-way controller if the failed line holds (almost) nothing.
    fn monitor_brakes(&mut self, m: &Measurements, airspeed: f64) {
        let dt = m.imu.dt_s;
        if dt <= 0.0 {
            return;
        }
        let w_body = m.imu.delta_theta_body_rad / dt - self.nav.gyro_bias();
        let heading_rate = (self.nav.attitude() * w_body).z;
        let pulls = parafoil_dyn::Controls::new(self.last_delta_a, self.last_delta_s).left_right();
        if let Some(v) = self.brakes.update(
            m.time_s,
            dt,
            pulls,
            heading_rate,
            airspeed,
            self.nav.altitude_m(),
        ) {
            if v.held_pull < ONE_WAY_BELOW_PULL {
                // Only the healthy line's side is left to turn to.
                self.controller.turn_one_way(v.line == BrakeLine::Left);
            }
            self.events.push(GncEvent {
                time_s: m.time_s,
                kind: GncEventKind::BrakeFault {
                    line: v.line,
                    held_pull: v.held_pull,
                },
            });
        }
    }

    /// The loiter `l`, circling the way the vehicle can still turn once a brake line that
    /// holds (almost) no pull has failed (clockwise is turning right).
    fn oriented(&self, mut l: Loiter) -> Loiter {
        if let Some(v) = self.brakes.verdict()
            && v.held_pull < ONE_WAY_BELOW_PULL
        {
            l.clockwise = v.line == BrakeLine::Left;
        }
        l
    }

    /// The brake monitor's verdict, once it has found a line failed.
    pub fn brake_verdict(&self) -> Option<BrakeVerdict> {
        self.brakes.verdict()
    }

    /// The navigation filter's cycle on the screened measurements `m`: started from the
    /// hand-over on the first tick, then propagated by the IMU (or, without it, dead-reckoned
    /// on the airspeed along the last attitude plus the wind estimate), and corrected on its
    /// own clock.
    fn navigate(&mut self, m: &Measurements, imu_ok: bool, air_ok: bool) {
        let t = m.time_s;
        if !self.nav.is_initialized() {
            let h = m.handover.unwrap_or_else(|| {
                // No hand-over: start at the fix (or the target) at the altimeter's height
                // above the map's terrain there (or on that terrain without a lock).
                let fix = m.nav_fix_ne_m.unwrap_or_default();
                let terrain = self.surface.elevation_m(fix.x, fix.y);
                NavHandover {
                    north_m: fix.x,
                    east_m: fix.y,
                    altitude_m: m.altimeter_m.unwrap_or(0.0) + terrain,
                    velocity_ned_m_s: Vector3::zeros(),
                    attitude: UnitQuaternion::identity(),
                }
            });
            self.nav.start(t, &h);
        } else {
            let fallback = if imu_ok {
                Vector3::zeros()
            } else {
                let va = if air_ok {
                    m.airspeed_m_s
                } else {
                    self.last_airspeed_m_s
                };
                let dir = self.nav.attitude() * self.nav.trim_air_direction_body();
                let v = dir * va + self.wind.estimate();
                if v.iter().all(|c| c.is_finite()) {
                    v
                } else {
                    self.nav.velocity_ned()
                }
            };
            self.nav.propagate(t, imu_ok.then_some(&m.imu), fallback);
        }
        if let Some(fix) = m.nav_fix_ne_m {
            self.nav.queue_fix(m.nav_fix_time_s, fix);
        }
        if self.nav.update_due() {
            let p = self.nav.position_ned();
            self.terrain_m = self.surface.elevation_m(p.x, p.y);
            let air = air_ok.then_some(m.airspeed_m_s);
            if self.nav.update(m.altimeter_m, self.terrain_m, air) {
                self.push(t, GncEventKind::NavFixRejected);
            }
        }
    }

    fn sensor_events(&mut self, m: &Measurements, h_est: f64) {
        let t = m.time_s;
        let locked = m.altimeter_m.is_some();
        if locked != self.altimeter_locked {
            self.altimeter_locked = locked;
            self.push(t, GncEventKind::AltimeterLock { locked });
        }
        let f = &self.config.sensors.nav_fix;
        let period = 1.0 / f.rate_hz;
        if m.nav_fix_ne_m.is_some() {
            self.last_fix_time_s = Some(t);
            if self.fix_outage {
                self.fix_outage = false;
                self.push(t, GncEventKind::NavFixOutage { active: false });
            }
        } else if !self.fix_outage {
            // Counted from the first tick: the first image's fix is still being processed.
            let since = t - *self.last_fix_time_s.get_or_insert(t);
            // Single failed matches are expected; three in a row over ground the onboard
            // map says the camera can match, below its acquisition altitude, are an outage.
            if since > 3.5 * period + 1e-9 && self.fix_expected(h_est) {
                self.fix_outage = true;
                self.push(t, GncEventKind::NavFixOutage { active: true });
            }
        }
    }

    /// Whether the onboard map and the camera model say a fix can be made at the navigation
    /// estimate (altitude `h_est` m).
    #[cold]
    fn fix_expected(&self, h_est: f64) -> bool {
        let f = &self.config.sensors.nav_fix;
        let p = self.nav.position_ned();
        let range = (h_est - self.terrain_m).max(0.0);
        h_est <= f.max_altitude_m
            && self
                .surface
                .textured_fraction(p.x, p.y, range * f.half_fov_rad.tan())
                >= f.min_textured_fraction
    }
}
