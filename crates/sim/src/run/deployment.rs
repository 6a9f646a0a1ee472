//! A run up to its parafoil deployment, shared by every vehicle model's run loop: the random
//! streams and models set up, the drogue stage flown, the GNC and sensors built and the
//! trimmed glide at the deployment point ([`deploy`]); how a loop integrates between GNC
//! ticks ([`StepPlan`]); and the environment's expansion about a step's start
//! ([`extend_and_expand`]). The loops (`flight`, `glide`, `multibody`) depend on this module,
//! never the other way round.

use gnc::{Gnc, SensorRngs, Sensors};
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::drogue::DrogueParams;
use parafoil_dyn::{Controls, SixDof, SixDofState, trim};
use rand_chacha::ChaCha8Rng;
use titan_env::{
    Atmosphere, EnvSample, EnvSampler, Gravity, LocalExpansion, WindPerturbation, frame,
};

use super::descent::{Air, Floor, descend, drifting_start};
use super::rng::{Purpose, stream};
use super::ticker::Ticker;
use super::{EventKind, Observer, RunEvent, RunResult, RunStatus};
use crate::scenario::file::VehicleModel;
use crate::{Scenario, ScenarioError};

/// A run set up to its deployment ([`deploy`], `Flight::start`): flying under its parafoil, or already over (a drogue
/// stage that never reached deployment).
// Built once per run and matched at once: boxing the larger variant would save nothing.
#[allow(clippy::large_enum_variant)]
pub(super) enum Started<F> {
    Flying(F),
    Ended(RunResult),
}

/// A run at parafoil deployment, before its dynamics are chosen: the random streams and
/// models set up, the drogue stage (if any) flown, the GNC and sensors built, the trimmed
/// glide at the deployment point and the direction and airspeed the canopy opens with.
pub(super) struct Deployment<'o, O: Observer + ?Sized> {
    pub(super) model: SixDof,
    pub(super) perturbation: WindPerturbation,
    pub(super) turbulence_rng: ChaCha8Rng,
    pub(super) ticker: Ticker<'o, O>,
    /// Deployment time, s.
    pub(super) t: f64,
    /// Deployment point, m (NED).
    pub(super) position_ned_m: Vector3<f64>,
    /// The straight trimmed glide there.
    pub(super) trim: parafoil_dyn::Trim,
    /// Heading the canopy opens at, rad from north.
    pub(super) heading_rad: f64,
    /// Airspeed it opens with, m/s.
    pub(super) airspeed_m_s: f64,
    /// Wind at the deployment point, m/s (NED).
    pub(super) wind_ned_m_s: Vector3<f64>,
}

impl<O: Observer + ?Sized> Deployment<'_, O> {
    /// The rigid body as the canopy opens: at the deployment point, in the trimmed glide's
    /// attitude turned to the opening heading, at the opening airspeed in the wind there,
    /// controls neutral.
    pub(super) fn opening_state(&self) -> SixDofState {
        let (roll, pitch, _) = self.trim.state.attitude.euler_angles();
        let attitude = UnitQuaternion::from_euler_angles(roll, pitch, self.heading_rad);
        let air_body =
            self.trim.state.velocity_body_m_s * (self.airspeed_m_s / self.trim.airspeed_m_s);
        SixDofState {
            position_ned_m: self.position_ned_m,
            velocity_body_m_s: air_body + attitude.inverse() * self.wind_ned_m_s,
            attitude,
            rates_body_rad_s: Vector3::zeros(),
            deflection: Controls::NEUTRAL,
        }
    }
}

