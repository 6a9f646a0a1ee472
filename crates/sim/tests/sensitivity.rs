//! The sensitivity estimators ([`titan_sim::campaign::sensitivity`]) on synthetic models whose
//! indices are known in closed form.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use titan_sim::campaign::sensitivity::{ranks, sobol, srrc};

fn normals(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| StandardNormal.sample(rng)).collect()
}

/// Y = exp(a X1 + b X2 + s E), X1, X2, X3, E independent N(0, 1). Y's ranks are those of the
/// Gaussian Z = a X1 + b X2 + s E, and the ranks of normals are their normal CDFs, so the
/// population rank regression has independent regressors: its coefficients are the
/// Spearman correlations, (6 / pi) asin(rho_i / 2) with rho_i = a_i / sd(Z) (Kendall &
/// Gibbons, *Rank Correlation Methods*, 1990, eq. 9.9), and R^2 is their sum of squares.
fn spearman(rho: f64) -> f64 {
    6.0 / std::f64::consts::PI * (rho / 2.0).asin()
}

#[test]
fn srrc_recovers_the_spearman_coefficients_of_a_monotone_model() {
    let (a, b, s) = (2.0_f64, -1.0, 1.0);
    let n = 4000;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let x = [
        normals(&mut rng, n),
        normals(&mut rng, n),
        normals(&mut rng, n),
    ];
    let e = normals(&mut rng, n);
    let y: Vec<f64> = (0..n)
        .map(|i| (a * x[0][i] + b * x[1][i] + s * e[i]).exp())
        .collect();
    let sd = (a * a + b * b + s * s).sqrt();
    let truth = [spearman(a / sd), spearman(b / sd), 0.0];
    let r = srrc("y", &["x1", "x2", "x3"], &x, &y, 5, 200).unwrap();
    let by = |name: &str| r.inputs.iter().find(|i| i.input == name).unwrap();
    // Tolerance 0.03: about three standard errors of a Spearman coefficient of 4000 draws
    // ((1 - rho_s^2) / sqrt(n) <= 0.016).
    for (name, t) in ["x1", "x2", "x3"].into_iter().zip(truth) {
        let row = by(name);
        assert!((row.srrc - t).abs() < 0.03, "{name}: {} vs {t}", row.srrc);
        let [lo, hi] = row.srrc_ci95;
        assert!(lo < t && t < hi, "{name}: {t} outside [{lo}, {hi}]");
    }
    let r2: f64 = truth.iter().map(|t| t * t).sum();
    assert!((r.r2 - r2).abs() < 0.03, "R^2 {} vs {r2}", r.r2);
    // Ranked by |SRRC|: x1 first, the inert x3 last.
    assert_eq!(r.inputs[0].input, "x1");
    assert_eq!(r.inputs[2].input, "x3");
    // The rank transform makes it blind to the monotone exp: ln Y gives the same table.
    let ln: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    assert_eq!(srrc("y", &["x1", "x2", "x3"], &x, &ln, 5, 200).unwrap(), r);
    // The same seed gives the same intervals, bit for bit; another seed other ones.
    assert_eq!(srrc("y", &["x1", "x2", "x3"], &x, &y, 5, 200).unwrap(), r);
    assert_ne!(
        srrc("y", &["x1", "x2", "x3"], &x, &y, 6, 200)
            .unwrap()
            .inputs[0]
            .srrc_ci95,
        r.inputs[0].srrc_ci95
    );
}

#[test]
fn srrc_bootstrap_interval_covers_the_truth_about_95_percent_of_the_time() {
    // 200 independent samples of 100 draws of the model above (a = 1, b = 0.5, s = 1); the
    // 95% percentile interval of x1's SRRC covers the Spearman truth. With 200 repetitions
    // the binomial standard error of a 95% coverage is 1.5%: accept 89-99% (4 SE below, as
    // the percentile bootstrap is known to under-cover slightly at small n).
    let (a, b, s) = (1.0_f64, 0.5, 1.0);
    let truth = spearman(a / (a * a + b * b + s * s).sqrt());
    let mut covered = 0;
    for rep in 0..200u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + rep);
        let x = [normals(&mut rng, 100), normals(&mut rng, 100)];
        let e = normals(&mut rng, 100);
        let y: Vec<f64> = (0..100)
            .map(|i| a * x[0][i] + b * x[1][i] + s * e[i])
            .collect();
        let r = srrc("y", &["x1", "x2"], &x, &y, rep, 200).unwrap();
        let row = r.inputs.iter().find(|i| i.input == "x1").unwrap();
        let [lo, hi] = row.srrc_ci95;
        covered += usize::from(lo <= truth && truth <= hi);
    }
    assert!((178..=198).contains(&covered), "{covered} of 200");
}

