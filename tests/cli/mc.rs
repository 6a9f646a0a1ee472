//! End-to-end tests of `titan-sim mc`, `merge` and `rerun` on a short (2.5 km) descent.

use std::path::Path;

use predicates::prelude::*;
use serde_json::Value;

use crate::common;
use common::{scenario, titan_sim};

const SHORT: &str = "name: short
mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}
dispersions:
  deploy_position: {model: disk, radius_m: 300}
  wind_meridional_m_s: {model: normal, mean: 0, sigma: 0.5}
";

fn mc(dir: &Path, scen: &str, out: &str, extra: &[&str]) {
    titan_sim()
        .args(["mc", scen, "--quiet", "--seed", "7", "--out"])
        .arg(dir.join(out))
        .args(extra)
        .assert()
        .success();
}

fn read(dir: &Path, out: &str, file: &str) -> String {
    std::fs::read_to_string(dir.join(out).join(file)).unwrap()
}

#[test]
fn runs_csv_is_identical_for_1_2_and_3_threads_and_slices_merge_byte_for_byte() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    mc(d.path(), &s, "t1", &["--runs", "9", "--threads", "1"]);
    mc(d.path(), &s, "t2", &["--runs", "9", "--threads", "2"]);
    mc(d.path(), &s, "t3", &["--runs", "9", "--threads", "3"]);
    let one = read(d.path(), "t1", "runs.csv");
    assert_eq!(one.lines().count(), 10, "header + 9 rows");
    assert_eq!(one, read(d.path(), "t2", "runs.csv"));
    assert_eq!(one, read(d.path(), "t3", "runs.csv"));

    mc(d.path(), &s, "a", &["--runs", "9", "--runs-range", "0..4"]);
    mc(
        d.path(),
        &s,
        "b",
        &["--runs", "9", "--runs-range", "4..9", "--threads", "1"],
    );
    titan_sim()
        .arg("merge")
        .arg(d.path().join("b"))
        .arg(d.path().join("a"))
        .arg("--out")
        .arg(d.path().join("m"))
        .assert()
        .success();
    assert_eq!(one, read(d.path(), "m", "runs.csv"));
    // The GNC's verdict columns survive the merge: 0/1 and a predicted miss where (and only
    // where) the GNC judged the target out of reach, agreeing with the status of a landing.
    let merged = read(d.path(), "m", "runs.csv");
    let mut lines = merged.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("{name} not in {header:?}"))
    };
    let (i_status, i_u, i_p) = (
        col("status"),
        col("gnc_unreachable"),
        col("gnc_predicted_miss_m"),
    );
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let predicted: f64 = f[i_p].parse().unwrap();
        match f[i_u] {
            "1" => assert!(predicted >= 0.0, "{line}"),
            "0" => assert!(predicted.is_nan(), "{line}"),
            other => panic!("gnc_unreachable `{other}` in {line}"),
        }
        if matches!(f[i_status], "landed" | "unreachable") {
            assert_eq!(f[i_status] == "unreachable", f[i_u] == "1", "{line}");
        }
    }
    // The merged summary has the same statistics as the single campaign (timing aside).
    let strip = |t: String| {
        let mut v: Value = serde_json::from_str(&t).unwrap();
        v.as_object_mut().unwrap().remove("timing");
        v
    };
    assert_eq!(
        strip(read(d.path(), "t1", "summary.json")),
        strip(read(d.path(), "m", "summary.json"))
    );
}

