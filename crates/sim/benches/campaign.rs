//! Cost of one Monte Carlo run of the embedded default scenario: dispersions drawn, the
//! 40 km guided 6-DOF descent flown to touchdown (run 0: 5 387 s of flight, ~27 000 RK4 steps
//! of 0.2 s and ~54 000 GNC ticks, landing 6.5 m from the target), on one thread. This is the
//! per-run cost that `titan-sim mc --runs 5000` multiplies by 5000 / threads. Unlike the
//! campaign's wall time, the median of a single-thread benchmark does not depend on how many
//! cores the host grants.
//!
//! `cargo bench -p titan-sim --bench campaign`

use divan::black_box;
use titan_sim::Scenario;
use titan_sim::campaign::fly_run;

/// Run 0 of seed 1, the same workload every sample: runs differ in flight time and pattern,
/// so mixing them would measure the mix rather than the code.
#[divan::bench(sample_count = 15, sample_size = 1)]
fn default_scenario_run(bencher: divan::Bencher) {
    let scenario = Scenario::default_scenario().expect("embedded default scenario");
    bencher.bench_local(|| {
        fly_run(black_box(&scenario), 1, black_box(0), false)
            .result
            .flight_time_s
    });
}

fn main() {
    divan::main();
}
