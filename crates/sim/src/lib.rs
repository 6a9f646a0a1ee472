//! The titan-sim engine: scenario files, the mission runner, Monte Carlo campaigns,
//! statistics, recorders and the Huygens validation. The one place the CLI and the Python
//! bindings share: front ends hold no logic of their own.
//!
//! The folders follow the pipeline: [`scenario`] (files, defaults, dispersions) ->
//! [`run`] (one descent, several in SIMD lanes) -> [`campaign`] (Monte Carlo draws,
//! statistics, output files) and [`record`] (what one run leaves behind); [`validation`]
//! replays Huygens' descent.
//!
//! Units are SI and angles radians in every runtime type; scenario files use degrees only
//! where a field name says `_deg`. Positions are in the North-East-Down frame at the target.
#![warn(missing_docs)]

pub mod campaign;
pub mod error;
pub mod profile;
pub mod record;
pub mod run;
pub mod scenario;
pub mod trim;
pub mod validation;

pub use error::ScenarioError;
pub use profile::{EnvRow, VehicleRow, env_profile, vehicle_profile};
pub use run::{
    CanopyPose, EventKind, Observer, RunEvent, RunResult, RunStatus, Sample, fly, phase_name,
};
pub use scenario::{Scenario, ScenarioFile};
pub use trim::{ModeReport, TrimReport, trim_report};
