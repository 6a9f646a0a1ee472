//! The multibody canopy-payload model (docs/physics.md section 27) against independent numbers:
//! the rigid 6-DOF model in the stiff-joint limit, the invariants of free motion, and hand
//! calculations of the relative-yaw oscillator and of the payload's compound pendulum.

use crate::common;

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{
    Controls, ExternalLoads, JointKind, JointParams, Multibody, MultibodyState, SixDof,
    VehicleParams, trim,
};
use titan_env::UniformEnv;

const RHO: f64 = 5.43;
const G: f64 = 1.354;

fn stiff(kind: JointKind, k: f64) -> JointParams {
    // Damping ratio 0.5 for the smallest relative inertia, the canopy's ~0.8 kg m^2 in pitch
    // about K (larger damping makes the relative mode too fast for the 0.01 s step).
    let c = (k * 0.8).sqrt();
    JointParams {
        kind,
        yaw_stiffness_n_m_rad: k,
        yaw_damping_n_m_s_rad: c,
        bend_stiffness_n_m_rad: k,
        bend_damping_n_m_s_rad: c,
    }
}

/// Payload positions (NED, m) of the rigid model and of the multibody model with joint
/// stiffness `k` (N m/rad), every second, over `seconds` from the rigid trim at (0.0, 0.1)
/// with `turn` commanded from t = 0 (step 0.01 s).
fn rigid_and_multibody(
    params: &VehicleParams,
    kind: JointKind,
    k: f64,
    turn: Controls,
    seconds: f64,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let rigid = SixDof::new(params).unwrap();
    let mb = Multibody::new(params, stiff(kind, k)).unwrap();
    let env = UniformEnv::new(RHO, G, Vector3::zeros());
    let t0 = trim(&rigid, RHO, G, &Controls::new(0.0, 0.1))
        .unwrap()
        .state;
    let (mut r, mut m) = (t0, mb.from_rigid(&t0));
    let dt = 0.01;
    let r_p = *rigid.vehicle().r_payload_m();
    let mut out = Vec::new();
    let n = (seconds / dt).round() as usize;
    for i in 0..n {
        let t = i as f64 * dt;
        if i % 100 == 0 {
            out.push((r.position_ned_m + r.attitude * r_p, m.position_ned_m));
        }
        r = rigid.step(&r, &turn, t, dt, &env);
        m = mb.step(&m, &turn, t, dt, &env);
    }
    assert!(m.is_finite() && r.is_finite());
    out
}

fn max_gap(track: &[(Vector3<f64>, Vector3<f64>)]) -> f64 {
    track
        .iter()
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max)
}

#[test]
fn stiff_joint_flies_like_the_rigid_model() {
    // A joint that is stiff in all three axes turns both models into the same rigid body
    // (from_rigid starts the multibody model in the rigid configuration), so the payload
    // tracks may differ only by the joint's static deflection, which scales as 1/k: the gap
    // must shrink ~4x when k grows 4x (first order in 1/k; accept 3-5x) and be below 0.5 m
    // over the 60 s turn (~1.2 km of track) at k = 2e4 N m/rad.
    for (params, name) in [
        (VehicleParams::default(), "munk off"),
        (
            VehicleParams {
                munk_moment: true,
                ..VehicleParams::default()
            },
            "munk on",
        ),
    ] {
        let turn = Controls::new(0.3, 0.1);
        let soft = max_gap(&rigid_and_multibody(
            &params,
            JointKind::NineDof,
            5e3,
            turn,
            60.0,
        ));
        let hard = max_gap(&rigid_and_multibody(
            &params,
            JointKind::NineDof,
            2e4,
            turn,
            60.0,
        ));
        let ratio = soft / hard;
        println!("{name}: gap {soft:.4} m at k 5e3, {hard:.4} m at 2e4, ratio {ratio:.2}");
        assert!(hard < 0.5, "{name}: gap {hard} m");
        assert!((3.0..5.0).contains(&ratio), "{name}: ratio {ratio}");
    }
    // Trim: in the straight glide the stiff multibody model stays at the rigid trim; the
    // payload velocity after 20 s differs by the static deflection only (< 1 mm/s here).
    let params = VehicleParams::default();
    let rigid = SixDof::new(&params).unwrap();
    let mb = Multibody::new(&params, stiff(JointKind::NineDof, 2e4)).unwrap();
    let t0 = trim(&rigid, RHO, G, &Controls::new(0.0, 0.1))
        .unwrap()
        .state;
    let env = UniformEnv::new(RHO, G, Vector3::zeros());
    let mut m = mb.from_rigid(&t0);
    let v0 = m.velocity_ned_m_s();
    for i in 0..2000 {
        m = mb.step(&m, &Controls::new(0.0, 0.1), i as f64 * 0.01, 0.01, &env);
    }
    let dv = (m.velocity_ned_m_s() - v0).norm();
    assert!(dv < 1e-3, "trim velocity moved by {dv} m/s");
}

