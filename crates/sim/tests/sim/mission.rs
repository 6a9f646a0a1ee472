//! The embedded mission-grade scenario `titan-mission`: it parses, disperses what a mission
//! study would, and its Huygens-like unguided baseline lands in an ellipse of the size the
//! studies quote (200-500 km long, 50-100 km wide at 99%: the paper's introduction).

use rayon::prelude::*;
use titan_sim::Scenario;
use titan_sim::campaign::draws::{DispersedInputs, apply, draw_inputs};
use titan_sim::campaign::stats::landing_stats;
use titan_sim::run::descent::baseline_landing;

fn mission() -> Scenario {
    Scenario::embedded("titan-mission")
        .expect("titan-mission is embedded")
        .expect("titan-mission parses")
}

#[test]
fn titan_mission_parses_starts_at_drogue_deployment_and_round_trips() {
    let s = mission();
    assert!((140_000.0..=150_000.0).contains(&s.mission.initial_altitude_m));
    let d = s.mission.drogue.expect("a drogue stage");
    assert_eq!(d.parafoil_deploy_altitude_m, 40_000.0);
    let again = Scenario::from_yaml_str(&s.to_yaml(), "shown", None).unwrap();
    assert_eq!(again.file, s.file);
    // The uncertainties of issue 22 section 3 that the dispersions can express today.
    let dispersed: Vec<&str> = s
        .dispersions
        .scalars()
        .into_iter()
        .filter_map(|(name, d)| d.map(|_| name))
        .collect();
    for name in [
        "wind_speed_scale",
        "wind_meridional_m_s",
        "density_scale",
        "drogue_drag_area_scale",
        "lift_scale",
        "drag_scale",
        "payload_mass_scale",
        "sensor_noise_scale",
    ] {
        assert!(dispersed.contains(&name), "{name} not dispersed");
    }
    assert!(s.perturbations.large_scale.is_some(), "large-scale offsets");
}

#[test]
fn drogue_drag_area_scale_divides_the_drogue_mass_per_drag_area_only() {
    let s = mission();
    let nominal = s.mission.drogue.unwrap().mass_per_drag_area_kg_m2;
    let inputs = DispersedInputs {
        values: vec![("drogue_drag_area_scale", 1.25)],
    };
    let flown = apply(&s, &inputs);
    let d = flown.mission.drogue.unwrap();
    assert!((d.mass_per_drag_area_kg_m2 - nominal / 1.25).abs() < 1e-12);
    assert_eq!(
        flown.mission.baseline_mass_per_drag_area_kg_m2,
        s.mission.baseline_mass_per_drag_area_kg_m2
    );
    // The campaign draws stay inside the file's +-10%.
    for run in 0..50 {
        let k = draw_inputs(&s.dispersions, 11, run)
            .get("drogue_drag_area_scale")
            .unwrap();
        assert!((0.9..=1.1).contains(&k), "{k}");
    }
}

/// The baselines of `titan-sim mc titan-mission --baseline --seed 11 --runs 200` (the same
/// draws and wind streams): a parachute descent is a point mass, cheap enough for 200 runs
/// in a debug build, and 200 runs fix the 99% axes to about 5% (1 / sqrt(2 x 200)).
#[test]
fn unguided_baseline_lands_in_a_200_to_500_km_by_50_to_100_km_99_percent_ellipse() {
    let s = mission();
    let points: Vec<(f64, f64)> = (0..200u64)
        .into_par_iter()
        .map(|run| {
            let flown = apply(&s, &draw_inputs(&s.dispersions, 11, run));
            let b = baseline_landing(&flown, 11, run)
                .unwrap_or_else(|| panic!("run {run}: the baseline did not land"));
            (b.north_m, b.east_m)
        })
        .collect();
    let stats = landing_stats(&points).unwrap();
    let e99 = stats.ellipses[3];
    let (major_km, minor_km) = (2.0 * e99.semi_major_m / 1e3, 2.0 * e99.semi_minor_m / 1e3);
    assert!(
        (200.0..=500.0).contains(&major_km),
        "99% major axis {major_km:.1} km"
    );
    assert!(
        (50.0..=100.0).contains(&minor_km),
        "99% minor axis {minor_km:.1} km"
    );
    // East-west, as the zonal wind makes it.
    assert!(
        (e99.azimuth_deg - 90.0).abs() < 15.0,
        "azimuth {:.1} deg",
        e99.azimuth_deg
    );
}
