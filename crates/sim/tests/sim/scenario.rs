//! Scenario loading: defaults, round trips, tables from files.

use std::io::Write;

use titan_env::{Atmosphere, TabulatedAtmosphere};
use titan_sim::scenario::{DEFAULT_SCENARIO_YAML, parse_yaml, to_yaml};
use titan_sim::{Scenario, ScenarioError, ScenarioFile};

#[test]
fn empty_file_is_the_embedded_default() {
    let embedded = parse_yaml(DEFAULT_SCENARIO_YAML, "default").unwrap();
    assert_eq!(embedded, ScenarioFile::default());
    assert_eq!(parse_yaml("", "empty").unwrap(), ScenarioFile::default());
    assert_eq!(
        parse_yaml("# nothing\n", "c").unwrap(),
        ScenarioFile::default()
    );
}

#[test]
fn resolved_yaml_round_trips() {
    let s = Scenario::default_scenario().unwrap();
    let text = s.to_yaml();
    let back = parse_yaml(&text, "shown").unwrap();
    assert_eq!(back, s.file);
    assert_eq!(to_yaml(&back), text);
}

#[test]
fn gusts_round_trip() {
    let yaml = "environment:\n  wind:\n    perturbations:\n      gusts:\n        - start_time_s: 10\n          duration_s: 4\n          amplitude_ned_m_s: [0, 3, 0]\n";
    let s = Scenario::from_yaml_str(yaml, "g", None).unwrap();
    assert_eq!(s.perturbations.gusts.len(), 1);
    assert_eq!(s.perturbations.gusts[0].amplitude_ned_m_s, [0.0, 3.0, 0.0]);
    let back = parse_yaml(&s.to_yaml(), "again").unwrap();
    assert_eq!(back, s.file);
}

#[test]
fn deployment_point_has_the_requested_spherical_altitude() {
    let s = Scenario::default_scenario().unwrap();
    let p = s.mission.initial_position_ned_m;
    assert_eq!((p.x, p.y), (-30_000.0, -30_000.0));
    // Hand check: the NED depth is below -40 km by the curvature drop d^2 / 2R ~ 350 m.
    assert!((titan_env::frame::altitude_m(&p) - 40_000.0).abs() < 1e-6);
    assert!(
        p.z > -40_000.0 + 300.0 && p.z < -40_000.0 + 400.0,
        "{}",
        p.z
    );
}

#[test]
fn csv_atmosphere_matches_the_built_in_table() {
    let builtin = TabulatedAtmosphere::huygens();
    let dir = tempfile::tempdir().unwrap();
    let csv_path = dir.path().join("huygens.csv");
    let mut f = std::fs::File::create(&csv_path).unwrap();
    writeln!(f, "altitude_m,density_kg_m3,temperature_k,pressure_pa").unwrap();
    for r in builtin.rows() {
        // `{}` prints the shortest representation that reads back to the same f64.
        writeln!(
            f,
            "{},{},{},{}",
            r.altitude_m,
            r.density_kg_m3,
            r.temperature_k.unwrap(),
            r.pressure_pa.unwrap()
        )
        .unwrap();
    }
    drop(f);
    let scen_path = dir.path().join("s.yaml");
    std::fs::write(
        &scen_path,
        "environment:\n  atmosphere:\n    model: table\n    file: huygens.csv\n",
    )
    .unwrap();
    let s = Scenario::from_path(&scen_path).unwrap();
    for i in 0..=300 {
        let alt = -5_000.0 + 500.0 * f64::from(i);
        let a = s.environment.atmosphere.density_kg_m3(alt);
        assert_eq!(a, builtin.density_kg_m3(alt), "density at {alt}");
        assert_eq!(
            s.environment.atmosphere.temperature_k(alt),
            builtin.temperature_k(alt)
        );
    }
}

#[test]
fn csv_with_missing_column_is_rejected_with_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("w.csv"),
        "altitude_m,east_m_s\n0,1\n1000,2\n",
    )
    .unwrap();
    let scen = dir.path().join("s.yaml");
    std::fs::write(
        &scen,
        "environment:\n  wind:\n    profile:\n      model: table\n      file: w.csv\n",
    )
    .unwrap();
    let err = Scenario::from_path(&scen).unwrap_err();
    let ScenarioError::Table { line, field, .. } = &err else {
        panic!("expected a table error, got {err}");
    };
    assert_eq!(
        (*line, field.as_str()),
        (1, "environment.wind.profile.file")
    );
    assert!(err.to_string().contains("north_m_s"), "{err}");
}

#[test]
fn parse_error_names_field_line_and_column() {
    let err = parse_yaml("integration:\n  step_s: -0.1\n", "x.yaml").unwrap_err();
    let ScenarioError::Parse {
        field,
        line,
        column,
        ..
    } = &err
    else {
        panic!("{err}");
    };
    assert_eq!(
        (field.as_str(), *line, *column),
        ("integration.step_s", 2, 11)
    );
}

