//! Tests of the three perturbation layers and of their sum.

use super::turbulence::{SAMPLE_EDGE_TOLERANCE, TurbulenceSegment, TurbulenceState};
use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn turbulence_only(cfg: TurbulenceConfig) -> PerturbationConfig {
    PerturbationConfig {
        large_scale: None,
        turbulence: Some(cfg),
        gusts: Vec::new(),
    }
}

fn large_scale_only(cfg: LargeScaleConfig) -> PerturbationConfig {
    PerturbationConfig {
        large_scale: Some(cfg),
        turbulence: None,
        gusts: Vec::new(),
    }
}

/// Series of turbulence samples (north, east, down), m/s, at the sample times, advancing
/// once per sample at constant airspeed and altitude.
fn turbulence_series(
    cfg: TurbulenceConfig,
    v: f64,
    alt: f64,
    n: usize,
    seed: u64,
) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p = WindPerturbation::new(&turbulence_only(cfg), &mut rng).unwrap();
    let dt = cfg.sample_interval_s;
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            p.advance(t, v, alt, &mut rng);
            let w = p.offset_ned_m_s(t, alt);
            [w.x, w.y, w.z]
        })
        .collect()
}

#[test]
fn sigma_ramps_by_hand() {
    // Large scale: 0.75 m/s up to 5 km, 2 m/s from 10 km, linear between: at 7.5 km
    // 0.75 + 0.5 x 1.25 = 1.375 m/s, slope 1.25 / 5000 = 2.5e-4 (m/s)/m. Turbulence:
    // 0.1 m/s up to h_bl = 300 m, 0.3 m/s from 600 m: at 450 m 0.2 m/s, slope 0.2 / 300.
    let ls = LargeScaleConfig::default();
    let tb = TurbulenceConfig::default();
    let cases = [
        (ls.sigma_m_s(-10.0), (0.75, 0.0)),
        (ls.sigma_m_s(5_000.0), (0.75, 0.0)),
        (ls.sigma_m_s(7_500.0), (1.375, 2.5e-4)),
        (ls.sigma_m_s(10_000.0), (2.0, 0.0)),
        (ls.sigma_m_s(60_000.0), (2.0, 0.0)),
        (tb.sigma_m_s(0.0), (0.1, 0.0)),
        (tb.sigma_m_s(300.0), (0.1, 0.0)),
        (tb.sigma_m_s(450.0), (0.2, 0.2 / 300.0)),
        (tb.sigma_m_s(600.0), (0.3, 0.0)),
    ];
    for ((v, dv), (ev, edv)) in cases {
        assert!(
            (v - ev).abs() < 1e-14 && (dv - edv).abs() < 1e-18,
            "{v} {dv} vs {ev} {edv}"
        );
    }
}

#[test]
fn turbulence_same_seed_is_bit_identical() {
    let cfg = TurbulenceConfig::default();
    let a = turbulence_series(cfg, 8.0, 2_000.0, 5_000, 42);
    let b = turbulence_series(cfg, 8.0, 2_000.0, 5_000, 42);
    let c = turbulence_series(cfg, 8.0, 2_000.0, 5_000, 43);
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits))
    );
    assert_ne!(a, c);
}

#[test]
fn turbulence_std_and_autocorrelation_match_ar1() {
    // Aloft (1 km > 2 x 300 m) the configured sigma and length hold on every axis.
    // L = 50 m, V = 10 m/s, dt = 0.1 s: a = exp(-0.02) = 0.98020 and ~2000 effective
    // independent samples in 200 000, so the std estimate is good to ~2%.
    let cfg = TurbulenceConfig {
        sigma_aloft_m_s: 0.4,
        length_scale_aloft_m: 50.0,
        ..TurbulenceConfig::default()
    };
    let (v, alt, n) = (10.0, 1_000.0, 200_000);
    let series = turbulence_series(cfg, v, alt, n, 7);
    let a_expected = (-v * cfg.sample_interval_s / 50.0_f64).exp();
    for j in 0..3 {
        let x: Vec<f64> = series.iter().map(|s| s[j]).collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let std = var.sqrt();
        assert!((std / 0.4 - 1.0).abs() < 0.10, "axis {j}: std {std}");
        let cov1 = x
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (n - 1) as f64;
        let rho1 = cov1 / var;
        assert!(
            (rho1 - a_expected).abs() < 0.05,
            "axis {j}: lag-1 {rho1} vs {a_expected}"
        );
    }
}

