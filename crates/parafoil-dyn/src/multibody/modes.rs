//! Steady flight and linearised modes of the multibody models (docs/physics.md section 27).
//!
//! **Trim.** As for the rigid body (section 15) a trim is a relative equilibrium in still,
//! uniform air: both bodies turn at the same heading rate psi_dot about the NED vertical, so
//! every body-frame velocity and rate is constant and the joint neither twists nor bends further.
//! Unknowns: the payload's velocity (payload frame), its roll and pitch, the canopy's attitude
//! relative to the payload (a rotation vector in the payload frame, 9-DOF, or the relative yaw,
//! 8-DOF) and psi_dot; equations: the payload's dv/dt and dw_p/dt and the canopy's dw_c/dt
//! (9-DOF) or d sigma/dt (8-DOF) vanish (9 or 7 of each). Damped Newton iterations on a
//! central-difference Jacobian start from the rigid model's trim in the rigid configuration
//! (the exact answer for a stiff joint); if they stall, the model is flown for
//! [`SETTLE_TIME_S`] from there and the Newton iteration restarts from where it settled.
//!
//! **Modes.** The Jacobian of the right-hand side by central differences in Euler-angle
//! coordinates: [u, v, w, phi, theta, psi, p, q, r] of the payload, then the canopy's
//! [phi_c, theta_c, psi_c, p_c, q_c, r_c] (9-DOF, 15 states) or the relative yaw and its rate
//! [psi_rel, r_rel] (8-DOF, 11 states), and its eigenvalues from the real Schur form. A mode
//! whose eigenvector moves the canopy against the payload (the relative angles' squared
//! magnitude above half that of both bodies' angles) is named by its largest relative axis:
//! in roll and pitch a relative (payload pendulum) mode if the payload swings more on that
//! axis, else the canopy rolling or pitching about the joint; in yaw the oscillatory torsion
//! on the spring (relative yaw) or a real root (the canopy's yaw about the joint, damped by its
//! aerodynamics). The others are named by the rigid model's heuristic on the payload's nine
//! states ([`mod@crate::linearize`]).

use nalgebra::{Complex, DMatrix, DVector, UnitQuaternion, Vector3};
use titan_env::{EnvSample, UniformEnv};

use super::{JointKind, Multibody, MultibodyState};
use crate::actuator::Controls;
use crate::error::DynError;
use crate::linearize::{ModeKind, classify};
use crate::sixdof::SixDof;
use crate::trim::GlideFigures;

/// Residual (infinity norm of the accelerations, m/s^2 and rad/s^2) below which a multibody
/// trim is accepted.
pub const TRIM_TOLERANCE: f64 = 1e-9;

/// Simulated time, s, the fallback spends letting transients decay before the second Newton
/// solve.
pub const SETTLE_TIME_S: f64 = 200.0;

/// A steady flight condition of the multibody model and its performance figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyTrim {
    /// Air density of the trim, kg/m^3.
    pub density_kg_m3: f64,
    /// Gravity magnitude of the trim (pointing down), m/s^2.
    pub gravity_m_s2: f64,
    /// Saturated deflections flown (fractions of full deflection).
    pub controls: Controls,
    /// The trim state, payload centre at the NED origin, payload heading zero (north).
    pub state: MultibodyState,
    /// Airspeed of the solid mass centre (canopy shell and payload), m/s.
    pub airspeed_m_s: f64,
    /// Canopy angle of attack (from the canopy chord, rigging included), rad.
    pub alpha_rad: f64,
    /// Canopy sideslip angle, rad.
    pub beta_rad: f64,
    /// Payload roll angle, rad.
    pub roll_rad: f64,
    /// Payload pitch angle, rad.
    pub pitch_rad: f64,
    /// Rotation vector of the canopy relative to the payload, payload frame (FRD), rad.
    pub relative_rotation_rad: Vector3<f64>,
    /// Glide-path angle of the solid mass centre below the horizontal, rad (positive down).
    pub glide_angle_rad: f64,
    /// Horizontal speed of the solid mass centre, m/s.
    pub horizontal_speed_m_s: f64,
    /// Sink rate of the solid mass centre, m/s (positive down).
    pub sink_rate_m_s: f64,
    /// Glide ratio, horizontal speed over sink rate.
    pub glide_ratio: f64,
    /// Heading rate psi_dot, rad/s (positive: right turn).
    pub turn_rate_rad_s: f64,
    /// Radius of the solid mass centre's horizontal circle, m (infinite for a straight glide).
    pub turn_radius_m: f64,
    /// Infinity norm of the accelerations at the solution, m/s^2 and rad/s^2 mixed.
    pub residual: f64,
    /// Newton iterations of the last solve.
    pub newton_iterations: usize,
}

