//! Bad and absurd input at the command line (issue 25): every command refuses it with a
//! message naming the field (and line, for files), exit code 2 and no output files, or flies
//! it to a clear status; nothing hangs, and a run that did not land prints no landing.

use std::path::Path;
use std::time::Duration;

use predicates::prelude::*;

use crate::common;
use common::{scenario, titan_sim};

/// The short (2.5 km) descent of tests/cli/mc.rs, with `extra` YAML appended.
fn short(extra: &str) -> String {
    format!(
        "name: short
mission:
  initial: {{north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}}
{extra}"
    )
}

/// A command that must not take long: a hang is a failure, not a stuck test suite.
fn cmd() -> assert_cmd::Command {
    let mut c = titan_sim();
    c.timeout(Duration::from_secs(60));
    c
}

/// Runs each command that loads a scenario on `file` and checks the refusal: exit 2, every
/// string of `needles` in the message, nothing on stdout and no campaign folder.
fn refused_by_every_command(dir: &Path, file: &str, needles: &[&str]) {
    let out = dir.join("mc-out");
    let runs: [Vec<String>; 4] = [
        vec!["run".into(), file.into()],
        vec![
            "mc".into(),
            file.into(),
            "--runs".into(),
            "2".into(),
            "--quiet".into(),
            "--out".into(),
            out.display().to_string(),
        ],
        vec!["trim".into(), file.into()],
        vec!["env".into(), file.into()],
    ];
    for args in runs {
        let assert = cmd().args(&args).assert().code(2).stdout("");
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).into_owned();
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: `{n}` not in {stderr}");
        }
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

#[test]
fn runs_with_a_runs_range_beyond_them_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    cmd()
        .args([
            "mc",
            "--runs",
            "10",
            "--runs-range",
            "5..50",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(
            predicate::str::contains("--runs-range: 5..50")
                .and(predicate::str::contains("--runs 10")),
        );
    assert!(!out.exists());
}

#[test]
fn a_step_far_below_the_gnc_period_is_refused_naming_the_field() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), &short("integration: {step_s: 0.0000001}\n"));
    refused_by_every_command(
        d.path(),
        &s,
        &["integration.step_s", "0.0000001 s", "0.001 s"],
    );
}

#[test]
fn a_bad_faults_entry_is_refused_naming_the_field() {
    let d = tempfile::tempdir().unwrap();
    // A brake fault without its side: a cross-field check in resolve.
    let s = scenario(
        d.path(),
        &short("faults:\n  - {kind: brake_stuck, at_s: 30}\n"),
    );
    refused_by_every_command(
        d.path(),
        &s,
        &["s.yaml:5:", "faults[0].side", "left | right"],
    );
    // Two triggers at once, in the second entry: its line (8), not the first's.
    let s = scenario(
        d.path(),
        &short(
            "faults:
  - kind: trn_outage
    at_s: 5
    duration_s: 10
  - kind: altimeter_failure
    at_s: 5
    below_altitude_m: 900
",
        ),
    );
    refused_by_every_command(
        d.path(),
        &s,
        &["s.yaml:8:", "faults[1].below_altitude_m", "not both"],
    );
    // A duration on a permanent fault, and a sensor on a fault that takes none.
    let s = scenario(
        d.path(),
        &short("faults:\n  - {kind: brake_broken, side: left, at_s: 5, duration_s: 3}\n"),
    );
    refused_by_every_command(
        d.path(),
        &s,
        &["s.yaml:5:", "faults[0].duration_s", "permanent"],
    );
    let s = scenario(
        d.path(),
        &short("faults:\n  - {kind: trn_outage, at_s: 5, duration_s: 3, sensor: velocity}\n"),
    );
    refused_by_every_command(d.path(), &s, &["s.yaml:5:", "faults[0].sensor"]);
    // More entries than a scenario may list: the section's line.
    let entries: String = (0..17)
        .map(|i| format!("  - {{kind: altimeter_failure, at_s: {i}}}\n"))
        .collect();
    let s = scenario(d.path(), &short(&format!("faults:\n{entries}")));
    refused_by_every_command(d.path(), &s, &["s.yaml:5:", "`faults`", "at most 16"]);
    // A negative trigger time: a range check at parse time, with its line.
    let s = scenario(
        d.path(),
        &short("faults:\n  - kind: trn_outage\n    at_s: -4\n    duration_s: 10\n"),
    );
    refused_by_every_command(d.path(), &s, &["s.yaml:6:", "faults[0].at_s", "got -4"]);
    // An unknown kind.
    let s = scenario(
        d.path(),
        &short("faults:\n  - {kind: wing_falls_off, at_s: 5}\n"),
    );
    refused_by_every_command(d.path(), &s, &["faults[0].kind", "wing_falls_off"]);
}