/// Sets up run `run` of campaign `seed` to its parafoil deployment: random streams, the drogue
/// stage if any, the trimmed glide at deployment and the GNC.
pub(super) fn deploy<'o, O: Observer + ?Sized>(
    scenario: &Scenario,
    seed: u64,
    run: u64,
    observer: &'o mut O,
) -> Result<Started<Deployment<'o, O>>, ScenarioError> {
    let invalid = |field: &str, e: String| ScenarioError::Invalid {
        field: field.to_owned(),
        message: e,
    };
    let env = &scenario.environment;
    let mission = &scenario.mission;
    let model = SixDof::new(&scenario.vehicle).map_err(|e| invalid("vehicle", e.to_string()))?;

    let mut profile_rng = stream(seed, run, Purpose::WindLargeScale);
    let mut turbulence_rng = stream(seed, run, Purpose::Turbulence);
    let mut perturbation = WindPerturbation::new(&scenario.perturbations, &mut profile_rng)
        .map_err(|e| invalid("environment.wind.perturbations", e.to_string()))?;
    let sensor_rngs: SensorRngs<ChaCha8Rng> = SensorRngs {
        imu: stream(seed, run, Purpose::Imu),
        air_data: stream(seed, run, Purpose::AirDataSensor),
        altimeter: stream(seed, run, Purpose::Altimeter),
        nav_fix: stream(seed, run, Purpose::NavFix),
    };
    let p_start = mission.initial_position_ned_m;
    let alt_start = mission.initial_altitude_m;
    // The turbulence clock starts with the run.
    perturbation.advance(
        0.0,
        mission.initial_airspeed_m_s,
        alt_start,
        &mut turbulence_rng,
    );
    let mut events = Vec::new();

    // Optional drogue stage: an unguided drag-area point mass down to parafoil deployment.
    let (p0, drogue_velocity, t_deploy) = match &mission.drogue {
        None => (p_start, None, 0.0),
        Some(stage) => {
            let mass = scenario.vehicle.canopy.mass_kg + scenario.vehicle.payload.mass_kg;
            let params =
                DrogueParams::from_mass_per_drag_area(mass, stage.mass_per_drag_area_kg_m2)
                    .map_err(|e| invalid("mission.drogue", e.to_string()))?;
            let start = drifting_start(env, &perturbation, &params, p_start);
            events.push(RunEvent {
                time_s: 0.0,
                kind: EventKind::Drogue,
                detail: format!(
                    "drogue descent from {alt_start:.0} m, {:.0} m N, {:.0} m E of the target",
                    p_start.x, p_start.y
                ),
            });
            let mut air = Air {
                env,
                perturbation: &mut perturbation,
                turbulence_rng: &mut turbulence_rng,
            };
            match descend(
                &mut air,
                &params,
                (start, 0.0),
                Floor::Altitude(stage.parafoil_deploy_altitude_m),
                mission.max_flight_time_s,
                stage.step_s,
            ) {
                Some((s, t)) => (s.position_ned_m, Some(s.velocity_ned_m_s), t),
                None => {
                    return Ok(Started::Ended(stage_failure(
                        scenario,
                        "the drogue did not reach the parafoil deployment altitude in time",
                        events,
                    )));
                }
            }
        }
    };
    let alt0 = frame::altitude_m(&p0);
    let rho0 = env.density_scale * env.atmosphere.density_kg_m3(alt0);
    let g0 = env.gravity.gravity_m_s2(alt0);
    let trim0 = trim(&model, rho0, g0, &Controls::NEUTRAL)
        .map_err(|e| invalid("vehicle", format!("no trimmed glide at deployment: {e}")))?;
    // The GNC knows the nominal design only; the run's hardware measures its truth.
    // The map is onboard (the GNC plans and navigates on it) and is also the surface the
    // sensors see: one shared copy.
    let surface: std::sync::Arc<dyn gnc::SurfaceView> = scenario.surface().clone();
    let mut config = scenario.gnc().clone();
    if scenario.vehicle_model == VehicleModel::PointMass {
        // The point mass turns through its own bank model, not the rigid body's spiral mode
        // that the brake monitor's turn model describes: its fits read healthy lines as weak.
        config.fault_detection.enabled = false;
    }
    let gnc =
        Gnc::with_surface(config, surface.clone()).map_err(|e| invalid("gnc", e.to_string()))?;
    let sensors = Sensors::over(scenario.sensors.clone(), surface).map_err(|e| match &e {
        gnc::GncError::InvalidConfig { field, .. } => {
            invalid(&format!("gnc.{field}"), format!("dispersed hardware: {e}"))
        }
        _ => invalid("gnc.sensors", e.to_string()),
    })?;

    // Deployment: the canopy opens in its trimmed glide attitude, at the initial heading (or,
    // after a drogue, pointing at the target) and at the initial airspeed (or the drogue's
    // airspeed), carried by the local wind. The mismatch with the trimmed airspeed is the
    // deployment transient; the inflation itself is not modelled.
    let wind0 = env
        .sampler(Some(&perturbation))
        .sample(t_deploy, &p0, &Vector3::zeros())
        .wind_ned_m_s;
    let (heading0, airspeed0) = match drogue_velocity {
        None => (mission.initial_heading_rad, mission.initial_airspeed_m_s),
        Some(v) => ((-p0.y).atan2(-p0.x), (v - wind0).norm()),
    };
    events.push(RunEvent {
        time_s: t_deploy,
        kind: EventKind::Deploy,
        detail: format!(
            "parafoil deployed at {:.0} m, {:.0} m N, {:.0} m E of the target",
            alt0, p0.x, p0.y
        ),
    });
    for e in &events {
        observer.event(e);
    }
    let ticker = Ticker {
        gnc,
        sensors,
        sensor_rngs,
        last_truth: None,
        observer,
        events,
        actuator_limit: scenario.vehicle.actuator.max_deflection,
        ticks: 0,
        sum_abs_da: 0.0,
        travel_da: 0.0,
        saturated_ticks: 0,
        last_cmd: Controls::NEUTRAL,
        deploy_ned_m: p0,
        deploy_altitude_m: alt0,
        unreachable: None,
        plans_seen: 0,
        faults: super::faults::Faults::new(&scenario.faults),
    };
    Ok(Started::Flying(Deployment {
        model,
        perturbation,
        turbulence_rng,
        ticker,
        t: t_deploy,
        position_ned_m: p0,
        trim: trim0,
        heading_rad: heading0,
        airspeed_m_s: airspeed0,
        wind_ned_m_s: wind0,
    }))
}

