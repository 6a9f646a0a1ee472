//! The GNC crate's integration tests, one test binary: planner, controller, estimators and
//! the allocation-free tick, each on its own.
//!
//! One binary instead of one per file: the shared dependencies are compiled and linked once,
//! and the test harness runs every module's tests in parallel.

mod controller;
mod estimators;
mod planner;
mod reachability;
