//! titan-env's integration tests, one test binary: the Huygens PDS tables and property tests
//! of the models.
//!
//! One binary instead of one per file: the shared dependencies are compiled and linked once,
//! and the test harness runs every module's tests in parallel.

mod huygens_pds;
mod properties;
