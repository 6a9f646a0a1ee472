//! One run, from the scenario to its result: [`fly`] sets it up to its parafoil deployment
//! (`deployment`, with the drogue stage) and hands it to its vehicle model's run loop: the
//! multirate rigid-body loop ([`flight`]), the point mass's (`glide`) or the multibody
//! model's (`multibody`). The loops share the protocol of a step across a GNC tick (`across`,
//! also what several runs in SIMD lanes use: [`batch`]), the GNC tick and its bookkeeping
//! (`ticker`), the parachute descent loop ([`descent`]) and the per-run random streams
//! ([`rng`]). Every arrow points one way: this module dispatches to the loops, the loops use
//! `deployment`, and nothing there calls back.
//!
//! A run reports to an [`Observer`] ([`Sample`]s at each GNC tick, [`RunEvent`]s) and ends in
//! a [`RunResult`] with its [`RunStatus`].

mod across;
pub mod batch;
mod deployment;
pub mod descent;
mod faults;
pub mod flight;
mod glide;
mod multibody;
mod plant;
pub mod rng;
mod ticker;

use gnc::Phase;
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{AeroOutput, Controls, SixDofState};
use serde::Serialize;
use titan_env::EnvSample;

use crate::scenario::file::VehicleModel;
use crate::{Scenario, ScenarioError};

pub use deployment::StepPlan;

/// Flies one descent of `scenario` with random streams of campaign `seed`, run `run`,
/// reporting to `observer`.
///
/// # Errors
/// Only for a scenario the models reject (e.g. a vehicle that cannot trim); a run that
/// diverges or times out is an `Ok` result with that status.
pub fn fly<O: Observer + ?Sized>(
    scenario: &Scenario,
    seed: u64,
    run: u64,
    observer: &mut O,
) -> Result<RunResult, ScenarioError> {
    match scenario.vehicle_model {
        VehicleModel::PointMass => {
            return glide::fly_point_mass(scenario, seed, run, observer);
        }
        VehicleModel::Multibody9Dof => {
            let kind = parafoil_dyn::JointKind::NineDof;
            return multibody::fly_multibody(scenario, kind, seed, run, observer);
        }
        VehicleModel::Multibody8Dof => {
            let kind = parafoil_dyn::JointKind::EightDof;
            return multibody::fly_multibody(scenario, kind, seed, run, observer);
        }
        VehicleModel::Rigid6Dof => {}
    }
    let mut flight = match flight::Flight::start(scenario, seed, run, observer)? {
        deployment::Started::Flying(flight) => flight,
        deployment::Started::Ended(result) => return Ok(result),
    };
    loop {
        if let Some(result) = flight.advance() {
            return Ok(result);
        }
    }
}

/// How a run ended. A physical failure is a status, never an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// Touched down; the target was reachable.
    Landed,
    /// Touched down, but guidance had found the target out of reach and flew to the closest
    /// reachable point.
    Unreachable,
    /// The state became non-finite or unphysical.
    Diverged,
    /// Still flying at the scenario's `mission.max_flight_time_s`.
    Timeout,
    /// The run could not start (e.g. a dispersed vehicle with no trimmed glide).
    Error,
}

impl RunStatus {
    /// The snake-case name used in files (`landed`, `unreachable`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Landed => "landed",
            Self::Unreachable => "unreachable",
            Self::Diverged => "diverged",
            Self::Timeout => "timeout",
            Self::Error => "error",
        }
    }

    /// Whether the run reached the ground (`landed` or `unreachable`): only then has it a
    /// landing point, a miss and a touchdown speed.
    pub fn touched_down(self) -> bool {
        matches!(self, Self::Landed | Self::Unreachable)
    }

    /// The status of a snake-case name ([`RunStatus::as_str`]), if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Self::Landed,
            Self::Unreachable,
            Self::Diverged,
            Self::Timeout,
            Self::Error,
        ]
        .into_iter()
        .find(|s| s.as_str() == name)
    }
}

/// Snake-case name of a guidance phase.
pub fn phase_name(phase: Phase) -> &'static str {
    match phase {
        Phase::Unguided => "unguided",
        Phase::Homing => "homing",
        Phase::EnergyManagement => "energy_management",
        Phase::TerminalApproach => "terminal_approach",
        Phase::Flare => "flare",
    }
}

