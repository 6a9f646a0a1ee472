//! End-to-end tests of the `titan-sim` binary, one test binary: a module per command or
//! concern, each running the built CLI (assert_cmd) as a user would.
//!
//! One binary instead of one per file: the shared dependencies are compiled and linked once,
//! and the test harness runs every module's tests in parallel.

mod commands;
mod common;
mod designs;
mod input;
mod lean;
mod mc;
mod mcap;
mod resume;
mod sensitivity;
mod sweep;
mod validate;
