//! Free motion: no aerodynamic forces, no gravity, uniform density and still air.
//!
//! Invariants (Kirchhoff/Lamb, docs/physics.md section 2): for a body in an ideal fluid at rest,
//! with no external load, the total linear momentum (body plus the fluid's apparent impulse)
//! and the total angular momentum about a fixed point are constant in the inertial (NED)
//! frame, and so is the total kinetic energy 1/2 [v; w]^T M6 [v; w]. The derivative computes the
//! equations with structured 3x3 terms; the invariants are evaluated independently from the 6x6
//! block matrices. The full Kirchhoff form needs the Munk term, so `munk_moment = true` here.

use crate::common;

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{Controls, SixDof, SixDofState};
use titan_env::UniformEnv;

/// Relative drifts of linear momentum, angular momentum and energy after 200 s at step `dt`,
/// and the largest quaternion-norm error seen.
fn run_dt(munk: bool, enclosed_air: bool, dt: f64) -> (f64, f64, f64, f64) {
    let mut params = common::no_aero_params();
    params.munk_moment = munk;
    params.enclosed_air = enclosed_air;
    let model = SixDof::new(&params).unwrap();
    let rho = 5.43;
    let env = UniformEnv::new(rho, 0.0, Vector3::zeros());
    let mut s = SixDofState {
        position_ned_m: Vector3::new(10.0, -20.0, -3000.0),
        velocity_body_m_s: Vector3::new(6.0, 0.8, 2.5),
        attitude: UnitQuaternion::from_euler_angles(0.2, -0.3, 1.0),
        rates_body_rad_s: Vector3::new(0.4, -0.25, 0.3),
        deflection: Controls::NEUTRAL,
    };
    let wind = Vector3::zeros();
    let (p0, h0) = model.momentum_ned(&s, rho, &wind);
    let e0 = model.kinetic_energy_j(&s, rho, &wind);
    let mut max_q_err: f64 = 0.0;
    // 200 s: dozens of tumbling periods at these rates.
    let n = (200.0 / dt).round() as usize;
    for i in 0..n {
        s = model.step(&s, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
        max_q_err = max_q_err.max((s.attitude.quaternion().norm() - 1.0).abs());
    }
    let (p1, h1) = model.momentum_ned(&s, rho, &wind);
    let e1 = model.kinetic_energy_j(&s, rho, &wind);
    (
        (p1 - p0).norm() / p0.norm(),
        (h1 - h0).norm() / h0.norm(),
        (e1 - e0).abs() / e0,
        max_q_err,
    )
}

#[test]
fn momentum_angular_momentum_and_energy_are_conserved() {
    // Exact invariants of the continuous equations; the only drift is RK4 truncation error,
    // which must (a) be small and (b) shrink at least ~16x when the step halves (fourth order).
    // A wrong sign or a missing term instead gives a drift of order 1e-2 that does not shrink
    // with the step. Tolerances: measured drifts at dt = 0.005 s are ~1e-7 after 200 s of
    // tumbling at 0.3-0.5 rad/s; 1e-6 leaves margin. Ratio bound 10 (expected >= 16).
    for enclosed_air in [true, false] {
        let coarse = run_dt(true, enclosed_air, 0.01);
        let fine = run_dt(true, enclosed_air, 0.005);
        let names = ["linear momentum", "angular momentum", "energy"];
        let pairs = [(coarse.0, fine.0), (coarse.1, fine.1), (coarse.2, fine.2)];
        for (name, (c, f)) in names.iter().zip(pairs) {
            assert!(f < 1e-6, "{name} drift {f:e} (enclosed air {enclosed_air})");
            assert!(
                c / f > 10.0,
                "{name} drift does not converge: {c:e} -> {f:e}"
            );
        }
        // Renormalised every step: unit norm to round-off.
        assert!(fine.3 < 1e-14, "quaternion norm error {:e}", fine.3);
    }
}

#[test]
fn dropping_the_steady_munk_moment_breaks_energy_conservation() {
    // Without v_r x (M_a v_r) the equations are no longer a Kirchhoff system: with alpha
    // changing as the body tumbles, the missing moment does work. This checks the switch acts
    // (the drift is ~3e-2 after 200 s, far above the ~1e-7 of the full form).
    let (_, _, de, _) = run_dt(false, true, 0.01);
    assert!(
        de > 1e-4,
        "energy drift {de:e} should be visible without the Munk term"
    );
}
