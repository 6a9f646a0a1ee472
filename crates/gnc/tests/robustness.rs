//! The headline descent when the GNC's assumptions are wrong: a planning model whose lift
//! coefficient is 5% off (the in-flight glide calibration must absorb it), and no wind-profile
//! prior at all (the planner assumes the current wind estimate at every altitude).

mod common;

use common::{fly, logistic_wind};
use gnc::{GncConfig, WindPrior};

fn misses(cfg: &GncConfig) -> Vec<f64> {
    let mut m: Vec<f64> = (20..23u64)
        .map(|seed| {
            fly(
                cfg.clone(),
                seed,
                -30_000.0,
                -30_000.0,
                40_000.0,
                seed as f64,
                logistic_wind,
                20_000.0,
            )
            .miss_m
        })
        .collect();
    m.sort_by(f64::total_cmp);
    m
}

#[test]
fn planning_lift_coefficient_5_percent_high_still_lands_within_50_m() {
    // With C_L 5% high the uncalibrated planner over-predicts the glide by 5%: over the last
    // ~1.5 km of S-turns that alone is tens of metres short. Achieved with calibration: < 25 m.
    let mut cfg = GncConfig::default();
    cfg.vehicle.cl *= 1.05;
    let m = misses(&cfg);
    eprintln!("C_L +5%: {m:?}");
    assert!(m.iter().all(|&x| x < 50.0), "{m:?}");
}

#[test]
fn constant_wind_prior_still_lands_within_50_m() {
    // The first plans see 17.7 m/s at every altitude and find the target unreachable; the
    // replans recover as the estimate follows the real profile down. Achieved: < 30 m.
    let mut cfg = GncConfig::default();
    cfg.guidance.wind_prior = WindPrior::Constant;
    let m = misses(&cfg);
    eprintln!("constant prior: {m:?}");
    assert!(m.iter().all(|&x| x < 50.0), "{m:?}");
}
