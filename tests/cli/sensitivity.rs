//! End-to-end tests of `titan-sim sensitivity` on a short (2.5 km) descent.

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
  wind_speed_scale: null
  density_scale: null
  payload_mass_scale: null
  lift_scale: null
  drag_scale: null
";

fn sensitivity(dir: &Path, scen: &str, out: &str, extra: &[&str]) -> String {
    let o = titan_sim()
        .args([
            "sensitivity",
            scen,
            "--quiet",
            "--seed",
            "7",
            "--bootstrap",
            "100",
        ])
        .arg("--out")
        .arg(dir.join(out))
        .args(extra)
        .assert()
        .success();
    String::from_utf8(o.get_output().stdout.clone()).unwrap()
}

fn read(dir: &Path, out: &str, file: &str) -> String {
    std::fs::read_to_string(dir.join(out).join(file)).unwrap()
}

fn json(dir: &Path, out: &str) -> Value {
    serde_json::from_str(&read(dir, out, "summary.json")).unwrap()
}

#[test]
fn sobol_design_writes_its_table_and_plot_identically_for_1_and_2_threads() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let args = ["--method", "sobol", "--runs", "6"];
    let one = sensitivity(
        d.path(),
        &s,
        "t1",
        &[&args[..], &["--threads", "1"]].concat(),
    );
    let two = sensitivity(
        d.path(),
        &s,
        "t2",
        &[&args[..], &["--threads", "2"]].concat(),
    );
    let strip = |t: &str| t.replace(&d.path().display().to_string(), "");
    assert_eq!(
        strip(&one).replace("/t1/", "/tN/"),
        strip(&two).replace("/t2/", "/tN/")
    );
    for file in ["summary.json", "tornado.svg", "sensitivity.md"] {
        assert_eq!(
            read(d.path(), "t1", file),
            read(d.path(), "t2", file),
            "{file}"
        );
    }
    // Three groups (the offsets, the meridional wind, the processes): (3 + 2) x 6 runs.
    assert!(one.contains("(3 + 2) x 6 = 30 runs"), "{one}");
    assert!(
        one.contains("S_T 95% CI") && one.contains("random_processes"),
        "{one}"
    );
    let v = json(d.path(), "t1");
    let sens = &v["sensitivity"];
    assert_eq!(sens["method"], "sobol");
    assert_eq!(sens["runs_flown"], 30);
    assert_eq!(v["runs"], 12, "the summary is that of the 2N base runs");
    let outputs = sens["outputs"].as_array().unwrap();
    let names: Vec<&str> = outputs
        .iter()
        .map(|o| o["output"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["north_m", "east_m", "miss_m"]);
    for o in outputs {
        let groups = o["sobol"]["inputs"].as_array().unwrap();
        assert_eq!(groups.len(), 3, "{o}");
        assert!(groups.iter().all(|g| g["total"].is_number()), "{o}");
        assert_eq!(o["srrc"]["inputs"].as_array().unwrap().len(), 3, "{o}");
    }
    let svg = read(d.path(), "t1", "tornado.svg");
    assert!(
        svg.starts_with("<svg") && svg.contains("deploy_position"),
        "{svg}"
    );
    let md = read(d.path(), "t1", "sensitivity.md");
    assert!(md.contains("| input group | S_1 |"), "{md}");
    // A and B are runs 0..12 of the campaign, flown in batches beside the AB runs: their
    // summary is that of `mc --runs 12`.
    assert_eq!(
        without(v, &["sensitivity", "timing"]),
        mc_summary(d.path(), &s, 12)
    );
}

fn without(mut v: Value, keys: &[&str]) -> Value {
    for k in keys {
        v.as_object_mut().unwrap().remove(*k);
    }
    v
}

fn mc_summary(dir: &Path, scen: &str, runs: u64) -> Value {
    let out = dir.join(format!("mc{runs}"));
    titan_sim()
        .args([
            "mc",
            scen,
            "--quiet",
            "--seed",
            "7",
            "--runs",
            &runs.to_string(),
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    without(serde_json::from_str(&text).unwrap(), &["timing"])
}

#[test]
fn srrc_runs_are_the_campaign_runs_of_mc() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let out = sensitivity(d.path(), &s, "sens", &["--runs", "8", "--threads", "2"]);
    assert!(out.contains("rank regression (SRRC) on 8 runs"), "{out}");
    assert!(
        out.contains("deploy_offset_north_m") && out.contains("R^2"),
        "{out}"
    );
    let with = json(d.path(), "sens");
    assert_eq!(with["sensitivity"]["method"], "srrc");
    assert_eq!(
        without(with, &["sensitivity", "timing"]),
        mc_summary(d.path(), &s, 8)
    );
}

#[test]
fn bad_arguments_exit_2_and_write_nothing() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let calm = d.path().join("calm");
    std::fs::create_dir(&calm).unwrap();
    let none = scenario(
        &calm,
        &SHORT
            .replace("{model: disk, radius_m: 300}", "{model: none}")
            .replace("{model: normal, mean: 0, sigma: 0.5}", "null"),
    );
    for (scen, args, message) in [
        (&s, vec!["--runs", "4"], "--runs 4"),
        (&s, vec!["--bootstrap", "10"], "--bootstrap"),
        (&s, vec!["--threads", "0"], "--threads"),
        (&none, vec![], "no dispersions"),
    ] {
        let out = d.path().join("never");
        titan_sim()
            .args(["sensitivity", scen.as_str(), "--quiet", "--out"])
            .arg(&out)
            .args(&args)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(message));
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
    titan_sim()
        .args(["sensitivity", "--method", "anova"])
        .assert()
        .code(2);
}
