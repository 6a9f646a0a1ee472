//! Numerical linearisation about a trim and the dynamic modes (paper section 7).
//!
//! The 12-state Euler-angle model [N, E, D, u, v, w, phi, theta, psi, p, q, r] is reduced to the
//! nine states x = [u, v, w, phi, theta, psi, p, q, r]: in uniform still air nothing depends on
//! position, so the position states only add three zero eigenvalues. Heading psi is kept (its
//! column of A is zero, giving the neutral heading mode). Over a steady turn the trim is a
//! relative equilibrium: the dynamics do not depend on psi, so A is the same for every point of
//! the turn. A = df/dx and B = df/d[delta_a, delta_s] come from central differences of the full
//! 6-DOF derivative (with the Euler kinematics phi_dot = p + (q sin phi + r cos phi) tan theta,
//! theta_dot = q cos phi - r sin phi, psi_dot = (q sin phi + r cos phi) / cos theta).
//!
//! # Mode names (heuristic)
//!
//! Each eigenvector (found by inverse iteration) is made dimensionless: velocities divided by
//! the trim airspeed (so u/V, v/V ~ beta, w/V ~ alpha), angles in radians, and rates divided by
//! |lambda| (turning a rate into the angle it sweeps). The squared magnitudes, normalised to
//! sum to 1, are the participation factors. Then:
//!
//! * |lambda| ~ 0 with psi dominant: heading (neutral);
//! * longitudinal share (u, w, theta, q) > 1/2:
//!   oscillatory with w >= u (angle of attack varies: the payload swings): pitch pendulum;
//!   oscillatory with u > w (speed varies at nearly constant angle of attack): phugoid;
//!   real: pitch subsidence if theta+q lead, else heave (w) or surge (u) subsidence;
//! * lateral (v, phi, psi, p, r) otherwise:
//!   oscillatory and phi+p above psi+r: roll pendulum; oscillatory otherwise: dutch roll;
//!   real: spiral for the slowest non-zero real lateral root; roll subsidence if phi+p lead,
//!   yaw/sideslip subsidence otherwise.
//!
//! For the paper's vehicle in a straight glide at Titan's surface this gives: heading (0), spiral
//! (-0.18 /s), phugoid (period 32 s, damping 0.65), pitch pendulum (2.1 s, 0.89), and three
//! real lateral roots (roll subsidence -1.5 /s, yaw/sideslip subsidences -4.2 and -10.8 /s:
//! the lateral pendulum is overdamped). At 40 km the lateral pendulum becomes an oscillatory
//! roll pendulum (2.4 s, 0.42).
//!
//! The classification is a label for humans; the eigenvalues and participations are the data.

use nalgebra::{Complex, SMatrix, SVector, UnitQuaternion, Vector3};
use titan_env::UniformEnv;

use crate::actuator::Controls;
use crate::error::DynError;
use crate::sixdof::{SixDof, SixDofState};
use crate::trim::Trim;

/// Number of linearised states.
pub const N_STATES: usize = 9;

/// Names of the linearised states, in order.
pub const STATE_NAMES: [&str; N_STATES] = ["u", "v", "w", "phi", "theta", "psi", "p", "q", "r"];

/// What a mode looks like (see the module docs for the heuristic).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeKind {
    /// Oscillation of pitch attitude and rate: the payload swinging fore and aft.
    PitchPendulum,
    /// Slow oscillation dominated by speed and normal velocity.
    Phugoid,
    /// Real root dominated by the normal velocity w.
    HeaveSubsidence,
    /// Real root dominated by the forward velocity u.
    SurgeSubsidence,
    /// Real root dominated by pitch attitude and rate.
    PitchSubsidence,
    /// Oscillation of roll attitude and rate: the payload swinging sideways.
    RollPendulum,
    /// Oscillation dominated by yaw and sideslip.
    DutchRoll,
    /// Fast real root dominated by roll.
    RollSubsidence,
    /// Slowest real lateral root: divergence or convergence of bank and heading rate.
    Spiral,
    /// Other real lateral root dominated by yaw rate or sideslip.
    YawSubsidence,
    /// Zero root of the heading (neutral: the dynamics ignore heading).
    Heading,
}

impl ModeKind {
    /// A short human-readable name.
    pub fn label(&self) -> &'static str {
        match self {
            ModeKind::PitchPendulum => "pitch pendulum",
            ModeKind::Phugoid => "phugoid",
            ModeKind::HeaveSubsidence => "heave subsidence",
            ModeKind::SurgeSubsidence => "surge subsidence",
            ModeKind::PitchSubsidence => "pitch subsidence",
            ModeKind::RollPendulum => "roll pendulum",
            ModeKind::DutchRoll => "dutch roll",
            ModeKind::RollSubsidence => "roll subsidence",
            ModeKind::Spiral => "spiral",
            ModeKind::YawSubsidence => "yaw/sideslip subsidence",
            ModeKind::Heading => "heading (neutral)",
        }
    }
}

