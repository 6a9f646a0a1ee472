//! Closed-loop guided descents with the point-mass plant (see `common`): the GNC sees the truth
//! only through its noisy sensors, the true atmosphere is the Huygens table while the GNC's
//! onboard model is the corrected exponential (up to ~10% apart).

mod common;

use common::{fly, logistic_wind};
use gnc::{
    ControllerConfig, GncConfig, GncEventKind, GncMode, HeadingController, NavFixConfig, Phase,
    SensorConfig,
};
use nalgebra::Vector3;
use parafoil_dyn::point_mass::{PointMassParams, PointMassState, rk4_step};
use titan_env::EnvSample;

/// A gentle logistic-like wind for the short descent: 3 m/s eastward aloft fading to ~0.2 m/s
/// at the ground, plus 0.5 m/s toward the north.
fn short_wind(h: f64) -> Vector3<f64> {
    Vector3::new(0.5, 3.0 / (1.0 + ((2500.0 - h) / 1000.0).exp()), 0.0)
}

fn phase_changes(o: &common::Outcome) -> Vec<(f64, Phase, Phase)> {
    o.events
        .iter()
        .filter_map(|e| match e.kind {
            GncEventKind::PhaseChange { from, to } => Some((e.time_s, from, to)),
            _ => None,
        })
        .collect()
}

#[test]
fn short_descent_lands_within_50_m() {
    // Achieved: ~3 m (seed 1). Requirement from the brief: < 50 m.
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
        "short: miss {:.1} m at {:.0} s, plans {}, phases {:?}",
        o.miss_m,
        o.time_s,
        o.plans,
        phase_changes(&o)
    );
    assert!(o.miss_m < 50.0, "miss {} m", o.miss_m);
    assert_eq!(o.final_phase, Phase::Flare);
    assert!(!o.unreachable);
}

#[test]
fn headline_40_km_descent_lands_within_50_m() {
    // 40 km, 30 km west and 30 km south of the target, W = 46.5 / (1 + exp((45200 - h) / 10700))
    // m/s eastward. Achieved ~1-7 m over the seeds tried; requirement < 50 m.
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
    let phases = phase_changes(&o);
    eprintln!(
        "40 km: miss {:.1} m at {:.0} s, plans {}, phases {:?}",
        o.miss_m, o.time_s, o.plans, phases
    );
    assert!(o.miss_m < 50.0, "miss {} m", o.miss_m);
    assert_eq!(o.final_phase, Phase::Flare);
    // Tens of km of excess glide from 40 km: the planner loiters, then S-turns in.
    let order: Vec<Phase> = phases.iter().map(|p| p.2).collect();
    assert_eq!(
        order,
        vec![
            Phase::EnergyManagement,
            Phase::TerminalApproach,
            Phase::Flare
        ]
    );
    assert!(
        phases.windows(2).all(|w| w[0].0 < w[1].0),
        "events in time order"
    );
    // Estimates against truth along the way (sampled every 10 s): the wind estimate within
    // 0.5 m/s (windowed mean lagging a turning vehicle in shear); the density within 18% of the
    // Huygens truth: the onboard exponential model alone is 10.6% low at 20 km (5.43 exp(-1.024)
    // = 1.950 against 2.181 kg/m^3), plus 3 sigma of the filtered altimeter noise there
    // (0.05 * 20 / 19.53 / 3 = 1.7% each).
    let worst_wind = o.wind_errors.iter().cloned().fold(0.0, f64::max);
    let worst_rho = o.density_errors.iter().map(|e| e.abs()).fold(0.0, f64::max);
    eprintln!("worst wind error {worst_wind:.3} m/s, worst density error {worst_rho:.3}");
    assert!(worst_wind < 0.5, "{worst_wind}");
    assert!(worst_rho < 0.18, "{worst_rho}");
    // The plant's bank stays below full deflection's 0.6 rad.
    assert!(o.max_bank_rad <= 0.6 + 1e-12);
}

#[test]
fn headline_descent_median_miss_over_seeds() {
    // Five noise seeds with different initial headings: median (and every run) within 50 m.
    let mut misses: Vec<f64> = (10..15u64)
        .map(|seed| {
            fly(
                GncConfig::default(),
                seed,
                -30_000.0,
                -30_000.0,
                40_000.0,
                seed as f64 * 1.3,
                logistic_wind,
                20_000.0,
            )
            .miss_m
        })
        .collect();
    misses.sort_by(f64::total_cmp);
    eprintln!("misses over seeds: {misses:?}");
    assert!(misses[2] < 50.0, "median {}", misses[2]);
    assert!(misses[4] < 50.0, "worst {}", misses[4]);
}

#[test]
fn target_150_km_away_is_reported_unreachable_and_the_run_ends() {
    let o = fly(
        GncConfig::default(),
        3,
        -150_000.0,
        0.0,
        40_000.0,
        0.5,
        logistic_wind,
        20_000.0,
    );
    eprintln!(
        "far: landing {:?}, miss {:.0} m at {:.0} s",
        o.landing, o.miss_m, o.time_s
    );
    let first = o
        .events
        .iter()
        .find(|e| matches!(e.kind, GncEventKind::Unreachable { .. }))
        .expect("an Unreachable event");
    assert_eq!(first.time_s, 0.0, "detected by the first plan");
    assert!(o.unreachable);
    assert_eq!(
        o.final_phase,
        Phase::Flare,
        "flares short of the target all the same"
    );
    // The run ends on the ground in the normal descent time (~6000 s from 40 km), having
    // flown toward the target: still-air glide ~54 km plus ~20 km of eastward drift.
    assert!(o.time_s < 10_000.0);
    assert!(o.landing.0 > -110_000.0, "{:?}", o.landing);
}

