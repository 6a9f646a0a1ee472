//! Exploration runs (ignored by default): prints misses over seeds and variations.
mod common;
use common::{fly, logistic_wind};
use gnc::{GncConfig, WindPrior};

#[test]
#[ignore]
fn explore() {
    let mut cfgs: Vec<(&str, GncConfig)> = vec![("default", GncConfig::default())];
    let mut c = GncConfig::default();
    c.guidance.wind_prior = WindPrior::Constant;
    cfgs.push(("const-prior", c));
    let mut c = GncConfig::default();
    c.vehicle.cl *= 1.05;
    cfgs.push(("cl+5%", c));
    let mut c = GncConfig::default();
    c.vehicle.cd *= 1.05;
    cfgs.push(("cd+5%", c));
    let mut c = GncConfig::default();
    c.sensors.nav_fix.outage_probability = 0.5;
    c.sensors.nav_fix.outage_altitude_band_m = Some((2000.0, 8000.0));
    cfgs.push(("outage", c));
    for (name, cfg) in cfgs {
        let mut misses = vec![];
        for seed in 0..6u64 {
            let hd = seed as f64 * 1.1;
            let o = fly(
                cfg.clone(),
                seed,
                -30_000.0,
                -30_000.0,
                40_000.0,
                hd,
                logistic_wind,
                20_000.0,
            );
            misses.push(o.miss_m);
        }
        misses.sort_by(|a, b| a.partial_cmp(b).unwrap());
        eprintln!(
            "{name}: {:?}",
            misses
                .iter()
                .map(|m| (m * 10.0).round() / 10.0)
                .collect::<Vec<_>>()
        );
    }
}

#[test]
#[ignore]
fn explore_one() {
    for enabled in [false, true] {
        let mut c = GncConfig::default();
        c.guidance.wind_prior = WindPrior::Constant;
        c.calibration.enabled = enabled;
        let o = fly(
            c,
            1,
            -30_000.0,
            -30_000.0,
            40_000.0,
            1.1,
            logistic_wind,
            20_000.0,
        );
        eprintln!(
            "calib {enabled}: miss {:.1} landing {:?} plans {}",
            o.miss_m, o.landing, o.plans
        );
        for e in &o.events {
            if !matches!(e.kind, gnc::GncEventKind::Replan { .. }) {
                eprintln!("   {:.1} {:?}", e.time_s, e.kind);
            }
        }
    }
}
