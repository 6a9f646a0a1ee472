//! Trim (paper section 7) and the linearised modes about it.

use crate::common;

use nalgebra::Vector3;
use parafoil_dyn::linearize::STATE_NAMES;
use parafoil_dyn::{Controls, ModeKind, SixDof, VehicleParams, linearize, trim};
use titan_env::UniformEnv;

fn model() -> SixDof {
    SixDof::new(&VehicleParams::default()).unwrap()
}

#[test]
fn trim_is_a_fixed_point_of_the_dynamics() {
    let m = model();
    for (rho, controls) in [
        (5.43, Controls::NEUTRAL),
        (0.69, Controls::NEUTRAL),
        (5.43, Controls::new(0.6, 0.0)),
        (2.0, Controls::new(-0.3, 0.4)),
    ] {
        let t = trim(&m, rho, common::G0, &controls).unwrap();
        let env = UniformEnv::new(rho, common::G0, Vector3::zeros());
        let d = m.derivative(&t.state, &env.0);
        // Body-frame accelerations vanish (tolerance TRIM_TOLERANCE = 1e-9).
        let acc = d.generalized_acceleration().amax();
        assert!(
            acc < 1e-9,
            "acceleration {acc:e} at rho {rho}, {controls:?}"
        );
        assert!(t.residual < 1e-9);
        // The body rates are the vertical turn rate seen in the body frame.
        let w_ned = t.state.attitude * t.state.rates_body_rad_s;
        assert!((w_ned - Vector3::new(0.0, 0.0, t.turn_rate_rad_s)).norm() < 1e-12);
        // Straight glide for delta_a = 0.
        if controls.delta_a == 0.0 {
            assert!(t.turn_rate_rad_s.abs() < 1e-9 && t.turn_radius_m.is_infinite());
        }
        // The turn radius is the horizontal speed over the turn rate.
        if controls.delta_a != 0.0 {
            let r = t.horizontal_speed_m_s / t.turn_rate_rad_s.abs();
            assert!((t.turn_radius_m - r).abs() < 1e-9 * r);
        }
    }
}

#[test]
fn airspeed_scales_as_inverse_sqrt_density() {
    // Hand check: in a straight glide no inertial term acts, so alpha is set by the moment
    // balance alone and V = sqrt(2 W / (rho S C_R)): V_40 / V_0 = sqrt(rho_0 g_40 / (rho_40 g_0))
    // up to the payload buoyancy (rho V_s = 0.68 kg of 201.4 at the surface, 0.09 kg at 40 km),
    // which shifts the ratio by 0.15%. Densities: Huygens at 0 and 40 km (docs/physics.md section
    // 4), gravity 1.3543 and 1.3132 m/s^2 (section 3). Tolerance 0.5%.
    let m = model();
    let (rho0, rho40) = (5.345, 0.6927);
    let (g0, g40) = (1.3543, 1.3132);
    let s = trim(&m, rho0, g0, &Controls::NEUTRAL).unwrap();
    let h = trim(&m, rho40, g40, &Controls::NEUTRAL).unwrap();
    let expected = (rho0 * g40 / (rho40 * g0)).sqrt();
    let ratio = h.airspeed_m_s / s.airspeed_m_s;
    assert!(
        (ratio - expected).abs() < 0.005 * expected,
        "{ratio} vs {expected}"
    );
    // Same alpha and glide angle (within 1 mrad: buoyancy's small moment).
    assert!((h.alpha_rad - s.alpha_rad).abs() < 1e-3);
    assert!((h.glide_angle_rad - s.glide_angle_rad).abs() < 1e-3);
}