#[test]
fn same_seed_gives_bit_identical_runs() {
    let a = fly(
        GncConfig::default(),
        4,
        -2000.0,
        -3000.0,
        5000.0,
        0.0,
        short_wind,
        5000.0,
    );
    let b = fly(
        GncConfig::default(),
        4,
        -2000.0,
        -3000.0,
        5000.0,
        0.0,
        short_wind,
        5000.0,
    );
    assert_eq!(a.landing.0.to_bits(), b.landing.0.to_bits());
    assert_eq!(a.landing.1.to_bits(), b.landing.1.to_bits());
    assert_eq!(a.delta_a_sum.to_bits(), b.delta_a_sum.to_bits());
    assert_eq!(a.events, b.events);
    let c = fly(
        GncConfig::default(),
        5,
        -2000.0,
        -3000.0,
        5000.0,
        0.0,
        short_wind,
        5000.0,
    );
    assert_ne!(
        a.delta_a_sum.to_bits(),
        c.delta_a_sum.to_bits(),
        "another seed, other noise"
    );
}

#[test]
fn trn_outage_does_not_break_guidance() {
    // No fixes between 500 m and 4 km, and 30% of the others lost.
    let cfg = GncConfig {
        sensors: SensorConfig {
            nav_fix: NavFixConfig {
                outage_altitude_band_m: Some((500.0, 4000.0)),
                outage_probability: 0.3,
                ..NavFixConfig::default()
            },
            ..SensorConfig::default()
        },
        ..GncConfig::default()
    };
    let o = fly(cfg, 6, -2000.0, -3000.0, 5000.0, 0.0, short_wind, 5000.0);
    eprintln!("outage: miss {:.1} m", o.miss_m);
    let outages: Vec<bool> = o
        .events
        .iter()
        .filter_map(|e| match e.kind {
            GncEventKind::NavFixOutage { active } => Some(active),
            _ => None,
        })
        .collect();
    assert!(
        outages.contains(&true) && outages.contains(&false),
        "{outages:?}"
    );
    assert_eq!(o.final_phase, Phase::Flare);
    assert!(o.miss_m < 50.0, "coasting on velocity: {} m", o.miss_m);
}

#[test]
fn gnc_off_holds_fixed_controls() {
    let cfg = GncConfig {
        mode: GncMode::Off {
            delta_a: 0.25,
            delta_s: 0.1,
        },
        ..GncConfig::default()
    };
    let o = fly(cfg, 7, 0.0, 0.0, 1000.0, 0.0, |_| Vector3::zeros(), 2000.0);
    assert_eq!(o.final_phase, Phase::Unguided);
    assert!(
        o.events
            .iter()
            .all(|e| !matches!(e.kind, GncEventKind::Replan { .. }))
    );
    // delta_a summed over the ticks of the flight: 0.25 per 0.1 s tick.
    let ticks = (o.time_s / 0.1).ceil();
    assert!(
        (o.delta_a_sum - 0.25 * ticks).abs() <= 0.25 + 1e-9,
        "{} vs {}",
        o.delta_a_sum,
        ticks
    );
    // A steady right turn at 0.25 V / 47 m ~ 0.04 rad/s: circling, it lands near where it
    // started (radius ~ V / 0.04 ~ 150 m at these densities).
    assert!(o.miss_m < 700.0, "{}", o.miss_m);
}

#[test]
fn controller_turns_toward_a_waypoint_on_either_side() {
    // Point-mass plant heading north at 1 km; the waypoint lies 60 deg to the right (or left).
    // The controller's delta_a drives the harness' turn plant (6-DOF-like heading-rate response);
    // the heading must turn the right way at once and settle within 5 deg of the bearing inside
    // 60 s (a 60 deg turn at the ~2.9 deg/s the scheduled authority allows takes ~25 s).
    let params = PointMassParams::default();
    let env = |_t: f64, _p: &Vector3<f64>, _v: &Vector3<f64>| EnvSample {
        density_kg_m3: 5.1,
        gravity_ned_m_s2: Vector3::new(0.0, 0.0, 1.353),
        wind_ned_m_s: Vector3::zeros(),
        wind_rate_ned_m_s2: Vector3::zeros(),
    };
    for side in [1.0_f64, -1.0] {
        let sg = params.steady_glide(5.1, 1.353).unwrap();
        let mut s = PointMassState::from_north_east_altitude(
            0.0,
            0.0,
            1000.0,
            sg.airspeed_m_s,
            sg.flight_path_angle_rad,
            0.0,
        );
        let wp = (
            5000.0 * 60f64.to_radians().cos(),
            side * 5000.0 * 60f64.to_radians().sin(),
        );
        let mut c = HeadingController::new(ControllerConfig::default()).unwrap();
        let mut plant = common::TurnPlant::default();
        let g_eff = params.effective_gravity_m_s2(5.1, 1.353);
        for k in 0..600 {
            let p = s.position_ned();
            let bearing = (wp.1 - p.y).atan2(wp.0 - p.x);
            let dt = if k == 0 { 0.0 } else { 0.1 };
            let da = c.command_at(bearing, s.heading_rad, s.airspeed_m_s, dt);
            if k == 0 {
                assert_eq!(da.signum(), side, "first command turns toward the waypoint");
            }
            let bank = plant.bank(da, s.airspeed_m_s, g_eff, 0.1);
            s = rk4_step(&params, &s, bank, k as f64 * 0.1, 0.1, env);
        }
        let p = s.position_ned();
        let bearing = (wp.1 - p.y).atan2(wp.0 - p.x);
        assert!(
            (s.heading_rad - bearing).abs() < 5f64.to_radians(),
            "side {side}: {} vs {}",
            s.heading_rad,
            bearing
        );
        assert_eq!(s.heading_rad.signum(), side);
    }
}
