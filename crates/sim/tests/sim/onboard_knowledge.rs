//! The knowledge boundary: a run's dispersed truth reaches the GNC only through its sensors,
//! and the default campaign's accuracy with that honest knowledge, on a held-out seed, through
//! the product's campaign loop.

use crate::gnc_support;

use gnc_support::{HELD_OUT_SEED, default_scenario, scenario};
use titan_sim::campaign::draws::{apply, draw_inputs};
use titan_sim::campaign::{ArgumentNames, Campaign};
use titan_sim::{Observer, Sample, fly};

/// A dispersion overlay that moves every truth quantity the GNC could be handed: the
/// aerodynamics, the mass, the density and the sensor hardware (noise and biases).
const EVERYTHING_DISPERSED: &str = "
dispersions:
  lift_scale: {model: uniform, min: 0.8, max: 1.2}
  drag_scale: {model: uniform, min: 0.8, max: 1.2}
  payload_mass_scale: {model: uniform, min: 0.9, max: 1.1}
  density_scale: {model: uniform, min: 0.9, max: 1.1}
  sensor_noise_scale: {model: uniform, min: 0.5, max: 2.0}
  altimeter_bias: {model: normal, mean: 0.0, sigma: 0.024}
  nav_fix_bias_m: {model: normal, mean: 0.0, sigma: 30.0}
";

#[test]
fn dispersed_runs_start_from_the_nominal_gnc() {
    let nominal = scenario(EVERYTHING_DISPERSED);
    for run in 0..40 {
        let inputs = draw_inputs(&nominal.dispersions, 7, run);
        let truth = apply(&nominal, &inputs);
        // The draws did change the truth...
        assert_ne!(truth.vehicle.aero, nominal.vehicle.aero, "run {run}");
        assert_ne!(truth.vehicle.payload, nominal.vehicle.payload, "run {run}");
        assert_ne!(truth.sensors, nominal.sensors, "run {run}");
        // ...and nothing of them reached the onboard configuration.
        assert_eq!(truth.gnc(), nominal.gnc(), "run {run}");
        // A dispersed scenario refuses an onboard edit.
        assert!(truth.clone().with_gnc(|g| g.rate_hz = 5.0).is_err());
    }
    // The GNC assumes the design's sensors without their biases (which it cannot know).
    let biased = scenario(
        "gnc: {sensors: {altimeter: {relative_bias: 0.024}, nav_fix: {bias_north_m: 50}}}",
    );
    assert_eq!(biased.sensors.altimeter.relative_bias, 0.024);
    assert_eq!(biased.gnc().sensors.altimeter.relative_bias, 0.0);
    assert_eq!(biased.gnc().sensors.nav_fix.bias_ned_m, [0.0; 3]);
}

/// The planning glide ratio the GNC flew at its first tick (before any calibration sample).
#[derive(Default)]
struct FirstPlanningGlide(Option<f64>);

impl Observer for FirstPlanningGlide {
    fn sample(&mut self, s: &Sample<'_>) {
        self.0.get_or_insert(s.telemetry.planning_glide_ratio);
    }
}

#[test]
fn the_runner_hands_the_gnc_the_nominal_planning_model() {
    // Lift 20% low and drag 20% high: the run's vehicle trims at L/D 1.10 against the
    // nominal 1.41, so a runner that trimmed the run's own vehicle would start the GNC 22% off
    // the nominal model.
    let nominal = scenario(
        "dispersions:\n  lift_scale: {model: fixed, value: 0.8}\n  drag_scale: {model: fixed, value: 1.2}\n",
    );
    let nominal_glide = nominal.gnc().vehicle.cl / nominal.gnc().vehicle.cd;
    let truth = apply(&nominal, &draw_inputs(&nominal.dispersions, 3, 0));
    let mut seen = FirstPlanningGlide::default();
    fly(&truth, 3, 0, &mut seen).expect("the run flies");
    let flown = seen.0.expect("at least one GNC tick");
    // Equal up to the rounding of the calibration's (ratio, force coefficient) form.
    assert!(
        (flown / nominal_glide - 1.0).abs() < 1e-12,
        "the GNC's first planning glide ratio {flown} against the nominal {nominal_glide}"
    );
    // The truth glides visibly worse: the test above would see a leak.
    let true_glide = titan_sim::trim::trim_report(&truth, 40_000.0, 0.0, 0.0)
        .expect("the run's vehicle trims")
        .glide_ratio;
    assert!(
        true_glide < 0.85 * nominal_glide,
        "{true_glide} against {nominal_glide}"
    );
}

/// Campaign seed of the default campaign's accuracy test and of the README's headline
/// numbers: never used for tuning (the guidance was tuned on campaign seed 1 and on run 0 of
/// seeds 1..=20; [`HELD_OUT_SEED`] is the other tests' held-out seed).
const ACCURACY_SEED: u64 = 20_261_220;

#[test]
fn the_default_campaign_lands_within_its_floors_on_a_held_out_seed() {
    // The default scenario disperses lift and drag +-10% and the payload mass +-5%; the GNC
    // knows the nominal design only. Floors: CEP50 <= 30 m, R90 <= 150 m, >= 97% landed
    // (issue floors on 400 runs; 200 here to keep the debug-build suite short).
    let nominal = default_scenario();
    let names = ArgumentNames {
        runs: "runs",
        run_range: "run_range",
        threads: "threads",
    };
    let campaign =
        Campaign::new(&nominal, 200, None, ACCURACY_SEED, false, None, names).expect("options");
    let out = campaign.run(&|| {}).expect("campaign");
    let s = &out.summary;
    let landed = s.status_counts.landed as f64 / s.runs as f64;
    let cep50 = s.cep50_target_m.expect("landings");
    let r90 = s.landing.as_ref().expect("landings").r90_m;
    eprintln!(
        "held-out default campaign: landed {:.1}%, CEP50 {cep50:.1} m, R90 {r90:.1} m, p99 {:.1} m",
        100.0 * landed,
        s.p99_miss_m.unwrap_or(f64::NAN)
    );
    assert!(landed >= 0.97, "landed {landed}");
    assert!(cep50 <= 30.0, "CEP50 {cep50} m");
    assert!(r90 <= 150.0, "R90 {r90} m");
    assert_ne!(ACCURACY_SEED, HELD_OUT_SEED);
}

#[test]
fn the_onboard_models_come_from_the_gnc_section() {
    let s = scenario(
        "gnc:
  density_model: {rho0_kg_m3: 6.0, scale_height_m: 20000}
  planning_vehicle: {model: coefficients, cl: 0.6, cd: 0.45}
  wind_prior: {model: none}
",
    );
    let g = s.gnc();
    assert_eq!((g.vehicle.cl, g.vehicle.cd), (0.6, 0.45));
    assert_eq!(g.guidance.wind_prior, gnc::WindPrior::Constant);
    match &g.density.model {
        gnc::DensityModel::Exponential(e) => {
            assert_eq!((e.rho0_kg_m3, e.scale_height_m), (6.0, 20_000.0))
        }
        other => panic!("{other:?}"),
    }
    // The default: the nominal profile as the prior, the corrected eq. 2 on board.
    let d = default_scenario();
    assert!(matches!(
        d.gnc().guidance.wind_prior,
        gnc::WindPrior::Logistic { .. }
    ));
    assert_eq!(d.gnc().density, gnc::GncConfig::default().density);
}