#[test]
fn planner_steps_are_read_and_out_of_range_ones_refused_by_name() {
    let s = Scenario::from_yaml_str(
        "gnc:\n  planner: {step_s: 8, terminal_step_s: 2}\n",
        "x",
        None,
    )
    .unwrap();
    let guidance = &s.gnc().guidance;
    assert_eq!(
        (guidance.plan_step_s, guidance.terminal_plan_step_s),
        (8.0, 2.0)
    );
    for (yaml, field) in [
        ("step_s: 30", "gnc.planner.step_s"),
        ("terminal_step_s: 0.001", "gnc.planner.terminal_step_s"),
    ] {
        let text = format!("gnc:\n  planner: {{{yaml}}}\n");
        let err = Scenario::from_yaml_str(&text, "x", None).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
}

#[test]
fn too_coarse_step_is_rejected() {
    let err = Scenario::from_yaml_str("integration:\n  step_s: 5\n", "x", None).unwrap_err();
    assert!(err.to_string().contains("integration.step_s"), "{err}");
    // A step may hold one GNC tick at its midpoint, not more: 0.3 s at 10 Hz is refused, and
    // 0.4 s is fine at 5 Hz.
    let err = Scenario::from_yaml_str("integration:\n  step_s: 0.3\n", "x", None).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("integration.step_s") && msg.contains("two GNC periods"),
        "{msg}"
    );
    let slow = "gnc:\n  rate_hz: 5.0\nintegration:\n  step_s: 0.4\n";
    assert!(Scenario::from_yaml_str(slow, "x", None).is_ok());
}

#[test]
fn step_plan_spans_two_ticks_or_divides_one() {
    use titan_sim::run::StepPlan;
    let across = StepPlan::new(0.1, 0.2);
    assert!(across.across_tick && across.substeps == 1 && across.step_s == 0.2);
    let one = StepPlan::new(0.1, 0.1);
    assert!(!one.across_tick && one.substeps == 1 && one.step_s == 0.1);
    // Between one and two periods: one step per period.
    assert_eq!(StepPlan::new(0.1, 0.15).step_s, 0.1);
    // Below a period: the largest whole fraction not above the request (a third of the
    // period, up to rounding, stays three steps).
    let third = StepPlan::new(0.1, 0.1 / 3.0);
    assert_eq!((third.substeps, third.across_tick), (3, false));
    assert_eq!(StepPlan::new(0.1, 0.04).substeps, 3);
}

/// A run's dispersed scenario keeps the nominal file and says so; the dotted-path readers,
/// which read the file, refuse it instead of describing what did not fly.
#[test]
fn a_dispersed_scenario_is_marked_and_has_no_file_form() {
    use titan_sim::campaign::draws::{apply, draw_inputs};
    use titan_sim::scenario::path;
    let nominal = Scenario::default_scenario().unwrap();
    assert!(!nominal.dispersed);
    let flown = apply(&nominal, &draw_inputs(&nominal.dispersions, 1, 0));
    assert!(flown.dispersed);
    assert_eq!(flown.file, nominal.file);
    assert!(path::get(&nominal, "vehicle.payload.mass_kg").is_ok());
    let e = path::get(&flown, "vehicle.payload.mass_kg").unwrap_err();
    assert!(e.to_string().contains("dispersed"), "{e}");
    assert!(path::set(&flown, "vehicle.payload.mass_kg", serde_json::json!(150.0)).is_err());
}

/// Settings applied together equal the same settings applied one after another, and a bad
/// setting among them is refused by its name: `set_all` validates once, at the end, what
/// `set` validates each time.
#[test]
fn settings_applied_together_equal_settings_applied_in_turn() {
    use serde_json::json;
    use titan_sim::scenario::path;
    let nominal = Scenario::default_scenario().unwrap();
    let settings = [
        ("vehicle.model", json!("point_mass")),
        ("vehicle.payload.mass_kg", json!(180.0)),
        ("gnc.rate_hz", json!(2.0)),
    ];
    let in_turn = settings
        .iter()
        .try_fold(nominal.clone(), |s, (p, v)| path::set(&s, p, v.clone()))
        .unwrap();
    let together = path::set_all(&nominal, settings.iter().map(|(p, v)| (*p, v.clone()))).unwrap();
    assert_eq!(together.file, in_turn.file);
    assert_eq!(together.point_mass, in_turn.point_mass);
    assert_eq!(
        path::get(&together, "vehicle.payload.mass_kg").unwrap(),
        180.0
    );
    assert_ne!(together.file, nominal.file);

    let e = path::set_all(
        &nominal,
        [
            ("gnc.rate_hz", json!(2.0)),
            ("vehicle.payload.mass_kgg", json!(1.0)),
        ],
    )
    .unwrap_err();
    assert!(e.to_string().contains("vehicle.payload.mass_kgg"), "{e}");
    let e = path::set_all(&nominal, [("vehicle.payload.mass_kg", json!(-1.0))]).unwrap_err();
    assert!(e.to_string().contains("vehicle.payload.mass_kg"), "{e}");
}
