//! Guidance, navigation and control for the Titan parafoil (paper sections 8-11).
//!
//! ```text
//! truth ─► sensors (eq. 8, one random stream each) ─► navigation filter (velocity + TRN + altimeter)
//!                                                  ├► wind estimator (eqs. 9-11)
//!                                                  └► density estimator (eq. 12)
//! estimates ─► planner (3-DOF point mass on spherical Titan, eq. 13) ─► waypoints
//!           ─► phase logic (homing, energy management, terminal S-turns, flare)
//!           ─► heading controller (eq. 14) ─► delta_a, delta_s
//! ```
//!
//! The runner builds a [`Gnc`] from a [`GncConfig`] (plain structs with documented defaults)
//! and calls [`Gnc::tick`] at [`Gnc::period_s`] with a [`TruthSample`] and the sensors' random
//! streams ([`SensorRngs`]). Guidance and control see only estimates.
//!
//! Frames and units: SI; angles in radians; positions in the NED frame at the target (x north,
//! y east, z down), altitudes above Titan's reference sphere. The target is the NED origin.
//! Headings and courses are measured from north toward east; positive `delta_a` turns right.
#![warn(missing_docs)]

pub mod angles;
pub mod calibration;
pub mod controller;
pub mod density_estimator;
pub mod error;
pub mod guidance;
pub mod navigation;
pub mod planner;
pub mod sensors;
pub mod system;
pub mod wind_estimator;

pub use calibration::{GlideCalibration, GlideCalibrationConfig};
pub use controller::{ControllerConfig, HeadingController};
pub use density_estimator::{DensityEstimator, DensityEstimatorConfig, DensityModel};
pub use error::GncError;
pub use guidance::{GuidanceConfig, Loiter, Phase, PlanningModel, PlanningWind, Weave, WindPrior};
pub use navigation::{NavConfig, NavFilter};
pub use planner::{EnergyPattern, Plan, PlanStart, Planner, Waypoint};
pub use sensors::{
    AltimeterConfig, Measurements, NavFixConfig, SensorConfig, SensorRngs, Sensors, TruthSample,
};
pub use system::{
    Gnc, GncConfig, GncEvent, GncEventKind, GncMode, GncOutput, ReplanReason, Telemetry,
};
pub use wind_estimator::{WindEstimator, WindEstimatorConfig};
