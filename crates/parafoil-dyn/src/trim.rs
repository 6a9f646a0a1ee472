//! Steady gliding and steadily turning flight in still, uniform air (paper section 7).
//!
//! A trim is a relative equilibrium of the body-frame dynamics: constant body velocity, constant
//! body rates, constant roll and pitch, and a heading that turns at a constant rate psi_dot
//! (zero for a straight glide). The body rates are then the NED vertical rotation
//! psi_dot e_z seen in the body: w = psi_dot (-sin theta, sin phi cos theta, cos phi cos theta).
//!
//! Unknowns x = [u, v, w, phi, theta, psi_dot], equations dv/dt = 0, dw/dt = 0 (six each). The
//! solver first integrates the full 6-DOF model from a point-mass guess for
//! [`SETTLE_TIME_S`] (stable modes decay; a turn converges onto its steady spiral if the spiral
//! mode is stable), then polishes with damped Newton iterations on a central-difference
//! Jacobian until the residual (the infinity norm of [dv/dt; dw/dt], m/s^2 and rad/s^2) is below
//! [`TRIM_TOLERANCE`]. If the integration diverges the Newton solve starts from the guess.

use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};
use titan_env::{EnvSample, UniformEnv};

use crate::actuator::Controls;
use crate::error::DynError;
use crate::sixdof::{SixDof, SixDofState};

/// Residual (infinity norm of [dv/dt; dw/dt], m/s^2 and rad/s^2) below which the trim is
/// accepted.
pub const TRIM_TOLERANCE: f64 = 1e-9;

/// Simulated time, s, spent letting transients decay before the Newton polish.
pub const SETTLE_TIME_S: f64 = 300.0;

/// A steady flight condition and its performance figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// Air density of the trim, kg/m^3.
    pub density_kg_m3: f64,
    /// Gravity magnitude of the trim (pointing down), m/s^2.
    pub gravity_m_s2: f64,
    /// Saturated deflections flown (fractions of full deflection).
    pub controls: Controls,
    /// The trim state at the NED origin with heading zero (north); rates are the steady turn
    /// rates, deflection = `controls`.
    pub state: SixDofState,
    /// Airspeed of the mass centre B, m/s (= ground speed in still air).
    pub airspeed_m_s: f64,
    /// Canopy angle of attack (from the canopy chord, rigging included), rad.
    pub alpha_rad: f64,
    /// Canopy sideslip angle, rad.
    pub beta_rad: f64,
    /// Roll angle, rad.
    pub roll_rad: f64,
    /// Pitch angle, rad.
    pub pitch_rad: f64,
    /// Glide-path angle below the horizontal, rad (positive descending): atan(sink / horizontal).
    pub glide_angle_rad: f64,
    /// Horizontal speed of B, m/s.
    pub horizontal_speed_m_s: f64,
    /// Sink rate of B, m/s (positive down).
    pub sink_rate_m_s: f64,
    /// Glide ratio, horizontal speed over sink rate.
    pub glide_ratio: f64,
    /// Heading rate psi_dot, rad/s (positive: right turn, clockwise seen from above).
    pub turn_rate_rad_s: f64,
    /// Radius of B's horizontal circle, m (`f64::INFINITY` for a straight glide).
    pub turn_radius_m: f64,
    /// Infinity norm of [dv/dt; dw/dt] at the solution, m/s^2 and rad/s^2 mixed.
    pub residual: f64,
    /// Newton iterations used in the polish.
    pub newton_iterations: usize,
}

type X = SVector<f64, 6>;

fn state_from_unknowns(x: &X, controls: &Controls) -> SixDofState {
    let (phi, theta, psi_dot) = (x[3], x[4], x[5]);
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    SixDofState {
        position_ned_m: Vector3::zeros(),
        velocity_body_m_s: Vector3::new(x[0], x[1], x[2]),
        attitude: UnitQuaternion::from_euler_angles(phi, theta, 0.0),
        rates_body_rad_s: Vector3::new(-st, sp * ct, cp * ct) * psi_dot,
        deflection: *controls,
    }
}

fn residual(model: &SixDof, env: &EnvSample, x: &X, controls: &Controls) -> X {
    model
        .derivative(&state_from_unknowns(x, controls), env)
        .generalized_acceleration()
}