/// What a multibody mode looks like.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MultibodyModeKind {
    /// A mode of the vehicle as a whole, named as the rigid model's.
    Rigid(ModeKind),
    /// Canopy and payload rolling against each other, the payload swinging more: its lateral
    /// pendulum under the canopy.
    RelativeRoll,
    /// Canopy and payload pitching against each other, the payload swinging more: its
    /// fore-aft pendulum under the canopy.
    RelativePitch,
    /// Canopy and payload twisting against each other on the joint's yaw spring (oscillatory).
    RelativeYaw,
    /// The canopy rolling about the joint against the payload (the canopy moving more).
    CanopyRoll,
    /// The canopy pitching about the joint against the payload (the canopy moving more).
    CanopyPitch,
    /// The canopy yawing about the joint against the payload, a real root (its aerodynamic
    /// yaw damping overcoming the spring).
    CanopyYaw,
}

impl MultibodyModeKind {
    /// A short human-readable name.
    pub fn label(&self) -> &'static str {
        match self {
            MultibodyModeKind::Rigid(k) => k.label(),
            MultibodyModeKind::RelativeRoll => "relative roll (payload pendulum)",
            MultibodyModeKind::RelativePitch => "relative pitch (payload pendulum)",
            MultibodyModeKind::RelativeYaw => "relative yaw",
            MultibodyModeKind::CanopyRoll => "canopy roll about the joint",
            MultibodyModeKind::CanopyPitch => "canopy pitch about the joint",
            MultibodyModeKind::CanopyYaw => "canopy yaw about the joint",
        }
    }
}

/// One eigenvalue (of a complex pair, the one with positive imaginary part) of a multibody
/// linearisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyMode {
    /// Real part, 1/s (negative: stable).
    pub eigenvalue_re: f64,
    /// Imaginary part, rad/s (>= 0).
    pub eigenvalue_im: f64,
    /// Damped period 2 pi / Im, s (`None` for a real root).
    pub period_s: Option<f64>,
    /// Damping ratio -Re / |lambda| (NaN for a root below 1e-7 /s).
    pub damping_ratio: f64,
    /// ln 2 / |Re|, s: time to halve (stable) or double (unstable) the amplitude.
    pub time_to_half_or_double_s: f64,
    /// Name from the eigenvector (module docs).
    pub kind: MultibodyModeKind,
}

/// The Jacobian and modes of a multibody model about an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct MultibodyLinearization {
    /// Names of the states, in the order of `a`'s rows (SI: m/s, rad, rad/s).
    pub state_names: &'static [&'static str],
    /// d x_dot / d x.
    pub a: DMatrix<f64>,
    /// Modes, one per real root or complex pair, sorted by |lambda| ascending.
    pub modes: Vec<MultibodyMode>,
}

const NAMES_9: [&str; 15] = [
    "u", "v", "w", "phi", "theta", "psi", "p", "q", "r", "phi_c", "theta_c", "psi_c", "p_c", "q_c",
    "r_c",
];
const NAMES_8: [&str; 11] = [
    "u", "v", "w", "phi", "theta", "psi", "p", "q", "r", "psi_rel", "r_rel",
];

fn v3(x: &DVector<f64>, i: usize) -> Vector3<f64> {
    Vector3::new(x[i], x[i + 1], x[i + 2])
}

/// The trim unknowns' state (module docs).
fn trim_state(kind: JointKind, x: &DVector<f64>, controls: &Controls) -> MultibodyState {
    let qp = UnitQuaternion::from_euler_angles(x[3], x[4], 0.0);
    let (q_rel, psi_dot) = match kind {
        JointKind::NineDof => (UnitQuaternion::from_scaled_axis(v3(x, 5)), x[8]),
        JointKind::EightDof => (UnitQuaternion::from_euler_angles(0.0, 0.0, x[5]), x[6]),
    };
    let qc = qp * q_rel;
    let turn = Vector3::new(0.0, 0.0, psi_dot);
    MultibodyState {
        position_ned_m: Vector3::zeros(),
        velocity_body_m_s: v3(x, 0),
        attitude: qp,
        rates_body_rad_s: qp.inverse() * turn,
        canopy_attitude: qc,
        canopy_rates_rad_s: qc.inverse() * turn,
        deflection: *controls,
    }
}

