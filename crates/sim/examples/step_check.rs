//! Justifies the integration step: flies sampled Monte Carlo runs of a scenario at its step
//! and at half of it and prints how far each landing point moves.
//!
//! `cargo run --release -p titan-sim --example step_check -- [RUNS] [scenario.yaml]`
use titan_sim::Scenario;
use titan_sim::campaign::fly_run;

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let scenario = match args.next() {
        Some(p) => Scenario::from_path(std::path::Path::new(&p)),
        None => Scenario::default_scenario(),
    }
    .unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let mut half = scenario.clone();
    half.integration.step_s /= 2.0;
    let mut moves = Vec::with_capacity(runs as usize);
    for run in 0..runs {
        let a = fly_run(&scenario, 1, run, false).result;
        let b = fly_run(&half, 1, run, false).result;
        let moved =
            (a.landing_north_m - b.landing_north_m).hypot(a.landing_east_m - b.landing_east_m);
        moves.push(moved);
        println!(
            "run {run:3}: {} miss {:8.1} m / {} {:8.1} m at half step: landing moved {moved:.3} m",
            a.status.as_str(),
            a.miss_m,
            b.status.as_str(),
            b.miss_m
        );
    }
    moves.sort_by(f64::total_cmp);
    let worst = moves.last().copied().unwrap_or(0.0);
    let median = moves.get(moves.len() / 2).copied().unwrap_or(0.0);
    let over = moves.iter().filter(|&&m| m >= 10.0).count();
    println!(
        "step {} s vs {} s: largest landing-point change {worst:.3} m over {runs} runs \
         (median {median:.3} m, {over} at 10 m or more)",
        scenario.integration.step_s, half.integration.step_s
    );
}
