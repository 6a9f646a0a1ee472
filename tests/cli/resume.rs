//! `titan-sim mc` survives interruption (issue 25): a campaign killed with SIGKILL at random
//! moments and resumed with `mc --resume` ends with the runs.csv and summary.json (timing
//! aside) of an uninterrupted one, byte for byte; Ctrl-C stops cleanly and says how to
//! resume; a resume that contradicts the campaign is refused.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common;
use common::{scenario, titan_sim};

/// The short descent of tests/cli/mc.rs, shortened to 1.2 km so that a campaign of a few
/// dozen runs takes seconds in the debug test profile.
const SHORT: &str = "name: short
mission:
  initial: {north_m: -700, east_m: -500, altitude_m: 1200, airspeed_m_s: 9, heading_deg: 30}
dispersions:
  deploy_position: {model: disk, radius_m: 300}
  wind_meridional_m_s: {model: normal, mean: 0, sigma: 0.5}
";

const RUNS: &str = "40";

fn mc_args(scen: &str, out: &Path) -> Vec<String> {
    vec![
        "mc".into(),
        scen.into(),
        "--runs".into(),
        RUNS.into(),
        "--seed".into(),
        "5".into(),
        "--threads".into(),
        "2".into(),
        "--quiet".into(),
        "--out".into(),
        out.display().to_string(),
    ]
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

/// summary.json without its machine-dependent timing, as text.
fn summary_without_timing(dir: &Path) -> String {
    let mut v: Value = serde_json::from_str(&read(dir, "summary.json")).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string_pretty(&v).unwrap()
}

/// The binary's path, for spawning a process this test can kill.
fn binary() -> std::path::PathBuf {
    titan_sim().get_program().into()
}

/// SplitMix64: the test's own seeded random numbers (reproducible kill moments).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Rows (not counting the header) in a runs.csv, complete or not.
fn rows_on_disk(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("runs.csv")).map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn a_campaign_killed_at_five_random_moments_resumes_to_identical_bytes() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let whole = d.path().join("whole");
    let t0 = Instant::now();
    titan_sim().args(mc_args(&s, &whole)).assert().success();
    let full_s = t0.elapsed().as_secs_f64();
    let expected_csv = read(&whole, "runs.csv");
    let expected_summary = summary_without_timing(&whole);
    let runs: usize = RUNS.parse().unwrap();
    assert_eq!(expected_csv.lines().count(), runs + 1);

    let mut rng = 0x25_u64;
    let mut partial_prefixes = Vec::new();
    for k in 0..5 {
        let out = d.path().join(format!("killed-{k}"));
        let mut child = Command::new(binary())
            .args(mc_args(&s, &out))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Once the folder is started (campaign.json written before the first run), a moment
        // uniform in the first 90% of an uninterrupted campaign's time.
        let frac = (splitmix(&mut rng) >> 11) as f64 / (1u64 << 53) as f64;
        let started = Instant::now();
        while !out.join("campaign.json").exists() && started.elapsed() < Duration::from_secs(30) {
            std::thread::sleep(Duration::from_millis(2));
        }
        std::thread::sleep(Duration::from_secs_f64(0.9 * frac * full_s));
        child.kill().unwrap(); // SIGKILL on Unix
        let status = child.wait().unwrap();
        let on_disk = rows_on_disk(&out);
        partial_prefixes.push((frac, status.success(), on_disk));
        titan_sim()
            .args(["mc", "--quiet", "--resume"])
            .arg(&out)
            .assert()
            .success();
        assert_eq!(
            read(&out, "runs.csv"),
            expected_csv,
            "kill {k} at {frac:.3}"
        );
        assert_eq!(summary_without_timing(&out), expected_summary, "kill {k}");
        let progress: Value = serde_json::from_str(&read(&out, "progress.json")).unwrap();
        assert_eq!(progress["complete"], true, "{progress}");
        assert_eq!(progress["next_run"], runs as u64, "{progress}");
    }
    // The kills are not all before the first row or after the last: the test resumed real
    // prefixes.
    assert!(
        partial_prefixes
            .iter()
            .any(|&(_, done, rows)| !done && rows > 0 && rows < runs),
        "no kill left a partial campaign: {partial_prefixes:?} (full run {full_s:.2} s)"
    );
}

#[test]
fn sigint_stops_cleanly_and_says_how_to_resume() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let out = d.path().join("c");
    let mut args = mc_args(&s, &out);
    args[3] = "400".into();
    let child = Command::new(binary())
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the first rows, then Ctrl-C.
    let start = Instant::now();
    while rows_on_disk(&out) < 2 && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: kill(2) on the child's own pid with SIGINT.
    let pid = i32::try_from(child.id()).unwrap();
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("stopped: runs 0.."), "{stderr}");
    assert!(
        stderr.contains(&format!("titan-sim mc --resume {}", out.display())),
        "{stderr}"
    );
    // What is on disk is a whole prefix: every line complete, runs 0..n in order, and no
    // summary of a campaign that did not finish.
    let csv = read(&out, "runs.csv");
    assert!(csv.ends_with('\n'));
    for (k, line) in csv.lines().skip(1).enumerate() {
        assert!(line.starts_with(&format!("{k},")), "{line}");
    }
    assert!(!out.join("summary.json").exists());
    let progress: Value = serde_json::from_str(&read(&out, "progress.json")).unwrap();
    assert_eq!(progress["complete"], false);
    assert_eq!(progress["next_run"], (csv.lines().count() - 1) as u64);
    // merge refuses the unfinished slice.
    titan_sim()
        .arg("merge")
        .arg(&out)
        .arg("--out")
        .arg(d.path().join("m"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("--resume"));
}

#[test]
fn a_resume_that_contradicts_the_campaign_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), SHORT);
    let out = d.path().join("c");
    let mut args = mc_args(&s, &out);
    args[3] = "3".into();
    titan_sim().args(&args).assert().success();
    let other = d.path().join("other.yaml");
    std::fs::write(&other, SHORT.replace("1200", "1300")).unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--seed", "6"], "seed 5, not --seed 6"),
        (&[other.to_str().unwrap()], "other.yaml"),
        (&["--runs", "4"], "--runs 4"),
        (&["--runs-range", "0..2"], "--runs-range 0..2"),
        (&["--baseline"], "--baseline"),
    ];
    for (extra, needle) in cases {
        titan_sim()
            .args(["mc", "--quiet", "--resume"])
            .arg(&out)
            .args(extra)
            .assert()
            .code(2)
            .stderr(predicates::str::contains(needle));
    }
    // The same scenario file and seed are accepted; a finished campaign resumes to itself.
    let before = read(&out, "runs.csv");
    titan_sim()
        .args(["mc", "--quiet", "--seed", "5", "--resume"])
        .arg(&out)
        .arg(&s)
        .assert()
        .success();
    assert_eq!(read(&out, "runs.csv"), before);
    titan_sim()
        .args(["mc", "--quiet", "--resume"])
        .arg(d.path().join("nothing-here"))
        .assert()
        .code(2)
        .stderr(predicates::str::contains("campaign.json"));
}
