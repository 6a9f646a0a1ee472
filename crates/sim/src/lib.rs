//! The titan-sim engine: scenario files, environment profiles, and (as they land) the mission
//! runner, Monte Carlo, statistics and recorders. The one place the CLI and the Python
//! bindings share: front ends hold no logic of their own.
//!
//! Units are SI and angles radians in every runtime type; scenario files use degrees only
//! where a field name says `_deg`. Positions are in the North-East-Down frame at the target.
#![warn(missing_docs)]

mod batch;
pub mod clock;
pub mod descent;
pub mod dispersion;
pub mod error;
pub mod mc;
pub mod output;
pub mod profile;
pub mod record;
pub mod rng;
pub mod runner;
pub mod scenario;
pub mod stats;
pub mod trim;
pub mod validate;

pub use error::ScenarioError;
pub use profile::{EnvRow, env_profile};
/// The former path of the MCAP recorder and reader, kept for the CLI's integration tests
/// (`tests/cli_mcap.rs`); new code names `record`.
#[doc(hidden)]
pub use record as record_mcap;
pub use runner::{Observer, RunEvent, RunResult, RunStatus, Sample, fly};
pub use scenario::{Scenario, ScenarioFile};
pub use trim::{ModeReport, TrimReport, trim_report};
