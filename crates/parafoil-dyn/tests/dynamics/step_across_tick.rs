//! [`SixDof::step_across_tick`]: one RK4 step spanning two GNC periods, with the second
//! command taken at the step's midpoint. Checked against the plain step (no command change:
//! the same step to the bit), against a fine integration (the midpoint state it reports), and
//! against stepping to every tick at a quarter of the step (a closed-loop-like command
//! history through titan-env's perturbed environment, turbulence on a 0.1 s clock).

use nalgebra::Vector3;
use parafoil_dyn::{Controls, SixDof, SixDofState, VehicleParams, trim};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use titan_env::{EnvSampler, Environment, PerturbationConfig, WindPerturbation};

fn model() -> SixDof {
    SixDof::new(&VehicleParams::default()).unwrap()
}

/// A trimmed glide at 5 km, then disturbed: rolled, yawing and with the brakes moving.
fn turning_start(model: &SixDof) -> SixDofState {
    let env = Environment::nominal();
    let h0 = 5000.0;
    let t0 = trim(
        model,
        env.density_kg_m3(h0),
        env.gravity_m_s2(h0),
        &Controls::NEUTRAL,
    )
    .unwrap();
    let mut s = t0.state;
    s.position_ned_m = Vector3::new(0.0, 0.0, -h0);
    s.rates_body_rad_s = Vector3::new(0.15, -0.05, 0.2);
    s.deflection = Controls::new(0.2, 0.1);
    s
}

#[test]
fn without_a_command_change_it_is_the_plain_step() {
    // Command = current deflection: the actuator stays put, so the exact midpoint deflection
    // and the plain step's interpolated one coincide, and the two steps are the same sums.
    let model = model().with_step_s(0.1);
    let mut s = turning_start(&model);
    s.deflection = Controls::new(0.3, 0.0);
    let env = Environment::nominal();
    let view = env.sampler(None);
    let first = view.sample(0.0, &s.position_ned_m, &s.velocity_ned_m_s());
    let plain = model.step_from(&s, &s.deflection, 0.0, 0.2, &view, &first);
    let mut ticked = false;
    let across = model.step_across_tick(&s, &s.deflection, 0.0, 0.2, &view, &view, &first, |m| {
        ticked = true;
        m.deflection
    });
    assert!(ticked);
    assert_eq!(plain, across);
}

#[test]
fn midpoint_state_is_second_order_accurate() {
    // Reference: 64 plain steps over the first half. The estimate's local error is O(dt^3):
    // halving the step must cut it by at least 5 (8 for order 3; measured 7-9).
    let model = model();
    let s = turning_start(&model);
    let env = Environment::nominal();
    let view = env.sampler(None);
    let cmd = Controls::new(-0.4, 0.3);
    let error_at = |dt: f64| {
        let first = view.sample(0.0, &s.position_ned_m, &s.velocity_ned_m_s());
        let mut mid = None;
        model.step_across_tick(&s, &cmd, 0.0, dt, &view, &view, &first, |m| {
            mid = Some(*m);
            cmd
        });
        let mid = mid.unwrap();
        let n = 64;
        let h = 0.5 * dt / n as f64;
        let mut r = s;
        // The reference holds `cmd` with the exact first-order lag at each fine step.
        for i in 0..n {
            r = model.step(&r, &cmd, i as f64 * h, h, &view);
        }
        (
            (mid.position_ned_m - r.position_ned_m).norm(),
            (mid.velocity_body_m_s - r.velocity_body_m_s).norm(),
            (mid.rates_body_rad_s - r.rates_body_rad_s).norm(),
            (mid.attitude.angle_to(&r.attitude)),
        )
    };
    let (p2, v2, w2, q2) = error_at(0.2);
    let (p1, v1, w1, q1) = error_at(0.1);
    // Below the default sensor noise (velocity 0.1 m/s, heading 1 deg = 0.017 rad) even in
    // this disturbed start, where the fast modes (10 /s) act on a 5 m/s^3 jerk (measured at
    // 0.2 s: 2.1e-5 m, 1.3e-2 m/s, 2.3e-2 rad/s, 2.4e-3 rad); in steady flight far smaller.
    assert!(
        p2 < 1e-4 && v2 < 3e-2 && w2 < 5e-2 && q2 < 5e-3,
        "{p2} {v2} {w2} {q2}"
    );
    for (coarse, fine) in [(p2, p1), (v2, v1), (w2, w1), (q2, q1)] {
        assert!(
            coarse > 5.0 * fine,
            "error {coarse:e} at 0.2 s vs {fine:e} at 0.1 s"
        );
    }
}

