//! parafoil-dyn's integration tests, one test binary: a module per model or property, each
//! against hand calculations, invariants or the paper's numbers.
//!
//! One binary instead of one per file: the shared dependencies are compiled and linked once,
//! and the test harness runs every module's tests in parallel.

mod common;
mod controls;
mod drogue;
mod free_motion;
mod glide;
mod local_env;
mod mass_matrix;
mod multibody;
mod multibody_modes;
mod point_mass;
mod step_across_tick;
mod step_size;
mod trim_modes;
mod wind;