#[test]
fn an_absurd_altitude_is_named_with_its_line() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), "mission:\n  initial:\n    altitude_m: 1e300\n");
    refused_by_every_command(
        d.path(),
        &s,
        &[
            "s.yaml:3:",
            "mission.initial.altitude_m",
            "at most 1500000 m",
            "got 1e300",
        ],
    );
}

#[test]
fn inspect_of_a_file_that_is_not_mcap_cannot_read_it() {
    let d = tempfile::tempdir().unwrap();
    let junk = d.path().join("junk.mcap");
    std::fs::write(&junk, b"this is not an MCAP file\n").unwrap();
    cmd()
        .arg("inspect")
        .arg(&junk)
        .assert()
        .code(2)
        .stdout("")
        .stderr(
            predicate::str::contains("cannot read")
                .and(predicate::str::contains("junk.mcap"))
                .and(predicate::str::contains("write").not()),
        );
}

#[test]
fn a_run_that_did_not_land_prints_no_touchdown() {
    let d = tempfile::tempdir().unwrap();
    // 2.5 km at ~5 m/s takes minutes: stopped after 20 s it has not landed.
    let s = scenario(d.path(), &short("  max_flight_time_s: 20\n"));
    let out = cmd().arg("run").arg(&s).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("short, seed 1: timeout"), "{text}");
    assert!(text.contains("no touchdown"), "{text}");
    for landing in ["touchdown speed", "landing point", "miss distance"] {
        assert!(!text.contains(landing), "`{landing}` in {text}");
    }
}

#[test]
fn a_duplicate_key_names_its_path_and_line_not_the_parser_options() {
    let d = tempfile::tempdir().unwrap();
    let top = scenario(d.path(), "name: a\nname: b\n");
    refused_by_every_command(d.path(), &top, &["s.yaml:2:", "`name`", "twice"]);
    let nested = scenario(
        d.path(),
        "vehicle:\n  payload:\n    mass_kg: 100\n    mass_kg: 200\n",
    );
    refused_by_every_command(
        d.path(),
        &nested,
        &["s.yaml:4:", "`vehicle.payload.mass_kg`", "twice"],
    );
    let e = cmd().arg("run").arg(&nested).assert().code(2);
    let stderr = String::from_utf8_lossy(&e.get_output().stderr).into_owned();
    assert!(!stderr.contains("DuplicateKeyPolicy"), "{stderr}");
    assert!(!stderr.contains("Options"), "{stderr}");
}

#[test]
fn absurd_winds_are_refused_naming_the_field() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(
        d.path(),
        &short("environment:\n  wind:\n    profile: {model: logistic, w300_m_s: 1e6}\n"),
    );
    refused_by_every_command(
        d.path(),
        &s,
        &[
            "environment.wind.profile.w300_m_s",
            "between -1000 and 1000 m/s",
        ],
    );
    let s = scenario(
        d.path(),
        &short("environment:\n  wind: {meridional_m_s: -1e6}\n"),
    );
    refused_by_every_command(d.path(), &s, &["environment.wind.meridional_m_s"]);
    let table = d.path().join("wind.csv");
    std::fs::write(
        &table,
        "altitude_m,north_m_s,east_m_s\n0,0,1\n5000,0,1000000\n",
    )
    .unwrap();
    let s = scenario(
        d.path(),
        &short("environment:\n  wind:\n    profile: {model: table, file: wind.csv}\n"),
    );
    refused_by_every_command(d.path(), &s, &["wind.csv:3:", "east_m_s"]);
}

