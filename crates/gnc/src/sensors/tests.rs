//! Tests of the sensor models against their configured statistics and schedules.

use super::*;
use crate::error::GncError;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn rngs(seed: u64) -> SensorRngs<ChaCha8Rng> {
    SensorRngs {
        velocity: ChaCha8Rng::seed_from_u64(seed),
        air_data: ChaCha8Rng::seed_from_u64(seed + 1),
        altimeter: ChaCha8Rng::seed_from_u64(seed + 2),
        nav_fix: ChaCha8Rng::seed_from_u64(seed + 3),
    }
}

fn truth(t: f64, h: f64) -> TruthSample {
    TruthSample::from_air_velocity(
        t,
        Vector3::new(100.0, 200.0, -h),
        Vector3::new(10.0, 5.0, 4.0),
        Vector3::new(10.0, 0.0, 4.0),
        1.0,
    )
}

#[test]
fn truth_air_data_inverts_the_air_velocity() {
    // (airspeed, flight-path angle, heading) -> air_velocity (sin_cos) -> TruthSample
    // (atan2): a round trip through two independent codings, including straight up and
    // down (no horizontal component) and headings in every quadrant.
    let p = Vector3::new(0.0, 0.0, -5_000.0);
    let cases = [
        (9.0, -0.69, 0.3),
        (12.0, 0.2, 2.9),
        (7.5, -1.2, -2.0),
        (30.0, 0.0, -0.7),
        (5.0, -std::f64::consts::FRAC_PI_2, 0.0),
        (5.0, std::f64::consts::FRAC_PI_2, 0.0),
    ];
    for (v, gamma, chi) in cases {
        let va = air_velocity(v, gamma, chi);
        let t = TruthSample::from_air_velocity(0.0, p, va, va, 1.0);
        assert!((t.airspeed_m_s - v).abs() < 1e-12 * v, "{v} {gamma} {chi}");
        assert!(
            (t.flight_path_angle_rad - gamma).abs() < 1e-12,
            "{v} {gamma} {chi}"
        );
        if gamma.abs() < 1.5 {
            assert!((t.heading_rad - chi).abs() < 1e-12, "{v} {gamma} {chi}");
        }
    }
    let still = TruthSample::from_air_velocity(0.0, p, Vector3::zeros(), Vector3::zeros(), 1.0);
    assert_eq!(
        (still.airspeed_m_s, still.flight_path_angle_rad),
        (0.0, 0.0)
    );
}

#[test]
fn altimeter_noise_follows_the_relative_sigma_and_range() {
    let mut s = Sensors::new(SensorConfig::default()).unwrap();
    let mut r = rngs(1);
    let (mut sum_hi, mut sum_lo) = (0.0, 0.0);
    let n = 4000;
    for i in 0..n {
        let m = s.measure(&truth(i as f64 * 0.1, 20_000.0), &mut r);
        sum_hi += ((m.altimeter_m.unwrap() - 20_000.0) / 20_000.0).powi(2);
        let m = s.measure(&truth(i as f64 * 0.1, 2_000.0), &mut r);
        sum_lo += ((m.altimeter_m.unwrap() - 2_000.0) / 2_000.0).powi(2);
    }
    // Sample rms of 4000 normal draws: within 5% of sigma (5 standard errors ~ 5.6%).
    let (rms_hi, rms_lo) = ((sum_hi / n as f64).sqrt(), (sum_lo / n as f64).sqrt());
    assert!((rms_hi / 0.05 - 1.0).abs() < 0.06, "{rms_hi}");
    assert!((rms_lo / 0.02 - 1.0).abs() < 0.06, "{rms_lo}");
    assert!(
        s.measure(&truth(1e4, 36_000.0), &mut r)
            .altimeter_m
            .is_none()
    );
    assert!(s.measure(&truth(1e4, 100.0), &mut r).altimeter_m.is_none());
}

#[test]
fn nav_fixes_arrive_at_their_rate_and_not_in_the_outage_band() {
    let cfg = SensorConfig {
        nav_fix: NavFixConfig {
            outage_altitude_band_m: Some((1000.0, 2000.0)),
            ..NavFixConfig::default()
        },
        ..SensorConfig::default()
    };
    let mut s = Sensors::new(cfg.clone()).unwrap();
    let mut r = rngs(2);
    let mut fixes = 0;
    for i in 0..100 {
        if s.measure(&truth(i as f64 * 0.1, 5000.0), &mut r)
            .nav_fix_ned_m
            .is_some()
        {
            fixes += 1;
        }
    }
    assert_eq!(fixes, 10, "10 s at 1 Hz");
    for i in 100..200 {
        assert!(
            s.measure(&truth(i as f64 * 0.1, 1500.0), &mut r)
                .nav_fix_ned_m
                .is_none()
        );
    }
}

