//! Galilean invariance: a uniform, constant wind shifts the ground track by W t and leaves the
//! air-relative motion unchanged (every term of the equations of motion sees either the
//! air-relative velocity or the time derivative of the ground velocity, docs/physics.md section 2).

use crate::common;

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

/// Uniformly accelerating wind W(t) = a t, no gravity.
struct AcceleratingWind {
    density: f64,
    a: Vector3<f64>,
}

impl titan_env::EnvSampler for AcceleratingWind {
    fn sample(&self, t: f64, _p: &Vector3<f64>, _v: &Vector3<f64>) -> titan_env::EnvSample {
        titan_env::EnvSample {
            density_kg_m3: self.density,
            gravity_ned_m_s2: Vector3::zeros(),
            wind_ned_m_s: self.a * t,
            wind_rate_ned_m_s2: self.a,
        }
    }
}

#[test]
fn neutrally_buoyant_body_is_carried_by_an_accelerating_fluid() {
    // Classical result (e.g. Auton, Hunt & Prud'homme 1988): a body whose mass equals the mass
    // of fluid it displaces, in a uniformly accelerating ideal fluid, accelerates with the fluid
    // whatever its added-mass tensor: (m + M_a) dv/dt = (rho V + M_a) a. Here the payload box
    // (0.125 m^3) weighs rho V_s = 0.5 kg at rho = 4 kg/m^3, the canopy shell is negligible
    // (1e-9 kg) and the enclosed air is neutrally buoyant by construction; aerodynamics off.
    // This exercises the wind-rate terms: the apparent-mass M_a dW/dt, the Froude-Krylov forces
    // on the payload and the enclosed air, and their moments about B.
    let mut params = common::no_aero_params();
    params.payload.mass_kg = 0.5;
    params.canopy.mass_kg = 1e-9;
    let model = SixDof::new(&params).unwrap();
    let env = AcceleratingWind {
        density: 4.0,
        a: Vector3::new(0.3, -0.2, 0.1),
    };
    let mut s = SixDofState {
        position_ned_m: Vector3::zeros(),
        velocity_body_m_s: Vector3::zeros(),
        attitude: UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7),
        rates_body_rad_s: Vector3::zeros(),
        deflection: Controls::NEUTRAL,
    };
    let dt = DEFAULT_STEP_S;
    let n = 400;
    for i in 0..n {
        s = model.step(&s, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
    }
    let t = n as f64 * dt;
    // Exact: v = a t, x = a t^2 / 2, no rotation. RK4 integrates polynomials of degree <= 4
    // exactly, so the only errors are round-off and the 1e-9 kg canopy's torque: ~m_c r_K a =
    // 1e-9 N m on a pitch inertia ~10 kg m^2 (enclosed air at 2.9 m), i.e. ~2e-9 rad/s after
    // 20 s; tolerance 1e-8 rad/s.
    let v = s.velocity_ned_m_s();
    assert!((v - env.a * t).norm() < 1e-8 * (env.a * t).norm(), "v {v}");
    assert!((s.position_ned_m - env.a * (0.5 * t * t)).norm() < 1e-7);
    assert!(
        s.rates_body_rad_s.norm() < 1e-8,
        "rates {}",
        s.rates_body_rad_s
    );

    // Control: the paper's vehicle, 120 times heavier than the fluid it displaces (payload box
    // plus canopy volume), lags far behind the fluid under the same forcing.
    let heavy = SixDof::new(&common::no_aero_params()).unwrap();
    let mut s2 = SixDofState {
        velocity_body_m_s: Vector3::zeros(),
        ..s
    };
    s2.attitude = UnitQuaternion::identity();
    for i in 0..n {
        s2 = heavy.step(&s2, &Controls::NEUTRAL, i as f64 * dt, dt, &env);
    }
    assert!(s2.velocity_ned_m_s().norm() < 0.2 * (env.a * t).norm());
}
