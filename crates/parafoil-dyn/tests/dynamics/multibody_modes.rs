//! Trim and linearised modes of the multibody models (docs/physics.md section 27) against
//! hand calculations (compound pendulum, torsional oscillator) and the rigid model's trim in
//! the stiff-joint limit.

use crate::common;

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{
    Controls, ExternalLoads, JointKind, JointParams, Multibody, MultibodyLinearization,
    MultibodyModeKind, MultibodyState, SixDof, VehicleParams, linearize_multibody, trim_multibody,
};
use titan_env::UniformEnv;

const RHO: f64 = 5.43;
const G: f64 = 1.354;

/// The eigenvalue (re, im) of the only mode named `kind`.
fn only(lin: &MultibodyLinearization, kind: MultibodyModeKind) -> (f64, f64) {
    let found: Vec<_> = lin.modes.iter().filter(|m| m.kind == kind).collect();
    assert_eq!(found.len(), 1, "{kind:?} in {:#?}", lin.modes);
    (found[0].eigenvalue_re, found[0].eigenvalue_im)
}

fn at_rest(attitude: UnitQuaternion<f64>, canopy: UnitQuaternion<f64>) -> MultibodyState {
    MultibodyState {
        position_ned_m: Vector3::zeros(),
        velocity_body_m_s: Vector3::zeros(),
        attitude,
        rates_body_rad_s: Vector3::zeros(),
        canopy_attitude: canopy,
        canopy_rates_rad_s: Vector3::zeros(),
        deflection: Controls::NEUTRAL,
    }
}

#[test]
fn held_canopy_modes_are_the_payloads_compound_pendulum_and_torsion() {
    // A 1e9 kg canopy held against gravity at K (as the pendulum test of tests/multibody.rs)
    // in vacuum, and a payload box of unequal edges hanging at rest under the ball joint Q.
    // Hand values, small oscillations about Q at l = |PQ| = harness + h/2:
    //   pitch: w^2 = m g l / (I_yy + m l^2),  roll: w^2 = m g l / (I_xx + m l^2),
    //   yaw on the joint's spring k and damper c: lambda = -c / (2 I_zz) +- i sqrt(k / I_zz -
    //   (c / (2 I_zz))^2), the box inertias I_xx = m (w^2 + h^2) / 12 etc.
    // The canopy's finite mass shifts these by ~m_p / m_c = 2e-7 and its finite pitch inertia
    // (~1e8 kg m^2 about K, turned by the swing's force at Q on the 1.63 m arm) by
    // ~m_p g e_c / (I_c w^2) = 3e-6; the central differences of the Jacobian are exact to
    // ~1e-9 for these smooth terms: tolerance 1e-5 relative.
    let mut params = VehicleParams::default();
    params.canopy.mass_kg = 1e9;
    params.payload.length_m = 0.8;
    params.payload.width_m = 0.4;
    let q = params.payload;
    let (m, m_c) = (q.mass_kg, params.canopy.mass_kg);
    let l = q.harness_length_m + 0.5 * q.height_m;
    let i_xx = m * (q.width_m.powi(2) + q.height_m.powi(2)) / 12.0;
    let i_yy = m * (q.length_m.powi(2) + q.height_m.powi(2)) / 12.0;
    let i_zz = m * (q.length_m.powi(2) + q.width_m.powi(2)) / 12.0;
    let pendulum = |i: f64| (m * G * l / (i + m * l * l)).sqrt();
    let support = ExternalLoads {
        canopy_force_ned_n: Vector3::new(0.0, 0.0, -(m_c + m) * G),
        payload_force_ned_n: Vector3::zeros(),
    };
    let joint = JointParams::new(JointKind::NineDof);
    let (k, c) = (joint.yaw_stiffness_n_m_rad, joint.yaw_damping_n_m_s_rad);
    let mb = Multibody::new(&params, joint)
        .unwrap()
        .with_external_loads(support);
    let env = UniformEnv::new(0.0, G, Vector3::zeros());
    let s = at_rest(UnitQuaternion::identity(), UnitQuaternion::identity());
    let lin = linearize_multibody(&mb, &s, &env.0).unwrap();
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-5 * want.abs();
    let (re, im) = only(&lin, MultibodyModeKind::RelativePitch);
    assert!(
        close(im, pendulum(i_yy)) && re.abs() < 1e-6,
        "pitch {re} {im}"
    );
    let (re, im) = only(&lin, MultibodyModeKind::RelativeRoll);
    assert!(
        close(im, pendulum(i_xx)) && re.abs() < 1e-6,
        "roll {re} {im}"
    );
    let sigma = c / (2.0 * i_zz);
    let (re, im) = only(&lin, MultibodyModeKind::RelativeYaw);
    assert!(
        close(re, -sigma) && close(im, (k / i_zz - sigma * sigma).sqrt()),
        "yaw {re} {im}"
    );
}

