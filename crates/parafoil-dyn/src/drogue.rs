//! Drag-area point mass for the drogue and parachute phases (no lift, no steering).
//!
//! State: target-NED position (m) and ground velocity (m/s). The only forces are gravity (the
//! environment's vector), an optional buoyancy along the local up, and drag on the air-relative
//! velocity `v_r = v - w`:
//!
//! ```text
//! dv/dt = g (1 - rho V_b / m) - rho C_D A |v_r| v_r / (2 m)
//! ```
//!
//! so in still air the descent settles at the terminal speed `sqrt(2 m g' / (rho C_D A))`, and the
//! model is fully described by the mass per drag area `m / (C_D A)`: Huygens flew ~7.1 kg/m^2 under
//! its main canopy and ~41.6 kg/m^2 under the stabilizer (docs/physics.md section 5).

use nalgebra::Vector3;
use thiserror::Error;
use titan_env::EnvSample;

/// A drogue parameter out of its physical range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DrogueError {
    /// A field of [`DrogueParams`] or a constructor argument is out of range; `field` names it.
    #[error("invalid drogue value `{field}` = {value}: {reason}")]
    Invalid {
        /// Name of the offending field, e.g. `cd_area_m2`.
        field: &'static str,
        /// The rejected value, in the field's SI unit.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
}

/// Mass and drag area of a probe hanging under a drag parachute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrogueParams {
    /// Total suspended mass, kg.
    pub mass_kg: f64,
    /// Drag coefficient times reference area of probe plus parachute, m^2.
    pub cd_area_m2: f64,
    /// Displaced volume for buoyancy, m^3 (0 neglects buoyancy).
    pub buoyancy_volume_m3: f64,
}

/// Huygens' mass per drag area under its main canopy, kg/m^2 (docs/physics.md section 5).
pub const HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2: f64 = 7.1;
/// Huygens' mass per drag area under its stabilizer (drogue), kg/m^2 (docs/physics.md section 5).
pub const HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2: f64 = 41.6;

fn check(field: &'static str, value: f64, allow_zero: bool) -> Result<(), DrogueError> {
    let ok = value.is_finite() && (value > 0.0 || (allow_zero && value == 0.0));
    if ok {
        Ok(())
    } else {
        Err(DrogueError::Invalid {
            field,
            value,
            reason: if allow_zero {
                "must be finite and >= 0"
            } else {
                "must be finite and > 0"
            },
        })
    }
}

impl DrogueParams {
    /// Validated parameters: mass (kg) and drag area (m^2) finite and > 0, buoyancy volume
    /// (m^3) finite and >= 0.
    pub fn new(
        mass_kg: f64,
        cd_area_m2: f64,
        buoyancy_volume_m3: f64,
    ) -> Result<Self, DrogueError> {
        let p = Self {
            mass_kg,
            cd_area_m2,
            buoyancy_volume_m3,
        };
        p.validate()?;
        Ok(p)
    }

    /// Parameters from a mass (kg) and a mass per drag area `m / (C_D A)` (kg/m^2), no buoyancy.
    pub fn from_mass_per_drag_area(
        mass_kg: f64,
        mass_per_drag_area_kg_m2: f64,
    ) -> Result<Self, DrogueError> {
        check("mass_kg", mass_kg, false)?;
        check("mass_per_drag_area_kg_m2", mass_per_drag_area_kg_m2, false)?;
        Self::new(mass_kg, mass_kg / mass_per_drag_area_kg_m2, 0.0)
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), DrogueError> {
        check("mass_kg", self.mass_kg, false)?;
        check("cd_area_m2", self.cd_area_m2, false)?;
        check("buoyancy_volume_m3", self.buoyancy_volume_m3, true)
    }

    /// Mass per drag area m / (C_D A), kg/m^2.
    #[inline]
    pub fn mass_per_drag_area_kg_m2(&self) -> f64 {
        self.mass_kg / self.cd_area_m2
    }

