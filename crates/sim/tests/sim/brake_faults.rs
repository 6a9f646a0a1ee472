//! The brake monitor (docs/physics.md section 28) through the product's campaign loop, on the
//! held-out seed: a stuck or broken line is isolated (the healthy one blamed rarely), fault-free runs
//! raise no verdict, and the recovery lands the runs far closer than flying on as if both lines
//! worked.

use crate::gnc_support::scenario;
use titan_sim::campaign::{ArgumentNames, Campaign, RunRow};
use titan_sim::{EventKind, Scenario};

/// The held-out campaign seed of the README's headline numbers (never used for tuning).
const SEED: u64 = 20_261_220;
/// Runs per fault class.
const RUNS: u64 = 40;
/// The fault's onset: 2000 s after deployment (at about 20 km), dispersed +-1200 s.
const ONSET: &str = "dispersions:\n  fault_at_s: {model: uniform, min: -1200, max: 1200}\n";

fn campaign(s: &Scenario, runs: u64) -> Vec<RunRow> {
    let names = ArgumentNames {
        runs: "runs",
        run_range: "run_range",
        threads: "threads",
    };
    let c = Campaign::new(s, runs, None, SEED, false, None, names).expect("options");
    c.run(&|| {}).expect("the campaign completes").rows
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The runs of the fault `fault` (a `faults:` entry) with the monitor on or off.
fn fault_class(fault: &str, monitor: bool) -> Vec<RunRow> {
    let s = scenario(&format!(
        "gnc:\n  fault_detection: {{brakes: {monitor}}}\nfaults:\n  - {fault}\n{ONSET}"
    ));
    campaign(&s, RUNS)
}

#[test]
fn a_dead_line_is_isolated_and_the_other_line_lands_the_vehicle_closer() {
    for (fault, line) in [
        ("{kind: brake_broken, side: left, at_s: 2000}", "left"),
        ("{kind: brake_stuck, side: right, at_s: 2000}", "right"),
    ] {
        let rows = fault_class(fault, true);
        let mut latency = Vec::new();
        let mut wrong = Vec::new();
        for r in &rows {
            let onset = r
                .result
                .events
                .iter()
                .find(|e| e.kind == EventKind::Fault)
                .map(|e| e.time_s)
                .expect("the fault began");
            let t = r.result.brake_fault_detected_s;
            // Never before the onset.
            if let Some(found) = r.result.brake_fault_line {
                assert!(
                    t >= onset,
                    "run {}: verdict at {t} s before {onset} s",
                    r.run
                );
                if found == line {
                    latency.push(t - onset);
                } else {
                    wrong.push(r.run);
                }
            }
        }
        let within_60 = latency.iter().filter(|&&l| l <= 60.0).count();
        let on = median(rows.iter().map(|r| r.result.miss_m).collect());
        let off = median(
            fault_class(fault, false)
                .iter()
                .map(|r| r.result.miss_m)
                .collect(),
        );
        eprintln!(
            "{fault}: isolated in {} of {} runs ({within_60} within 60 s of the onset, median {:.0} s after it), the healthy line blamed in runs {wrong:?}; median miss {on:.0} m with the recovery, {off:.0} m without",
            latency.len(),
            rows.len(),
            median(latency.clone()),
        );
        // The healthy line blamed in at most 5% of the runs (a stuck line holding a pull
        // whose side guidance never asks for more than that pull).
        assert!(
            wrong.len() * 20 <= rows.len(),
            "{fault}: wrong line in {wrong:?}"
        );
        // A line that is never asked to pull more than it holds cannot show its fault (the
        // monitor is passive): found before touchdown in at least 90% of the runs.
        assert!(
            latency.len() * 10 >= rows.len() * 9,
            "{fault}: {}",
            latency.len()
        );
        // The recovery at least halves the median miss.
        assert!(
            2.0 * on < off,
            "{fault}: {on:.0} m with, {off:.0} m without"
        );
    }
}

#[test]
fn fault_free_runs_raise_no_brake_verdict() {
    let rows = campaign(&scenario(""), 100);
    let alarms: Vec<_> = rows
        .iter()
        .filter(|r| r.result.brake_fault_detected_s.is_finite())
        .map(|r| (r.run, r.result.brake_fault_detected_s))
        .collect();
    assert!(alarms.is_empty(), "false alarms (run, time s): {alarms:?}");
}