/// Something that happened during a run, at a simulation time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunEvent {
    /// Simulation time, s since deployment.
    pub time_s: f64,
    /// What happened.
    pub kind: EventKind,
    /// Human-readable detail.
    pub detail: String,
}

/// The kinds of [`RunEvent`]. Files name them by [`EventKind::as_str`] (the serde names are
/// the same).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A drogue stage began.
    Drogue,
    /// The parafoil opened.
    Deploy,
    /// Guidance changed phase.
    Phase,
    /// Guidance planned again.
    Replan,
    /// Guidance found the target out of reach.
    Unreachable,
    /// Guidance found the target reachable again.
    Reachable,
    /// The radar altimeter acquired or lost its lock.
    Altimeter,
    /// Navigation fixes stopped or resumed.
    NavFix,
    /// A hardware fault of the run began or ended (the truth; the GNC is not told).
    Fault,
    /// The GNC judged a sensor faulty, or healthy again.
    SensorFault,
    /// The vehicle touched down.
    Touchdown,
    /// The state became non-finite or unphysical.
    Diverged,
    /// The run reached its time limit.
    Timeout,
}

impl EventKind {
    /// The snake-case name used in files (`deploy`, `nav_fix`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Drogue => "drogue",
            Self::Deploy => "deploy",
            Self::Phase => "phase",
            Self::Replan => "replan",
            Self::Unreachable => "unreachable",
            Self::Reachable => "reachable",
            Self::Altimeter => "altimeter",
            Self::NavFix => "nav_fix",
            Self::Fault => "fault",
            Self::SensorFault => "sensor_fault",
            Self::Touchdown => "touchdown",
            Self::Diverged => "diverged",
            Self::Timeout => "timeout",
        }
    }
}

impl std::fmt::Display for EventKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // `pad`, so that width and alignment in a format string apply.
        f.pad(self.as_str())
    }
}

/// The outcome of one run: one row of a Monte Carlo table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// How the run ended.
    pub status: RunStatus,
    /// Why, for a failed run.
    pub reason: Option<String>,
    /// Landing (or final) point, m north of the target.
    pub landing_north_m: f64,
    /// Landing (or final) point, m east of the target.
    pub landing_east_m: f64,
    /// Horizontal distance from the target, m.
    pub miss_m: f64,
    /// Time from deployment to touchdown (or the end of the run), s.
    pub flight_time_s: f64,
    /// Vertical speed at touchdown, m/s (positive down).
    pub touchdown_vertical_m_s: f64,
    /// Horizontal ground speed at touchdown, m/s.
    pub touchdown_horizontal_m_s: f64,
    /// Deployment point, m north of the target.
    pub deploy_north_m: f64,
    /// Deployment point, m east of the target.
    pub deploy_east_m: f64,
    /// Deployment altitude, m.
    pub deploy_altitude_m: f64,
    /// Mean of |delta_a| commanded over the flight, fraction of full deflection.
    pub mean_abs_delta_a: f64,
    /// Total travel of the commanded delta_a, sum of |change|, fractions of full deflection.
    pub delta_a_travel: f64,
    /// Fraction of the flight with |delta_a| commanded at the actuator limit.
    pub delta_a_saturated_fraction: f64,
    /// Horizontal wind-estimate error at the end, m/s (estimate minus truth, norm).
    pub final_wind_error_m_s: f64,
    /// Relative density-estimate error at the end (estimate / truth - 1).
    pub final_density_error: f64,
    /// Whether the GNC judged the target out of reach when the run ended (from its own
    /// estimates: the last plan found no path that reaches it).
    pub gnc_unreachable: bool,
    /// The miss the GNC predicted when it last judged the target out of reach, m (NaN when it
    /// judged the target reachable at the end).
    pub gnc_predicted_miss_m: f64,
    /// Horizontal error of the navigation filter's position at the end, m (estimate minus
    /// truth, norm; NaN before the filter started): what of the miss the navigation explains.
    pub final_nav_error_m: f64,
    /// Camera TRN fixes the navigation filter took over the flight.
    pub nav_fixes_used: u32,
    /// Camera TRN fixes its innovation gate rejected.
    pub nav_fixes_rejected: u32,
    /// When the GNC's brake monitor found a line failed, s (NaN: never).
    pub brake_fault_detected_s: f64,
    /// Which line it found failed (`left` or `right`).
    pub brake_fault_line: Option<&'static str>,
    /// Events in time order.
    pub events: Vec<RunEvent>,
}

