//! The screening form of a scenario (`titan-sim sweep --screen`, `titan_sim.sweep(...,
//! screen=True)`): the same mission, sensors, GNC design and dispersions flown by the point
//! mass with the GNC ticking at 1 Hz, for a trade study that screens a grid cheaply and
//! confirms its choice with the 6-DOF (docs/physics.md section 25).
//!
//! The GNC's per-sample filters keep their time behaviour at the lower rate
//! ([`gnc::rate`]); the point mass then takes one RK4 step per tick, the turbulence clock
//! runs at the tick rate, since the point mass holds the environment over its step anyway,
//! the drogue descent before deployment steps at the tick period too, and the planner
//! simulates the descent with steps twice the design's.

use serde_json::Value;

use super::{Scenario, path};
use crate::error::ScenarioError;

/// GNC rate of the screening form, Hz.
pub const SCREENING_GNC_RATE_HZ: f64 = 1.0;

/// Planner steps of the screening form, s: above the terminal approach and in it (twice
/// the design's).
pub const SCREENING_PLANNER_STEPS_S: (f64, f64) = (8.0, 2.0);

/// The settings the screening form changes, as (dotted path, value).
pub fn screening_settings() -> [(&'static str, Value); 7] {
    let period = Value::from(1.0 / SCREENING_GNC_RATE_HZ);
    let (plan, terminal) = SCREENING_PLANNER_STEPS_S;
    [
        ("vehicle.model", Value::from("point_mass")),
        ("gnc.rate_hz", Value::from(SCREENING_GNC_RATE_HZ)),
        ("gnc.planner.step_s", Value::from(plan)),
        ("gnc.planner.terminal_step_s", Value::from(terminal)),
        ("integration.step_s", period.clone()),
        ("mission.drogue.step_s", period.clone()),
        (
            "environment.wind.perturbations.turbulence.sample_interval_s",
            period,
        ),
    ]
}

/// `scenario` in its screening form ([`screening_settings`]), validated like a file.
///
/// # Errors
/// What the scenario with all the settings applied fails on, naming the field (for example
/// a multibody `vehicle.joint` section, which the point mass does not take).
pub fn screening(scenario: &Scenario) -> Result<Scenario, ScenarioError> {
    path::set_all(scenario, screening_settings())
}