/// One eigenvalue (of a complex pair, the one with positive imaginary part) and its traits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Real part of the eigenvalue, 1/s (negative: stable).
    pub eigenvalue_re: f64,
    /// Imaginary part of the eigenvalue, rad/s (>= 0; > 0 for an oscillation).
    pub eigenvalue_im: f64,
    /// Damped period 2 pi / Im, s (`None` for a real root).
    pub period_s: Option<f64>,
    /// Damping ratio -Re / |lambda| (1 for a stable real root, -1 unstable, NaN for a root
    /// below 1e-7 /s, i.e. neutral).
    pub damping_ratio: f64,
    /// Time to halve (stable) or double (unstable) the amplitude, ln 2 / |Re|, s
    /// (infinite for a neutral root).
    pub time_to_half_or_double_s: f64,
    /// Name from the participation heuristic.
    pub kind: ModeKind,
    /// Participation factors in the order of [`STATE_NAMES`], summing to 1.
    pub participation: [f64; N_STATES],
}

/// Jacobians and modes about a trim.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// d x_dot / d x, x = [`STATE_NAMES`] (SI: m/s, rad, rad/s).
    pub a: SMatrix<f64, N_STATES, N_STATES>,
    /// d x_dot / d [delta_a, delta_s] (per full deflection).
    pub b: SMatrix<f64, N_STATES, 2>,
    /// Modes, one per real root or complex pair, sorted by |lambda| ascending.
    pub modes: Vec<Mode>,
}

type X = SVector<f64, N_STATES>;

fn state_of(x: &X, deflection: &Controls) -> SixDofState {
    SixDofState {
        position_ned_m: Vector3::zeros(),
        velocity_body_m_s: Vector3::new(x[0], x[1], x[2]),
        attitude: UnitQuaternion::from_euler_angles(x[3], x[4], x[5]),
        rates_body_rad_s: Vector3::new(x[6], x[7], x[8]),
        deflection: *deflection,
    }
}

fn f(model: &SixDof, env: &UniformEnv, x: &X, deflection: &Controls) -> X {
    let s = state_of(x, deflection);
    let d = model.derivative(&s, &env.0);
    let (phi, theta) = (x[3], x[4]);
    let (p, q, r) = (x[6], x[7], x[8]);
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let qr = q * sp + r * cp;
    let dv = d.velocity_rate_body_m_s2;
    let dw = d.rates_rate_body_rad_s2;
    X::from_column_slice(&[
        dv.x,
        dv.y,
        dv.z,
        p + qr * st / ct,
        q * cp - r * sp,
        qr / ct,
        dw.x,
        dw.y,
        dw.z,
    ])
}

