//! Control sign conventions (crate docs of `actuator`): positive delta_a turns right,
//! positive delta_s brakes.

use crate::common;

use nalgebra::Vector3;
use parafoil_dyn::{Controls, DEFAULT_STEP_S, SixDof, VehicleParams, trim};
use titan_env::UniformEnv;

/// Heading change (rad, unwrapped) and the signed track curvature sum over 60 s of constant
/// `delta_a` from a straight surface glide.
fn turn(delta_a: f64) -> (f64, f64) {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let env = UniformEnv::new(common::RHO0, common::G0, Vector3::zeros());
    let t = trim(&model, common::RHO0, common::G0, &Controls::NEUTRAL).unwrap();
    let mut s = t.state;
    let cmd = Controls::new(delta_a, 0.0);
    let mut yaw = s.euler_angles().2;
    let mut cross_sum = 0.0;
    let mut v_prev = s.velocity_ned_m_s();
    let dt = DEFAULT_STEP_S;
    for i in 0..(60.0 / dt) as usize {
        s = model.step(&s, &cmd, i as f64 * dt, dt, &env);
        yaw = common::unwrap_angle(yaw, s.euler_angles().2);
        let v = s.velocity_ned_m_s();
        // z of v_prev x v in NED (z down): positive when the track turns from north toward
        // east, i.e. clockwise seen from above.
        cross_sum += v_prev.x * v.y - v_prev.y * v.x;
        v_prev = v;
    }
    (yaw - t.state.euler_angles().2, cross_sum)
}

#[test]
fn positive_delta_a_turns_right() {
    let (dpsi_right, curl_right) = turn(0.5);
    let (dpsi_left, curl_left) = turn(-0.5);
    // Trim turn rate at delta_a = 0.5 is ~0.075 rad/s, so ~4 rad in 60 s; require > 1 rad.
    assert!(dpsi_right > 1.0, "heading change {dpsi_right}");
    assert!(
        curl_right > 0.0,
        "track must curve clockwise seen from above"
    );
    assert!(dpsi_left < -1.0 && curl_left < 0.0);
    // Mirror symmetry of the vehicle: the left turn is the mirror image of the right turn.
    assert!(
        (dpsi_right + dpsi_left).abs() < 1e-6 * dpsi_right,
        "{dpsi_right} {dpsi_left}"
    );
}

#[test]
fn trim_turn_rate_sign_and_radius() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let right = trim(&model, common::RHO0, common::G0, &Controls::new(1.0, 0.0)).unwrap();
    let left = trim(&model, common::RHO0, common::G0, &Controls::new(-1.0, 0.0)).unwrap();
    assert!(right.turn_rate_rad_s > 0.0 && left.turn_rate_rad_s < 0.0);
    // Banks into the turn.
    assert!(right.roll_rad > 0.0 && left.roll_rad < 0.0);
    // Hand estimate from yaw-moment balance alone, C_nr r b/(2V) + C_nda delta_a = 0:
    // R = V / r = b C_nr / (2 C_nda delta_a) = 3.07 * 0.27 / (2 * 0.0115) = 36.0 m at full
    // deflection. It ignores C_nb, C_np and the bank (r = psi_dot cos(phi) cos(theta)), so
    // allow 15%.
    let r_est = 3.07 * 0.27 / (2.0 * 0.0115);
    assert!(
        (right.turn_radius_m - r_est).abs() < 0.15 * r_est,
        "radius {} vs {r_est}",
        right.turn_radius_m
    );
    // Commands beyond full deflection saturate.
    let over = trim(&model, common::RHO0, common::G0, &Controls::new(3.0, 0.0)).unwrap();
    assert_eq!(over.controls, Controls::new(1.0, 0.0));
    assert!((over.turn_rate_rad_s - right.turn_rate_rad_s).abs() < 1e-9);
}

#[test]
fn positive_delta_s_slows_the_glide() {
    // What is tested: at delta_s = 0.5 the trimmed airspeed, horizontal speed and sink rate are
    // all lower than at delta_s = 0 (Table 3: C_Lds = 0.15 and C_Dds = 0.1 both raise the
    // resultant coefficient, so the same weight is carried at a lower dynamic pressure).
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let (rho, g) = (common::RHO0, common::G0);
    let t0 = trim(&model, rho, g, &Controls::NEUTRAL).unwrap();
    let t1 = trim(&model, rho, g, &Controls::new(0.0, 0.5)).unwrap();
    assert!(t1.airspeed_m_s < t0.airspeed_m_s);
    assert!(t1.horizontal_speed_m_s < t0.horizontal_speed_m_s);
    assert!(t1.sink_rate_m_s < t0.sink_rate_m_s);
    // Hand estimate at unchanged alpha: V ~ (C_L^2 + C_D^2)^(-1/4), coefficients of Table 2/3
    // plus the payload's 0.4 * 0.25 (|cos| + |sin|) / S. The trim alpha moves by < 0.5 deg, so
    // the ratio must agree within 1%.
    let a = t0.alpha_rad;
    let a_b = a + 12.0_f64.to_radians();
    let payload = 0.4 * 0.25 * (a_b.cos() + a_b.sin()) / (3.07 * 1.02);
    let cr = |ds: f64| {
        let cl = 0.091 + 0.90 * a + 0.15 * ds;
        let cd = 0.343 + 0.12 * a * a + 0.1 * ds + payload;
        (cl * cl + cd * cd).sqrt()
    };
    let est = (cr(0.0) / cr(0.5)).sqrt();
    let ratio = t1.airspeed_m_s / t0.airspeed_m_s;
    assert!(
        (ratio - est).abs() < 0.01,
        "speed ratio {ratio} vs estimate {est}"
    );
}
