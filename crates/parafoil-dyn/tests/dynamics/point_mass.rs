//! Checks of the 3-DOF point-mass glider against hand calculations and invariants.

use nalgebra::Vector3;
use parafoil_dyn::point_mass::{
    PointMassParams, PointMassState, derivative, rk4_step, spherical_gravity_m_s2,
};
use titan_env::EnvSample;
use titan_env::constants::MEAN_RADIUS_M;

/// Surface density measured by HASI, kg/m^3 (docs/physics.md section 3).
const RHO0: f64 = 5.345;

fn uniform(
    rho: f64,
    g: f64,
    wind: Vector3<f64>,
) -> impl Fn(f64, &Vector3<f64>, &Vector3<f64>) -> EnvSample {
    move |_t, _p, _v| EnvSample {
        density_kg_m3: rho,
        gravity_ned_m_s2: Vector3::new(0.0, 0.0, g),
        wind_ned_m_s: wind,
        wind_rate_ned_m_s2: Vector3::zeros(),
    }
}

fn fly(
    params: &PointMassParams,
    mut s: PointMassState,
    bank: f64,
    dt: f64,
    steps: usize,
    env: impl Fn(f64, &Vector3<f64>, &Vector3<f64>) -> EnvSample,
) -> PointMassState {
    for i in 0..steps {
        s = rk4_step(params, &s, bank, i as f64 * dt, dt, &env);
    }
    s
}

#[test]
fn steady_glide_matches_hand_calculation_and_integration_settles_on_it() {
    let p = PointMassParams::default();
    let g = spherical_gravity_m_s2(MEAN_RADIUS_M);
    let sg = p.steady_glide(RHO0, g).unwrap();
    // Hand calculation (python, docs/physics.md constants): g = 1.354293 m/s^2,
    // g' = g (1 - 5.345 * 0.125 / 201.4) = 1.349801, V = sqrt(2 m g' / (rho S sqrt(CL^2+CD^2)))
    // = 7.22664 m/s, sink = V sin(atan(0.37/0.5)) = 4.29872 m/s.
    assert!((sg.airspeed_m_s - 7.22664).abs() < 1e-4, "{sg:?}");
    assert!((sg.sink_rate_m_s - 4.29872).abs() < 1e-4, "{sg:?}");
    assert!((sg.glide_ratio - 0.5 / 0.37).abs() < 1e-12);

    // Released 30% fast and level, the phugoid is damped and the glide settles on the helper's
    // values; the residual is the curvature term V cos(gamma) / r (~3e-6 rad/s), far below 1e-3.
    let s0 = PointMassState::from_ned(
        &Vector3::new(0.0, 0.0, -3000.0),
        1.3 * sg.airspeed_m_s,
        0.0,
        0.0,
    );
    let s = fly(&p, s0, 0.0, 0.05, 6000, uniform(RHO0, g, Vector3::zeros()));
    assert!(
        (s.airspeed_m_s / sg.airspeed_m_s - 1.0).abs() < 1e-3,
        "{s:?}"
    );
    assert!(
        (s.flight_path_angle_rad - sg.flight_path_angle_rad).abs() < 1e-3,
        "{s:?}"
    );
}

#[test]
fn still_air_glide_ratio_is_cl_over_cd() {
    let p = PointMassParams::default();
    let g = spherical_gravity_m_s2(MEAN_RADIUS_M);
    let sg = p.steady_glide(RHO0, g).unwrap();
    let s0 = PointMassState::from_ned(
        &Vector3::new(0.0, 0.0, -2000.0),
        sg.airspeed_m_s,
        sg.flight_path_angle_rad,
        0.7,
    );
    let s = fly(&p, s0, 0.0, 0.1, 2000, uniform(RHO0, g, Vector3::zeros()));
    let p1 = s.position_ned();
    // Ground distance along the sphere and height lost; CL/CD = 1.35135 (curvature: ~1e-4).
    let dist = MEAN_RADIUS_M * (p1.x.powi(2) + p1.y.powi(2)).sqrt() / (MEAN_RADIUS_M + 2000.0);
    let dh = s0.altitude_m() - s.altitude_m();
    assert!((dist / dh - 0.5 / 0.37).abs() < 2e-3, "L/D {}", dist / dh);
}

#[test]
fn banked_flight_turns_at_the_steady_turn_rate_in_the_bank_direction() {
    let p = PointMassParams::default();
    let g = spherical_gravity_m_s2(MEAN_RADIUS_M);
    for bank in [0.3_f64, -0.3] {
        let st = p.steady_turn(RHO0, g, bank).unwrap();
        // Hand calculation for |bank| = 0.3 rad: V = 7.33235 m/s, rate = g' tan(phi) / V
        // = 0.0569452 rad/s, radius = 101.795 m.
        assert!((st.airspeed_m_s - 7.33235).abs() < 1e-4);
        assert!((st.turn_rate_rad_s - bank.signum() * 0.0569452).abs() < 1e-6);
        assert!((st.turn_radius_m - 101.795).abs() < 1e-2);
        let s0 = PointMassState::from_ned(
            &Vector3::new(0.0, 0.0, -5000.0),
            st.airspeed_m_s,
            st.flight_path_angle_rad,
            0.0,
        );
        let s1 = fly(&p, s0, bank, 0.05, 2000, uniform(RHO0, g, Vector3::zeros()));
        let s2 = fly(&p, s1, bank, 0.05, 200, uniform(RHO0, g, Vector3::zeros()));
        let rate = (s2.heading_rad - s1.heading_rad) / 10.0;
        assert!(
            (rate - st.turn_rate_rad_s).abs() < 1e-4 * 0.057,
            "{rate} vs {st:?}"
        );
        assert!((s2.airspeed_m_s - st.airspeed_m_s).abs() < 1e-3);
    }
}