    /// Still-air terminal speed sqrt(2 m g' / (rho C_D A)), m/s, at density `density_kg_m3`
    /// (kg/m^3) and gravity magnitude `gravity_m_s2` (m/s^2), with g' the buoyancy-reduced gravity.
    /// NaN for a non-positive density.
    #[inline]
    pub fn terminal_speed_m_s(&self, density_kg_m3: f64, gravity_m_s2: f64) -> f64 {
        let g_eff = gravity_m_s2 * (1.0 - density_kg_m3 * self.buoyancy_volume_m3 / self.mass_kg);
        (2.0 * self.mass_kg * g_eff / (density_kg_m3 * self.cd_area_m2)).sqrt()
    }
}

/// Position and ground velocity of the drogue-borne probe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrogueState {
    /// Position in the target NED frame, m.
    pub position_ned_m: Vector3<f64>,
    /// Ground-relative velocity in the target NED frame, m/s.
    pub velocity_ned_m_s: Vector3<f64>,
}

/// Time derivative of a [`DrogueState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrogueDerivative {
    /// d(position)/dt = velocity, m/s, NED.
    pub velocity_ned_m_s: Vector3<f64>,
    /// d(velocity)/dt, m/s^2, NED.
    pub acceleration_ned_m_s2: Vector3<f64>,
}

impl crate::rk4::Integrable for DrogueState {
    type Real = f64;
    type Derivative = DrogueDerivative;

    #[inline]
    fn advance(&self, d: &DrogueDerivative, h_s: f64) -> Self {
        Self {
            position_ned_m: self.position_ned_m + d.velocity_ned_m_s * h_s,
            velocity_ned_m_s: self.velocity_ned_m_s + d.acceleration_ned_m_s2 * h_s,
        }
    }
}

/// Time derivative of the drogue state in the environment `env` (density kg/m^3, gravity and
/// wind as target-NED vectors, SI). Buoyancy acts against the gravity vector. Allocation-free.
pub fn derivative(params: &DrogueParams, state: &DrogueState, env: &EnvSample) -> DrogueDerivative {
    let rho = env.density_kg_m3;
    let v_r = state.velocity_ned_m_s - env.wind_ned_m_s;
    let drag = v_r * (-0.5 * rho * params.cd_area_m2 * v_r.norm() / params.mass_kg);
    let buoyancy_factor = 1.0 - rho * params.buoyancy_volume_m3 / params.mass_kg;
    DrogueDerivative {
        velocity_ned_m_s: state.velocity_ned_m_s,
        acceleration_ned_m_s2: env.gravity_ned_m_s2 * buoyancy_factor + drag,
    }
}

/// One classical RK4 step of `dt_s` seconds from `state` at time `t_s` (s).
/// `env(t, position_ned, velocity_ned)` returns the environment at a time (s), target-NED
/// position (m) and ground velocity (m/s); it is called four times per step. Allocation-free.
pub fn rk4_step<F>(
    params: &DrogueParams,
    state: &DrogueState,
    t_s: f64,
    dt_s: f64,
    mut env: F,
) -> DrogueState
where
    F: FnMut(f64, &Vector3<f64>, &Vector3<f64>) -> EnvSample,
{
    crate::rk4::rk4_step(state, t_s, dt_s, |t: f64, s: &DrogueState| {
        let e = env(t, &s.position_ned_m, &s.velocity_ned_m_s);
        derivative(params, s, &e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_fields_by_name() {
        let e = DrogueParams::new(200.0, 0.0, 0.0).unwrap_err();
        assert!(matches!(
            e,
            DrogueError::Invalid {
                field: "cd_area_m2",
                ..
            }
        ));
        let e = DrogueParams::from_mass_per_drag_area(200.0, f64::INFINITY).unwrap_err();
        assert!(matches!(
            e,
            DrogueError::Invalid {
                field: "mass_per_drag_area_kg_m2",
                ..
            }
        ));
        let p = DrogueParams::from_mass_per_drag_area(200.0, 41.6).unwrap();
        assert!((p.mass_per_drag_area_kg_m2() - 41.6).abs() < 1e-12);
    }
}