#[test]
fn turbulence_boundary_layer_uses_its_sigma_and_lengths() {
    // 100 m in the 300 m boundary layer: sigma 0.1 m/s; L_w = h = 100 m and
    // L_u = 100 / (0.177 + 0.823 / 3)^1.2 = 100 / 0.451333^1.2 = 259.78 m (MIL-F-8785C form).
    let cfg = TurbulenceConfig::default();
    assert_eq!(cfg.sigma_m_s(100.0), (0.1, 0.0));
    let l = cfg.length_scales_m(100.0);
    assert!((l[2] - 100.0).abs() < 1e-12);
    assert!((l[0] - 259.78).abs() < 0.01, "L_u {}", l[0]);
    // Continuity at the top of the boundary layer (L = h_bl) and aloft values above 600 m.
    let below = cfg.length_scales_m(300.0 - 1e-9);
    let above = cfg.length_scales_m(300.0 + 1e-9);
    for j in 0..3 {
        assert!((below[j] - 300.0).abs() < 1e-6 && (above[j] - 300.0).abs() < 1e-3);
    }
    assert_eq!(cfg.length_scales_m(601.0), [533.4; 3]);
    assert_eq!(cfg.sigma_m_s(601.0).0, 0.3);
    assert_eq!(cfg.length_scales_m(0.0), [10.0; 3]);

    // Statistics at 100 m, V = 5 m/s: a_w = exp(-0.5 / 100) = 0.99501; std within 10%.
    let series = turbulence_series(cfg, 5.0, 100.0, 200_000, 3);
    let x: Vec<f64> = series.iter().map(|s| s[2]).collect();
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    assert!((var.sqrt() / 0.1 - 1.0).abs() < 0.10, "std {}", var.sqrt());
    let rho1 = x
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / (n - 1.0)
        / var;
    assert!((rho1 - (-0.005_f64).exp()).abs() < 0.05, "lag-1 {rho1}");
}

#[test]
fn turbulence_draws_do_not_depend_on_advance_step() {
    let cfg = TurbulenceConfig::default();
    let mut rng_fine = ChaCha8Rng::seed_from_u64(11);
    let mut rng_coarse = ChaCha8Rng::seed_from_u64(11);
    let mut fine = WindPerturbation::new(&turbulence_only(cfg), &mut rng_fine).unwrap();
    let mut coarse = WindPerturbation::new(&turbulence_only(cfg), &mut rng_coarse).unwrap();
    let (v, alt) = (6.0, 1_500.0);
    fine.advance(0.0, v, alt, &mut rng_fine);
    coarse.advance(0.0, v, alt, &mut rng_coarse);
    for k in 1..=3_000 {
        let t_coarse = k as f64 * 0.1;
        coarse.advance(t_coarse, v, alt, &mut rng_coarse);
        for m in 1..=10 {
            fine.advance((10 * (k - 1) + m) as f64 * 0.01, v, alt, &mut rng_fine);
        }
        // Compare at sample times and between them, inside the covered window.
        for frac in [0.0, 0.25, 0.5, 0.9] {
            let t = t_coarse - 0.1 * frac;
            assert_eq!(
                fine.offset_ned_m_s(t, alt),
                coarse.offset_ned_m_s(t, alt),
                "t = {t}"
            );
            assert_eq!(
                fine.offset_rate_ned_m_s2(t, alt, -5.0),
                coarse.offset_rate_ned_m_s2(t, alt, -5.0)
            );
        }
    }
    assert_eq!(
        fine.turbulence_samples_drawn(),
        coarse.turbulence_samples_drawn()
    );
    assert_eq!(coarse.turbulence_samples_drawn(), 3_001);
    // Both streams consumed the same number of draws: their next outputs agree.
    assert_eq!(rng_fine.random::<u64>(), rng_coarse.random::<u64>());
}

