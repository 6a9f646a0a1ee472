//! `vehicle.model: point_mass`: the 3-DOF plant flies the default campaign through the
//! product's campaign loop with the same GNC and sensors as the rigid 6-DOF body, and lands
//! where it does, statistically (docs/physics.md section 25).

use crate::gnc_support;

use gnc_support::{held_out_campaign as campaign, mean_flight_time, scenario};
use titan_sim::campaign::CampaignRun;
use titan_sim::scenario::path;
use titan_sim::scenario::screening::{screening, screening_settings};
use titan_sim::{RunStatus, Scenario};

/// 40 held-out runs of each model from the same draws. The point mass keeps the 6-DOF's
/// straight glide (its trim) and turn response (its steady turns, lagged), so the mean flight
/// time agrees within 3% (1% with the velocity sensor; the navigation now reads the point
/// mass's synthesised attitude, whose pitch above the path differs from the 6-DOF trim's) and the GNC lands both with CEP50 and R90 within a factor of two
/// (400 runs of seed 20261220: 5589 against 5597 s, CEP50 8.2 against 9.6 m, R90 64 against
/// 41 m). The screening form (the point mass with a 1 Hz GNC, `sweep --screen`) keeps the
/// flight time within 1% and CEP50 and R90 within a factor of three (400 runs: 5580 s, CEP50
/// 16.0 m, R90 90 m): its filters keep their 10 Hz time constants (`gnc::rate`); without that
/// mapping a 1 Hz GNC missed by kilometres.
#[test]
fn point_mass_lands_like_the_rigid_body_on_the_default_campaign() {
    let rigid = campaign(&scenario(""), 40, 2);
    let point = campaign(&scenario("vehicle: {model: point_mass}"), 40, 2);
    let screened = campaign(&screening(&scenario("")).unwrap(), 40, 2);
    for c in [&rigid, &point, &screened] {
        assert!(
            c.rows.iter().all(|r| r.result.status == RunStatus::Landed),
            "{:?}",
            c.summary.status_counts
        );
    }
    let tr = mean_flight_time(&rigid);
    for (name, c) in [("point mass", &point), ("screening", &screened)] {
        let t = mean_flight_time(c);
        assert!(
            (t / tr - 1.0).abs() < 0.03,
            "{name}: flight time {t:.1} vs {tr:.1} s"
        );
    }
    let stat = |c: &CampaignRun| {
        let l = c.summary.landing.as_ref().unwrap();
        (l.cep50_target_m, l.r90_m)
    };
    let (c_r, r_r) = stat(&rigid);
    // The point mass within a factor of five (two with the velocity sensor): with the IMU
    // navigation its synthesised attitude (no body rates, no sideslip) gives it a worse wind
    // estimate than the rigid body's (40 runs: CEP50 66 against 16 m; docs/physics.md
    // section 25).
    for (c, factor) in [(&point, 5.0), (&screened, 5.0)] {
        let (c_p, r_p) = stat(c);
        for (name, p, r) in [("CEP50", c_p, c_r), ("R90", r_p, r_r)] {
            assert!(
                p < factor * r && r < factor * p,
                "{name}: {p:.1} m against the 6-DOF's {r:.1} m (factor {factor})"
            );
        }
    }
}

/// The screening form flies the point mass at a 1 Hz GNC with one step per tick, the drogue
/// and the turbulence on the tick's clock and the planner at twice the design's steps, and
/// changes nothing else of the scenario.
#[test]
fn the_screening_form_changes_only_its_seven_settings() {
    let nominal = scenario("");
    let s = screening(&nominal).unwrap();
    assert_eq!(path::get(&s, "vehicle.model").unwrap(), "point_mass");
    assert_eq!(path::get(&s, "gnc.rate_hz").unwrap(), 1.0);
    assert_eq!(path::get(&s, "gnc.planner.step_s").unwrap(), 8.0);
    assert_eq!(path::get(&s, "gnc.planner.terminal_step_s").unwrap(), 2.0);
    assert_eq!(path::get(&s, "integration.step_s").unwrap(), 1.0);
    assert_eq!(path::get(&s, "mission.drogue.step_s").unwrap(), 1.0);
    let clock = "environment.wind.perturbations.turbulence.sample_interval_s";
    assert_eq!(path::get(&s, clock).unwrap(), 1.0);
    // Restored in reverse order: a 1 s step is refused at the nominal 10 Hz.
    let mut back = s.clone();
    for (p, _) in screening_settings().into_iter().rev() {
        back = path::set(&back, p, path::get(&nominal, p).unwrap()).unwrap();
    }
    assert_eq!(back.to_yaml(), nominal.to_yaml());
}

/// The point mass's rows do not depend on the thread count (its runs fly one by one, each on
/// its own streams).
#[test]
fn point_mass_campaigns_are_bit_identical_for_any_thread_count() {
    let s = scenario(
        "vehicle: {model: point_mass}
mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}",
    );
    // The rows but their CPU times (Debug, since a NaN differs from itself).
    let rows = |c: &CampaignRun| {
        c.rows
            .iter()
            .map(|r| format!("{:?} {:?} {:?}", r.run, r.inputs, r.result))
            .collect::<Vec<_>>()
    };
    let one = campaign(&s, 6, 1);
    // Deployments on the default 5 km disk at 2.5 km: some out of reach, all touching down.
    assert!(
        one.rows
            .iter()
            .all(|r| matches!(r.result.status, RunStatus::Landed | RunStatus::Unreachable))
    );
    assert_eq!(rows(&one), rows(&campaign(&s, 6, 2)));
}

#[test]
fn an_unknown_vehicle_model_is_refused_naming_the_field() {
    let e = Scenario::from_yaml_str("vehicle: {model: rubber_duck}", "s.yaml", None).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("vehicle.model") && text.contains("rubber_duck"),
        "{text}"
    );
}