#[test]
fn eight_dof_with_a_stiff_yaw_joint_flies_like_the_rigid_model() {
    // The 8-DOF joint is rigid in pitch and roll by construction; with a stiff yaw spring the
    // 60 s turn matches the rigid model as the 9-DOF does (same bound and 1/k scaling).
    let params = VehicleParams::default();
    let turn = Controls::new(0.3, 0.1);
    let soft = max_gap(&rigid_and_multibody(
        &params,
        JointKind::EightDof,
        5e3,
        turn,
        60.0,
    ));
    let hard = max_gap(&rigid_and_multibody(
        &params,
        JointKind::EightDof,
        2e4,
        turn,
        60.0,
    ));
    println!("8-DOF: gap {soft:.4} m at k 5e3, {hard:.4} m at 2e4");
    assert!(hard < 0.5 && (3.0..5.0).contains(&(soft / hard)));
}

fn free_state(mb: &Multibody) -> MultibodyState {
    let qp = UnitQuaternion::from_euler_angles(0.2, -0.3, 1.0);
    let mut s = MultibodyState {
        position_ned_m: Vector3::new(10.0, -20.0, -3000.0),
        velocity_body_m_s: Vector3::new(1.5, 0.3, 0.6),
        attitude: qp,
        rates_body_rad_s: Vector3::new(0.4, -0.25, 0.3),
        canopy_attitude: qp * UnitQuaternion::from_euler_angles(0.15, -0.1, 0.2),
        canopy_rates_rad_s: Vector3::new(-0.3, 0.5, 0.1),
        deflection: Controls::NEUTRAL,
    };
    if mb.joint().kind == JointKind::EightDof {
        // Only relative yaw: the canopy is the payload turned about its z axis.
        s.canopy_attitude = qp * UnitQuaternion::from_euler_angles(0.0, 0.0, 0.2);
        s.canopy_rates_rad_s = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.2).inverse()
            * (s.rates_body_rad_s + Vector3::new(0.0, 0.0, 0.35));
    }
    s
}

