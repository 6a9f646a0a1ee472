//! Closed-loop guided descents with the point-mass plant (see `common`).

mod common;

use common::{fly, logistic_wind};
use gnc::{GncConfig, GncEventKind, Phase};
use nalgebra::Vector3;

/// A gentle logistic-like wind for the short descent: 3 m/s eastward aloft fading to ~0.3 m/s
/// at the ground, plus 0.5 m/s toward the north.
fn short_wind(h: f64) -> Vector3<f64> {
    Vector3::new(0.5, 3.0 / (1.0 + ((2500.0 - h) / 1000.0).exp()), 0.0)
}

#[test]
fn short_descent_lands_within_50_m() {
    let o = fly(
        GncConfig::default(),
        1,
        -2000.0,
        -3000.0,
        5000.0,
        0.0,
        short_wind,
        5000.0,
    );
    eprintln!(
        "short: miss {:.1} m at {:.0} s, plans {}, events {:?}",
        o.miss_m,
        o.time_s,
        o.plans,
        o.events
            .iter()
            .filter(|e| matches!(e.kind, GncEventKind::PhaseChange { .. }))
            .collect::<Vec<_>>()
    );
    assert!(o.miss_m < 50.0, "miss {} m", o.miss_m);
}

#[test]
fn headline_40_km_descent_lands_within_50_m() {
    let o = fly(
        GncConfig::default(),
        2,
        -30_000.0,
        -30_000.0,
        40_000.0,
        0.0,
        logistic_wind,
        20_000.0,
    );
    eprintln!(
        "40 km: miss {:.1} m at {:.0} s, plans {}, events {:?}",
        o.miss_m,
        o.time_s,
        o.plans,
        o.events
            .iter()
            .filter(|e| matches!(e.kind, GncEventKind::PhaseChange { .. }))
            .collect::<Vec<_>>()
    );
    assert!(o.miss_m < 50.0, "miss {} m", o.miss_m);
    assert_eq!(o.final_phase, Phase::Flare);
}