#[test]
fn straight_glide_modes_are_stable_and_decoupled() {
    let m = model();
    let t = trim(&m, 5.43, common::G0, &Controls::NEUTRAL).unwrap();
    let lin = linearize(&m, &t).unwrap();
    // Mirror symmetry: longitudinal (u, w, theta, q) and lateral (v, phi, psi, p, r) states do
    // not couple in a straight glide.
    let lon = [0, 2, 4, 7];
    let lat = [1, 3, 5, 6, 8];
    for &i in &lon {
        for &j in &lat {
            assert!(
                lin.a[(i, j)].abs() < 1e-7,
                "A[{},{}]",
                STATE_NAMES[i],
                STATE_NAMES[j]
            );
            assert!(
                lin.a[(j, i)].abs() < 1e-7,
                "A[{},{}]",
                STATE_NAMES[j],
                STATE_NAMES[i]
            );
        }
    }
    // Invariant of any eigen-solver: the eigenvalues sum to the trace of A.
    let sum: f64 = lin
        .modes
        .iter()
        .map(|md| {
            if md.eigenvalue_im > 0.0 {
                2.0 * md.eigenvalue_re
            } else {
                md.eigenvalue_re
            }
        })
        .sum();
    assert!(
        (sum - lin.a.trace()).abs() < 1e-8 * lin.a.trace().abs(),
        "{sum} vs {}",
        lin.a.trace()
    );
    let count: usize = lin
        .modes
        .iter()
        .map(|md| if md.eigenvalue_im > 0.0 { 2 } else { 1 })
        .sum();
    assert_eq!(count, 9);
    // Heading is neutral (the dynamics ignore it); every other root is stable.
    let heading: Vec<_> = lin
        .modes
        .iter()
        .filter(|md| md.kind == ModeKind::Heading)
        .collect();
    assert_eq!(heading.len(), 1);
    for md in &lin.modes {
        if md.kind != ModeKind::Heading {
            assert!(md.eigenvalue_re < 0.0, "unstable {:?}", md);
        }
        let total: f64 = md.participation.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
    // A phugoid and a spiral are identified in the straight glide at the surface.
    assert!(lin.modes.iter().any(|md| md.kind == ModeKind::Phugoid));
    assert!(lin.modes.iter().any(|md| md.kind == ModeKind::Spiral));
}

#[test]
fn jacobian_predicts_small_perturbations() {
    // First-order check of A and B against the nonlinear derivative: for a perturbation of
    // size 1e-4 the linear prediction matches to second order (relative error ~1e-4).
    let m = model();
    let t = trim(&m, 3.0, common::G0, &Controls::new(0.2, 0.1)).unwrap();
    let lin = linearize(&m, &t).unwrap();
    let env = UniformEnv::new(3.0, common::G0, Vector3::zeros());
    let mut s = t.state;
    let dx = 1e-4;
    s.velocity_body_m_s.z += dx;
    s.rates_body_rad_s.x += dx;
    s.deflection.delta_a += dx;
    let d0 = m.derivative(&t.state, &env.0).generalized_acceleration();
    let d1 = m.derivative(&s, &env.0).generalized_acceleration();
    // Rows u..w are 0..3, p..r are 6..9 of the 9-state model.
    let pred_col = lin.a.column(2) * dx + lin.a.column(6) * dx + lin.b.column(0) * dx;
    for (k, row) in [0, 1, 2, 6, 7, 8].iter().enumerate() {
        let actual = d1[k] - d0[k];
        let predicted = pred_col[*row];
        assert!(
            (actual - predicted).abs() < 1e-3 * actual.abs().max(1e-6),
            "row {}: {actual:e} vs {predicted:e}",
            STATE_NAMES[*row]
        );
    }
}

#[test]
fn phugoid_period_scales_like_lanchester() {
    // Lanchester's phugoid: T = pi sqrt(2) V / g. The absolute value does not apply to a
    // pendulum-stable parafoil (ours is longer), but the scaling T ~ V / g between two
    // altitudes at the same alpha is a check on the inertial terms: expected ratio
    // (V_40 / V_0) (g_0 / g_40). Tolerance 5%.
    let m = model();
    let period = |rho: f64, g: f64| {
        let t = trim(&m, rho, g, &Controls::NEUTRAL).unwrap();
        let lin = linearize(&m, &t).unwrap();
        let ph = lin
            .modes
            .iter()
            .find(|md| md.kind == ModeKind::Phugoid)
            .expect("phugoid");
        (ph.period_s.unwrap(), t.airspeed_m_s)
    };
    let (t0, v0) = period(5.345, 1.3543);
    let (t40, v40) = period(0.6927, 1.3132);
    let expected = (v40 / v0) * (1.3543 / 1.3132);
    let ratio = t40 / t0;
    assert!(
        (ratio - expected).abs() < 0.05 * expected,
        "{ratio} vs {expected}"
    );
}