#[test]
fn malformed_yaml_and_bad_tables_are_refused_by_every_command() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), "mission: [unclosed\n");
    refused_by_every_command(d.path(), &s, &["s.yaml:"]);
    let s = scenario(d.path(), &short("vehicle:\n  payload: {mass_kg: -3}\n"));
    refused_by_every_command(
        d.path(),
        &s,
        &["vehicle.payload.mass_kg", "greater than zero"],
    );
    let table = d.path().join("rho.csv");
    std::fs::write(&table, "altitude_m,density_kg_m3\n0,5.4\n1000,NaN\n").unwrap();
    let s = scenario(
        d.path(),
        &short("environment:\n  atmosphere: {model: table, file: rho.csv}\n"),
    );
    refused_by_every_command(d.path(), &s, &["rho.csv:3:", "density_kg_m3"]);
    std::fs::write(&table, "altitude_m,density_kg_m3\n").unwrap();
    refused_by_every_command(d.path(), &s, &["rho.csv"]);
}

/// `mc --runs 20` of `file` into `dir`/`out`: it must finish (exit 0) within the time bound;
/// the runs.csv rows as (status, reason, fields by column name) and the console text.
fn campaign_of_20(
    dir: &Path,
    file: &str,
) -> (Vec<std::collections::HashMap<String, String>>, String) {
    let out = dir.join("out");
    let o = cmd()
        .args(["mc", file, "--runs", "20", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(out.join("runs.csv")).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect::<Vec<_>>();
    assert_eq!(rows.len(), 20);
    (rows, String::from_utf8_lossy(&o.stdout).into_owned())
}

/// The runs.csv fields that only a run that reached the ground has.
const LANDING_FIELDS: [&str; 5] = [
    "landing_north_m",
    "landing_east_m",
    "miss_m",
    "touchdown_vertical_m_s",
    "touchdown_horizontal_m_s",
];

#[test]
fn a_featherweight_payload_flies_to_a_clear_status_without_landing_figures() {
    // 1e-9 kg under a 1.4 kg canopy: the vehicle's fastest modes outrun the integrator at
    // once (mc.rs: lighter payloads have faster roots), so the run diverges; it must say so.
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), &short("vehicle:\n  payload: {mass_kg: 1e-9}\n"));
    let out = cmd().arg("run").arg(&s).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("short, seed 1: diverged"), "{text}");
    assert!(text.contains("no touchdown"), "{text}");
    for landing in ["touchdown speed", "landing point", "miss distance"] {
        assert!(!text.contains(landing), "`{landing}` in {text}");
    }
    let (rows, console) = campaign_of_20(d.path(), &s);
    assert!(console.contains("diverged 20"), "{console}");
    assert!(!console.contains("CEP50"), "{console}");
    for row in &rows {
        assert_eq!(row["status"], "diverged", "{row:?}");
        assert!(row["reason"].contains("unphysical"), "{row:?}");
        for f in LANDING_FIELDS {
            assert_eq!(row[f], "", "{f} of a run that did not land: {row:?}");
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("out/summary.json")).unwrap())
            .unwrap();
    assert!(summary["landing"].is_null(), "{summary}");
}

/// The touchdown speed, m/s (vertical, horizontal), that `titan-sim run` prints for `file`.
fn touchdown_speed(file: &str) -> (f64, f64) {
    let out = cmd().arg("run").arg(file).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let line = text
        .lines()
        .find(|l| l.contains("touchdown speed"))
        .unwrap_or_else(|| panic!("no touchdown speed in {text}"));
    let v: Vec<f64> = line
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    (v[0], v[1])
}

