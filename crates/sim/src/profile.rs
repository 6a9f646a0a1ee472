//! Profiles: the environment models and the vehicle's air-dependent mass properties of a
//! scenario, evaluated at chosen altitudes.

use nalgebra::Vector3;
use serde::Serialize;
use titan_env::{Atmosphere, Gravity, WindField};

use crate::Scenario;
use crate::error::ScenarioError;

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

/// The vehicle's mass properties at one altitude (the nominal vehicle in the scenario's
/// atmosphere): the apparent masses and inertias of the canopy (paper eq. 5, docs/physics.md
/// section 2) and the enclosed air grow with the density, the solid parts do not.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VehicleRow {
    /// Altitude above the reference sphere, m.
    pub alt_m: f64,
    /// Air density including the scenario's density scale, kg/m^3.
    pub density_kg_m3: f64,
    /// Apparent mass along the canopy chord (surge), A, kg (canopy frame).
    pub apparent_mass_a_kg: f64,
    /// Apparent mass along the span (side), B, kg (canopy frame).
    pub apparent_mass_b_kg: f64,
    /// Apparent mass normal to the canopy (heave), C, kg (canopy frame).
    pub apparent_mass_c_kg: f64,
    /// Apparent roll inertia I_A, kg m^2 (canopy frame, about the apparent-mass centre).
    pub apparent_inertia_a_kg_m2: f64,
    /// Apparent pitch inertia I_B, kg m^2.
    pub apparent_inertia_b_kg_m2: f64,
    /// Apparent yaw inertia I_C, kg m^2.
    pub apparent_inertia_c_kg_m2: f64,
    /// Mass of the air enclosed by the canopy, kg (0 when `vehicle.enclosed_air` is off).
    pub enclosed_air_kg: f64,
    /// Mass of the solid parts (canopy fabric, lines, payload), kg.
    pub solid_mass_kg: f64,
    /// Mass ratio m / (rho S^(3/2)) of the solid mass (docs/physics.md note 3).
    pub mass_ratio: f64,
}

/// The nominal vehicle's mass properties at each altitude (m above the reference sphere), in
/// the scenario's mean atmosphere.
///
/// # Errors
/// A vehicle the model rejects (the scenario loader has already checked it, so only a
/// scenario built by hand can fail here).
pub fn vehicle_profile(
    scenario: &Scenario,
    altitudes_m: &[f64],
) -> Result<Vec<VehicleRow>, ScenarioError> {
    let vehicle =
        parafoil_dyn::Vehicle::new(&scenario.vehicle).map_err(|e| ScenarioError::Invalid {
            field: "vehicle".to_owned(),
            message: e.to_string(),
        })?;
    let shape = *vehicle.apparent_mass_shape();
    let env = &scenario.environment;
    Ok(altitudes_m
        .iter()
        .map(|&alt_m| {
            let rho = env.density_scale * env.atmosphere.density_kg_m3(alt_m);
            VehicleRow {
                alt_m,
                density_kg_m3: rho,
                apparent_mass_a_kg: rho * shape.a_m3,
                apparent_mass_b_kg: rho * shape.b_m3,
                apparent_mass_c_kg: rho * shape.c_m3,
                apparent_inertia_a_kg_m2: rho * shape.ia_m5,
                apparent_inertia_b_kg_m2: rho * shape.ib_m5,
                apparent_inertia_c_kg_m2: rho * shape.ic_m5,
                enclosed_air_kg: vehicle.enclosed_air_mass_kg(rho),
                solid_mass_kg: vehicle.solid_mass_kg(),
                mass_ratio: vehicle.mass_ratio(rho),
            }
        })
        .collect())
}
