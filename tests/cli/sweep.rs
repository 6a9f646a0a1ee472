//! End-to-end tests of `titan-sim sweep` (and `merge` of sweep slices) on a short (2.5 km)
//! descent: the grid's outputs, a point's independence of the grid around it, and bad
//! parameters refused before anything is written.

use std::path::Path;

use predicates::prelude::*;

use crate::common;
use common::{scenario, titan_sim};

const SHORT: &str = "name: short
mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}
dispersions:
  deploy_position: {model: disk, radius_m: 300}
";

fn sweep(dir: &Path, scen: &str, out: &str, extra: &[&str]) {
    titan_sim()
        .args([
            "sweep", scen, "--quiet", "--seed", "5", "--runs", "3", "--out",
        ])
        .arg(dir.join(out))
        .args(extra)
        .assert()
        .success();
}

fn read(dir: &Path, rel: &str) -> String {
    std::fs::read_to_string(dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

const GRID: [&str; 4] = [
    "--param",
    "vehicle.payload.mass_kg=180,220",
    "--param",
    "mission.initial.heading_deg=0:90:45",
];

#[test]
fn a_grid_writes_one_row_and_one_campaign_per_point_independent_of_the_grid() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    sweep(d.path(), &s, "all", &GRID);
    let csv = read(d.path(), "all/sweep.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7, "header + 2 x 3 points:\n{csv}");
    assert!(
        lines[0].starts_with(
            "point,vehicle.payload.mass_kg,mission.initial.heading_deg,seed,runs,landed"
        )
    );
    // The 95% interval of each headline metric follows it as `_lo` and `_hi`.
    for c in [
        "unreachable_fraction,unreachable_fraction_lo,unreachable_fraction_hi,",
        "cep50_m,cep50_m_lo,cep50_m_hi,r90_m,r90_m_lo,r90_m_hi,r99_m,r99_m_lo,r99_m_hi,",
        "cep50_reachable_m,cep50_reachable_m_lo,cep50_reachable_m_hi,",
    ] {
        assert!(lines[0].contains(c), "{c}: {}", lines[0]);
    }
    // First parameter slowest; the range includes its end.
    assert!(lines[1].starts_with("0,180,0,"), "{}", lines[1]);
    assert!(lines[3].starts_with("2,180,90,"), "{}", lines[3]);
    assert!(lines[6].starts_with("5,220,90,"), "{}", lines[6]);
    for p in 0..6 {
        let runs = read(d.path(), &format!("all/points/p{p:04}/runs.csv"));
        assert_eq!(runs.lines().count(), 4, "header + 3 runs");
        let yaml = read(d.path(), &format!("all/points/p{p:04}/scenario.yaml"));
        assert!(yaml.contains(if p < 3 {
            "mass_kg: 180"
        } else {
            "mass_kg: 220"
        }));
    }
    assert!(Path::new(&d.path().join("all/sweep.json")).exists());
    let svg = read(d.path(), "all/sweep.svg");
    assert!(svg.starts_with("<svg") && svg.contains("vehicle.payload.mass_kg"));

    // A slice of the grid flies its points exactly as the whole grid did.
    sweep(
        d.path(),
        &s,
        "part",
        &[&GRID[..], &["--points-range", "4..6"]].concat(),
    );
    for p in [4, 5] {
        let rel = |root: &str| format!("{root}/points/p{p:04}/runs.csv");
        assert_eq!(
            read(d.path(), &rel("all")),
            read(d.path(), &rel("part")),
            "point {p}"
        );
    }
    sweep(
        d.path(),
        &s,
        "head",
        &[&GRID[..], &["--points-range", "0..4"]].concat(),
    );
    titan_sim()
        .arg("merge")
        .arg(d.path().join("part"))
        .arg(d.path().join("head"))
        .arg("--out")
        .arg(d.path().join("merged"))
        .assert()
        .success()
        .stdout(predicate::str::contains("points 0..6"));
    assert_eq!(csv, read(d.path(), "merged/sweep.csv"));

    // Each point folder is an ordinary campaign: rerun replays its runs bit-identically.
    titan_sim()
        .arg("rerun")
        .arg(d.path().join("all/points/p0004"))
        .args(["--run", "2"])
        .assert()
        .success()
        .stdout(predicate::str::contains("identical to run 2"));
}

#[test]
fn bad_parameters_exit_2_naming_them_and_write_nothing() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let cases: [(&str, &str); 5] = [
        ("vehicle.payload.mass_kgg=1,2", "mass_kgg"),
        ("vehicle.payload.mass_kg=-5,200", "vehicle.payload.mass_kg"),
        (
            "vehicle.payload.mass_kg=1:0:1",
            "STOP must not be below START",
        ),
        ("vehicle.payload.mass_kg=0:1e9:1", "more than"),
        ("vehicle.model=rigid_6dof,rubber_duck", "vehicle.model"),
    ];
    for (param, named) in cases {
        let out = d.path().join("never");
        titan_sim()
            .args([
                "sweep", &s, "--quiet", "--runs", "2", "--param", param, "--out",
            ])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(named));
        assert!(!out.exists(), "{param}: {out:?} was written");
    }
    titan_sim()
        .args(["sweep", &s, "--quiet", "--runs", "2"])
        .args([
            "--param",
            "vehicle.payload.mass_kg=200",
            "--points-range",
            "1..3",
        ])
        .arg("--out")
        .arg(d.path().join("never"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--points-range"));
}

/// `--screen` flies every point in the screening form (the point mass with a 1 Hz GNC): the
/// point folders' scenarios say so, `sweep.json` records it, and `merge` refuses to join a
/// screened slice with a full one. A multibody scenario, which the point mass cannot fly,
/// is refused naming the field, with nothing written.
#[test]
fn a_screened_sweep_flies_the_point_mass_at_1_hz_and_merges_only_with_screened_slices() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let grid = ["--param", "vehicle.payload.mass_kg=180,220"];
    titan_sim()
        .args([
            "sweep", &s, "--quiet", "--seed", "5", "--runs", "3", "--screen",
        ])
        .args(grid)
        .arg("--out")
        .arg(d.path().join("screened"))
        .assert()
        .success()
        .stdout(predicate::str::contains("screened: point mass, 1 Hz GNC"));
    let yaml = read(d.path(), "screened/points/p0001/scenario.yaml");
    for setting in ["model: point_mass", "rate_hz: 1.0", "step_s: 1.0"] {
        assert!(yaml.contains(setting), "{setting} missing:\n{yaml}");
    }
    assert!(read(d.path(), "screened/sweep.json").contains("\"screen\": true"));
    let csv = read(d.path(), "screened/sweep.csv");
    assert_eq!(csv.lines().count(), 3, "{csv}");

    sweep(
        d.path(),
        &s,
        "full",
        &[&grid[..], &["--points-range", "1..2"]].concat(),
    );
    sweep(
        d.path(),
        &s,
        "head",
        &[&grid[..], &["--screen", "--points-range", "0..1"]].concat(),
    );
    titan_sim()
        .arg("merge")
        .arg(d.path().join("head"))
        .arg(d.path().join("full"))
        .arg("--out")
        .arg(d.path().join("mixed"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("screening"));

    let nine = scenario(
        d.path(),
        &format!(
            "{SHORT}vehicle: {{model: multibody_9dof, joint: {{yaw_stiffness_n_m_rad: 17}}}}\n"
        ),
    );
    let out = d.path().join("never");
    titan_sim()
        .args(["sweep", &nine, "--quiet", "--runs", "2", "--screen"])
        .args(grid)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--screen").and(predicate::str::contains("vehicle")));
    assert!(!out.exists());
}

/// A sweep says per parameter whether it is the truth's alone or a design choice the GNC
/// shares; over a truth-only parameter each point's GNC keeps the nominal wind prior, which
/// the point's scenario.yaml states, and the point folders replay exactly with `rerun` and
/// `mc --resume`.
#[test]
fn a_sweep_over_the_truth_wind_keeps_the_gnc_prior_and_replays_exactly() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    titan_sim()
        .args(["sweep", &s, "--quiet", "--seed", "5", "--runs", "3"])
        .args(["--param", "environment.wind.profile.w300_m_s=30,60"])
        .args(["--param", "mission.initial.heading_deg=0,90"])
        .arg("--out")
        .arg(d.path().join("wind"))
        .assert()
        .success()
        .stdout(
            predicate::str::contains("environment.wind.profile.w300_m_s: truth-only").and(
                predicate::str::contains("mission.initial.heading_deg: design-shared"),
            ),
        );
    let info: serde_json::Value = serde_json::from_str(&read(d.path(), "wind/sweep.json")).unwrap();
    assert_eq!(
        info["knowledge"],
        serde_json::json!(["truth-only", "design-shared"])
    );
    let yaml = read(d.path(), "wind/points/p0003/scenario.yaml");
    // The truth's profile at 60 m/s, the GNC's prior the nominal 46.5 m/s, stated.
    assert!(yaml.contains("w300_m_s: 60"), "{yaml}");
    let prior = &yaml[yaml.find("wind_prior:").expect("a wind prior")..];
    assert!(
        prior.starts_with("wind_prior:\n    model: logistic\n    w300_m_s: 46.5"),
        "{yaml}"
    );
    let point = d.path().join("wind/points/p0003");
    titan_sim()
        .arg("rerun")
        .arg(&point)
        .args(["--run", "1"])
        .assert()
        .success()
        .stdout(predicate::str::contains("identical to run 1"));
    // Cut the campaign back to its first row and resume it: the same rows again.
    let runs = read(&point, "runs.csv");
    let first_two: String = runs.lines().take(2).map(|l| format!("{l}\n")).collect();
    std::fs::write(point.join("runs.csv"), first_two).unwrap();
    std::fs::remove_file(point.join("summary.json")).unwrap();
    titan_sim()
        .args(["mc", "--quiet", "--resume"])
        .arg(&point)
        .assert()
        .success();
    assert_eq!(read(&point, "runs.csv"), runs);
}