#[test]
fn a_constant_input_is_reported_inert_and_too_few_runs_are_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let x = [normals(&mut rng, 50), vec![1.0; 50]];
    let y: Vec<f64> = x[0].iter().map(|v| 3.0 * v).collect();
    let r = srrc("y", &["x", "fixed"], &x, &y, 1, 100).unwrap();
    assert!((r.inputs[0].srrc - 1.0).abs() < 1e-12 && (r.r2 - 1.0).abs() < 1e-12);
    assert_eq!(r.inputs[1].input, "fixed");
    assert_eq!((r.inputs[1].srrc, r.inputs[1].srrc_ci95), (0.0, [0.0, 0.0]));
    let short = [x[0][..3].to_vec(), x[1][..3].to_vec()];
    assert!(srrc("y", &["x", "fixed"], &short, &y[..3], 1, 100).is_err());
    assert!(srrc("y", &["x", "fixed"], &x, &[2.0; 50], 1, 100).is_err());
    assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
}

/// The Ishigami function (Ishigami & Homma 1990), X_i ~ U(-pi, pi), a = 7, b = 0.1.
fn ishigami(x: [f64; 3]) -> f64 {
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

#[test]
fn sobol_recovers_the_ishigami_indices() {
    // The analytic indices (Saltelli et al., *Global Sensitivity Analysis. The Primer*, 2008,
    // section 4.9): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, V1 = (1 + b pi^4/5)^2 / 2,
    // V2 = a^2/8, V3 = 0, V13 = 8 b^2 pi^8 / 225.
    let (a, b, pi) = (7.0_f64, 0.1_f64, std::f64::consts::PI);
    let v = a * a / 8.0 + b * pi.powi(4) / 5.0 + b * b * pi.powi(8) / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + b * pi.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * pi.powi(8) / 225.0;
    let first = [v1 / v, v2 / v, 0.0];
    let total = [(v1 + v13) / v, v2 / v, v13 / v];

    let n = 20_000;
    let mut rng = ChaCha8Rng::seed_from_u64(2010);
    let mut draw = || -> [f64; 3] { std::array::from_fn(|_| rng.random_range(-pi..pi)) };
    let (xa, xb): (Vec<[f64; 3]>, Vec<[f64; 3]>) = (0..n).map(|_| (draw(), draw())).unzip();
    let f_a: Vec<f64> = xa.iter().map(|&x| ishigami(x)).collect();
    let f_b: Vec<f64> = xb.iter().map(|&x| ishigami(x)).collect();
    let f_ab: Vec<Vec<f64>> = (0..3)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let mut x = xa[j];
                    x[i] = xb[j][i];
                    ishigami(x)
                })
                .collect()
        })
        .collect();
    let s = sobol("y", &["x1", "x2", "x3"], &f_a, &f_b, &f_ab, 9, 200).unwrap();
    assert!((s.variance - v).abs() / v < 0.03, "V {} vs {v}", s.variance);
    // Tolerance 0.03 on every index: at N = 20 000 the bootstrap standard errors of these
    // estimators are 0.006-0.012 (the intervals' half-widths / 1.96), so 0.03 is 2.5-5 of them.
    for (i, name) in ["x1", "x2", "x3"].into_iter().enumerate() {
        let r = s.inputs.iter().find(|r| r.input == name).unwrap();
        assert!((r.first_order - first[i]).abs() < 0.03, "S_{name} {r:?}");
        assert!((r.total - total[i]).abs() < 0.03, "S_T{name} {r:?}");
        let half = (r.total_ci95[1] - r.total_ci95[0]) / 2.0;
        assert!(half > 0.0 && half < 0.03, "{r:?}");
    }
    // x1 has the largest total index (it interacts with x3); x3 alone explains nothing.
    assert_eq!(s.inputs[0].input, "x1");
    assert!((s.sum_first_order - first.iter().sum::<f64>()).abs() < 0.05);
}

#[test]
fn sobol_of_an_additive_model_gives_equal_first_order_and_total_indices() {
    // Y = 3 X1 + X2 with X uniform on [0, 1): S_1 = S_T = 9/10 and 1/10 exactly.
    let n = 20_000;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut u = || -> [f64; 2] { [rng.random(), rng.random()] };
    let (xa, xb): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..n).map(|_| (u(), u())).unzip();
    let f = |x: [f64; 2]| 3.0 * x[0] + x[1];
    let f_a: Vec<f64> = xa.iter().map(|&x| f(x)).collect();
    let f_b: Vec<f64> = xb.iter().map(|&x| f(x)).collect();
    let f_ab: Vec<Vec<f64>> = (0..2)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let mut x = xa[j];
                    x[i] = xb[j][i];
                    f(x)
                })
                .collect()
        })
        .collect();
    let s = sobol("y", &["x1", "x2"], &f_a, &f_b, &f_ab, 1, 100).unwrap();
    for (name, t) in [("x1", 0.9), ("x2", 0.1)] {
        let r = s.inputs.iter().find(|r| r.input == name).unwrap();
        // Tolerance 0.02: about three bootstrap standard errors at this N.
        assert!((r.first_order - t).abs() < 0.02, "{r:?}");
        assert!((r.total - t).abs() < 0.02, "{r:?}");
        assert!(
            r.first_order_ci95[0] < t && t < r.first_order_ci95[1],
            "{r:?}"
        );
    }
}