fn eigenvector(
    a: &SMatrix<f64, N_STATES, N_STATES>,
    lambda: Complex<f64>,
) -> Option<[Complex<f64>; N_STATES]> {
    let shift = lambda + Complex::new(1e-7 * (1.0 + lambda.norm()), 1e-9);
    let mut m: SMatrix<Complex<f64>, N_STATES, N_STATES> = a.map(|v| Complex::new(v, 0.0));
    for i in 0..N_STATES {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    let mut x = SVector::<Complex<f64>, N_STATES>::from_element(Complex::new(1.0, 0.0));
    for _ in 0..4 {
        x = lu.solve(&x)?;
        let n = x.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        x /= Complex::new(n, 0.0);
    }
    let mut out = [Complex::new(0.0, 0.0); N_STATES];
    out.copy_from_slice(x.as_slice());
    Some(out)
}

pub(crate) fn classify(
    lambda: Complex<f64>,
    part: &[f64; N_STATES],
    slowest_lateral_real: f64,
) -> ModeKind {
    let [u, v, w, phi, theta, psi, p, q, r] = *part;
    let oscillatory = lambda.im > 1e-6 * (1.0 + lambda.norm());
    if lambda.norm() < 1e-7 && psi > 0.5 {
        return ModeKind::Heading;
    }
    let longitudinal = u + w + theta + q;
    if longitudinal > 0.5 {
        if oscillatory {
            // A swinging payload changes the angle of attack (w); a phugoid trades speed (u)
            // and flight-path angle at nearly constant angle of attack.
            if w >= u {
                ModeKind::PitchPendulum
            } else {
                ModeKind::Phugoid
            }
        } else if theta + q > u.max(w) {
            ModeKind::PitchSubsidence
        } else if w >= u {
            ModeKind::HeaveSubsidence
        } else {
            ModeKind::SurgeSubsidence
        }
    } else if oscillatory {
        if phi + p > psi + r {
            ModeKind::RollPendulum
        } else {
            ModeKind::DutchRoll
        }
    } else if lambda.norm() <= slowest_lateral_real * (1.0 + 1e-9) {
        ModeKind::Spiral
    } else if phi + p > (psi + r).max(v) {
        ModeKind::RollSubsidence
    } else {
        ModeKind::YawSubsidence
    }
}

/// Linearises `model` about `trim` (from [`crate::trim()`] with the same model) and names its
/// modes.
///
/// # Errors
/// [`DynError::LinearizationFailed`] if the Jacobian is not finite or its Schur form does not
/// converge.
pub fn linearize(model: &SixDof, trim: &Trim) -> Result<Linearization, DynError> {
    let env = UniformEnv::new(trim.density_kg_m3, trim.gravity_m_s2, Vector3::zeros());
    let (phi, theta, psi) = trim.state.euler_angles();
    let v = trim.state.velocity_body_m_s;
    let w = trim.state.rates_body_rad_s;
    let x0 = X::from_column_slice(&[v.x, v.y, v.z, phi, theta, psi, w.x, w.y, w.z]);
    let d0 = trim.controls;

    let mut a = SMatrix::<f64, N_STATES, N_STATES>::zeros();
    for j in 0..N_STATES {
        let h = 1e-6 * x0[j].abs().max(1.0);
        let mut xp = x0;
        let mut xm = x0;
        xp[j] += h;
        xm[j] -= h;
        a.set_column(
            j,
            &((f(model, &env, &xp, &d0) - f(model, &env, &xm, &d0)) / (2.0 * h)),
        );
    }
    let mut b = SMatrix::<f64, N_STATES, 2>::zeros();
    let h = 1e-6;
    for (j, dc) in [Controls::new(h, 0.0), Controls::new(0.0, h)]
        .iter()
        .enumerate()
    {
        let dp = Controls::new(d0.delta_a + dc.delta_a, d0.delta_s + dc.delta_s);
        let dm = Controls::new(d0.delta_a - dc.delta_a, d0.delta_s - dc.delta_s);
        b.set_column(
            j,
            &((f(model, &env, &x0, &dp) - f(model, &env, &x0, &dm)) / (2.0 * h)),
        );
    }
    if !a.iter().chain(b.iter()).all(|v| v.is_finite()) {
        return Err(DynError::LinearizationFailed("non-finite Jacobian"));
    }
    let schur = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 100_000).ok_or(
        DynError::LinearizationFailed("Schur decomposition did not converge"),
    )?;
    let eig = schur.complex_eigenvalues();

    let speed = v.norm().max(1e-6);
    let mut raw: Vec<(Complex<f64>, [f64; N_STATES])> = Vec::with_capacity(N_STATES);
    for &lambda in eig.iter() {
        if lambda.im < 0.0 {
            continue;
        }
        let vec = eigenvector(&a, lambda).ok_or(DynError::LinearizationFailed(
            "eigenvector iteration failed",
        ))?;
        let rate_scale = 1.0 / lambda.norm().max(1e-3);
        let mut part = [0.0; N_STATES];
        for (i, c) in vec.iter().enumerate() {
            let scale = match i {
                0..=2 => 1.0 / speed,
                3..=5 => 1.0,
                _ => rate_scale,
            };
            part[i] = c.norm_sqr() * scale * scale;
        }
        let total: f64 = part.iter().sum();
        part.iter_mut().for_each(|p| *p /= total);
        raw.push((lambda, part));
    }
    // The slowest non-zero real lateral root is the spiral candidate.
    let slowest_lateral_real = raw
        .iter()
        .filter(|(l, p)| {
            l.im.abs() < 1e-6 * (1.0 + l.norm())
                && l.norm() >= 1e-7
                && p[0] + p[2] + p[4] + p[7] <= 0.5
        })
        .map(|(l, _)| l.norm())
        .fold(f64::INFINITY, f64::min);

    let mut modes: Vec<Mode> = raw
        .iter()
        .map(|(lambda, part)| {
            let mag = lambda.norm();
            let oscillatory = lambda.im > 1e-6 * (1.0 + mag);
            let neutral = mag < 1e-7;
            Mode {
                eigenvalue_re: lambda.re,
                eigenvalue_im: if oscillatory { lambda.im } else { 0.0 },
                period_s: oscillatory.then(|| 2.0 * std::f64::consts::PI / lambda.im),
                damping_ratio: if neutral { f64::NAN } else { -lambda.re / mag },
                time_to_half_or_double_s: if neutral {
                    f64::INFINITY
                } else {
                    std::f64::consts::LN_2 / lambda.re.abs()
                },
                kind: classify(*lambda, part, slowest_lateral_real),
                participation: *part,
            }
        })
        .collect();
    modes.sort_by(|x, y| {
        let mx = x.eigenvalue_re.hypot(x.eigenvalue_im);
        let my = y.eigenvalue_re.hypot(y.eigenvalue_im);
        mx.total_cmp(&my)
    });
    Ok(Linearization { a, b, modes })
}
