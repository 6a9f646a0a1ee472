//! A fixed loop of RK4 steps in titan-env's perturbed default environment, for instruction
//! counting (`valgrind --tool=callgrind`, divided by the step count): a machine-independent
//! companion to the timing benchmark `benches/dynamics.rs`. Steps as the runner does (the
//! environment sampled at the step's start and expanded there for the later stages); with
//! `full` as the second argument, samples the full models at every stage instead.
//!
//! `cargo build --release -p parafoil-dyn --example step_instructions`, then
//! `valgrind --tool=callgrind target/release/examples/step_instructions 100000 [full]`.

use nalgebra::Vector3;
use parafoil_dyn::{Controls, SixDof, VehicleParams, trim};
use rand::SeedableRng;
use std::hint::black_box;
use titan_env::{EnvSampler, Environment, PerturbationConfig, WindPerturbation};

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let full = std::env::args().nth(2).as_deref() == Some("full");
    let dt = 0.1;
    let model = SixDof::new(&VehicleParams::default())
        .expect("default vehicle")
        .with_step_s(dt);
    let t = trim(&model, 3.5, 1.34, &Controls::new(0.3, 0.1)).expect("trim");
    let mut s = t.state;
    s.position_ned_m = Vector3::new(100.0, -50.0, -10_000.0);
    let env = Environment::nominal();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut pert =
        WindPerturbation::new(&PerturbationConfig::default(), &mut rng).expect("perturbation");
    pert.advance(0.0, 6.0, 10_000.0, &mut rng);
    pert.advance(12.5, 6.0, 10_000.0, &mut rng);
    let cmd = Controls::new(0.3, 0.1);
    let mut last = s;
    for _ in 0..steps {
        // The same start every time: the cost of one step, not of a trajectory.
        let s = black_box(&s);
        let view = env.sampler(Some(&pert));
        last = if full {
            model.step(s, black_box(&cmd), 12.34, dt, &view)
        } else {
            let around = view.around(12.34, &s.position_ned_m);
            let first = around.sample(12.34, &s.position_ned_m, &s.velocity_ned_m_s());
            model.step_from(s, black_box(&cmd), 12.34, dt, &around, &first)
        };
    }
    println!(
        "{steps} steps; last position {:?}",
        black_box(last).position_ned_m
    );
}
