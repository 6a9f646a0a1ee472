//! `mc --sampling lhs|sobol` and `mc --until`: deterministic for any thread count, shard
//! split (merged) and resume, and refused where they cannot be.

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

fn mc(dir: &Path, scen: &str, out: &str, extra: &[&str]) -> String {
    let o = titan_sim()
        .args(["mc", scen, "--quiet", "--seed", "7", "--out"])
        .arg(dir.join(out))
        .args(extra)
        .assert()
        .success();
    String::from_utf8_lossy(&o.get_output().stdout).into_owned()
}

fn read(dir: &Path, out: &str, file: &str) -> String {
    std::fs::read_to_string(dir.join(out).join(file)).unwrap()
}

fn merge(dir: &Path, slices: &[&str], out: &str) {
    let mut cmd = titan_sim();
    cmd.arg("merge");
    for s in slices {
        cmd.arg(dir.join(s));
    }
    cmd.arg("--out").arg(dir.join(out)).assert().success();
}

/// The values of runs.csv's column `name`.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|c| *c == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn designed_sampling_is_identical_for_1_and_2_threads_and_merged_slices() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    mc(d.path(), &s, "random", &["--runs", "10"]);
    for sampling in ["lhs", "sobol"] {
        let t1 = format!("{sampling}-t1");
        mc(
            d.path(),
            &s,
            &t1,
            &["--runs", "10", "--sampling", sampling, "--threads", "1"],
        );
        let t2 = format!("{sampling}-t2");
        mc(
            d.path(),
            &s,
            &t2,
            &["--runs", "10", "--sampling", sampling, "--threads", "2"],
        );
        let one = read(d.path(), &t1, "runs.csv");
        assert_eq!(one, read(d.path(), &t2, "runs.csv"), "{sampling}");
        assert_ne!(one, read(d.path(), "random", "runs.csv"), "{sampling}");
        let (a, b, m) = (
            format!("{sampling}-a"),
            format!("{sampling}-b"),
            format!("{sampling}-m"),
        );
        let slice = |r: &'static str| ["--runs", "10", "--sampling", sampling, "--runs-range", r];
        mc(d.path(), &s, &a, &slice("0..3"));
        mc(d.path(), &s, &b, &slice("3..10"));
        merge(d.path(), &[&b, &a], &m);
        assert_eq!(one, read(d.path(), &m, "runs.csv"), "{sampling} merged");
        let info: Value = serde_json::from_str(&read(d.path(), &m, "campaign.json")).unwrap();
        assert_eq!(info["sampling"], sampling);
        let summary: Value = serde_json::from_str(&read(d.path(), &m, "summary.json")).unwrap();
        assert_eq!(summary["sampling"], sampling);
        // rerun replays a designed run bit for bit.
        titan_sim()
            .args(["rerun"])
            .arg(d.path().join(&m))
            .args(["--run", "6"])
            .assert()
            .success()
            .stdout(predicate::str::contains("identical to run 6"));
    }
    // The Latin hypercube end to end: the 10 runs' meridional winds (normal, sigma 0.5 m/s)
    // fall one in each tenth of their distribution.
    let wind = column(&read(d.path(), "lhs-t1", "runs.csv"), "wind_meridional_m_s");
    let mut strata: Vec<usize> = wind
        .iter()
        .map(|&w| (0.5 * erfc_approx(-w / 0.5 / std::f64::consts::SQRT_2) * 10.0) as usize)
        .collect();
    strata.sort_unstable();
    assert_eq!(strata, (0..10).collect::<Vec<_>>(), "{wind:?}");
    // The random design's campaign.json is today's: no sampling key.
    assert!(!read(d.path(), "random", "campaign.json").contains("sampling"));
}

/// erfc by Abramowitz & Stegun 7.1.26 (absolute error below 1.5e-7, ample to place a value
/// in a tenth of its distribution).
fn erfc_approx(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let e = poly * (-z * z).exp();
    if x >= 0.0 { e } else { 2.0 - e }
}