#[test]
fn turbulence_is_continuous_and_rate_is_slope() {
    let cfg = TurbulenceConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut p = WindPerturbation::new(&turbulence_only(cfg), &mut rng).unwrap();
    let alt = 2_000.0;
    p.advance(0.0, 10.0, alt, &mut rng);
    p.advance(2.0, 10.0, alt, &mut rng);
    // Continuity across a sample time.
    let t = 1.0;
    let jump = p.offset_ned_m_s(t + 1e-9, alt) - p.offset_ned_m_s(t - 1e-9, alt);
    assert!(jump.norm() < 1e-7, "jump {jump}");
    // Inside an interval the rate is the slope (linear interpolation: exact up to rounding).
    let t = 1.234;
    let h = 1e-4;
    let fd = (p.offset_ned_m_s(t + h, alt) - p.offset_ned_m_s(t - h, alt)) / (2.0 * h);
    let rate = p.offset_rate_ned_m_s2(t, alt, 0.0);
    assert!((fd - rate).norm() < 1e-8, "{fd} vs {rate}");
    // At exactly the newest sample time the rate is the last interval's slope (an RK4
    // stage at the end of the step), not zero.
    let h = 1e-4;
    let fd_left = (p.offset_ned_m_s(2.0, alt) - p.offset_ned_m_s(2.0 - h, alt)) / h;
    let rate_end = p.offset_rate_ned_m_s2(2.0, alt, 0.0);
    assert!(rate_end.norm() > 0.0);
    assert!(
        (fd_left - rate_end).norm() < 1e-8,
        "{fd_left} vs {rate_end}"
    );
    // Beyond the newest sample the newest value is held.
    // (At 2.0 s exactly the value is x19 + 1 * (x20 - x19): equal up to one rounding.)
    assert!((p.offset_ned_m_s(50.0, alt) - p.offset_ned_m_s(2.0, alt)).norm() < 1e-15);
    assert_eq!(p.offset_rate_ned_m_s2(50.0, alt, 0.0), Vector3::zeros());
}

#[test]
fn a_remembered_turbulence_piece_is_the_lookup_at_every_draw() {
    // The memo of `segment` must never hand out a piece from before a draw (the first one
    // included), at the step and midpoint times a run looks up several times between draws.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut tb = TurbulenceState::new(TurbulenceConfig::default());
    let bits = |p: TurbulenceSegment, t: f64| {
        let (x, dx) = p.eval(p.position(t));
        [x, dx]
            .concat()
            .into_iter()
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    for k in 0..40 {
        let t = 0.2 * k as f64;
        for probe in [t, t + 0.1, t] {
            assert_eq!(
                bits(tb.segment(probe), probe),
                bits(tb.lookup(probe), probe),
                "t {probe}"
            );
        }
        tb.advance(t + 0.1, 8.0, 2_000.0, &mut rng);
        for probe in [t, t, t + 0.1] {
            assert_eq!(
                bits(tb.segment(probe), probe),
                bits(tb.lookup(probe), probe),
                "t {probe}"
            );
        }
        tb.advance(t + 0.2, 8.0, 2_000.0, &mut rng);
    }
}

#[test]
fn turbulence_piece_evaluates_like_the_lookup() {
    // The piece found at one time gives the lookup's value and rate at every other time it
    // holds (to rounding: the lookup interpolates from the same two samples), and refuses
    // times outside it.
    let cfg = TurbulenceConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut tb = TurbulenceState::new(cfg);
    tb.advance(0.0, 8.0, 2_000.0, &mut rng);
    tb.advance(10.0, 8.0, 2_000.0, &mut rng);
    let mut inside = 0;
    for i in 0..400 {
        let t_ref = -1.0 + i as f64 * 0.031;
        let piece = tb.segment(t_ref);
        for dt in [0.0, 0.013, 0.05, 0.0999, 0.1, 0.25] {
            let t = t_ref + dt;
            let s = piece.position(t);
            if !piece.contains(s) {
                continue;
            }
            inside += 1;
            let (x, dx) = piece.eval(s);
            let (xu, dxu) = tb.unit(t);
            let on_knot = (s - s.round()).abs() <= 2.0 * SAMPLE_EDGE_TOLERANCE;
            for j in 0..3 {
                assert!((x[j] - xu[j]).abs() < 1e-12, "t {t}: {x:?} vs {xu:?}");
                if !on_knot {
                    assert_eq!(dx[j], dxu[j], "t {t}");
                }
            }
        }
        // Inside the retained history (the newest 64 samples: from 3.7 s) and the drawn
        // range, a piece spans one 0.1 s interval.
        if (3.7..9.9).contains(&t_ref) {
            assert!(
                !piece.contains(piece.position(t_ref + 0.11)),
                "t_ref {t_ref}"
            );
        }
    }
    assert!(inside > 1000, "{inside}");
}

#[test]
fn turbulence_is_zero_before_first_advance() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let p = WindPerturbation::new(&turbulence_only(TurbulenceConfig::default()), &mut rng).unwrap();
    assert_eq!(p.offset_ned_m_s(3.0, 100.0), Vector3::zeros());
    assert_eq!(p.turbulence_samples_drawn(), 0);
}