#[test]
fn a_tiny_canopy_under_a_heavy_payload_lands_hard_at_the_speed_its_loading_gives() {
    // 1000 kg under 1 m x 1.02 m flies: the same aerodynamics at the same trim give an
    // airspeed proportional to sqrt(weight / area) (physics.md section 29), here
    // sqrt((1001.4 / 1.02) / (201.4 / (3.07 x 1.02))) = 3.91 times the nominal canopy's.
    // 25%: the payload's drag (0.1 m^2 against a canopy of 1 m^2) and the flare, which the
    // faster vehicle starts nearer the ground, are left out of that ratio.
    let d = tempfile::tempdir().unwrap();
    let nominal = touchdown_speed(&scenario(d.path(), &short("")));
    let s = scenario(
        d.path(),
        &short("vehicle:\n  canopy: {span_m: 1}\n  payload: {mass_kg: 1000}\n"),
    );
    let heavy = touchdown_speed(&s);
    let ratio = ((1001.4_f64 / 1.02) / (201.4 / (3.07 * 1.02))).sqrt();
    let expected = nominal.0.hypot(nominal.1) * ratio;
    let got = heavy.0.hypot(heavy.1);
    assert!(
        (got / expected - 1.0).abs() < 0.25,
        "touchdown at {got:.1} m/s, expected {expected:.1} m/s ({nominal:?} x {ratio:.2})"
    );
    let (rows, _) = campaign_of_20(d.path(), &s);
    for row in &rows {
        let touched = matches!(row["status"].as_str(), "landed" | "unreachable");
        assert!(touched || row["status"] == "diverged", "{row:?}");
        for f in LANDING_FIELDS {
            assert_eq!(row[f].is_empty(), !touched, "{f}: {row:?}");
        }
    }
}

#[test]
fn a_wind_scale_beyond_any_titan_wind_is_refused_or_ends_the_run_it_hits() {
    let d = tempfile::tempdir().unwrap();
    // 200 m/s x 5.5 = 1100 m/s: a bounded factor is refused before any run, at its line.
    const WIND: &str = "environment:
  wind:
    profile: {model: logistic, w300_m_s: 200, z0_m: 45200, scale_length_m: 10700}
";
    let s = scenario(
        d.path(),
        &short(&format!(
            "{WIND}dispersions:\n  wind_speed_scale: {{model: fixed, value: 5.5}}\n"
        )),
    );
    refused_by_every_command(
        d.path(),
        &s,
        &[
            "s.yaml:8:21: `dispersions.wind_speed_scale`",
            "factor, 5.5,",
            "beyond 1000 m/s",
        ],
    );
    // An unbounded normal can draw such a factor: that run alone ends in `error` naming
    // the field (a wind beyond 1000 m/s from 5 up, a factor beyond 10 from 10 up); the others fly.
    let s = scenario(
        d.path(),
        &short(&format!(
            "{WIND}dispersions:\n  wind_speed_scale: {{model: normal, mean: 1, sigma: 5, min: 0.5}}\n"
        )),
    );
    let (rows, _) = campaign_of_20(d.path(), &s);
    let errors: Vec<_> = rows.iter().filter(|r| r["status"] == "error").collect();
    assert!(!errors.is_empty() && errors.len() < 20, "{rows:?}");
    for row in &rows {
        let k: f64 = row["wind_speed_scale"].parse().unwrap();
        assert_eq!(row["status"] == "error", k * 200.0 > 1000.0, "{row:?}");
        if k > 10.0 {
            assert!(row["reason"].contains("beyond 10"), "{row:?}");
        }
    }
    for row in errors {
        assert!(
            row["reason"].contains("dispersions.wind_speed_scale"),
            "{row:?}"
        );
        for f in LANDING_FIELDS {
            assert_eq!(row[f], "", "{f}: {row:?}");
        }
    }
}
