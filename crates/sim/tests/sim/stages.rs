//! Mission stages: drogue descent, parafoil deployment, guided flight to touchdown.

use titan_sim::{RunStatus, Scenario, fly};

const DROGUE: &str = "
environment:
  wind:
    perturbations:
      large_scale: {enabled: false}
      turbulence: {enabled: false}
mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 6000, airspeed_m_s: 9, heading_deg: 30}
  drogue: {enabled: true, mass_per_drag_area_kg_m2: 41.6, parafoil_deploy_altitude_m: 3000}
";

#[test]
fn drogue_stage_hands_over_to_the_parafoil_at_the_deployment_altitude() {
    let s = Scenario::from_yaml_str(DROGUE, "drogue", None).unwrap();
    let r = fly(&s, 1, 0, &mut ()).unwrap();
    assert_eq!(r.status, RunStatus::Landed, "{r:?}");
    let kinds: Vec<&str> = r.events.iter().map(|e| e.kind.as_str()).collect();
    assert_eq!(&kinds[..2], &["drogue", "deploy"]);
    assert_eq!(*kinds.last().unwrap(), "touchdown");
    assert!(
        (r.deploy_altitude_m - 3000.0).abs() < 1e-6,
        "{}",
        r.deploy_altitude_m
    );
    // Hand calculation of the drogue time: at terminal speed v(h) = sqrt(2 g (m/CdA) / rho(h))
    // with rho = 5.43 exp(-h / 19.5 km) and g ~ 1.352 m/s^2, the time from 6 to 3 km is
    // integral dh / v = (2 H / v0) (exp(-h1 / 2H) - exp(-h2 / 2H)),
    // v0 = sqrt(2 g 41.6 / 5.43) = 4.552 m/s.
    let (h_scale, v0) = (19_500.0_f64, (2.0 * 1.352 * 41.6 / 5.43_f64).sqrt());
    let expected = 2.0 * h_scale / v0
        * ((-3000.0 / (2.0 * h_scale)).exp() - (-6000.0 / (2.0 * h_scale)).exp());
    let t_deploy = r.events[1].time_s;
    assert!(
        (t_deploy / expected - 1.0).abs() < 0.02,
        "{t_deploy} vs {expected}"
    );
    // The drogue drifts with the wind (eastward logistic profile, ~0.8 m/s here).
    assert!(r.deploy_east_m > -1000.0, "{}", r.deploy_east_m);
    assert!(
        (r.deploy_north_m + 1500.0).abs() < 5.0,
        "{}",
        r.deploy_north_m
    );
}

#[test]
fn deployment_must_be_below_the_drogue_start() {
    let bad = DROGUE.replace(
        "parafoil_deploy_altitude_m: 3000",
        "parafoil_deploy_altitude_m: 7000",
    );
    let err = Scenario::from_yaml_str(&bad, "bad", None).unwrap_err();
    assert!(
        err.to_string()
            .contains("mission.drogue.parafoil_deploy_altitude_m"),
        "{err}"
    );
}

#[test]
fn embedded_full_descent_scenario_starts_at_140_km_with_a_drogue() {
    let s = Scenario::embedded("titan-full-descent").unwrap().unwrap();
    assert_eq!(s.mission.initial_altitude_m, 140_000.0);
    let d = s.mission.drogue.unwrap();
    assert_eq!(d.parafoil_deploy_altitude_m, 40_000.0);
    assert!(Scenario::embedded("no-such").is_none());
}

/// The drogue's step (`mission.drogue.step_s`) is a numerical setting, not physics: from the
/// mission's 145 km entry, 1 s steps (the screening form's) open the parafoil within 10 m of
/// where 0.2 s steps do, after tens of kilometres of drift. RK4's error in the speed's
/// relaxation to terminal (v_t / g, 5-40 s above 40 km) is O((h / tau)^4) per step.
#[test]
fn a_coarser_drogue_step_moves_the_deployment_by_metres() {
    use titan_sim::scenario::path;
    let fine = Scenario::embedded("titan-mission").unwrap().unwrap();
    let coarse = path::set(&fine, "mission.drogue.step_s", 1.0.into()).unwrap();
    for run in 0..3 {
        let (a, b) = (
            fly(&fine, 9001, run, &mut ()).unwrap(),
            fly(&coarse, 9001, run, &mut ()).unwrap(),
        );
        let shift = (a.deploy_north_m - b.deploy_north_m).hypot(a.deploy_east_m - b.deploy_east_m);
        let drift = (a.deploy_north_m - fine.mission.initial_position_ned_m.x)
            .hypot(a.deploy_east_m - fine.mission.initial_position_ned_m.y);
        assert!(shift < 10.0, "run {run}: {shift} m");
        assert!(drift > 10_000.0, "run {run}: drift {drift} m");
        // At 40 km to the linear interpolation of the crossing within a step (~1e-5 m).
        assert!(
            (b.deploy_altitude_m - 40_000.0).abs() < 1e-3,
            "{}",
            b.deploy_altitude_m
        );
    }
    let err = path::set(&fine, "mission.drogue.step_s", 5.0.into()).unwrap_err();
    assert!(err.to_string().contains("mission.drogue.step_s"), "{err}");
}
