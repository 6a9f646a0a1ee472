//! The titan_sim library's integration tests, one test binary: a module per concern, all
//! flown through the product's own run loop and campaign (`titan_sim::fly`, `Campaign`).
//!
//! One binary instead of one per file: the shared dependencies are compiled and linked once,
//! and the test harness runs every module's tests in parallel.

mod brake_faults;
mod dem_touchdown;
mod faults;
mod fuzz_inputs;
mod gnc_landing;
mod gnc_robustness;
mod gnc_support;
mod guidance_law;
mod mission;
mod multibody;
mod nav_consistency;
mod onboard_knowledge;
mod point_mass;
mod record_mcap;
mod resume_memory;
mod scenario;
mod stages;
mod surface;
mod svg_plots;