#[test]
fn designs_refuse_to_mix_on_resume_and_merge() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    mc(
        d.path(),
        &s,
        "a",
        &["--runs", "6", "--sampling", "lhs", "--runs-range", "0..3"],
    );
    mc(d.path(), &s, "b", &["--runs", "6", "--runs-range", "3..6"]);
    titan_sim()
        .arg("merge")
        .arg(d.path().join("a"))
        .arg(d.path().join("b"))
        .arg("--out")
        .arg(d.path().join("m"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("sampling lhs of 6 runs"));
    titan_sim()
        .arg("mc")
        .arg("--resume")
        .arg(d.path().join("a"))
        .args(["--sampling", "sobol"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("samples its dispersions by lhs"));
    // An LHS slice's strata are the campaign's 6 runs: another --runs is another design.
    titan_sim()
        .arg("mc")
        .arg("--resume")
        .arg(d.path().join("a"))
        .args(["--runs", "8"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("of 6, not --runs 8"));
    titan_sim()
        .args(["mc", "--sampling", "halton", "--runs", "2"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--sampling"));
}

#[test]
fn until_stops_at_a_checkpoint_whatever_the_threads_and_matches_its_merged_slices() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    // A loose tolerance is met at the first checkpoint, 128 runs.
    let until = ["--runs", "400", "--until", "cep50:60%"];
    let out1 = mc(
        d.path(),
        &s,
        "u1",
        &[&until[..], &["--threads", "1"]].concat(),
    );
    mc(
        d.path(),
        &s,
        "u2",
        &[&until[..], &["--threads", "2", "--sampling", "random"]].concat(),
    );
    assert!(
        out1.contains("until           cep50:60%: met at 128 runs"),
        "{out1}"
    );
    let one = read(d.path(), "u1", "runs.csv");
    assert_eq!(one.lines().count(), 129, "header + 128 rows");
    assert_eq!(one, read(d.path(), "u2", "runs.csv"));
    let info: Value = serde_json::from_str(&read(d.path(), "u1", "campaign.json")).unwrap();
    assert_eq!(
        (info["run_end"].as_u64(), info["runs"].as_u64()),
        (Some(128), Some(400))
    );
    // The runs it chose are the campaign's runs 0..128: a split of them merges to the same.
    mc(
        d.path(),
        &s,
        "a",
        &["--runs", "128", "--runs-range", "0..50"],
    );
    mc(
        d.path(),
        &s,
        "b",
        &["--runs", "128", "--runs-range", "50..128"],
    );
    merge(d.path(), &["a", "b"], "m");
    assert_eq!(one, read(d.path(), "m", "runs.csv"));
    // Resuming the finished campaign flies nothing more; the rule given must be its own.
    titan_sim()
        .arg("mc")
        .arg("--resume")
        .arg(d.path().join("u1"))
        .args(["--quiet", "--runs", "400", "--until", "cep50:60%"])
        .assert()
        .success();
    assert_eq!(one, read(d.path(), "u1", "runs.csv"));
    titan_sim()
        .arg("mc")
        .arg("--resume")
        .arg(d.path().join("u1"))
        .args(["--until", "r99:1m"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not --until r99:1m"));
    // An impossible tolerance flies every run and says so, also with a Sobol design.
    let out = mc(
        d.path(),
        &s,
        "u3",
        &[
            "--runs",
            "140",
            "--until",
            "cep50:0.001m",
            "--sampling",
            "sobol",
        ],
    );
    assert!(out.contains("not met by --runs 140"), "{out}");
    assert_eq!(read(d.path(), "u3", "runs.csv").lines().count(), 141);
}

#[test]
fn bad_until_rules_exit_2_naming_the_flag() {
    for bad in ["cep70:5%", "r99:5", "r99:-1m", "cep50"] {
        titan_sim()
            .args(["mc", "--runs", "2", "--until", bad])
            .assert()
            .code(2)
            .stderr(predicate::str::contains("--until"));
    }
    let d = tempfile::tempdir().unwrap();
    titan_sim()
        .args([
            "mc",
            "--runs",
            "4",
            "--runs-range",
            "0..2",
            "--until",
            "cep50:5%",
            "--out",
        ])
        .arg(d.path().join("o"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--until"));
    assert!(!d.path().join("o").exists(), "no output for a refused rule");
}