#[test]
fn summary_has_the_documented_keys_and_rerun_reproduces_a_row() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    mc(d.path(), &s, "c", &["--runs", "4", "--baseline"]);
    let summary: Value = serde_json::from_str(&read(d.path(), "c", "summary.json")).unwrap();
    assert_eq!(summary["runs"], 4);
    assert!(summary["ok"].as_u64().is_some());
    assert!(summary["cep50_target_m"].as_f64().is_some());
    for k in ["semi_major_m", "semi_minor_m", "azimuth_deg"] {
        assert!(summary["ellipse_99"][k].as_f64().is_some(), "{k}");
    }
    assert!(
        summary["baseline"]["delivery_error_reduction_m"]
            .as_f64()
            .is_some()
    );
    // The tail: percentiles of the miss and fractions within 100 m and 1 km of the runs that
    // touched down (for the guided runs and the baseline), the unreachable share of all runs,
    // and the statistics of the runs the GNC judged reachable.
    let landing = &summary["landing"];
    for k in ["p95_miss_m", "p99_miss_m"] {
        assert!(summary[k].as_f64().is_some(), "{k}");
        assert!(summary["baseline"][k].as_f64().is_some(), "baseline {k}");
    }
    assert_eq!(summary["p95_miss_m"], landing["r95_m"]);
    assert_eq!(summary["p99_miss_m"], landing["r99_m"]);
    for k in [
        "within_100m_fraction",
        "within_1km_fraction",
        "unreachable_fraction",
    ] {
        let v = summary[k].as_f64().unwrap_or_else(|| panic!("{k}"));
        assert!((0.0..=1.0).contains(&v), "{k} {v}");
    }
    for k in ["within_100m_fraction", "within_1km_fraction"] {
        let v = summary["baseline"][k].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&v), "baseline {k} {v}");
        assert_eq!(summary["baseline"][k], summary["baseline"]["unguided"][k]);
    }
    assert!(summary["within_100m_fraction"].as_f64() <= summary["within_1km_fraction"].as_f64());
    let unreachable = summary["status_counts"]["unreachable"].as_f64().unwrap();
    assert_eq!(
        summary["unreachable_fraction"].as_f64(),
        Some(unreachable / 4.0)
    );
    let reachable = &summary["landing_reachable"];
    if summary["status_counts"]["landed"].as_u64() == Some(0) {
        assert!(reachable.is_null());
    } else {
        assert_eq!(reachable["count"], summary["status_counts"]["landed"]);
        assert_eq!(summary["cep50_reachable_m"], reachable["cep50_target_m"]);
        assert_eq!(summary["r90_reachable_m"], reachable["r90_m"]);
    }
    // Every headline statistic has its 95% interval `[lo, hi]` beside it (a bound is null
    // where four runs are too few to give it), holding the value.
    let inside = |value: &Value, ci: &Value, k: &str| {
        let ci = ci.as_array().unwrap_or_else(|| panic!("{k}: {ci}"));
        assert_eq!(ci.len(), 2, "{k}");
        let v = value.as_f64().unwrap();
        assert!(
            ci[0].is_null() || ci[0].as_f64().unwrap() <= v,
            "{k} {ci:?}"
        );
        assert!(
            ci[1].is_null() || v <= ci[1].as_f64().unwrap(),
            "{k} {ci:?}"
        );
    };
    for k in [
        "cep50_target_m",
        "p95_miss_m",
        "p99_miss_m",
        "within_100m_fraction",
        "within_1km_fraction",
        "unreachable_fraction",
    ] {
        inside(&summary[k], &summary[format!("{k}_ci95")], k);
    }
    for k in ["cep50_target_m", "cep50_mean_m", "r90_m", "r95_m", "r99_m"] {
        inside(&landing[k], &landing[format!("{k}_ci95")], k);
    }
    // Wilson bounds of a share are never open.
    assert!(summary["unreachable_fraction_ci95"][1].as_f64().is_some());
    // Per-run CPU time comes from the thread clock: positive, and no more than the wall time
    // of the whole campaign (per thread). The steal share is a fraction, or null off Linux.
    let t = &summary["timing"];
    let (cpu, wall) = (
        t["cpu_per_run_mean_s"].as_f64().unwrap(),
        t["wall_s"].as_f64().unwrap(),
    );
    assert!(cpu > 0.0 && cpu <= wall, "{t}");
    let steal = &t["steal_fraction"];
    assert!(
        steal.is_null() || (0.0..=1.0).contains(&steal.as_f64().unwrap()),
        "{t}"
    );
    let svg = read(d.path(), "c", "dispersion.svg");
    // The legend names the 99% ellipse; the axes are in m or km, whichever fits the spread.
    assert!(svg.contains("guided 99%") && svg.contains("east of target ["));
    let header = read(d.path(), "c", "runs.csv");
    for col in [
        "run",
        "status",
        "deploy_offset_north_m",
        "wind_meridional_m_s",
        "landing_north_m",
        "miss_m",
        "gnc_unreachable",
        "gnc_predicted_miss_m",
        "baseline_miss_m",
    ] {
        assert!(
            header.lines().next().unwrap().split(',').any(|c| c == col),
            "{col}"
        );
    }
    titan_sim()
        .arg("rerun")
        .arg(d.path().join("c"))
        .args(["--run", "2", "--csv"])
        .arg(d.path().join("r2.csv"))
        .assert()
        .success()
        .stdout(predicate::str::contains("identical to run 2"));
    assert!(
        std::fs::read_to_string(d.path().join("r2.csv"))
            .unwrap()
            .lines()
            .count()
            > 10
    );
}

#[test]
fn a_diverging_run_is_a_row_and_the_others_finish() {
    // A 0.222 s step (one per 4.5 Hz GNC tick) is stable for the nominal payload (fastest
    // root -10.8 /s at the surface: |lambda dt| = 2.4 against RK4's 2.79) and unstable for
    // the lighter ones (mass x 0.005 and up), whose roots are faster.
    let d = tempfile::tempdir().unwrap();
    let s = scenario(
        d.path(),
        "mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}
gnc: {rate_hz: 4.5}
integration: {step_s: 0.2222222222}
dispersions:
  payload_mass_scale: {model: uniform, min: 0.005, max: 1.0}
  lift_scale: null
  drag_scale: null
",
    );
    titan_sim()
        .args(["mc", &s, "--quiet", "--runs", "10", "--out"])
        .arg(d.path().join("o"))
        .assert()
        .success();
    let csv = read(d.path(), "o", "runs.csv");
    assert_eq!(csv.lines().count(), 11);
    assert!(csv.contains(",diverged,"), "{csv}");
    assert!(csv.contains(",landed,"), "{csv}");
}

#[test]
fn bad_dispersion_specs_fail_before_any_run() {
    for (spec, needle) in [
        (
            "density_scale: {model: normal, mean: 1, sigma: -0.1, min: 0.5}",
            "dispersions.density_scale",
        ),
        (
            "wind_meridional_m_s: {model: normal, mean: 0, sigma: 1, min: 0.5}",
            "exclude the mean",
        ),
        (
            "deploy_position: {model: disk, radius_m: -5}",
            "dispersions.deploy_position",
        ),
    ] {
        let d = tempfile::tempdir().unwrap();
        let s = scenario(d.path(), &format!("dispersions:\n  {spec}\n"));
        titan_sim()
            .args(["mc", &s, "--runs", "2", "--quiet", "--out"])
            .arg(d.path().join("o"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
        assert!(!d.path().join("o").exists(), "no output for a bad spec");
    }
}

#[test]
fn bad_mc_arguments() {
    titan_sim().args(["mc", "--runs", "0"]).assert().code(2);
    titan_sim()
        .args(["mc", "--runs-range", "5..2"])
        .assert()
        .code(2);
    titan_sim()
        .args(["mc", "--runs", "2", "--out", "/proc/forbidden/x"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--out"));
}