fn unknowns_from_state(s: &SixDofState) -> X {
    let (phi, theta, _) = s.euler_angles();
    let w = s.rates_body_rad_s;
    let psi_dot = (w.y * phi.sin() + w.z * phi.cos()) / theta.cos();
    let v = s.velocity_body_m_s;
    X::new(v.x, v.y, v.z, phi, theta, psi_dot)
}

/// Point-mass guess: body level, flying along a glide path at the canopy alpha where the
/// coefficients give tan(gamma) = C_D / C_L, speed from the force balance.
fn initial_guess(model: &SixDof, density: f64, gravity: f64, controls: &Controls) -> X {
    let veh = model.vehicle();
    let k = &veh.params().aero;
    let mu = veh.params().canopy.rigging_rad;
    // Fixed-point iteration on gamma: alpha_c = gamma + mu with the body level.
    let mut gamma: f64 = 0.5;
    let mut cl = 0.5;
    let mut cd = 0.4;
    for _ in 0..50 {
        let alpha = gamma + mu;
        cl = k.cl0 + k.cl_alpha * alpha + k.cl_delta_s * controls.delta_s;
        cd = k.cd_base() + k.cd_alpha2 * alpha * alpha + k.cd_delta_s * controls.delta_s;
        if cl <= 0.05 {
            break;
        }
        gamma = (cd / cl).atan();
    }
    let cr = (cl * cl + cd * cd).sqrt().max(0.1);
    let speed = (2.0 * veh.solid_mass_kg() * gravity / (density * veh.area_m2() * cr)).sqrt();
    X::new(speed * gamma.cos(), 0.0, speed * gamma.sin(), 0.0, 0.0, 0.0)
}

