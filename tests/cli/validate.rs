//! End-to-end tests of `titan-sim validate huygens`: the replay of Huygens' descent meets the
//! acceptance (time within 2%, drift within 3 km), a failing comparison exits 1, bad input
//! exits 2 with a message naming the folder, file and line.

use std::path::{Path, PathBuf};

use predicates::prelude::*;
use serde_json::Value;

use crate::common;
use common::{num, titan_sim};

/// The repository's Huygens PDS folder: the tests that need it fail when it is missing.
fn huygens_dir() -> PathBuf {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/huygens"));
    assert!(
        dir.is_dir(),
        "the Huygens data folder {} is missing",
        dir.display()
    );
    dir
}

/// A temporary copy of the two tables the command reads, with `edit` applied to the HASI text.
fn copy_with_hasi_edit(dir: &Path, edit: impl Fn(&str) -> String) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("tempdir");
    let hasi = std::fs::read_to_string(dir.join("HASI_L4_ATMO_PROFILE_DESCEN.TAB")).unwrap();
    std::fs::write(
        tmp.path().join("HASI_L4_ATMO_PROFILE_DESCEN.TAB"),
        edit(&hasi),
    )
    .unwrap();
    std::fs::copy(dir.join("ZONALWIND.TAB"), tmp.path().join("ZONALWIND.TAB")).unwrap();
    tmp
}

#[test]
fn huygens_replay_meets_the_acceptance() {
    let dir = huygens_dir();
    let out = titan_sim()
        .args(["validate", "huygens", "--json", "--data"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).expect("JSON object");
    // Data README: impact 8869.8 s after T0; acceptance within 2%.
    let t = num(&r, "descent_time_s");
    assert!(((t - 8869.8) / 8869.8).abs() <= 0.02, "descent time {t} s");
    // Bird et al. 2005: 165.8 km east from 144 km to impact; acceptance within 3 km.
    let drift = num(&r, "drift_m");
    assert!((drift - 165_800.0).abs() <= 3_000.0, "drift {drift} m");
    // docs/physics.md section 5: ~141 km of it above 40 km (a rounded figure: 3 km).
    let above = num(&r, "drift_above_40km_m");
    assert!(
        (above - 141_000.0).abs() <= 3_000.0,
        "drift above 40 km {above} m"
    );
    assert_eq!(r["passed"], Value::Bool(true));
    // docs/physics.md section 5: 50.6, 12.6, 5.6, 4.7 m/s at 140, 40, 10, 1 km (published to 2-3
    // digits; the drag-area model should reproduce them within 3%).
    let rates = r["rates"].as_array().expect("rates");
    assert_eq!(rates.len(), 4);
    for (rate, (z, published)) in rates.iter().zip([
        (140_000.0, 50.6),
        (40_000.0, 12.6),
        (10_000.0, 5.6),
        (1_000.0, 4.7),
    ]) {
        assert_eq!(num(rate, "altitude_m"), z);
        let sim = num(rate, "simulated_m_s");
        assert!(
            ((sim - published) / published).abs() < 0.03,
            "rate at {z} m: {sim} vs {published}"
        );
    }
    // Impact at ~4.5 m/s (docs/physics.md section 5), to 0.2 m/s.
    assert!((num(&r, "impact_vertical_speed_m_s") - 4.5).abs() < 0.2);
    // Halving the step must not matter at the scale of the tolerances (0.1 s, 1 m).
    let check = &r["step_check"];
    assert!(num(check, "descent_time_change_s").abs() < 0.1);
    assert!(num(check, "drift_change_m").abs() < 1.0);
}

#[test]
fn huygens_table_names_the_quantities_and_passes() {
    let dir = huygens_dir();
    titan_sim()
        .args(["validate", "huygens", "--data"])
        .arg(&dir)
        .assert()
        .code(0)
        .stdout(
            predicate::str::contains("descent time T0 -> impact")
                .and(predicate::str::contains("drift east 144 km -> impact"))
                .and(predicate::str::contains("descent rate at 140 km"))
                .and(predicate::str::contains("8869.8"))
                .and(predicate::str::contains("RESULT: PASS")),
        );
}

#[test]
fn raw_dwe_wind_fails_the_drift_and_exits_1() {
    // The DWE profile is the probe's own velocity; used directly as the wind, the parachute
    // lag is counted twice and the drift overshoots by ~3.5 km (> 3 km): a genuine FAIL.
    let dir = huygens_dir();
    titan_sim()
        .args(["validate", "huygens", "--raw-wind", "--data"])
        .arg(&dir)
        .assert()
        .code(1)
        .stdout(predicate::str::contains("RESULT: FAIL"))
        .stderr(predicate::str::contains("FAILED").and(predicate::str::contains("drift")));
}

#[test]
fn missing_data_folder_exits_2_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no-such-folder");
    titan_sim()
        .args(["validate", "huygens", "--data"])
        .arg(&missing)
        .assert()
        .code(2)
        .stdout(predicate::str::is_empty())
        .stderr(predicate::str::contains("no-such-folder"));
}

#[test]
fn no_flag_replays_the_built_in_data_from_any_directory() {
    // A fresh temporary directory has no data folder anywhere near it.
    let tmp = tempfile::tempdir().unwrap();
    let from_files = titan_sim()
        .args(["validate", "huygens", "--json", "--data"])
        .arg(huygens_dir())
        .output()
        .unwrap();
    let built_in = titan_sim()
        .current_dir(tmp.path())
        .args(["validate", "huygens", "--json"])
        .output()
        .unwrap();
    assert_eq!(
        built_in.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&built_in.stderr)
    );
    // The same replay as the repository's files give.
    assert_eq!(built_in.stdout, from_files.stdout);
    titan_sim()
        .current_dir(tmp.path())
        .args(["validate", "huygens"])
        .assert()
        .code(0)
        .stdout(
            predicate::str::contains("<embedded data/huygens>")
                .and(predicate::str::contains("RESULT: PASS")),
        );
}

#[test]
fn missing_wind_file_exits_2_naming_it() {
    let dir = huygens_dir();
    let tmp = copy_with_hasi_edit(&dir, str::to_owned);
    std::fs::remove_file(tmp.path().join("ZONALWIND.TAB")).unwrap();
    titan_sim()
        .args(["validate", "huygens", "--data"])
        .arg(tmp.path())
        .assert()
        .code(2)
        .stdout(predicate::str::is_empty())
        .stderr(predicate::str::contains("ZONALWIND.TAB"));
}

#[test]
fn malformed_row_exits_2_naming_file_and_line() {
    let dir = huygens_dir();
    // Line 5 loses its density column.
    let tmp = copy_with_hasi_edit(&dir, |text| {
        text.lines()
            .enumerate()
            .map(|(i, l)| {
                if i == 4 {
                    l.rsplit_once(';').unwrap().0.to_owned()
                } else {
                    l.to_owned()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    });
    titan_sim()
        .args(["validate", "huygens", "--data"])
        .arg(tmp.path())
        .assert()
        .code(2)
        .stdout(predicate::str::is_empty())
        .stderr(
            predicate::str::contains("HASI_L4_ATMO_PROFILE_DESCEN.TAB:5:")
                .and(predicate::str::contains("columns")),
        );
}

#[test]
fn bad_step_exits_2() {
    titan_sim()
        .args(["validate", "huygens", "--step", "0", "--data", "."])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--step"));
}
