//! Stepping with the environment expanded about each step's start point ([`titan_env::LocalEnv`],
//! what the simulator's runner does) against sampling the full models at every RK4 stage: a
//! turning descent from 5 km through titan-env's default perturbed environment (logistic wind,
//! large-scale profile, turbulence) lands at the same point to well within the step's own
//! truncation error.

use nalgebra::Vector3;
use parafoil_dyn::{Controls, SixDof, SixDofState, VehicleParams, trim};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use titan_env::frame::altitude_m;
use titan_env::{EnvSampler, Environment, PerturbationConfig, WindPerturbation};

/// Flies from `start` with step `dt` (s) and constant command to the ground; `local` selects
/// the per-step expansion. The turbulence advances on its own 0.1 s clock with a fixed
/// airspeed, so both variants see the same draws. Returns the touchdown point, m NED.
fn land(model: &SixDof, start: &SixDofState, cmd: &Controls, dt: f64, local: bool) -> Vector3<f64> {
    let env = Environment::nominal();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut pert = WindPerturbation::new(&PerturbationConfig::default(), &mut rng).unwrap();
    let mut turb_rng = ChaCha8Rng::seed_from_u64(12);
    pert.advance(0.0, 6.0, 5_000.0, &mut turb_rng);
    let model = model.clone().with_step_s(dt);
    let mut s = *start;
    let mut t = 0.0;
    loop {
        pert.advance(t + dt, 6.0, 5_000.0, &mut turb_rng);
        let view = env.sampler(Some(&pert));
        let next = if local {
            let around = view.around(t, &s.position_ned_m);
            let first = around.sample(t, &s.position_ned_m, &s.velocity_ned_m_s());
            model.step_from(&s, cmd, t, dt, &around, &first)
        } else {
            model.step(&s, cmd, t, dt, &view)
        };
        let (h0, h1) = (
            altitude_m(&s.position_ned_m),
            altitude_m(&next.position_ned_m),
        );
        if h1 <= 0.0 {
            let f = h0 / (h0 - h1);
            return s.position_ned_m + (next.position_ned_m - s.position_ned_m) * f;
        }
        assert!(next.is_finite() && t < 5000.0, "descent did not end");
        s = next;
        t += dt;
    }
}

#[test]
fn local_expansion_lands_where_full_sampling_does() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let h0 = 5000.0;
    let env = Environment::nominal();
    let t0 = trim(
        &model,
        env.density_kg_m3(h0),
        env.gravity_m_s2(h0),
        &Controls::NEUTRAL,
    )
    .unwrap();
    let mut start = t0.state;
    start.position_ned_m = Vector3::new(0.0, 0.0, -h0);
    let cmd = Controls::new(0.3, 0.0);
    let exact = land(&model, &start, &cmd, 0.1, false);
    let local = land(&model, &start, &cmd, 0.1, true);
    let half = land(&model, &start, &cmd, 0.05, false);
    let expansion = (local - exact).norm();
    let truncation = (half - exact).norm();
    // The expansion's neglected terms are ~1e-9 m/s in the wind and 1e-12 m/s^2 in gravity
    // per stage (titan-env's `local_env_matches_full_sample_to_second_order_over_a_step`),
    // plus the large-scale slope carried past a node; over the ~1000 s descent they must stay
    // below 2 mm (measured 0.35 mm) and below the RK4 truncation error at this step (21 mm).
    assert!(
        expansion < 2e-3,
        "expansion moved the landing by {expansion} m"
    );
    assert!(
        expansion < truncation,
        "expansion {expansion} m vs half-step change {truncation} m"
    );
}