/// How the run loop integrates between GNC ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPlan {
    /// The integration step actually taken, s.
    pub step_s: f64,
    /// Whole steps per GNC tick (1 when a step spans two ticks).
    pub substeps: usize,
    /// Whether each step spans two GNC periods, with the second tick at its midpoint
    /// ([`SixDof::step_across_tick`]).
    pub across_tick: bool,
}

impl StepPlan {
    /// The plan for a GNC period `period_s` (s) and a requested step `step_s` (s): two
    /// periods per step when `step_s` is (up to rounding) at least twice the period; otherwise
    /// the largest whole fraction of the period not above `step_s` (the period itself for any
    /// `step_s` between one and two periods).
    pub fn new(period_s: f64, step_s: f64) -> Self {
        if step_s >= 2.0 * period_s * (1.0 - 1e-9) {
            return Self {
                step_s: 2.0 * period_s,
                substeps: 1,
                across_tick: true,
            };
        }
        let substeps = (period_s / step_s * (1.0 - 1e-9)).ceil().max(1.0);
        Self {
            step_s: period_s / substeps,
            substeps: substeps as usize,
            across_tick: false,
        }
    }
}

/// Extends the turbulence to `t + h_draw` and expands the environment about the step's start
/// point ([`LocalEnv`]): the later RK4 stages of the step sample that expansion, which is
/// exact in time and first-order in the stage's displacement of a metre or two. Returns the
/// expansion, detached from the perturbation state, and the sample at the start (the sensors'
/// truth and the first RK4 stage), which carries the rate of the interval being integrated.
///
/// A new turbulence sample takes the AR(1) coefficient of the airspeed at the sample before
/// it, which is the current time here (the runner's steps start on the turbulence clock's
/// ticks, or between them for steps shorter than its interval, which then draw nothing new):
/// the draws do not depend on the integration step, so step halving compares like with like.
/// The value at `t` needs only samples up to `t`, so the airspeed is known before the draw.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn extend_and_expand(
    env: &titan_env::Environment,
    perturbation: &mut WindPerturbation,
    turbulence_rng: &mut ChaCha8Rng,
    t: f64,
    h_draw: f64,
    position_ned_m: &Vector3<f64>,
    velocity_ned_m_s: &Vector3<f64>,
) -> (LocalExpansion, EnvSample) {
    let before = env.sampler(Some(&*perturbation)).around(t, position_ned_m);
    let wind = before
        .sample(t, position_ned_m, velocity_ned_m_s)
        .wind_ned_m_s;
    let expansion = before.detach();
    perturbation.advance(
        t + h_draw,
        (velocity_ned_m_s - wind).norm(),
        frame::altitude_m(position_ned_m),
        turbulence_rng,
    );
    let sample = expansion
        .attach(perturbation, t)
        .sample(t, position_ned_m, velocity_ned_m_s);
    (expansion, sample)
}

/// The result of a run whose drogue stage never reached parafoil deployment.
pub(super) fn stage_failure(
    scenario: &Scenario,
    reason: &str,
    mut events: Vec<RunEvent>,
) -> RunResult {
    let t_end = scenario.mission.max_flight_time_s;
    events.push(RunEvent {
        time_s: t_end,
        kind: EventKind::Timeout,
        detail: reason.to_owned(),
    });
    RunResult::not_flown(
        scenario,
        RunStatus::Timeout,
        reason.to_owned(),
        t_end,
        f64::NAN,
        events,
    )
}