/// Relative drifts of linear momentum, angular momentum and energy after 100 s of free
/// tumbling at step `dt`, and the largest error of the canopy's velocity against the central
/// difference of its position.
fn free_drift(kind: JointKind, dt: f64) -> (f64, f64, f64, f64) {
    let mut params = common::no_aero_params();
    params.munk_moment = true;
    let joint = JointParams {
        kind,
        yaw_stiffness_n_m_rad: 17.0,
        yaw_damping_n_m_s_rad: 0.0,
        bend_stiffness_n_m_rad: 17.0,
        bend_damping_n_m_s_rad: 0.0,
    };
    let mb = Multibody::new(&params, joint).unwrap();
    let env = UniformEnv::new(RHO, 0.0, Vector3::zeros());
    let mut s = free_state(&mb);
    let (p0, h0) = mb.momentum_ned(&s, RHO);
    let e0 = mb.energy_j(&s, RHO);
    let n = (100.0 / dt).round() as usize;
    let mut prev = mb.canopy_position_ned_m(&s);
    let mut worst_fd: f64 = 0.0;
    for i in 0..n {
        let next = mb.step(&s, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
        let here = mb.canopy_position_ned_m(&next);
        if i > 0 {
            // Central difference at the previous state: (x(t + h) - x(t - h)) / 2h.
            let fd = (here - prev) / (2.0 * dt);
            worst_fd = worst_fd.max((fd - mb.canopy_velocity_ned_m_s(&s)).norm());
        }
        prev = mb.canopy_position_ned_m(&s);
        s = next;
    }
    let (p1, h1) = mb.momentum_ned(&s, RHO);
    let e1 = mb.energy_j(&s, RHO);
    (
        (p1 - p0).norm() / p0.norm(),
        (h1 - h0).norm() / h0.norm(),
        (e1 - e0).abs() / e0,
        worst_fd,
    )
}

#[test]
fn free_motion_conserves_momentum_and_keeps_the_joint() {
    // No aerodynamics, no gravity, still air, Munk on, an undamped isotropic joint: linear
    // momentum, angular momentum about a fixed point and energy (kinetic plus spring) are
    // exact invariants, so their drift is RK4 truncation: < 1e-6 at dt = 0.005 s and at least
    // 10x smaller than at 0.01 s (fourth order predicts 16x; a wrong term drifts ~1e-2 and does
    // not shrink). The joint: the canopy centroid's position, derived from the payload's and
    // the two attitudes, changes at the velocity the dynamics use. The central difference's
    // own error is h^2/6 times the jerk (~1e-4 m/s here at h = 0.005 s), so the check is its
    // second-order convergence: the error falls 4x per halving (accept 3.5-4.5x; an
    // inconsistent velocity leaves an error that does not shrink) and stays below 1e-3 m/s.
    for kind in [JointKind::NineDof, JointKind::EightDof] {
        let coarse = free_drift(kind, 0.01);
        let fine = free_drift(kind, 0.005);
        println!("{kind:?}: coarse {coarse:?} fine {fine:?}");
        for (c, f, what) in [
            (coarse.0, fine.0, "momentum"),
            (coarse.1, fine.1, "angular momentum"),
            (coarse.2, fine.2, "energy"),
        ] {
            assert!(f < 1e-6, "{kind:?} {what}: drift {f}");
            assert!(f < 1e-14 || c / f > 10.0, "{kind:?} {what}: {c} -> {f}");
        }
        let fd_ratio = coarse.3 / fine.3;
        assert!(fine.3 < 1e-3, "{kind:?}: joint velocity error {}", fine.3);
        assert!((3.5..4.5).contains(&fd_ratio), "{kind:?}: ratio {fd_ratio}");
    }
}

/// Successive maxima (time, value) of a sampled signal.
fn peaks(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    (1..x.len() - 1)
        .filter(|&i| x[i] > x[i - 1] && x[i] >= x[i + 1])
        .map(|i| {
            // Parabola through the three samples around the maximum.
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            (t[i] + d * (t[1] - t[0]), b - 0.25 * (a - c) * d)
        })
        .collect()
}

#[test]
fn relative_yaw_release_rings_at_the_hand_frequency() {
    // Two inertias I_c, I_p on a torsional spring k and damper c about their common axis:
    // psi'' = -(1/I_c + 1/I_p)(k psi + c psi'), so w_n^2 = k (1/I_c + 1/I_p),
    // zeta = c (1/I_c + 1/I_p) / (2 w_n), w_d = w_n sqrt(1 - zeta^2). No aerodynamics or
    // gravity; density 5.43 kg/m^3 so the apparent inertia counts. Tolerances: period 0.3%
    // and log decrement 2% (the step is 1/150 of the period; peaks by parabolic fit).
    let mut params = common::no_aero_params();
    params.canopy.rigging_rad = 0.0;
    let (i_c, i_p) = common::hand_yaw_inertias(&params, RHO);
    let (k, c) = (17.0, 1.0);
    let inv = 1.0 / i_c + 1.0 / i_p;
    let w_n = (k * inv).sqrt();
    let zeta = c * inv / (2.0 * w_n);
    let w_d = w_n * (1.0 - zeta * zeta).sqrt();
    let period = std::f64::consts::TAU / w_d;
    println!("I_c {i_c:.4} I_p {i_p:.4} kg m^2: w_n {w_n:.4} rad/s, zeta {zeta:.4}");
    for kind in [JointKind::NineDof, JointKind::EightDof] {
        let joint = JointParams {
            kind,
            ..JointParams::new(kind)
        };
        assert_eq!(
            (joint.yaw_stiffness_n_m_rad, joint.yaw_damping_n_m_s_rad),
            (k, c)
        );
        let mb = Multibody::new(&params, joint).unwrap();
        let env = UniformEnv::new(RHO, 0.0, Vector3::zeros());
        let psi0 = 0.1;
        let mut s = MultibodyState {
            position_ned_m: Vector3::zeros(),
            velocity_body_m_s: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            rates_body_rad_s: Vector3::zeros(),
            canopy_attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, psi0),
            canopy_rates_rad_s: Vector3::zeros(),
            deflection: Controls::NEUTRAL,
        };
        let dt = period / 150.0;
        let (mut ts, mut psi) = (Vec::new(), Vec::new());
        for i in 0..(6.0 * period / dt) as usize {
            ts.push(i as f64 * dt);
            psi.push(mb.relative_rotation_rad(&s).z);
            s = mb.step(&s, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
        }
        let pk = peaks(&ts, &psi);
        assert!(pk.len() >= 4, "{kind:?}: {} peaks", pk.len());
        let (first, last) = (pk[0], pk[pk.len() - 1]);
        let n = (pk.len() - 1) as f64;
        let measured_period = (last.0 - first.0) / n;
        let decrement = (first.1 / last.1).ln() / n;
        let hand_decrement = zeta * w_n * period;
        println!(
            "{kind:?}: period {measured_period:.4} s (hand {period:.4}), decrement {decrement:.4} (hand {hand_decrement:.4})"
        );
        assert!((measured_period / period - 1.0).abs() < 3e-3);
        assert!((decrement / hand_decrement - 1.0).abs() < 0.02);
    }
}

#[test]
fn payload_swings_as_a_compound_pendulum_under_a_held_canopy() {
    // A canopy 1e9 kg heavy, held against gravity by a constant support force at K (the
    // multibody model's external-load input), and a payload pitched 0.05 rad about the ball
    // joint Q. In vacuum the payload is a compound pendulum about Q:
    // w^2 = m g l / (I_yy + m l^2), l = |PQ| = harness + h/2, I_yy = m (l_x^2 + l_z^2) / 12.
    // Corrections: the finite amplitude (theta^2 / 16 = 1.6e-4) and the canopy's motion
    // (m_p / m_c ~ 1e-7 and the canopy's tilt, ~1e-6); tolerance 0.1% on the period.
    let mut params = VehicleParams::default();
    params.canopy.mass_kg = 1e9;
    let m_c = params.canopy.mass_kg;
    let q = params.payload;
    let l = q.harness_length_m + 0.5 * q.height_m;
    let i_yy = q.mass_kg * (q.length_m.powi(2) + q.height_m.powi(2)) / 12.0;
    let w = (q.mass_kg * G * l / (i_yy + q.mass_kg * l * l)).sqrt();
    let period = std::f64::consts::TAU / w;
    let support = ExternalLoads {
        canopy_force_ned_n: Vector3::new(0.0, 0.0, -(m_c + q.mass_kg) * G),
        payload_force_ned_n: Vector3::zeros(),
    };
    let mb = Multibody::new(&params, JointParams::new(JointKind::NineDof))
        .unwrap()
        .with_external_loads(support);
    assert!((mb.payload_to_confluence_m().z + l).abs() < 1e-12);
    let env = UniformEnv::new(0.0, G, Vector3::zeros());
    let theta0 = 0.05;
    let qp = UnitQuaternion::from_euler_angles(0.0, theta0, 0.0);
    let q_point = Vector3::zeros();
    let s0 = MultibodyState {
        position_ned_m: q_point - qp * mb.payload_to_confluence_m(),
        velocity_body_m_s: Vector3::zeros(),
        attitude: qp,
        rates_body_rad_s: Vector3::zeros(),
        canopy_attitude: UnitQuaternion::identity(),
        canopy_rates_rad_s: Vector3::zeros(),
        deflection: Controls::NEUTRAL,
    };
    let dt = period / 200.0;
    let mut s = s0;
    let (mut ts, mut pitch) = (Vec::new(), Vec::new());
    for i in 0..(5.0 * period / dt) as usize {
        ts.push(i as f64 * dt);
        pitch.push(s.attitude.euler_angles().1);
        s = mb.step(&s, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
    }
    let pk = peaks(&ts, &pitch);
    assert!(pk.len() >= 4, "{} peaks", pk.len());
    let measured = (pk[pk.len() - 1].0 - pk[0].0) / (pk.len() - 1) as f64;
    println!("pendulum period {measured:.5} s, hand {period:.5} s");
    assert!((measured / period - 1.0).abs() < 1e-3);
    // Undamped: the amplitude holds (RK4's damping over 5 periods at 200 steps each < 0.1%).
    assert!((pk[pk.len() - 1].1 / theta0 - 1.0).abs() < 1e-3);
}
