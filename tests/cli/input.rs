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
