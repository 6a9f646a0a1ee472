//! Trim and stability of the scenario's vehicle at an altitude (paper section 7).

use parafoil_dyn::{Controls, SixDof, linearize, trim};
use serde::Serialize;
use titan_env::{Atmosphere, Gravity};

use crate::{Scenario, ScenarioError};

/// One dynamic mode of the linearised 6-DOF dynamics about the trim.
#[derive(Debug, Clone, Serialize)]
pub struct ModeReport {
    /// Mode name from the eigenvector participation heuristic (pendulum, roll, spiral, ...).
    pub name: String,
    /// Real part of the eigenvalue, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s (>= 0; the conjugate is implied).
    pub im: f64,
    /// Damped period, s (`None` for a real root).
    pub period_s: Option<f64>,
    /// Damping ratio, dimensionless.
    pub damping_ratio: f64,
    /// Time to halve (stable) or double (unstable) the amplitude, s.
    pub time_to_half_or_double_s: f64,
}

/// Steady flight and stability at one altitude: the `titan-sim trim` result.
#[derive(Debug, Clone, Serialize)]
pub struct TrimReport {
    /// Altitude, m.
    pub alt_m: f64,
    /// Air density used, kg/m^3.
    pub density_kg_m3: f64,
    /// Gravity magnitude used, m/s^2.
    pub gravity_m_s2: f64,
    /// Asymmetric deflection flown, fraction of full (positive turns right).
    pub delta_a: f64,
    /// Symmetric deflection flown, fraction of full.
    pub delta_s: f64,
    /// Airspeed of the system mass centre, m/s.
    pub airspeed_m_s: f64,
    /// Canopy angle of attack, degrees.
    pub alpha_deg: f64,
    /// Canopy sideslip, degrees.
    pub beta_deg: f64,
    /// Roll angle, degrees.
    pub roll_deg: f64,
    /// Pitch angle, degrees.
    pub pitch_deg: f64,
    /// Glide-path angle below the horizontal, degrees.
    pub glide_angle_deg: f64,
    /// Horizontal speed, m/s.
    pub horizontal_speed_m_s: f64,
    /// Sink rate, m/s (positive down).
    pub sink_rate_m_s: f64,
    /// Glide ratio, horizontal over vertical speed.
    pub glide_ratio: f64,
    /// Heading rate, degrees/s (positive: right turn).
    pub turn_rate_deg_s: f64,
    /// Turn radius, m (`None` for a straight glide).
    pub turn_radius_m: Option<f64>,
    /// Apparent-mass ratio m / (rho S^1.5), dimensionless (docs/physics.md correction 3).
    pub mass_ratio: f64,
    /// Residual of the trim (largest acceleration at the solution), m/s^2 or rad/s^2.
    pub residual: f64,
    /// All eigenvalues of the linearised dynamics as `[re, im]`, 1/s (conjugates listed).
    pub eigenvalues: Vec<[f64; 2]>,
    /// The modes, slowest first.
    pub modes: Vec<ModeReport>,
}

/// Trims the scenario's vehicle at `alt_m` (m) with deflections `delta_a`, `delta_s`
/// (fractions of full deflection) in still air, and linearises about the trim.
pub fn trim_report(
    scenario: &Scenario,
    alt_m: f64,
    delta_a: f64,
    delta_s: f64,
) -> Result<TrimReport, ScenarioError> {
    let bad = |field: &str, message: String| ScenarioError::Invalid {
        field: field.to_owned(),
        message,
    };
    if !alt_m.is_finite() || alt_m < 0.0 {
        return Err(bad("alt_m", format!("{alt_m} m is not an altitude >= 0")));
    }
    if !(-1.0..=1.0).contains(&delta_a) {
        return Err(bad("delta_a", format!("{delta_a} is outside [-1, 1]")));
    }
    if !(0.0..=1.0).contains(&delta_s) {
        return Err(bad("delta_s", format!("{delta_s} is outside [0, 1]")));
    }
    let env = &scenario.environment;
    let density = env.density_scale * env.atmosphere.density_kg_m3(alt_m);
    let gravity = env.gravity.gravity_m_s2(alt_m);
    let model = SixDof::new(&scenario.vehicle).map_err(|e| bad("vehicle", e.to_string()))?;
    let controls = Controls { delta_a, delta_s };
    let t = trim(&model, density, gravity, &controls).map_err(|e| bad("trim", e.to_string()))?;
    let lin = linearize(&model, &t).map_err(|e| bad("trim", e.to_string()))?;
    let mut eigenvalues = Vec::with_capacity(2 * lin.modes.len());
    for m in &lin.modes {
        eigenvalues.push([m.eigenvalue_re, m.eigenvalue_im]);
        if m.eigenvalue_im > 0.0 {
            eigenvalues.push([m.eigenvalue_re, -m.eigenvalue_im]);
        }
    }
    Ok(TrimReport {
        alt_m,
        density_kg_m3: density,
        gravity_m_s2: gravity,
        delta_a: t.controls.delta_a,
        delta_s: t.controls.delta_s,
        airspeed_m_s: t.airspeed_m_s,
        alpha_deg: t.alpha_rad.to_degrees(),
        beta_deg: t.beta_rad.to_degrees(),
        roll_deg: t.roll_rad.to_degrees(),
        pitch_deg: t.pitch_rad.to_degrees(),
        glide_angle_deg: t.glide_angle_rad.to_degrees(),
        horizontal_speed_m_s: t.horizontal_speed_m_s,
        sink_rate_m_s: t.sink_rate_m_s,
        glide_ratio: t.glide_ratio,
        turn_rate_deg_s: t.turn_rate_rad_s.to_degrees(),
        turn_radius_m: t.turn_radius_m.is_finite().then_some(t.turn_radius_m),
        mass_ratio: model.vehicle().mass_ratio(density),
        residual: t.residual,
        eigenvalues,
        modes: lin
            .modes
            .iter()
            .map(|m| ModeReport {
                name: m.kind.label().to_owned(),
                re: m.eigenvalue_re,
                im: m.eigenvalue_im,
                period_s: m.period_s,
                damping_ratio: m.damping_ratio,
                time_to_half_or_double_s: m.time_to_half_or_double_s,
            })
            .collect(),
    })
}