/// The accelerations that vanish at a trim: dv/dt, dw_p/dt and dw_c/dt (9-DOF) or
/// d sigma/dt (8-DOF).
fn accelerations(model: &Multibody, s: &MultibodyState, env: &EnvSample) -> DVector<f64> {
    let (_, dv, dwp, dwc) = model.accelerations(s, env);
    let mut out: Vec<f64> = dv.iter().chain(dwp.iter()).copied().collect();
    match model.joint().kind {
        JointKind::NineDof => out.extend(dwc.iter()),
        // R_pc dw_c/dt - dw_p/dt = dsigma/dt z + sigma w_p x z, whose z component is dsigma/dt.
        JointKind::EightDof => {
            out.push(((s.attitude.inverse() * s.canopy_attitude) * dwc - dwp).z);
        }
    }
    DVector::from_vec(out)
}

fn inf_norm(x: &DVector<f64>) -> f64 {
    x.iter().fold(
        0.0,
        |m, v| if v.is_nan() { f64::NAN } else { m.max(v.abs()) },
    )
}

/// The trim unknowns of a state flying a steady turn (heading rate from the payload's rates).
fn unknowns_of(model: &Multibody, s: &MultibodyState) -> DVector<f64> {
    let (phi, theta, _) = s.attitude.euler_angles();
    let w = s.rates_body_rad_s;
    let psi_dot = (w.y * phi.sin() + w.z * phi.cos()) / theta.cos();
    let v = s.velocity_body_m_s;
    let rel = model.relative_rotation_rad(s);
    let mut x = vec![v.x, v.y, v.z, phi, theta];
    match model.joint().kind {
        JointKind::NineDof => x.extend(rel.iter()),
        JointKind::EightDof => x.push(rel.z),
    }
    x.push(psi_dot);
    DVector::from_vec(x)
}

