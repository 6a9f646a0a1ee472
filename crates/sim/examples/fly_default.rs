//! Flies the default scenario once and prints the result (a quick manual check).
fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let s = titan_sim::Scenario::default_scenario().expect("default scenario");
    let t0 = std::time::Instant::now();
    let r = titan_sim::fly(&s, seed, 0, &mut ()).expect("run");
    println!(
        "{:?} miss {:.1} m at ({:.1}, {:.1}) t {:.0} s vz {:.2} vh {:.2}  wall {:.2?}",
        r.status,
        r.miss_m,
        r.landing_north_m,
        r.landing_east_m,
        r.flight_time_s,
        r.touchdown_vertical_m_s,
        r.touchdown_horizontal_m_s,
        t0.elapsed()
    );
    for e in r.events.iter().filter(|e| e.kind != "replan") {
        println!("  {:8.1} {} {}", e.time_s, e.kind, e.detail);
    }
    println!(
        "  replans: {}",
        r.events.iter().filter(|e| e.kind == "replan").count()
    );
}
