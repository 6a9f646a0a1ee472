//! Flies a scenario (default: the embedded one) for seeds 1..=N and prints the miss
//! distribution: the acceptance check of the guided landing.
//!
//! `cargo run --release -p titan-sim --example fly_seeds -- [N] [scenario.yaml]`
fn main() {
    let mut args = std::env::args().skip(1);
    let n: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20);
    let scenario = match args.next() {
        Some(path) => titan_sim::Scenario::from_path(std::path::Path::new(&path)),
        None => titan_sim::Scenario::default_scenario(),
    }
    .unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let t0 = std::time::Instant::now();
    let mut misses = Vec::new();
    for seed in 1..=n {
        let t = std::time::Instant::now();
        match titan_sim::fly(&scenario, seed, 0, &mut ()) {
            Ok(r) => {
                println!(
                    "seed {seed:3}: {:<11} miss {:8.1} m  t {:6.0} s  vz {:5.2} vh {:5.2} m/s  replans {:3}  cpu {:.3} s",
                    r.status.as_str(),
                    r.miss_m,
                    r.flight_time_s,
                    r.touchdown_vertical_m_s,
                    r.touchdown_horizontal_m_s,
                    r.events
                        .iter()
                        .filter(|e| e.kind == titan_sim::run::EventKind::Replan)
                        .count(),
                    t.elapsed().as_secs_f64()
                );
                misses.push(r.miss_m);
            }
            Err(e) => println!("seed {seed:3}: error {e}"),
        }
    }
    misses.sort_by(f64::total_cmp);
    if !misses.is_empty() {
        println!(
            "median miss {:.1} m, max {:.1} m, mean cpu per run {:.3} s",
            misses[misses.len() / 2],
            misses[misses.len() - 1],
            t0.elapsed().as_secs_f64() / n as f64
        );
    }
}