/// Damped Newton iteration on the residual from `x`: returns the last iterate, its residual
/// norm and the number of iterations (the caller judges convergence).
fn newton(
    model: &SixDof,
    env: &EnvSample,
    mut x: X,
    controls: &Controls,
) -> Result<(X, f64, usize), DynError> {
    let mut f = residual(model, env, &x, controls);
    let mut norm = inf_norm(&f);
    let mut iterations = 0;
    // NaN-safe: a NaN residual is never converged.
    while !(norm < TRIM_TOLERANCE || iterations >= 50) {
        iterations += 1;
        let mut jac = SMatrix::<f64, 6, 6>::zeros();
        for j in 0..6 {
            let h = 1e-6 * x[j].abs().max(1.0);
            let mut xp = x;
            let mut xm = x;
            xp[j] += h;
            xm[j] -= h;
            let col = (residual(model, env, &xp, controls) - residual(model, env, &xm, controls))
                / (2.0 * h);
            jac.set_column(j, &col);
        }
        let Some(dx) = jac.lu().solve(&(-f)) else {
            return Err(DynError::TrimFailed {
                reason: "singular Jacobian",
                residual: norm,
            });
        };
        // Backtracking: accept the first step length that reduces the residual.
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let xt = x + dx * lambda;
            let ft = residual(model, env, &xt, controls);
            let nt = inf_norm(&ft);
            if nt < norm || (norm.is_nan() && nt.is_finite()) {
                x = xt;
                f = ft;
                norm = nt;
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    Ok((x, norm, iterations))
}

/// `a` (rad) wrapped to (-pi, pi].
fn wrap_pi(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

fn inf_norm(x: &X) -> f64 {
    x.iter().fold(
        0.0,
        |m, v| if v.is_nan() { f64::NAN } else { m.max(v.abs()) },
    )
}

/// Steady flight of `model` at density `density_kg_m3` (kg/m^3) and gravity `gravity_m_s2`
/// (m/s^2, down) in still air with deflections `controls` (saturated first): a straight glide
/// for `delta_a = 0`, a steady turn otherwise.
///
/// # Errors
/// [`DynError::InvalidArgument`] for a non-positive or non-finite density or gravity or a
/// non-finite control; [`DynError::TrimFailed`] if no fixed point is found.
pub fn trim(
    model: &SixDof,
    density_kg_m3: f64,
    gravity_m_s2: f64,
    controls: &Controls,
) -> Result<Trim, DynError> {
    for (name, value) in [
        ("density_kg_m3", density_kg_m3),
        ("gravity_m_s2", gravity_m_s2),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(DynError::InvalidArgument {
                name,
                value,
                reason: "must be positive and finite",
            });
        }
    }
    for (name, value) in [
        ("controls.delta_a", controls.delta_a),
        ("controls.delta_s", controls.delta_s),
    ] {
        if !value.is_finite() {
            return Err(DynError::InvalidArgument {
                name,
                value,
                reason: "must be finite",
            });
        }
    }
    let controls = model.vehicle().params().actuator.saturate(controls);
    let uniform = UniformEnv::new(density_kg_m3, gravity_m_s2, Vector3::zeros());
    let env = uniform.0;

    let guess = initial_guess(model, density_kg_m3, gravity_m_s2, &controls);
    // Newton straight from the point-mass guess converges to the same fixed point for gliding
    // conditions (test `newton_alone_reaches_the_same_trim`) at ~1% of the cost of settling
    // first, which matters for the trim every Monte Carlo run computes at its deployment.
    let trimmed = |x: &X, norm: f64, iterations: usize| {
        report(
            model,
            &env,
            x,
            norm,
            iterations,
            density_kg_m3,
            gravity_m_s2,
            controls,
        )
    };
    if let Ok((x, norm, iterations)) = newton(model, &env, guess, &controls)
        && norm < TRIM_TOLERANCE
        && x[0] > 0.0
    {
        return Ok(trimmed(&x, norm, iterations));
    }

    // Otherwise settle by integration, then polish.
    let mut s = state_from_unknowns(&guess, &controls);
    let dt = crate::sixdof::DEFAULT_STEP_S;
    let n = (SETTLE_TIME_S / dt) as usize;
    for i in 0..n {
        s = model.step(&s, &controls, i as f64 * dt, dt, &uniform);
        if !s.is_finite() {
            break;
        }
    }
    let mut x = if s.is_finite() {
        unknowns_from_state(&s)
    } else {
        guess
    };
    if !inf_norm(&x).is_finite() {
        x = guess;
    }

    let (x, norm, iterations) = newton(model, &env, x, &controls)?;
    let converged = |n: f64| n < TRIM_TOLERANCE;
    if !converged(norm) {
        return Err(DynError::TrimFailed {
            reason: "Newton iteration stalled",
            residual: norm,
        });
    }
    // A speed with u < 0 would be backward flight: not a glide.
    if x[0].is_nan() || x[0] <= 0.0 {
        return Err(DynError::TrimFailed {
            reason: "converged to a non-forward flight condition",
            residual: norm,
        });
    }

    Ok(trimmed(&x, norm, iterations))
}

/// The [`Trim`] of a converged fixed point `x`.
#[allow(clippy::too_many_arguments)]
fn report(
    model: &SixDof,
    env: &EnvSample,
    x: &X,
    norm: f64,
    iterations: usize,
    density_kg_m3: f64,
    gravity_m_s2: f64,
    controls: Controls,
) -> Trim {
    // Newton may wander a whole turn in roll or pitch on its way: report the same attitude
    // with angles in (-pi, pi].
    let mut x = *x;
    x[3] = wrap_pi(x[3]);
    x[4] = wrap_pi(x[4]);
    let state = state_from_unknowns(&x, &controls);
    let aero = model.aero(&state, env);
    let turn_rate = x[5];
    let g = GlideFigures::of(&state.velocity_ned_m_s(), turn_rate);
    Trim {
        density_kg_m3,
        gravity_m_s2,
        controls,
        state,
        airspeed_m_s: state.velocity_body_m_s.norm(),
        alpha_rad: aero.alpha_rad,
        beta_rad: aero.beta_rad,
        roll_rad: x[3],
        pitch_rad: x[4],
        glide_angle_rad: g.glide_angle_rad,
        horizontal_speed_m_s: g.horizontal_speed_m_s,
        sink_rate_m_s: g.sink_rate_m_s,
        glide_ratio: g.glide_ratio,
        turn_rate_rad_s: turn_rate,
        turn_radius_m: g.turn_radius_m,
        residual: norm,
        newton_iterations: iterations,
    }
}

/// The performance figures of a steady flight, shared by the rigid and multibody trims.
pub(crate) struct GlideFigures {
    /// Glide-path angle below the horizontal, rad (positive descending).
    pub(crate) glide_angle_rad: f64,
    /// Horizontal speed, m/s.
    pub(crate) horizontal_speed_m_s: f64,
    /// Sink rate, m/s (positive down).
    pub(crate) sink_rate_m_s: f64,
    /// Horizontal speed over sink rate.
    pub(crate) glide_ratio: f64,
    /// Radius of the horizontal circle, m (`f64::INFINITY` for a straight glide).
    pub(crate) turn_radius_m: f64,
}

impl GlideFigures {
    /// The figures of ground velocity `v_ned` (m/s, NED) at heading rate `turn_rate_rad_s`
    /// (rad/s).
    pub(crate) fn of(v_ned: &Vector3<f64>, turn_rate_rad_s: f64) -> Self {
        let horizontal = v_ned.x.hypot(v_ned.y);
        let sink = v_ned.z;
        Self {
            glide_angle_rad: sink.atan2(horizontal),
            horizontal_speed_m_s: horizontal,
            sink_rate_m_s: sink,
            glide_ratio: horizontal / sink,
            // Below 1e-9 rad/s (one turn in 200 years) the glide is straight to round-off.
            turn_radius_m: if turn_rate_rad_s.abs() > 1e-9 {
                horizontal / turn_rate_rad_s.abs()
            } else {
                f64::INFINITY
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::VehicleParams;

    #[test]
    fn newton_alone_reaches_the_same_trim() {
        // The Newton polish started from the crude point-mass guess (no settling) must land on
        // the same fixed point as the full solver: both solve the same six equations.
        // `trim` tries that first, so the reference here is the settled start polished by the
        // same Newton iteration, and `trim` must agree with it whichever path it took.
        // Densities from 40 km (0.07 kg/m^3) to the surface; straight, turning and braked.
        let model = SixDof::new(&VehicleParams::default()).unwrap();
        for rho in [0.07, 0.3, 1.2, 5.43] {
            for controls in [
                Controls::NEUTRAL,
                Controls::new(0.5, 0.2),
                Controls::new(-0.3, 0.0),
            ] {
                let (g, env) = (1.354, UniformEnv::new(rho, 1.354, Vector3::zeros()));
                let guess = initial_guess(&model, rho, g, &controls);
                let (mut x, norm, iterations) = newton(&model, &env.0, guess, &controls).unwrap();
                x[3] = wrap_pi(x[3]);
                let straight = controls.delta_a == 0.0;
                // The straight glide (what every run trims at deployment) must converge
                // directly; from the zero-turn-rate guess a turn may not (the -0.3 turn at
                // 0.07 kg/m^3 stalls at 0.54), and `trim` then falls back to settling.
                assert!(!straight || norm < TRIM_TOLERANCE, "residual {norm}");
                assert!(iterations > 0);
                let mut s = state_from_unknowns(&guess, &controls);
                let dt = crate::sixdof::DEFAULT_STEP_S;
                for i in 0..(SETTLE_TIME_S / dt) as usize {
                    s = model.step(&s, &controls, i as f64 * dt, dt, &env);
                }
                let (mut xs, ns, _) =
                    newton(&model, &env.0, unknowns_from_state(&s), &controls).unwrap();
                xs[3] = wrap_pi(xs[3]);
                assert!(ns < TRIM_TOLERANCE, "settled residual {ns}");
                if norm < TRIM_TOLERANCE {
                    assert!((x - xs).amax() < 1e-7, "rho {rho}: {x} vs {xs}");
                }
                let t = trim(&model, rho, g, &controls).unwrap();
                assert!((unknowns_from_state(&t.state) - xs).amax() < 1e-7);
            }
        }
    }

    #[test]
    fn rejects_bad_arguments() {
        let model = SixDof::new(&VehicleParams::default()).unwrap();
        assert!(matches!(
            trim(&model, -1.0, 1.354, &Controls::NEUTRAL),
            Err(DynError::InvalidArgument {
                name: "density_kg_m3",
                ..
            })
        ));
        assert!(trim(&model, 5.43, f64::NAN, &Controls::NEUTRAL).is_err());
        assert!(trim(&model, 5.43, 1.354, &Controls::new(f64::NAN, 0.0)).is_err());
    }
}