/// Damped Newton iteration from `x`: the last iterate, its residual norm and the iterations.
fn newton(
    model: &Multibody,
    env: &EnvSample,
    mut x: DVector<f64>,
    controls: &Controls,
) -> (DVector<f64>, f64, usize) {
    let kind = model.joint().kind;
    let res = |x: &DVector<f64>| accelerations(model, &trim_state(kind, x, controls), env);
    let n = x.len();
    let mut f = res(&x);
    let mut norm = inf_norm(&f);
    let mut iterations = 0;
    while !(norm < TRIM_TOLERANCE || iterations >= 50) {
        iterations += 1;
        let mut jac = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            let h = 1e-6 * x[j].abs().max(1.0);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            jac.set_column(j, &((res(&xp) - res(&xm)) / (2.0 * h)));
        }
        let Some(dx) = jac.lu().solve(&(-&f)) else {
            break;
        };
        // Backtracking: the first step length that reduces the residual.
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let xt = &x + &dx * lambda;
            let ft = res(&xt);
            let nt = inf_norm(&ft);
            if nt < norm || (norm.is_nan() && nt.is_finite()) {
                (x, f, norm, accepted) = (xt, ft, nt, true);
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    (x, norm, iterations)
}

fn wrap_pi(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Steady flight of `model` at density `density_kg_m3` (kg/m^3) and gravity `gravity_m_s2`
/// (m/s^2, down) in still air with deflections `controls` (saturated first).
///
/// # Errors
/// [`DynError::InvalidArgument`] for a bad density, gravity or control (as
/// [`crate::trim::trim`]); [`DynError::TrimFailed`] if the rigid guess cannot be trimmed or no
/// fixed point with forward flight is found.
pub fn trim_multibody(
    model: &Multibody,
    density_kg_m3: f64,
    gravity_m_s2: f64,
    controls: &Controls,
) -> Result<MultibodyTrim, DynError> {
    let rigid = SixDof::new(model.vehicle().params())?;
    // Checks the arguments and gives the stiff-joint answer as the starting point.
    let guess = crate::trim::trim(&rigid, density_kg_m3, gravity_m_s2, controls)?;
    let controls = guess.controls;
    let uniform = UniformEnv::new(density_kg_m3, gravity_m_s2, Vector3::zeros());
    let env = uniform.0;
    let start = model.from_rigid(&guess.state);
    let (mut x, mut norm, mut iterations) =
        newton(model, &env, unknowns_of(model, &start), &controls);
    if !(norm < TRIM_TOLERANCE && x[0] > 0.0) {
        let dt = 0.01;
        let mut s = start;
        for i in 0..(SETTLE_TIME_S / dt) as usize {
            s = model.step(&s, &controls, i as f64 * dt, dt, &uniform);
            if !s.is_finite() {
                break;
            }
        }
        if s.is_finite() {
            (x, norm, iterations) = newton(model, &env, unknowns_of(model, &s), &controls);
        }
    }
    if norm.is_nan() || norm >= TRIM_TOLERANCE {
        return Err(DynError::TrimFailed {
            reason: "Newton iteration stalled",
            residual: norm,
        });
    }
    if x[0].is_nan() || x[0] <= 0.0 {
        return Err(DynError::TrimFailed {
            reason: "converged to a non-forward flight condition",
            residual: norm,
        });
    }
    x[3] = wrap_pi(x[3]);
    x[4] = wrap_pi(x[4]);
    let kind = model.joint().kind;
    let state = trim_state(kind, &x, &controls);
    let aero = model.aero(&state, &env);
    let p = model.vehicle().params();
    let (m_c, m_p) = (p.canopy.mass_kg, p.payload.mass_kg);
    let v_b = (model.canopy_velocity_ned_m_s(&state) * m_c + state.velocity_ned_m_s() * m_p)
        / (m_c + m_p);
    let turn_rate = x[x.len() - 1];
    let g = GlideFigures::of(&v_b, turn_rate);
    Ok(MultibodyTrim {
        density_kg_m3,
        gravity_m_s2,
        controls,
        state,
        airspeed_m_s: v_b.norm(),
        alpha_rad: aero.alpha_rad,
        beta_rad: aero.beta_rad,
        roll_rad: x[3],
        pitch_rad: x[4],
        relative_rotation_rad: model.relative_rotation_rad(&state),
        glide_angle_rad: g.glide_angle_rad,
        horizontal_speed_m_s: g.horizontal_speed_m_s,
        sink_rate_m_s: g.sink_rate_m_s,
        glide_ratio: g.glide_ratio,
        turn_rate_rad_s: turn_rate,
        turn_radius_m: g.turn_radius_m,
        residual: norm,
        newton_iterations: iterations,
    })
}

/// Euler-angle rates [phi, theta, psi]' of a body with roll `phi`, pitch `theta` (rad) and
/// body rates `w` (rad/s).
fn euler_rates(phi: f64, theta: f64, w: &Vector3<f64>) -> [f64; 3] {
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let qr = w.y * sp + w.z * cp;
    [w.x + qr * st / ct, w.y * cp - w.z * sp, qr / ct]
}

/// The state of linearisation coordinates `x` (module docs).
fn lin_state(kind: JointKind, x: &DVector<f64>, deflection: &Controls) -> MultibodyState {
    let qp = UnitQuaternion::from_euler_angles(x[3], x[4], x[5]);
    let wp = v3(x, 6);
    let (qc, wc) = match kind {
        JointKind::NineDof => (
            UnitQuaternion::from_euler_angles(x[9], x[10], x[11]),
            v3(x, 12),
        ),
        JointKind::EightDof => {
            let q_rel = UnitQuaternion::from_euler_angles(0.0, 0.0, x[9]);
            (
                qp * q_rel,
                q_rel.inverse() * (wp + Vector3::new(0.0, 0.0, x[10])),
            )
        }
    };
    MultibodyState {
        position_ned_m: Vector3::zeros(),
        velocity_body_m_s: v3(x, 0),
        attitude: qp,
        rates_body_rad_s: wp,
        canopy_attitude: qc,
        canopy_rates_rad_s: wc,
        deflection: *deflection,
    }
}

fn lin_coordinates(model: &Multibody, s: &MultibodyState) -> DVector<f64> {
    let (phi, theta, psi) = s.attitude.euler_angles();
    let (v, wp) = (s.velocity_body_m_s, s.rates_body_rad_s);
    let mut x = vec![v.x, v.y, v.z, phi, theta, psi, wp.x, wp.y, wp.z];
    match model.joint().kind {
        JointKind::NineDof => {
            let (a, b, c) = s.canopy_attitude.euler_angles();
            let wc = s.canopy_rates_rad_s;
            x.extend([a, b, c, wc.x, wc.y, wc.z]);
        }
        JointKind::EightDof => {
            let w_rel = s.attitude.inverse() * (s.canopy_attitude * s.canopy_rates_rad_s) - wp;
            x.extend([model.relative_rotation_rad(s).z, w_rel.z]);
        }
    }
    DVector::from_vec(x)
}

fn lin_rhs(model: &Multibody, env: &EnvSample, x: &DVector<f64>, d: &Controls) -> DVector<f64> {
    let kind = model.joint().kind;
    let s = lin_state(kind, x, d);
    let (_, dv, dwp, dwc) = model.accelerations(&s, env);
    let mut out: Vec<f64> = dv.iter().copied().collect();
    out.extend(euler_rates(x[3], x[4], &s.rates_body_rad_s));
    out.extend(dwp.iter());
    match kind {
        JointKind::NineDof => {
            out.extend(euler_rates(x[9], x[10], &s.canopy_rates_rad_s));
            out.extend(dwc.iter());
        }
        JointKind::EightDof => {
            out.push(x[10]);
            out.push(((s.attitude.inverse() * s.canopy_attitude) * dwc - dwp).z);
        }
    }
    DVector::from_vec(out)
}

/// Inverse iteration for the eigenvector of `a` at eigenvalue `lambda`.
fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    let n = a.nrows();
    let shift = lambda + Complex::new(1e-7 * (1.0 + lambda.norm()), 1e-9);
    let mut m: DMatrix<Complex<f64>> = a.map(|v| Complex::new(v, 0.0));
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    let mut x = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..4 {
        x = lu.solve(&x)?;
        let norm = x.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        x /= Complex::new(norm, 0.0);
    }
    Some(x)
}

/// The relative kind of a mode `lambda` with eigenvector `e` if it moves the canopy against
/// the payload (module docs): by its largest relative axis and, for roll and pitch, by which
/// body swings more on that axis; for yaw by whether it oscillates.
fn relative_kind(
    kind: JointKind,
    lambda: Complex<f64>,
    e: &DVector<Complex<f64>>,
) -> Option<MultibodyModeKind> {
    // Each body's roll, pitch and yaw amplitudes (8-DOF: the canopy's are the payload's
    // plus the relative yaw).
    let payload = [e[3], e[4], e[5]];
    let canopy = match kind {
        JointKind::NineDof => [e[9], e[10], e[11]],
        JointKind::EightDof => [e[3], e[4], e[5] + e[9]],
    };
    let rel: [f64; 3] = std::array::from_fn(|i| (canopy[i] - payload[i]).norm_sqr());
    let total: f64 = payload.iter().chain(&canopy).map(|c| c.norm_sqr()).sum();
    let sum: f64 = rel.iter().sum();
    if !(total > 0.0 && sum > 0.5 * total) {
        return None;
    }
    let axis = (0..3).max_by(|&i, &j| rel[i].total_cmp(&rel[j]))?;
    let payload_swings = payload[axis].norm() >= canopy[axis].norm();
    let oscillatory = lambda.im > 1e-6 * (1.0 + lambda.norm());
    Some(match (axis, payload_swings) {
        (0, true) => MultibodyModeKind::RelativeRoll,
        (0, false) => MultibodyModeKind::CanopyRoll,
        (1, true) => MultibodyModeKind::RelativePitch,
        (1, false) => MultibodyModeKind::CanopyPitch,
        _ if oscillatory => MultibodyModeKind::RelativeYaw,
        _ => MultibodyModeKind::CanopyYaw,
    })
}

/// Linearises `model` about `equilibrium` (a trim's state, or any state whose body-frame
/// velocities and rates are steady) in `env`, and names its modes.
///
/// # Errors
/// [`DynError::LinearizationFailed`] if the Jacobian is not finite, its Schur form does not
/// converge, or an eigenvector iteration fails.
pub fn linearize_multibody(
    model: &Multibody,
    equilibrium: &MultibodyState,
    env: &EnvSample,
) -> Result<MultibodyLinearization, DynError> {
    let kind = model.joint().kind;
    let x0 = lin_coordinates(model, equilibrium);
    let d0 = equilibrium.deflection;
    let n = x0.len();
    let mut a = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let h = 1e-6 * x0[j].abs().max(1.0);
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[j] += h;
        xm[j] -= h;
        a.set_column(
            j,
            &((lin_rhs(model, env, &xp, &d0) - lin_rhs(model, env, &xm, &d0)) / (2.0 * h)),
        );
    }
    if !a.iter().all(|v| v.is_finite()) {
        return Err(DynError::LinearizationFailed("non-finite Jacobian"));
    }
    let schur = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100_000).ok_or(
        DynError::LinearizationFailed("Schur decomposition did not converge"),
    )?;
    let speed = equilibrium.velocity_body_m_s.norm().max(1.0);
    let mut raw = Vec::with_capacity(n);
    for &lambda in schur.complex_eigenvalues().iter() {
        if lambda.im < 0.0 {
            continue;
        }
        let e = eigenvector(&a, lambda).ok_or(DynError::LinearizationFailed(
            "eigenvector iteration failed",
        ))?;
        // The payload's nine states scaled as the rigid heuristic expects.
        let rate_scale = 1.0 / lambda.norm().max(1e-3);
        let mut part = [0.0; crate::linearize::N_STATES];
        for (i, p) in part.iter_mut().enumerate() {
            let scale = match i {
                0..=2 => 1.0 / speed,
                3..=5 => 1.0,
                _ => rate_scale,
            };
            *p = e[i].norm_sqr() * scale * scale;
        }
        let total: f64 = part.iter().sum();
        if total > 0.0 {
            part.iter_mut().for_each(|p| *p /= total);
        }
        raw.push((lambda, part, relative_kind(kind, lambda, &e)));
    }
    let slowest_lateral_real = raw
        .iter()
        .filter(|(l, p, rel)| {
            rel.is_none()
                && l.im.abs() < 1e-6 * (1.0 + l.norm())
                && l.norm() >= 1e-7
                && p[0] + p[2] + p[4] + p[7] <= 0.5
        })
        .map(|(l, _, _)| l.norm())
        .fold(f64::INFINITY, f64::min);
    let mut modes: Vec<MultibodyMode> = raw
        .iter()
        .map(|(lambda, part, rel)| {
            let mag = lambda.norm();
            let oscillatory = lambda.im > 1e-6 * (1.0 + mag);
            let neutral = mag < 1e-7;
            MultibodyMode {
                eigenvalue_re: lambda.re,
                eigenvalue_im: if oscillatory { lambda.im } else { 0.0 },
                period_s: oscillatory.then(|| std::f64::consts::TAU / lambda.im),
                damping_ratio: if neutral { f64::NAN } else { -lambda.re / mag },
                time_to_half_or_double_s: if neutral {
                    f64::INFINITY
                } else {
                    std::f64::consts::LN_2 / lambda.re.abs()
                },
                kind: rel.unwrap_or_else(|| {
                    MultibodyModeKind::Rigid(classify(*lambda, part, slowest_lateral_real))
                }),
            }
        })
        .collect();
    modes.sort_by(|x, y| {
        let mx = x.eigenvalue_re.hypot(x.eigenvalue_im);
        let my = y.eigenvalue_re.hypot(y.eigenvalue_im);
        mx.total_cmp(&my)
    });
    let state_names: &'static [&'static str] = match kind {
        JointKind::NineDof => &NAMES_9,
        JointKind::EightDof => &NAMES_8,
    };
    Ok(MultibodyLinearization {
        state_names,
        a,
        modes,
    })
}

/// Linearises `model` about its trim `trim` (from [`trim_multibody`] with the same model).
///
/// # Errors
/// As [`linearize_multibody`].
pub fn linearize_trim(
    model: &Multibody,
    trim: &MultibodyTrim,
) -> Result<MultibodyLinearization, DynError> {
    let env = UniformEnv::new(trim.density_kg_m3, trim.gravity_m_s2, Vector3::zeros());
    linearize_multibody(model, &trim.state, &env.0)
}