#[test]
fn large_scale_same_seed_same_profile() {
    let cfg = LargeScaleConfig::default();
    let a =
        WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    let b =
        WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
    let c =
        WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(10)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    for z in [0.0, 1234.5, 40_000.0, 199_999.0] {
        assert_eq!(a.offset_ned_m_s(0.0, z), b.offset_ned_m_s(0.0, z));
        assert_eq!(a.offset_ned_m_s(0.0, z).z, 0.0);
    }
}

#[test]
fn large_scale_std_over_seeds_matches_sigma() {
    // At grid nodes the offset is sigma times a unit-variance normal. 4000 seeds:
    // the std estimate has ~1.1% relative error; allow 7%.
    let cfg = LargeScaleConfig::default();
    let n = 4_000;
    let alts = [1_000.0, 50_000.0, 120_000.0];
    let sigmas = [0.75, 2.0, 2.0];
    let mut sums = [[0.0_f64; 2]; 3];
    let mut lagged = 0.0;
    for seed in 0..n {
        let p = WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(seed))
            .unwrap();
        for (i, z) in alts.iter().enumerate() {
            let w = p.offset_ned_m_s(0.0, *z);
            sums[i][0] += w.x * w.x;
            sums[i][1] += w.y * w.y;
        }
        // Correlation one correlation length apart (both nodes aloft): exp(-1) = 0.368.
        lagged += p.offset_ned_m_s(0.0, 50_000.0).y * p.offset_ned_m_s(0.0, 53_000.0).y;
    }
    for ((sum, sigma), alt) in sums.iter().zip(sigmas).zip(alts) {
        for (c, s2) in sum.iter().enumerate() {
            let std = (s2 / n as f64).sqrt();
            assert!(
                (std / sigma - 1.0).abs() < 0.07,
                "alt {alt} comp {c}: std {std}"
            );
        }
    }
    let corr = lagged / n as f64 / (sums[1][1] / n as f64);
    assert!((corr - (-1.0_f64).exp()).abs() < 0.05, "corr {corr}");
}

