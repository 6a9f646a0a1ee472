//! Choice of the default step: a 5 km turning descent lands at the same point with half the step.

use crate::common;

use nalgebra::Vector3;
use parafoil_dyn::{Controls, DEFAULT_STEP_S, SixDof, SixDofState, VehicleParams, trim};
use titan_env::frame::altitude_m;

/// Integrates from `start` with step `dt` (s) and constant command until the altitude crosses
/// zero; returns the touchdown point (linear interpolation within the last step) and the time.
fn land(model: &SixDof, start: &SixDofState, cmd: &Controls, dt: f64) -> (Vector3<f64>, f64) {
    let env = common::ExpEnv::still();
    let mut s = *start;
    let mut t = 0.0;
    loop {
        let next = model.step(&s, cmd, t, dt, &env);
        let (h0, h1) = (
            altitude_m(&s.position_ned_m),
            altitude_m(&next.position_ned_m),
        );
        if h1 <= 0.0 {
            let f = h0 / (h0 - h1);
            return (
                s.position_ned_m + (next.position_ned_m - s.position_ned_m) * f,
                t + f * dt,
            );
        }
        assert!(next.is_finite() && t < 5000.0, "descent did not end");
        s = next;
        t += dt;
    }
}

#[test]
fn turning_descent_from_5_km_lands_within_1_m_at_half_step() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let h0 = 5000.0;
    let t0 = trim(
        &model,
        common::exp_density(h0),
        common::G0,
        &Controls::NEUTRAL,
    )
    .unwrap();
    let mut start = t0.state;
    start.position_ned_m = Vector3::new(0.0, 0.0, -h0);
    // Constant right turn (the actuator lag and rate limit act at the start).
    let cmd = Controls::new(0.3, 0.0);
    let (p1, t1) = land(&model, &start, &cmd, DEFAULT_STEP_S);
    let (p2, t2) = land(&model, &start, &cmd, DEFAULT_STEP_S / 2.0);
    let miss = (p1 - p2).norm();
    // Requirement (brief): within 1 m. The descent takes ~1000 s and about seven full turns,
    // so this also bounds the heading error accumulated over the turn (measured: 5 mm).
    assert!(
        miss < 1.0,
        "landing points differ by {miss} m (t {t1} vs {t2})"
    );
    assert!(t1 > 900.0 && t1 < 1500.0, "descent time {t1}");
    assert!((t1 - t2).abs() < 0.05);
}

#[test]
fn step_from_a_supplied_first_sample_equals_step() {
    // A loop that samples the environment for its sensors hands that sample to `step_from`;
    // the result must be the step that samples it itself (the sample differs from step's own
    // only by the rounding of the body-to-NED velocity, quaternion vs matrix).
    use titan_env::EnvSampler;
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let env = common::ExpEnv::still();
    let t = trim(
        &model,
        common::exp_density(3000.0),
        1.35,
        &Controls::NEUTRAL,
    )
    .unwrap();
    let mut s = t.state;
    s.position_ned_m = Vector3::new(200.0, -100.0, -3000.0);
    let cmd = Controls::new(0.4, 0.1);
    for _ in 0..200 {
        let first = env.sample(1.0, &s.position_ned_m, &s.velocity_ned_m_s());
        let a = model.step(&s, &cmd, 1.0, 0.1, &env);
        let b = model.step_from(&s, &cmd, 1.0, 0.1, &env, &first);
        assert!((a.position_ned_m - b.position_ned_m).norm() < 1e-9);
        assert!((a.velocity_body_m_s - b.velocity_body_m_s).norm() < 1e-9);
        assert!((a.rates_body_rad_s - b.rates_body_rad_s).norm() < 1e-9);
        assert!(a.attitude.angle_to(&b.attitude) < 1e-12);
        s = b;
    }
}