#[test]
fn each_sensor_uses_only_its_own_stream() {
    // Changing the altimeter configuration (here: removing it by range) and its stream's
    // seed must leave the velocity, air-data and nav-fix draws bit-identical.
    let mut a = Sensors::new(SensorConfig::default()).unwrap();
    let mut b = Sensors::new(SensorConfig {
        altimeter: AltimeterConfig {
            max_range_m: 0.0,
            min_range_m: 0.0,
            ..AltimeterConfig::default()
        },
        ..SensorConfig::default()
    })
    .unwrap();
    let mut ra = rngs(7);
    let mut rb = rngs(7);
    rb.altimeter = ChaCha8Rng::seed_from_u64(999);
    for i in 0..50 {
        let t = truth(i as f64 * 0.1, 3000.0);
        let (ma, mb) = (a.measure(&t, &mut ra), b.measure(&t, &mut rb));
        assert_eq!(ma.velocity_ned_m_s, mb.velocity_ned_m_s);
        assert_eq!(ma.airspeed_m_s, mb.airspeed_m_s);
        assert_eq!(ma.heading_rad, mb.heading_rad);
        assert_eq!(ma.nav_fix_ned_m, mb.nav_fix_ned_m);
        assert!(mb.altimeter_m.is_none());
    }
}

#[test]
fn invalid_configuration_names_the_field() {
    let cfg = SensorConfig {
        nav_fix: NavFixConfig {
            rate_hz: 0.0,
            ..NavFixConfig::default()
        },
        ..SensorConfig::default()
    };
    match Sensors::new(cfg.clone()) {
        Err(GncError::InvalidConfig { field, .. }) => {
            assert_eq!(field, "sensors.nav_fix.rate_hz")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn fixes_start_below_the_acquisition_altitude_and_carry_their_bias() {
    let cfg = SensorConfig {
        nav_fix: NavFixConfig {
            max_altitude_m: 30_000.0,
            bias_ned_m: [40.0, -25.0, 0.0],
            sigma_m: 1e-9,
            ..NavFixConfig::default()
        },
        ..SensorConfig::default()
    };
    let mut s = Sensors::new(cfg).unwrap();
    let mut r = rngs(4);
    for i in 0..50 {
        let m = s.measure(&truth(i as f64 * 0.1, 31_000.0), &mut r);
        assert!(m.nav_fix_ned_m.is_none(), "above the acquisition altitude");
    }
    let m = s.measure(&truth(5.0, 29_000.0), &mut r);
    let fix = m.nav_fix_ned_m.expect("a fix below 30 km");
    let p = truth(5.0, 29_000.0).position_ned_m;
    assert!((fix.x - p.x - 40.0).abs() < 1e-6 && (fix.y - p.y + 25.0).abs() < 1e-6);
}

#[test]
fn latency_delays_each_fix_and_tags_it_with_its_image_time() {
    let cfg = SensorConfig {
        nav_fix: NavFixConfig {
            latency_s: 2.5,
            ..NavFixConfig::default()
        },
        ..SensorConfig::default()
    };
    let mut s = Sensors::new(cfg).unwrap();
    let mut r = rngs(5);
    let mut deliveries = Vec::new();
    for i in 0..100 {
        let t = i as f64 * 0.1;
        let m = s.measure(&truth(t, 5000.0), &mut r);
        if m.nav_fix_ned_m.is_some() {
            deliveries.push((t, m.nav_fix_time_s));
        }
    }
    // Images at 0, 1, ..., 9 s, each delivered 2.5 s later: those of 0..=7 s by 9.9 s.
    assert_eq!(deliveries.len(), 8, "{deliveries:?}");
    for (k, (t, tf)) in deliveries.iter().enumerate() {
        assert!((tf - k as f64).abs() < 1e-9, "{deliveries:?}");
        assert!((t - tf - 2.5).abs() < 0.1 + 1e-9, "{deliveries:?}");
    }
}

#[test]
fn outage_windows_count_from_the_handover_and_the_handover_comes_first() {
    let cfg = SensorConfig {
        nav_fix: NavFixConfig {
            outage_windows_s: vec![(3.0, 6.0)],
            ..NavFixConfig::default()
        },
        ..SensorConfig::default()
    };
    let mut s = Sensors::new(cfg).unwrap();
    let mut r = rngs(6);
    let t0 = 1000.0;
    let mut fixes = Vec::new();
    for i in 0..100 {
        let t = t0 + i as f64 * 0.1;
        let m = s.measure(&truth(t, 5000.0), &mut r);
        assert_eq!(m.handover.is_some(), i == 0);
        if m.nav_fix_ned_m.is_some() {
            fixes.push((t - t0).round() as i64);
        }
    }
    assert_eq!(fixes, vec![0, 1, 2, 7, 8, 9]);
}

#[test]
fn handover_error_has_the_configured_sigma() {
    let n = 2000;
    let (mut sum_n, mut sum_h) = (0.0, 0.0);
    for k in 0..n {
        let mut s = Sensors::new(SensorConfig::default()).unwrap();
        let t = truth(0.0, 5000.0);
        let h = s.measure(&t, &mut rngs(100 + 4 * k)).handover.unwrap();
        sum_n += (h.north_m - t.position_ned_m.x).powi(2);
        sum_h += (h.altitude_m - t.altitude_m).powi(2);
    }
    // rms of 2000 normal draws: within 8% of sigma = 100 m (5 standard errors ~ 7.9%).
    let (rms_n, rms_h) = ((sum_n / n as f64).sqrt(), (sum_h / n as f64).sqrt());
    assert!((rms_n / 100.0 - 1.0).abs() < 0.08, "{rms_n}");
    assert!((rms_h / 100.0 - 1.0).abs() < 0.08, "{rms_h}");
}
