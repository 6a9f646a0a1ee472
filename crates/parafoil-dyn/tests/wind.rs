//! Galilean invariance: a uniform, constant wind shifts the ground track by W t and leaves the
//! air-relative motion unchanged (every term of the equations of motion sees either the
//! air-relative velocity or the time derivative of the ground velocity, PHYSICS.md section 2).

mod common;

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{Controls, DEFAULT_STEP_S, SixDof, SixDofState, VehicleParams, trim};
use titan_env::UniformEnv;

fn run(
    model: &SixDof,
    wind: Vector3<f64>,
    start_air_relative: &SixDofState,
    t_end: f64,
    dt: f64,
) -> SixDofState {
    let env = UniformEnv::new(3.0, 1.33, wind);
    let mut s = *start_air_relative;
    // Same air-relative velocity: v_ground = v_air + R_bn W.
    s.velocity_body_m_s += s.attitude.inverse_transform_vector(&wind);
    let cmd = Controls::new(0.4, 0.1);
    for i in 0..(t_end / dt).round() as usize {
        s = model.step(&s, &cmd, i as f64 * dt, dt, &env);
    }
    s.velocity_body_m_s -= s.attitude.inverse_transform_vector(&wind);
    s
}

#[test]
fn constant_wind_shifts_track_by_w_t() {
    for enclosed_air in [true, false] {
        for munk in [false, true] {
            let params = VehicleParams {
                enclosed_air,
                munk_moment: munk,
                ..VehicleParams::default()
            };
            let model = SixDof::new(&params).unwrap();
            let t = trim(&model, 3.0, 1.33, &Controls::NEUTRAL).unwrap();
            let mut start = t.state;
            // Off-trim start so the transient (and the turn commanded in `run`) is exercised.
            start.attitude *= UnitQuaternion::from_euler_angles(0.1, -0.1, 0.4);
            start.rates_body_rad_s = Vector3::new(0.1, 0.05, -0.1);
            let t_end = 120.0;
            let wind = Vector3::new(-4.0, 7.0, 0.5);
            let dt = DEFAULT_STEP_S;
            let calm = run(&model, Vector3::zeros(), &start, t_end, dt);
            let windy = run(&model, wind, &start, t_end, dt);
            let calm2 = run(&model, Vector3::zeros(), &start, t_end, dt / 2.0);
            let windy2 = run(&model, wind, &start, t_end, dt / 2.0);
            // Hand: shift W t = (-480, 840, 60) m. The continuous equations are exactly
            // invariant; the discrete runs differ by RK4 truncation only, because the windy run
            // integrates the ground velocity v = v_r + R_bn W whose R_bn W part rotates with the
            // body. So: small at the default step (1e-4 m over ~1 km of drift) and shrinking at
            // fourth order (> 10x when the step halves; measured 17x).
            let e1 = (windy.position_ned_m - calm.position_ned_m - wind * t_end).norm();
            let e2 = (windy2.position_ned_m - calm2.position_ned_m - wind * t_end).norm();
            assert!(
                e1 < 1e-4,
                "track shift error {e1:e} m (air {enclosed_air}, munk {munk})"
            );
            assert!(
                e1 / e2 > 10.0,
                "shift error not converging: {e1:e} -> {e2:e}"
            );
            let dv = (windy.velocity_body_m_s - calm.velocity_body_m_s).norm();
            let dv2 = (windy2.velocity_body_m_s - calm2.velocity_body_m_s).norm();
            assert!(
                dv < 1e-6 && dv / dv2 > 10.0,
                "air-relative velocity {dv:e} -> {dv2:e}"
            );
            assert!((windy.rates_body_rad_s - calm.rates_body_rad_s).norm() < 1e-6);
            assert!(windy.attitude.angle_to(&calm.attitude) < 1e-6);
        }
    }
}
