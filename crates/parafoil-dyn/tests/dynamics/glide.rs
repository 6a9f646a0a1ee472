//! Steady straight glide reached from a perturbed start, in still uniform air at the surface.

use crate::common;

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{Controls, DEFAULT_STEP_S, SixDof, VehicleParams, trim};
use titan_env::UniformEnv;

#[test]
fn perturbed_start_settles_into_force_balanced_glide() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let rho = common::RHO0;
    let g = common::G0;
    let env = UniformEnv::new(rho, g, Vector3::zeros());
    let t = trim(&model, rho, g, &Controls::NEUTRAL).unwrap();

    // Perturb: 30% faster, pitched up 15 deg, banked 10 deg, yawed, with body rates.
    let mut s = t.state;
    s.velocity_body_m_s *= 1.3;
    s.velocity_body_m_s.y += 0.5;
    s.attitude *= UnitQuaternion::from_euler_angles(0.17, 0.26, 0.3);
    s.rates_body_rad_s = Vector3::new(0.2, -0.15, 0.1);
    let dt = DEFAULT_STEP_S;
    let mut max_late_rate: f64 = 0.0;
    let mut initial_rate = s.rates_body_rad_s.norm();
    for i in 0..(400.0 / dt) as usize {
        s = model.step(&s, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
        if i == 10 {
            initial_rate = initial_rate.max(s.rates_body_rad_s.norm());
        }
        if i as f64 * dt > 350.0 {
            max_late_rate = max_late_rate.max(s.rates_body_rad_s.norm());
        }
    }
    // Transients decayed: the slowest stable root at the surface is ~ -0.17 /s (linearisation),
    // so after 350 s the rates are below 1e-9 rad/s (e^{-60} of the initial ~0.3 rad/s).
    assert!(
        max_late_rate < 1e-9,
        "late body rates {max_late_rate:e} (start {initial_rate})"
    );

    let sample = titan_env::EnvSampler::sample(&env, 0.0, &s.position_ned_m, &s.velocity_ned_m_s());
    let d = model.derivative(&s, &sample);
    assert!(d.generalized_acceleration().amax() < 1e-9);

    // Force balance: total aerodynamic force = -(weight - buoyancy of the payload box),
    // exactly vertical in NED. Hand: (m_solid - rho V_s) g = (201.4 - 5.43 * 0.125) * 1.3543.
    let aero = model.aero(&s, &sample);
    let f_ned = s.attitude * aero.force_body_n;
    let weight = (201.4 - rho * 0.125) * g;
    assert!(
        (f_ned.z + weight).abs() < 1e-6 * weight,
        "vertical {} vs {weight}",
        f_ned.z
    );
    assert!(
        f_ned.xy().norm() < 1e-6 * weight,
        "horizontal {}",
        f_ned.xy().norm()
    );

    // Glide angle: the flight path angle equals atan(D/L) with D, L the components of the
    // aerodynamic force along and normal to the air velocity (a point-mass identity).
    let v_ned = s.velocity_ned_m_s();
    let gamma = v_ned.z.atan2(v_ned.xy().norm());
    let v_hat = v_ned.normalize();
    let drag = -f_ned.dot(&v_hat);
    let lift = (f_ned + v_hat * drag).norm();
    assert!((gamma - (drag / lift).atan()).abs() < 1e-8, "gamma {gamma}");
    assert!((gamma - t.glide_angle_rad).abs() < 1e-8);

    // Straight: heading frozen (yaw rate zero) and no sideslip.
    assert!(aero.beta_rad.abs() < 1e-9);
    // The same fixed point as the trim solver (speed to 1e-8 m/s).
    assert!((s.velocity_body_m_s.norm() - t.airspeed_m_s).abs() < 1e-8);
}

#[test]
fn glide_performance_matches_coefficient_hand_calculation() {
    // Hand check of the trim with the Table 2/3 coefficients: at the trimmed canopy alpha,
    // C_L = 0.091 + 0.90 alpha and C_D = 0.25 + 0.07 + 0.019 + 0.004 + 0.12 alpha^2; the payload
    // adds 0.4 * A_proj / S with A_proj = 0.25 (|cos a_b| + |sin a_b|) for the body-axis flow
    // angle a_b = alpha - mu. In a straight glide (no rates) the canopy and payload see the same
    // air velocity, so tan(gamma) = C_D,total / C_L and (L^2 + D^2) = W^2 gives the airspeed.
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let (rho, g) = (common::RHO0, common::G0);
    let t = trim(&model, rho, g, &Controls::NEUTRAL).unwrap();
    let a = t.alpha_rad;
    let a_b = a - (-12.0_f64).to_radians();
    let s_ref = 3.07 * 1.02;
    let cl = 0.091 + 0.90 * a;
    let cd = 0.25
        + 0.07
        + 0.019
        + 0.004
        + 0.12 * a * a
        + 0.4 * 0.25 * (a_b.cos().abs() + a_b.sin().abs()) / s_ref;
    assert!((t.glide_angle_rad - (cd / cl).atan()).abs() < 1e-6);
    let weight = (201.4 - rho * 0.125) * g;
    let v = (2.0 * weight / (rho * s_ref * (cl * cl + cd * cd).sqrt())).sqrt();
    assert!(
        (t.airspeed_m_s - v).abs() < 1e-6 * v,
        "{} vs {v}",
        t.airspeed_m_s
    );
    assert!((t.glide_ratio - cl / cd).abs() < 1e-6);
    // Body pitch = body-axis flow angle minus glide angle... theta = a_b - gamma.
    assert!((t.pitch_rad - (a_b - t.glide_angle_rad)).abs() < 1e-9);
}
