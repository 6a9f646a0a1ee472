//! Guidance, navigation and control for the Titan parafoil (paper sections 8-11).
//!
//! ```text
//! truth ─► sensors (IMU, pitot, altimeter over the terrain, camera TRN over the map; one random
//!           stream each) ─► measurement screen ─► navigation ESKF (IMU-propagated; TRN, altimeter,
//!           pitot updates) ─► observation (velocity, attitude-derived air data)
//!                              ├► wind estimator (eqs. 9-11)
//!                              └► density estimator (eq. 12)
//! estimates ─► planner (quasi-steady point mass on spherical Titan) ─► pattern, reachability
//!           ─► phase logic (homing, energy management, terminal S-turns, flare)
//!           ─► real-time guidance laws (2 Hz) ─► heading controller (eq. 14, 10 Hz) ─► delta_a, delta_s
//! ```
//!
//! The runner builds a [`Gnc`] from a [`GncConfig`] (plain structs with documented defaults:
//! the nominal design, the sensor models assumed, the priors), measures the truth with the
//! run's own [`Sensors`] (the hardware flown, with its errors drawn from [`SensorRngs`]) and calls
//! [`Gnc::tick`] at [`Gnc::period_s`] with the [`Measurements`]. Nothing else of the truth
//! reaches the GNC; guidance and control see only estimates.
//!
//! Frames and units: SI; angles in radians; positions in the NED frame at the target (x north,
//! y east, z down), altitudes above Titan's reference sphere. The target is the NED origin.
//! Headings and courses are measured from north toward east; positive `delta_a` turns right.
//!
//! Choices worth knowing (each configurable, see the config structs):
//! * Every phase is flown by a real-time law on the current estimates ([`guidance`]): homing
//!   pursues the loiter centre (or the target) on a wind-corrected bearing, energy management
//!   follows a ground-fixed loiter circle, the terminal approach weaves S-turns sized by the
//!   glide distance left. Plans are made only while homing (on an interval, and on wind or
//!   tracking errors when the decision is close) to choose the energy-management pattern and to
//!   find an unreachable target; the planner simulates the same laws ([`planner`],
//!   [`quasi_steady`]).
//! * The excess altitude is burnt over the target, low down, where the winds are weakest and
//!   best known: far out only a loiter is chosen (or nothing), never S-turns, and the loiter is
//!   left with a margin that grows with the distance to go, because S-turns can burn excess
//!   but never make up a deficit.
//! * The heading controller's gains and authority scale with `V_ref / V` and it damps the
//!   heading rate ([`controller`]): a parafoil's turn rate per unit `delta_a` grows with
//!   airspeed, and turning at 40 km costs the 6-DOF half its glide ratio.
//! * The planner's point-mass C_L and C_D are recalibrated in flight from the measured glide
//!   angle and airspeed in straight flight ([`calibration`]), absorbing trim and model errors.
//! * The planning wind is the current estimate blended into an a-priori profile (default the
//!   logistic Huygens fit) with an altitude correlation length ([`PlanningWind`]).
//! * Cost: plans are made only while homing, and the glide-distance integral of the excess is
//!   evaluated on a schedule, not every tick (`examples/plan_cost.rs` measures a plan).
//!
//! ```
//! use gnc::{Gnc, GncConfig, Phase, SensorConfig, SensorRngs, Sensors, TruthSample};
//! use nalgebra::{UnitQuaternion, Vector3};
//! use rand::SeedableRng;
//! use rand_chacha::ChaCha8Rng;
//!
//! let mut gnc = Gnc::new(GncConfig::default()).unwrap();
//! let mut sensors = Sensors::new(SensorConfig::default()).unwrap();
//! let mut rngs = SensorRngs {
//!     imu: ChaCha8Rng::seed_from_u64(1),
//!     air_data: ChaCha8Rng::seed_from_u64(2),
//!     altimeter: ChaCha8Rng::seed_from_u64(3),
//!     nav_fix: ChaCha8Rng::seed_from_u64(4),
//! };
//! // 8 km up, 5 km south of the target, gliding north in still air, level.
//! let v_air = Vector3::new(9.0, 0.0, 5.0);
//! let g = Vector3::new(0.0, 0.0, 1.35);
//! let truth = TruthSample::new(
//!     0.0, Vector3::new(-5000.0, 0.0, -8000.0), v_air, v_air, UnitQuaternion::identity(), g, 3.0);
//! let out = gnc.tick(&sensors.measure(&truth, &mut rngs));
//! assert!(out.delta_a.abs() <= 1.0 && !out.unreachable);
//! assert!(gnc.waypoints().len() > 10);
//! assert!(out.phase >= Phase::Homing);
//! ```
#![warn(missing_docs)]

pub mod angles;
pub mod brake_monitor;
pub mod calibration;
pub mod controller;
pub mod density_estimator;
pub mod error;
pub mod guidance;
pub mod navigation;
pub mod planner;
pub mod quasi_steady;
pub mod rate;
pub mod sensors;
pub mod system;
pub mod wind_estimator;

pub use brake_monitor::{BrakeLine, BrakeMonitor, BrakeMonitorConfig, BrakeVerdict};
pub use calibration::{GlideCalibration, GlideCalibrationConfig};
pub use controller::{ControllerConfig, HeadingController};
pub use density_estimator::{DensityEstimator, DensityEstimatorConfig, DensityModel};
pub use error::GncError;
pub use guidance::{
    GlideSpeeds, GuidanceConfig, Loiter, Phase, PlanningModel, PlanningWind, Weave, WeaveOffset,
    WindPrior,
};
pub use navigation::{NavConfig, NavFilter, NavSolution};
pub use planner::{EnergyPattern, Plan, PlanStart, Planner, Waypoint, choose_pattern};
pub use quasi_steady::QuasiSteadyState;
pub use sensors::{
    AltimeterConfig, FlatTextured, HandoverConfig, ImuConfig, ImuHardware, ImuSample, Measurements,
    NavFixConfig, NavHandover, Observation, PitotConfig, SensorConfig, SensorRngs, Sensors,
    SurfaceView, TruthSample,
};
pub use system::{
    FROZEN_REPEATS, Gnc, GncConfig, GncEvent, GncEventKind, GncMode, GncOutput, ReplanReason,
    SensorChannel, SensorFaultKind, Telemetry,
};
pub use wind_estimator::{WindEstimator, WindEstimatorConfig};