#[test]
fn large_scale_rate_is_gradient_times_climb() {
    let cfg = LargeScaleConfig::default();
    let p =
        WindPerturbation::new(&large_scale_only(cfg), &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
    // In the sigma ramp (5-10 km) and off the 500 m nodes: central difference of the offset
    // along z(t) = z0 + c t. Exact for piecewise-linear pieces, up to rounding and the
    // quadratic term of sigma * x (h^2 scale, negligible).
    let c = -7.0;
    for z0 in [2_250.0, 7_130.0, 60_321.0] {
        let h = 1e-3;
        let fd = (p.offset_ned_m_s(h, z0 + c * h) - p.offset_ned_m_s(-h, z0 - c * h)) / (2.0 * h);
        let rate = p.offset_rate_ned_m_s2(0.0, z0, c);
        assert!((fd - rate).norm() < 1e-8, "z0 {z0}: {fd} vs {rate}");
    }
    // Continuous across a node.
    let jump = p.offset_ned_m_s(0.0, 10_500.0 + 1e-7) - p.offset_ned_m_s(0.0, 10_500.0 - 1e-7);
    assert!(jump.norm() < 1e-8);
    // Held outside the grid.
    assert_eq!(p.offset_ned_m_s(0.0, -100.0), p.offset_ned_m_s(0.0, 0.0));
    assert_eq!(
        p.offset_ned_m_s(0.0, 300_000.0),
        p.offset_ned_m_s(0.0, 200_000.0)
    );
}

#[test]
fn one_cosine_gust_shape() {
    let g = DiscreteGust {
        start_time_s: 10.0,
        duration_s: 4.0,
        amplitude_ned_m_s: [1.0, -2.0, 0.5],
    };
    // Peak amplitude at mid-duration (t = 12 s): 1 - cos(pi) = 2, halved.
    let peak = g.wind_ned_m_s(12.0);
    assert!((peak - Vector3::new(1.0, -2.0, 0.5)).norm() < 1e-12);
    assert!(g.rate_ned_m_s2(12.0).norm() < 1e-12);
    // Zero outside and at both ends.
    assert_eq!(g.wind_ned_m_s(9.99), Vector3::zeros());
    assert_eq!(g.wind_ned_m_s(14.01), Vector3::zeros());
    assert!(g.wind_ned_m_s(10.0).norm() < 1e-15);
    assert!(g.wind_ned_m_s(14.0).norm() < 1e-12);
    // Quarter duration: (1 - cos(pi/2)) / 2 = 0.5 of the amplitude; rate pi A / D.
    assert!((g.wind_ned_m_s(11.0).x - 0.5).abs() < 1e-12);
    assert!((g.rate_ned_m_s2(11.0).x - std::f64::consts::PI / 4.0).abs() < 1e-12);

    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let p = WindPerturbation::new(
        &PerturbationConfig {
            large_scale: None,
            turbulence: None,
            gusts: vec![g],
        },
        &mut rng,
    )
    .unwrap();
    assert_eq!(p.offset_ned_m_s(12.0, 500.0), peak);
    let h = 1e-5;
    let fd = (p.offset_ned_m_s(11.3 + h, 0.0) - p.offset_ned_m_s(11.3 - h, 0.0)) / (2.0 * h);
    assert!((fd - p.offset_rate_ned_m_s2(11.3, 0.0, 3.0)).norm() < 1e-8);
}

#[test]
fn config_validation_names_fields() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let check = |cfg: PerturbationConfig, field: &str, rng: &mut ChaCha8Rng| {
        let e = WindPerturbation::new(&cfg, rng).unwrap_err();
        assert!(e.to_string().contains(field), "{e} should name {field}");
    };
    check(
        large_scale_only(LargeScaleConfig {
            sigma_aloft_m_s: -1.0,
            ..Default::default()
        }),
        "large_scale.sigma_aloft_m_s",
        &mut rng,
    );
    check(
        large_scale_only(LargeScaleConfig {
            correlation_length_m: 0.0,
            ..Default::default()
        }),
        "large_scale.correlation_length_m",
        &mut rng,
    );
    check(
        large_scale_only(LargeScaleConfig {
            grid_spacing_m: 1e-6,
            ..Default::default()
        }),
        "large_scale.grid_spacing_m",
        &mut rng,
    );
    check(
        turbulence_only(TurbulenceConfig {
            sample_interval_s: f64::NAN,
            ..Default::default()
        }),
        "turbulence.sample_interval_s",
        &mut rng,
    );
    check(
        turbulence_only(TurbulenceConfig {
            length_scale_aloft_m: -3.0,
            ..Default::default()
        }),
        "turbulence.length_scale_aloft_m",
        &mut rng,
    );
    check(
        turbulence_only(TurbulenceConfig {
            sigma_boundary_m_s: f64::INFINITY,
            ..Default::default()
        }),
        "turbulence.sigma_boundary_m_s",
        &mut rng,
    );
    let gust = DiscreteGust {
        start_time_s: 0.0,
        duration_s: 1.0,
        amplitude_ned_m_s: [0.0; 3],
    };
    check(
        PerturbationConfig {
            large_scale: None,
            turbulence: None,
            gusts: vec![
                gust,
                DiscreteGust {
                    duration_s: 0.0,
                    ..gust
                },
            ],
        },
        "gusts[1].duration_s",
        &mut rng,
    );
    check(
        PerturbationConfig {
            large_scale: None,
            turbulence: None,
            gusts: vec![DiscreteGust {
                amplitude_ned_m_s: [0.0, f64::NAN, 0.0],
                ..gust
            }],
        },
        "gusts[0].amplitude_ned_m_s.east",
        &mut rng,
    );
    assert!(PerturbationConfig::default().validate().is_ok());
    assert!(PerturbationConfig::none().validate().is_ok());
}

#[test]
fn bad_vehicle_inputs_do_not_poison_turbulence() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut p = WindPerturbation::new(&PerturbationConfig::default(), &mut rng).unwrap();
    p.advance(0.0, f64::NAN, f64::NAN, &mut rng);
    p.advance(1.0, f64::INFINITY, -50.0, &mut rng);
    p.advance(f64::NAN, 5.0, 100.0, &mut rng);
    let w = p.offset_ned_m_s(0.55, 100.0);
    assert!(w.iter().all(|c| c.is_finite()), "{w}");
}