/// Flies 60 s from `start` under a command that changes every 0.1 s tick, through the
/// default perturbed environment; `across` steps 0.2 s across ticks, otherwise `per_tick`
/// plain steps of 0.1 s / per_tick. Returns the final state.
fn fly_ticks(model: &SixDof, start: &SixDofState, across: bool, per_tick: usize) -> SixDofState {
    let env = Environment::nominal();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut pert = WindPerturbation::new(&PerturbationConfig::default(), &mut rng).unwrap();
    let mut turb_rng = ChaCha8Rng::seed_from_u64(12);
    pert.advance(0.0, 6.0, 5_000.0, &mut turb_rng);
    let period = 0.1;
    let command = |tick: usize| {
        let t = tick as f64 * period;
        Controls::new(0.4 * (0.3 * t).sin(), 0.2 + 0.1 * (0.7 * t).cos())
    };
    let ticks = 600;
    let mut s = *start;
    if across {
        let model = model.clone().with_step_s(period);
        for pair in 0..ticks / 2 {
            let t = 2.0 * pair as f64 * period;
            pert.advance(t + 2.0 * period, 6.0, 5_000.0, &mut turb_rng);
            let view = env.sampler(Some(&pert));
            let local = view.around(t, &s.position_ned_m);
            let second = local.with_turbulence_piece_at(t + period);
            let first = local.sample(t, &s.position_ned_m, &s.velocity_ned_m_s());
            let c0 = command(2 * pair);
            s = model.step_across_tick(&s, &c0, t, 2.0 * period, &local, &second, &first, |_| {
                command(2 * pair + 1)
            });
        }
    } else {
        let h = period / per_tick as f64;
        let model = model.clone().with_step_s(h);
        for tick in 0..ticks {
            for sub in 0..per_tick {
                let t = tick as f64 * period + sub as f64 * h;
                pert.advance(t + h, 6.0, 5_000.0, &mut turb_rng);
                let view = env.sampler(Some(&pert));
                let local = view.around(t, &s.position_ned_m);
                let first = local.sample(t, &s.position_ned_m, &s.velocity_ned_m_s());
                s = model.step_from(&s, &command(tick), t, h, &local, &first);
            }
        }
    }
    assert!(s.is_finite());
    s
}

#[test]
fn ticks_inside_a_step_converge_with_the_step() {
    // Reference: 0.025 s steps, four per tick. After 60 s of changing commands and turbulence
    // the 0.2 s step across ticks (which crosses each command change, a kink in the
    // deflection, inside a step) must stay within twice the error of the 0.1 s step per tick
    // and within 5 cm (measured: 3.3 cm against 2.7 cm); likewise the velocity.
    let model = model();
    let start = turning_start(&model);
    let reference = fly_ticks(&model, &start, false, 4);
    let per_tick = fly_ticks(&model, &start, false, 1);
    let across = fly_ticks(&model, &start, true, 1);
    let e_tick = (per_tick.position_ned_m - reference.position_ned_m).norm();
    let e_across = (across.position_ned_m - reference.position_ned_m).norm();
    let v_tick = (per_tick.velocity_body_m_s - reference.velocity_body_m_s).norm();
    let v_across = (across.velocity_body_m_s - reference.velocity_body_m_s).norm();
    let moved = (reference.position_ned_m - start.position_ned_m).norm();
    assert!(moved > 300.0, "flew {moved} m");
    assert!(
        e_across < 0.05,
        "0.2 s across ticks: {e_across} m off after 60 s"
    );
    assert!(
        e_across < 2.0 * e_tick,
        "across {e_across} m vs per-tick {e_tick} m"
    );
    // The velocity sees the turbulence's slope directly: with stages 3-4 on the first half's
    // piece the velocity error grows from 0.55 mm/s to 2.6 mm/s (7 times the per-tick step's
    // 0.36 mm/s).
    assert!(
        v_across < 2.0 * v_tick,
        "across {v_across} m/s vs per-tick {v_tick} m/s"
    );
}
