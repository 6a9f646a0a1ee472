//! Environment profiles: the models of a scenario evaluated at chosen altitudes.

use nalgebra::Vector3;
use serde::Serialize;
use titan_env::{Atmosphere, Gravity, WindField};

use crate::Scenario;

/// The environment at one altitude directly above the target (mean wind, no perturbations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnvRow {
    /// Altitude above the reference sphere, m.
    pub alt_m: f64,
    /// Air density including the scenario's density scale, kg/m^3.
    pub density_kg_m3: f64,
    /// Temperature, K (`None` when the atmosphere model has none, e.g. the exponential fit).
    pub temperature_k: Option<f64>,
    /// Pressure, Pa (`None` when the model has none).
    pub pressure_pa: Option<f64>,
    /// Gravitational acceleration magnitude, m/s^2.
    pub gravity_m_s2: f64,
    /// Mean wind, northward component, m/s.
    pub wind_north_m_s: f64,
    /// Mean wind, eastward component, m/s.
    pub wind_east_m_s: f64,
    /// Mean wind, downward component, m/s.
    pub wind_down_m_s: f64,
}

/// Evaluates the scenario's environment at each altitude (m above the reference sphere).
pub fn env_profile(scenario: &Scenario, altitudes_m: &[f64]) -> Vec<EnvRow> {
    let env = &scenario.environment;
    altitudes_m
        .iter()
        .map(|&alt_m| {
            let wind: Vector3<f64> = env.wind.wind_ned_m_s(alt_m);
            EnvRow {
                alt_m,
                density_kg_m3: env.density_scale * env.atmosphere.density_kg_m3(alt_m),
                temperature_k: env.atmosphere.temperature_k(alt_m),
                pressure_pa: env.atmosphere.pressure_pa(alt_m),
                gravity_m_s2: env.gravity.gravity_m_s2(alt_m),
                wind_north_m_s: wind.x,
                wind_east_m_s: wind.y,
                wind_down_m_s: wind.z,
            }
        })
        .collect()
}