#[test]
fn uniform_wind_only_translates_the_track() {
    let p = PointMassParams::default();
    let g = spherical_gravity_m_s2(MEAN_RADIUS_M);
    let sg = p.steady_glide(RHO0, g).unwrap();
    let s0 = PointMassState::from_ned(
        &Vector3::new(100.0, -200.0, -3000.0),
        sg.airspeed_m_s,
        sg.flight_path_angle_rad,
        0.2,
    );
    let w = Vector3::new(1.0, 5.0, 0.0);
    let (dt, n) = (0.1, 3000);
    let a = fly(&p, s0, 0.1, dt, n, uniform(RHO0, g, Vector3::zeros()));
    let b = fly(&p, s0, 0.1, dt, n, uniform(RHO0, g, w));
    // Galilean invariance: the air-relative motion is unchanged and the track moves by w t.
    // Residual: the local frame and gravity direction rotate by (w t) / R ~ 6e-4 rad.
    let shift = b.position_ned() - a.position_ned();
    assert!((shift - w * (dt * n as f64)).norm() < 1.0, "{shift}");
    assert!((a.airspeed_m_s - b.airspeed_m_s).abs() < 1e-3);
}

#[test]
fn straight_flight_follows_a_great_circle() {
    // Far from the target (lambda = 0.1 rad, ~257 km), heading 60 deg, no bank: the track stays
    // in the plane through Titan's centre spanned by the initial radial and velocity vectors.
    // Without the meridian-convergence term it would leave the plane by kilometres.
    let p = PointMassParams::default();
    let g = spherical_gravity_m_s2(MEAN_RADIUS_M);
    let sg = p.steady_glide(0.5, g).unwrap();
    let s0 = PointMassState {
        airspeed_m_s: sg.airspeed_m_s,
        flight_path_angle_rad: sg.flight_path_angle_rad,
        heading_rad: 60f64.to_radians(),
        radius_m: MEAN_RADIUS_M + 50_000.0,
        latitude_rad: 0.1,
        longitude_rad: -0.05,
    };
    let c = Vector3::new(0.0, 0.0, MEAN_RADIUS_M);
    let normal = (s0.position_ned() - c)
        .cross(&s0.air_velocity_ned())
        .normalize();
    let s = fly(&p, s0, 0.0, 0.5, 8000, uniform(0.5, g, Vector3::zeros()));
    let travelled = (s.position_ned() - s0.position_ned()).norm();
    assert!(travelled > 60_000.0, "{travelled}");
    let off_plane = (s.position_ned() - c).dot(&normal);
    assert!(
        off_plane.abs() < 0.5,
        "left the great circle by {off_plane} m"
    );
}

#[test]
fn ground_velocity_obeys_newton_in_a_time_varying_wind() {
    // Wind ramping eastward at 0.05 m/s^2 with a northward shear: the wind-rate terms must make
    // the *ground* acceleration equal (L + D + weight - buoyancy) / m, whatever the wind does.
    let p = PointMassParams::default();
    let g = 1.3;
    let a_w = Vector3::new(0.02, 0.05, 0.0);
    let env = move |t: f64, _p: &Vector3<f64>, _v: &Vector3<f64>| EnvSample {
        density_kg_m3: 1.0,
        gravity_ned_m_s2: Vector3::new(0.0, 0.0, g),
        wind_ned_m_s: Vector3::new(0.0, 2.0, 0.0) + a_w * t,
        wind_rate_ned_m_s2: a_w,
    };
    let s0 = PointMassState::from_ned(&Vector3::new(0.0, 0.0, -10_000.0), 14.0, -0.5, 2.0);
    let dt = 1e-3;
    let mut s = s0;
    let mut t = 0.0;
    for _ in 0..5000 {
        s = rk4_step(&p, &s, 0.4, t, dt, env);
        t += dt;
    }
    let v_ground = |s: &PointMassState, t: f64| {
        s.air_velocity_ned() + env(t, &s.position_ned(), &Vector3::zeros()).wind_ned_m_s
    };
    let s_prev = rk4_step(&p, &s, 0.4, t, -dt, env);
    let s_next = rk4_step(&p, &s, 0.4, t, dt, env);
    let accel = (v_ground(&s_next, t + dt) - v_ground(&s_prev, t - dt)) / (2.0 * dt);

    // Forces from first principles in the target NED frame (local = target frame to 1e-5 here).
    let va = s.air_velocity_ned();
    let vhat = va.normalize();
    let q = 0.5 * 1.0 * va.norm_squared() * p.area_m2;
    let down = s.local_frame().down;
    let horiz_right = down.cross(&vhat).normalize(); // right of the velocity, horizontal
    let lift_up = horiz_right.cross(&vhat); // in the vertical plane, upward
    let lift_dir = lift_up * 0.4f64.cos() + horiz_right * 0.4f64.sin();
    let force = lift_dir * q * p.cl - vhat * q * p.cd
        + down * (p.mass_kg * g - 1.0 * g * p.buoyancy_volume_m3);
    let expected = force / p.mass_kg;
    assert!((accel - expected).norm() < 1e-5, "{accel} vs {expected}");
    // And the derivative evaluated at the state agrees with the state it came from.
    let d = derivative(&p, &s, 0.4, &env(t, &s.position_ned(), &va));
    assert!((d.radius_rate_m_s - (-v_ground(&s, t).dot(&down))).abs() < 1e-9);
}