#[test]
fn relative_yaw_mode_is_the_hand_torsional_oscillator() {
    // The release test's two inertias on the joint's spring and damper (tests/multibody.rs):
    // lambda = -zeta w_n +- i w_n sqrt(1 - zeta^2), w_n^2 = k (1/I_c + 1/I_p),
    // zeta = c (1/I_c + 1/I_p) / (2 w_n), with the canopy's apparent inertia at 5.43 kg/m^3;
    // no aerodynamics or gravity, rigging 0. Exact for the linear model: tolerance 1e-6
    // relative (central differences of smooth terms).
    let mut params = common::no_aero_params();
    params.canopy.rigging_rad = 0.0;
    let (i_c, i_p) = common::hand_yaw_inertias(&params, RHO);
    let inv = 1.0 / i_c + 1.0 / i_p;
    let env = UniformEnv::new(RHO, 0.0, Vector3::zeros());
    for kind in [JointKind::NineDof, JointKind::EightDof] {
        let joint = JointParams::new(kind);
        let (k, c) = (joint.yaw_stiffness_n_m_rad, joint.yaw_damping_n_m_s_rad);
        let w_n = (k * inv).sqrt();
        let zeta = c * inv / (2.0 * w_n);
        let mb = Multibody::new(&params, joint).unwrap();
        let s = at_rest(UnitQuaternion::identity(), UnitQuaternion::identity());
        let lin = linearize_multibody(&mb, &s, &env.0).unwrap();
        let (re, im) = only(&lin, MultibodyModeKind::RelativeYaw);
        let (hre, him) = (-zeta * w_n, w_n * (1.0 - zeta * zeta).sqrt());
        println!("{kind:?}: {re} {im} hand {hre} {him}");
        assert!((re / hre - 1.0).abs() < 1e-6, "{kind:?}: re {re} vs {hre}");
        assert!((im / him - 1.0).abs() < 1e-6, "{kind:?}: im {im} vs {him}");
    }
}

/// A joint of stiffness `k` (N m/rad) about every axis.
fn stiff(kind: JointKind, k: f64) -> JointParams {
    JointParams {
        kind,
        yaw_stiffness_n_m_rad: k,
        yaw_damping_n_m_s_rad: 1.0,
        bend_stiffness_n_m_rad: k,
        bend_damping_n_m_s_rad: 1.0,
    }
}

#[test]
fn a_stiff_joint_trims_as_the_rigid_body() {
    // With the joint's deflection ~ (moment it carries) / k the multibody trim tends to the
    // rigid trim as 1/k: at k = 1e5 N m/rad the airspeed, angle of attack, glide angle and
    // turn rate must agree within 1e-4 (relative, and rad for the angles), and quadrupling k
    // must shrink the largest gap 3.5-4.5x (a wrong term would leave a gap that does not
    // shrink). Straight glide and the delta_a 0.3 turn at the surface, both models.
    let params = VehicleParams::default();
    let rigid = SixDof::new(&params).unwrap();
    for controls in [Controls::new(0.0, 0.0), Controls::new(0.3, 0.0)] {
        let r = parafoil_dyn::trim(&rigid, RHO, G, &controls).unwrap();
        for kind in [JointKind::NineDof, JointKind::EightDof] {
            let gap = |k: f64| {
                let mb = Multibody::new(&params, stiff(kind, k)).unwrap();
                let t = trim_multibody(&mb, RHO, G, &controls).unwrap();
                [
                    t.airspeed_m_s / r.airspeed_m_s - 1.0,
                    t.alpha_rad - r.alpha_rad,
                    t.glide_angle_rad - r.glide_angle_rad,
                    (t.turn_rate_rad_s - r.turn_rate_rad_s) / r.turn_rate_rad_s.abs().max(1e-3),
                ]
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
            };
            let (g1, g4) = (gap(1e5), gap(4e5));
            println!("{controls:?} {kind:?}: gap {g1:.3e} -> {g4:.3e}");
            assert!(g1 < 1e-4, "{controls:?} {kind:?}: gap {g1}");
            // A symmetric straight glide does not twist the 8-DOF joint: no gap to shrink.
            if g1 > 1e-9 {
                assert!((3.5..4.5).contains(&(g1 / g4)), "{kind:?}: {g1} -> {g4}");
            }
        }
    }
}

#[test]
fn flight_relative_yaw_is_the_payload_twisting_under_the_held_canopy() {
    // The default joint in a straight glide at the surface. The canopy's aerodynamic yaw
    // damping (C_n_r on its small inertia: its own real yaw root near -36 /s) holds it against
    // the spring at the torsion mode's frequency, so the payload twists alone:
    // w ~ sqrt(k / I_p,zz), I_p,zz = m (l^2 + w^2) / 12 = 8.33 kg m^2, 1.43 rad/s. The
    // canopy's residual yaw softens the spring: tolerance 5% on |lambda|; the mode is stable.
    let params = VehicleParams::default();
    let q = params.payload;
    let i_zz = q.mass_kg * (q.length_m.powi(2) + q.width_m.powi(2)) / 12.0;
    for kind in [JointKind::NineDof, JointKind::EightDof] {
        let joint = JointParams::new(kind);
        let hand = (joint.yaw_stiffness_n_m_rad / i_zz).sqrt();
        let mb = Multibody::new(&params, joint).unwrap();
        let t = trim_multibody(&mb, RHO, G, &Controls::NEUTRAL).unwrap();
        let lin = parafoil_dyn::multibody::modes::linearize_trim(&mb, &t).unwrap();
        for m in &lin.modes {
            println!(
                "  {:<36} {:>10.4} {:>10.4} zeta {:.3}",
                m.kind.label(),
                m.eigenvalue_re,
                m.eigenvalue_im,
                m.damping_ratio
            );
        }
        let (re, im) = only(&lin, MultibodyModeKind::RelativeYaw);
        let w = re.hypot(im);
        println!("{kind:?}: relative yaw |lambda| {w:.4} rad/s, hand {hand:.4}");
        assert!(re < 0.0, "{kind:?}: relative yaw unstable, {re}");
        assert!((w / hand - 1.0).abs() < 0.05, "{kind:?}: {w} vs {hand}");
        assert_eq!(
            lin.modes
                .iter()
                .filter(|m| m.kind == MultibodyModeKind::CanopyYaw)
                .count(),
            1
        );
    }
}
