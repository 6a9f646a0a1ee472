//! Trim and stability of the scenario's vehicle at an altitude (paper section 7): the rigid
//! 6-DOF model (also for `vehicle.model: point_mass`, whose plant is derived from its trims) or
//! the multibody models (docs/physics.md section 27).

use parafoil_dyn::multibody::modes::linearize_trim;
use parafoil_dyn::{Controls, Multibody, SixDof, linearize, trim, trim_multibody};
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
    /// The dynamics trimmed: `rigid_6dof`, `multibody_9dof` or `multibody_8dof`.
    pub model: String,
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
    /// Airspeed of the solid mass centre (canopy shell and payload), m/s.
    pub airspeed_m_s: f64,
    /// Canopy angle of attack, degrees.
    pub alpha_deg: f64,
    /// Canopy sideslip, degrees.
    pub beta_deg: f64,
    /// Roll angle (the payload's for the multibody models), degrees.
    pub roll_deg: f64,
    /// Pitch angle (the payload's for the multibody models), degrees.
    pub pitch_deg: f64,
    /// Multibody models: the canopy's rotation relative to the payload (rotation vector,
    /// payload frame: roll, pitch, yaw components), degrees; `None` for the rigid body.
    pub relative_rotation_deg: Option<[f64; 3]>,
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
    let controls = Controls { delta_a, delta_s };
    let rigid = SixDof::new(&scenario.vehicle).map_err(|e| bad("vehicle", e.to_string()))?;
    let failed = |e: parafoil_dyn::DynError| bad("trim", e.to_string());
    let mut report = TrimReport {
        model: "rigid_6dof".to_owned(),
        alt_m,
        density_kg_m3: density,
        gravity_m_s2: gravity,
        delta_a,
        delta_s,
        airspeed_m_s: f64::NAN,
        alpha_deg: f64::NAN,
        beta_deg: f64::NAN,
        roll_deg: f64::NAN,
        pitch_deg: f64::NAN,
        relative_rotation_deg: None,
        glide_angle_deg: f64::NAN,
        horizontal_speed_m_s: f64::NAN,
        sink_rate_m_s: f64::NAN,
        glide_ratio: f64::NAN,
        turn_rate_deg_s: f64::NAN,
        turn_radius_m: None,
        mass_ratio: rigid.vehicle().mass_ratio(density),
        residual: f64::NAN,
        eigenvalues: Vec::new(),
        modes: Vec::new(),
    };
    let r = &mut report;
    // The rigid and the multibody trims and modes have the same fields (radians).
    macro_rules! fill {
        ($r:ident, $t:ident, $lin:ident) => {
            ($r.delta_a, $r.delta_s) = ($t.controls.delta_a, $t.controls.delta_s);
            $r.airspeed_m_s = $t.airspeed_m_s;
            ($r.alpha_deg, $r.beta_deg) = ($t.alpha_rad, $t.beta_rad);
            ($r.roll_deg, $r.pitch_deg) = ($t.roll_rad, $t.pitch_rad);
            $r.glide_angle_deg = $t.glide_angle_rad;
            $r.horizontal_speed_m_s = $t.horizontal_speed_m_s;
            $r.sink_rate_m_s = $t.sink_rate_m_s;
            ($r.glide_ratio, $r.turn_rate_deg_s) = ($t.glide_ratio, $t.turn_rate_rad_s);
            ($r.turn_radius_m, $r.residual) = (Some($t.turn_radius_m), $t.residual);
            $r.modes = $lin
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
                .collect();
        };
    }
    if let Some(joint) = scenario.joint {
        let model = Multibody::from_vehicle(rigid.vehicle().clone(), joint);
        let t = trim_multibody(&model, density, gravity, &controls).map_err(failed)?;
        let lin = linearize_trim(&model, &t).map_err(failed)?;
        let rel = t.relative_rotation_rad.map(f64::to_degrees);
        r.model = model_name(joint.kind).to_owned();
        r.relative_rotation_deg = Some([rel.x, rel.y, rel.z]);
        fill!(r, t, lin);
    } else {
        let t = trim(&rigid, density, gravity, &controls).map_err(failed)?;
        let lin = linearize(&rigid, &t).map_err(failed)?;
        fill!(r, t, lin);
    }
    // The trims' angles and rates are radians: the report's fields say degrees.
    for a in [
        &mut r.alpha_deg,
        &mut r.beta_deg,
        &mut r.roll_deg,
        &mut r.pitch_deg,
        &mut r.glide_angle_deg,
        &mut r.turn_rate_deg_s,
    ] {
        *a = a.to_degrees();
    }
    r.turn_radius_m = r.turn_radius_m.filter(|x| x.is_finite());
    for m in &r.modes {
        r.eigenvalues.push([m.re, m.im]);
        if m.im > 0.0 {
            r.eigenvalues.push([m.re, -m.im]);
        }
    }
    Ok(report)
}

fn model_name(kind: parafoil_dyn::JointKind) -> &'static str {
    match kind {
        parafoil_dyn::JointKind::NineDof => "multibody_9dof",
        parafoil_dyn::JointKind::EightDof => "multibody_8dof",
    }
}