impl RunResult {
    /// The row of a run that never flew its parafoil: `status` for `reason`, after
    /// `flight_time_s` (s), with the scenario's deployment point and `deploy_altitude_m` (m)
    /// and the `events` so far; every landing and estimate quantity is NaN.
    pub fn not_flown(
        scenario: &Scenario,
        status: RunStatus,
        reason: String,
        flight_time_s: f64,
        deploy_altitude_m: f64,
        events: Vec<RunEvent>,
    ) -> Self {
        let p = scenario.mission.initial_position_ned_m;
        Self {
            status,
            reason: Some(reason),
            landing_north_m: f64::NAN,
            landing_east_m: f64::NAN,
            miss_m: f64::NAN,
            flight_time_s,
            touchdown_vertical_m_s: f64::NAN,
            touchdown_horizontal_m_s: f64::NAN,
            deploy_north_m: p.x,
            deploy_east_m: p.y,
            deploy_altitude_m,
            mean_abs_delta_a: 0.0,
            delta_a_travel: 0.0,
            delta_a_saturated_fraction: 0.0,
            final_wind_error_m_s: f64::NAN,
            final_density_error: f64::NAN,
            gnc_unreachable: false,
            gnc_predicted_miss_m: f64::NAN,
            final_nav_error_m: f64::NAN,
            nav_fixes_used: 0,
            nav_fixes_rejected: 0,
            brake_fault_detected_s: f64::NAN,
            brake_fault_line: None,
            events,
        }
    }

    /// The row of a run the models rejected before it started ([`RunStatus::Error`]).
    pub fn error(scenario: &Scenario, error: &ScenarioError) -> Self {
        Self::not_flown(
            scenario,
            RunStatus::Error,
            error.to_string(),
            0.0,
            scenario.mission.initial_altitude_m,
            Vec::new(),
        )
    }
}

/// What an observer sees at each GNC tick (and at touchdown). At a tick inside an RK4 step
/// (a step of two GNC periods, [`StepPlan`]) the state is the step's midpoint estimate, the
/// one the GNC itself measured ([`parafoil_dyn::AcrossTick::midpoint`]).
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Simulation time, s.
    pub time_s: f64,
    /// Altitude above the reference sphere, m.
    pub altitude_m: f64,
    /// 6-DOF truth state: the rigid vehicle's (at its mass centre B), or the payload's for
    /// a multibody model (at the payload centre P, payload axes).
    pub state: &'a SixDofState,
    /// The canopy's pose for a multibody model; None for the single-body models.
    pub canopy: Option<CanopyPose>,
    /// Environment at the vehicle.
    pub env: &'a EnvSample,
    /// Aerodynamic forces, moments and air data.
    pub aero: &'a AeroOutput,
    /// Commanded deflections held until the next tick.
    pub command: Controls,
    /// Guidance phase.
    pub phase: Phase,
    /// GNC telemetry: its estimates and guidance internals (the truth is in `state` and `env`).
    pub telemetry: &'a gnc::Telemetry,
}

/// Where the canopy of a multibody vehicle is ([`Sample::canopy`]): the second body, which
/// the payload's [`SixDofState`] does not place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanopyPose {
    /// Position of the canopy centroid K, NED frame at the target, m.
    pub position_ned_m: Vector3<f64>,
    /// Rotation from the canopy frame (FRD) to NED.
    pub attitude: UnitQuaternion<f64>,
}

/// Receives samples and events of a run; reads, never steers. `()` records nothing.
pub trait Observer {
    /// Called at every GNC tick and once at touchdown.
    fn sample(&mut self, sample: &Sample<'_>);
    /// Called for every event, in time order.
    fn event(&mut self, _event: &RunEvent) {}
    /// Called at the tick at `time_s` (s) that made a new guidance plan, with its waypoints
    /// (north and east of the target in m, spherical altitude in m, planned times in s), before
    /// that tick's sample.
    fn plan(&mut self, _time_s: f64, _waypoints: &[gnc::Waypoint]) {}
    /// Whether the observer uses samples at all; when not, the runner skips building them
    /// (the aerodynamic breakdown of every tick) in the Monte Carlo hot loop.
    fn wants_samples(&self) -> bool {
        true
    }
}

impl Observer for () {
    fn sample(&mut self, _sample: &Sample<'_>) {}
    fn wants_samples(&self) -> bool {
        false
    }
}
