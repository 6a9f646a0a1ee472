//! Campaigns of any size either run in bounded memory or are refused up front.

use predicates::prelude::*;
use serde_json::Value;

use crate::common::{num, scenario, titan_sim};

#[test]
fn a_campaign_too_large_to_summarise_is_refused_before_any_output() {
    let d = tempfile::tempdir().unwrap();
    for args in [
        &["--runs", "1000000000000"][..],
        &["--runs-range", "0..1000000000000"][..],
    ] {
        let out = d.path().join("o");
        titan_sim()
            .arg("mc")
            .args(args)
            .args(["--quiet", "--out"])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains("too many runs to hold in memory"))
            .stderr(predicate::str::contains("88 bytes per run, 88.0 TB"))
            .stderr(predicate::str::contains(args.join(" ")))
            .stderr(predicate::str::contains("backtrace").not());
        assert!(!out.exists(), "no output folder for a refused campaign");
    }
}

/// A 29 kg payload (200 kg nominal) with a 0.222 s step is unstable: its state leaves the
/// physical range within the first second (the 4.5 Hz GNC and step of the diverging campaign
/// in tests/cli/mc.rs).
const DIVERGING: &str = "mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}
gnc: {rate_hz: 4.5}
integration: {step_s: 0.2222222222}
vehicle:
  payload: {mass_kg: 29}
";

/// The time in a reason `... at t = 0.89 s`.
fn reason_time(reason: &str) -> &str {
    let (_, t) = reason.rsplit_once("at t = ").expect(reason);
    t.strip_suffix(" s").expect(reason)
}

#[test]
fn a_diverged_run_ends_when_its_reason_says() {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), DIVERGING);
    let out = titan_sim().args(["run", &s]).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("state became"))
        .expect(&text);
    let t = reason_time(line);
    assert!(
        text.contains(&format!("the run ended diverged after {t} s of flight")),
        "{text}"
    );

    let out = titan_sim().args(["run", &s, "--json"]).assert().success();
    let json: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(json["status"], "diverged");
    let reason = json["reason"].as_str().unwrap();
    assert_eq!(
        format!("{:.2}", num(&json, "flight_time_s")),
        reason_time(reason)
    );
    let diverged = json["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kind"] == "diverged")
        .unwrap();
    assert_eq!(num(diverged, "time_s"), num(&json, "flight_time_s"));
}

/// Runs `mc` on the scenario `text` and returns its error message, checking the refusal:
/// exit 2 and no campaign folder.
fn refusal(text: &str) -> String {
    let d = tempfile::tempdir().unwrap();
    let s = scenario(d.path(), text);
    let out = d.path().join("o");
    let assert = titan_sim()
        .args(["mc", &s, "--runs", "2", "--quiet", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    assert!(!out.exists(), "no output for a refused scenario");
    String::from_utf8(assert.get_output().stderr.clone()).unwrap()
}

#[test]
fn every_refused_field_names_its_file_and_line() {
    for (text, needle) in [
        // Checked by the GNC when it is built.
        ("gnc: {rate_hz: 1e9}\n", "s.yaml:1:16: `gnc.rate_hz`: "),
        (
            "gnc:\n  planner: {step_s: 1e9}\n",
            "s.yaml:2:21: `gnc.planner.step_s`: ",
        ),
        // Checked across the fields of a dispersion, and against the nominal wind.
        (
            "dispersions:\n  wind_meridional_m_s: {model: normal, mean: 0, sigma: 1, min: 0.5}\n",
            "s.yaml:2:24: `dispersions.wind_meridional_m_s`: the bounds [0.5, inf] exclude the mean 0",
        ),
        (
            "dispersions:\n  wind_meridional_m_s:\n    model: uniform\n    min: -2000\n    max: 0\n",
            "s.yaml:3:5: `dispersions.wind_meridional_m_s`: its offsets from -2000",
        ),
        // Checked across sections.
        (
            "integration: {step_s: 0.9}\n",
            "s.yaml:1:23: `integration.step_s`: 0.9 s spans more than two GNC periods",
        ),
        (
            "mission:\n  drogue: {enabled: true, parafoil_deploy_altitude_m: 5e5}\n",
            "s.yaml:2:55: `mission.drogue.parafoil_deploy_altitude_m`",
        ),
        (
            "mission:\n  initial: {north_m: 1e7}\n",
            "s.yaml:2:12: `mission.initial`: the deployment point is farther",
        ),
    ] {
        let e = refusal(text);
        assert!(e.contains(needle), "`{needle}` not in {e}");
    }
}

#[test]
fn every_scale_dispersion_has_an_upper_bound_with_its_reason() {
    for name in [
        "wind_speed_scale",
        "wind_z0_scale",
        "wind_length_scale",
        "turbulence_scale",
        "density_scale",
        "payload_mass_scale",
        "lift_scale",
        "drag_scale",
        "sensor_noise_scale",
        "drogue_drag_area_scale",
    ] {
        let e = refusal(&format!(
            "dispersions:\n  {name}: {{model: uniform, min: 0.5, max: 1e6}}\n"
        ));
        let col = name.len() + 5;
        for needle in [
            format!("s.yaml:2:{col}: `dispersions.{name}`: its largest factor is 1000000"),
            "beyond 10 (a dispersion scatters the value the file sets".to_owned(),
        ] {
            assert!(e.contains(&needle), "`{needle}` not in {e}");
        }
    }
}
