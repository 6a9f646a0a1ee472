//! Landing-dispersion statistics as EDL teams report them (docs/physics.md section 7).

use nalgebra::{Matrix2, SymmetricEigen, Vector2};
use serde::Serialize;

use super::containment::{EmpiricalEllipse, axis_sigma_factors, empirical_ellipses};
use super::intervals::{Interval, quantile_interval, wilson_of_fraction};

/// Probabilities of the reported ellipses.
pub const ELLIPSE_PROBABILITIES: [f64; 4] = [0.50, 0.90, 0.95, 0.99];

/// A p-probability ellipse of a 2-D Gaussian fitted to the landing points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ellipse {
    /// Probability p the ellipse would hold for a Gaussian.
    pub probability: f64,
    /// sqrt(-2 ln(1 - p)): the semi-axes are k sigma_major, k sigma_minor.
    pub k: f64,
    /// Semi-major axis, m.
    pub semi_major_m: f64,
    /// 95% interval of the semi-major axis, m ([`super::containment`]).
    pub semi_major_m_ci95: Interval,
    /// Semi-minor axis, m.
    pub semi_minor_m: f64,
    /// 95% interval of the semi-minor axis, m.
    pub semi_minor_m_ci95: Interval,
    /// Azimuth of the major axis, degrees clockwise from north, in [0, 180).
    pub azimuth_deg: f64,
    /// Fraction of the landing points actually inside.
    pub fraction_inside: f64,
}

/// Summary statistics of a set of landing points (NED at the target, m). Every `*_ci95` is
/// the 95% confidence interval `[lower, upper]` of the statistic before it, in its unit
/// ([`super::intervals`]: order statistics for the quantiles, Wilson for the fractions; a
/// NaN bound, `null` in JSON, is a side too few points could bound). The Gaussian ellipses'
/// axes and the empirical ellipses have theirs by the methods of [`super::containment`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LandingStats {
    /// Number of landing points.
    pub count: usize,
    /// Mean landing point, m north.
    pub mean_north_m: f64,
    /// Mean landing point, m east.
    pub mean_east_m: f64,
    /// Sample covariance [[nn, ne], [ne, ee]], m^2.
    pub covariance_m2: [[f64; 2]; 2],
    /// 50/90/95/99% ellipses of the Gaussian fitted to the points, about the mean: what they
    /// hold is `fraction_inside`, not their probability, when the points are not Gaussian.
    pub ellipses: Vec<Ellipse>,
    /// 50/90/95/99% empirical containment ellipses: the robust shape scaled to hold that
    /// share of the points ([`super::containment`]).
    pub empirical_ellipses: Vec<EmpiricalEllipse>,
    /// Median distance from the target (accuracy), m.
    pub cep50_target_m: f64,
    /// 95% interval of the median distance from the target, m.
    pub cep50_target_m_ci95: Interval,
    /// Median distance from the mean landing point (precision), m.
    pub cep50_mean_m: f64,
    /// 95% interval of the median distance from the mean (the mean's own error neglected), m.
    pub cep50_mean_m_ci95: Interval,
    /// 90th percentile of the distance from the target, m.
    pub r90_m: f64,
    /// 95% interval of the 90th percentile, m.
    pub r90_m_ci95: Interval,
    /// 95th percentile of the distance from the target, m.
    pub r95_m: f64,
    /// 95% interval of the 95th percentile, m.
    pub r95_m_ci95: Interval,
    /// 99th percentile of the distance from the target, m.
    pub r99_m: f64,
    /// 95% interval of the 99th percentile, m.
    pub r99_m_ci95: Interval,
    /// Miss-distance percentiles (p, metres) for p = 0, 10, 25, 50, 75, 90, 95, 99, 100.
    pub miss_percentiles_m: Vec<(f64, f64)>,
    /// Fraction of the landing points within 100 m of the target.
    pub within_100m_fraction: f64,
    /// 95% Wilson interval of the fraction within 100 m.
    pub within_100m_fraction_ci95: Interval,
    /// Fraction of the landing points within 1 km of the target.
    pub within_1km_fraction: f64,
    /// 95% Wilson interval of the fraction within 1 km.
    pub within_1km_fraction_ci95: Interval,
}

/// Percentile `p` in [0, 100] of sorted data, linear between order statistics (numpy's default).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (p / 100.0).clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lo = rank.floor() as usize;
    let hi = rank.ceil() as usize;
    sorted[lo] + (sorted[hi] - sorted[lo]) * (rank - lo as f64)
}

/// Fraction of sorted data at or below `limit` (NaN for no data): the share of misses within
/// a radius, counted as reported ("within 100 m" includes 100 m).
pub fn fraction_within(sorted: &[f64], limit: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted.partition_point(|&v| v <= limit) as f64 / sorted.len() as f64
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// Statistics of `points` (north, east), m. Sums run sequentially in the given order, so the
/// result does not depend on how the points were computed.
pub fn landing_stats(points: &[(f64, f64)]) -> Option<LandingStats> {
    let n = points.len();
    if n == 0 {
        return None;
    }
    let nf = n as f64;
    let (sn, se) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let mean = Vector2::new(sn / nf, se / nf);
    let mut c = Matrix2::zeros();
    for &(x, y) in points {
        let d = Vector2::new(x, y) - mean;
        c += d * d.transpose();
    }
    if n > 1 {
        c /= nf - 1.0;
    }
    let eig = SymmetricEigen::new(c);
    let (i_major, i_minor) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let var_major = eig.eigenvalues[i_major].max(0.0);
    let var_minor = eig.eigenvalues[i_minor].max(0.0);
    let axis = eig.eigenvectors.column(i_major);
    let sigma_factors = axis_sigma_factors(
        points,
        &mean,
        &[axis.into(), eig.eigenvectors.column(i_minor).into()],
    );
    let mut azimuth = axis[1].atan2(axis[0]).to_degrees();
    azimuth = azimuth.rem_euclid(180.0);
    // Mahalanobis distance^2 of each point, counted inside each ellipse in one pass (no
    // per-point buffer: a campaign's statistics hold only its landing points).
    let inv = c.try_inverse();
    let k2: Vec<f64> = ELLIPSE_PROBABILITIES
        .iter()
        .map(|&p| {
            let k = (-2.0 * (1.0 - p).ln()).sqrt();
            k * k
        })
        .collect();
    let mut inside = vec![0usize; k2.len()];
    for &(x, y) in points {
        let d = Vector2::new(x, y) - mean;
        let v = inv.map_or(f64::INFINITY, |m| (d.transpose() * m * d)[(0, 0)]);
        for (count, &k2) in inside.iter_mut().zip(&k2) {
            *count += usize::from(v <= k2);
        }
    }
    let ellipses = ELLIPSE_PROBABILITIES
        .iter()
        .zip(&inside)
        .map(|(&p, &inside)| {
            let k = (-2.0 * (1.0 - p).ln()).sqrt();
            Ellipse {
                probability: p,
                k,
                semi_major_m: k * var_major.sqrt(),
                semi_major_m_ci95: sigma_factors[0].map(|f| f * k * var_major.sqrt()),
                semi_minor_m: k * var_minor.sqrt(),
                semi_minor_m_ci95: sigma_factors[1].map(|f| f * k * var_minor.sqrt()),
                azimuth_deg: azimuth,
                fraction_inside: inside as f64 / nf,
            }
        })
        .collect();
    // One distance buffer, about the mean first and then from the target.
    let mut dist: Vec<f64> = points
        .iter()
        .map(|&(x, y)| (x - mean.x).hypot(y - mean.y))
        .collect();
    dist.sort_by(f64::total_cmp);
    let cep50_mean_m = percentile(&dist, 50.0);
    let cep50_mean_m_ci95 = quantile_interval(&dist, 0.50);
    dist.clear();
    dist.extend(points.iter().map(|&(x, y)| x.hypot(y)));
    let miss = sorted(dist);
    let within_100m_fraction = fraction_within(&miss, 100.0);
    let within_1km_fraction = fraction_within(&miss, 1000.0);
    Some(LandingStats {
        count: n,
        mean_north_m: mean.x,
        mean_east_m: mean.y,
        covariance_m2: [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]],
        ellipses,
        empirical_ellipses: empirical_ellipses(points, &ELLIPSE_PROBABILITIES),
        cep50_target_m: percentile(&miss, 50.0),
        cep50_target_m_ci95: quantile_interval(&miss, 0.50),
        cep50_mean_m,
        cep50_mean_m_ci95,
        r90_m: percentile(&miss, 90.0),
        r90_m_ci95: quantile_interval(&miss, 0.90),
        r95_m: percentile(&miss, 95.0),
        r95_m_ci95: quantile_interval(&miss, 0.95),
        r99_m: percentile(&miss, 99.0),
        r99_m_ci95: quantile_interval(&miss, 0.99),
        miss_percentiles_m: [0.0, 10.0, 25.0, 50.0, 75.0, 90.0, 95.0, 99.0, 100.0]
            .iter()
            .map(|&p| (p, percentile(&miss, p)))
            .collect(),
        within_100m_fraction,
        within_100m_fraction_ci95: wilson_of_fraction(within_100m_fraction, n),
        within_1km_fraction,
        within_1km_fraction_ci95: wilson_of_fraction(within_1km_fraction, n),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    /// Samples of a Gaussian with sigma_major 3000 m along azimuth 30 deg and sigma_minor 800 m.
    fn gaussian(n: usize) -> Vec<(f64, f64)> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let az = 30.0_f64.to_radians();
        (0..n)
            .map(|_| {
                let a: f64 = StandardNormal.sample(&mut rng);
                let b: f64 = StandardNormal.sample(&mut rng);
                let (u, v) = (3000.0 * a, 800.0 * b);
                (
                    100.0 + u * az.cos() - v * az.sin(),
                    -50.0 + u * az.sin() + v * az.cos(),
                )
            })
            .collect()
    }

    #[test]
    fn ellipses_of_a_known_gaussian() {
        let s = landing_stats(&gaussian(100_000)).unwrap();
        let e99 = s.ellipses[3];
        // docs/physics.md section 7: k(99%) = 3.0349; 99% +- 0.5% of the samples inside.
        assert!((e99.k - 3.0349).abs() < 1e-4);
        assert!(
            (e99.fraction_inside - 0.99).abs() < 0.005,
            "{}",
            e99.fraction_inside
        );
        assert!((s.ellipses[0].fraction_inside - 0.50).abs() < 0.005);
        // Semi-axes within 1.5% of k sigma, azimuth within 1 degree.
        assert!((e99.semi_major_m / (3.0349 * 3000.0) - 1.0).abs() < 0.015);
        assert!((e99.semi_minor_m / (3.0349 * 800.0) - 1.0).abs() < 0.015);
        assert!((e99.azimuth_deg - 30.0).abs() < 1.0, "{}", e99.azimuth_deg);
        assert!((s.mean_north_m - 100.0).abs() < 30.0 && (s.mean_east_m + 50.0).abs() < 30.0);
    }

    #[test]
    fn cep_of_a_circular_gaussian() {
        // Circular Gaussian: CEP50 = sigma sqrt(2 ln 2) = 1.1774 sigma (Rayleigh median).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|_| {
                let a: f64 = StandardNormal.sample(&mut rng);
                let b: f64 = StandardNormal.sample(&mut rng);
                (10.0 * a, 10.0 * b)
            })
            .collect();
        let s = landing_stats(&pts).unwrap();
        assert!(
            (s.cep50_target_m / 11.774 - 1.0).abs() < 0.01,
            "{}",
            s.cep50_target_m
        );
        // R99: sigma sqrt(-2 ln 0.01) = 30.349.
        assert!((s.r99_m / 30.349 - 1.0).abs() < 0.02, "{}", s.r99_m);
    }

    /// Ten landings on the north axis, misses 10, 20, ..., 100 m, then 1000 and 5000 m.
    fn known_misses() -> Vec<(f64, f64)> {
        [
            50.0, 10.0, 100.0, 30.0, 5000.0, 20.0, 70.0, 1000.0, 40.0, 90.0, 60.0, 80.0,
        ]
        .iter()
        .map(|&m| (m, 0.0))
        .collect()
    }

    #[test]
    fn tail_percentiles_and_fractions_of_known_misses() {
        let s = landing_stats(&known_misses()).unwrap();
        // Sorted: 10 20 30 40 50 60 70 80 90 100 1000 5000 (n = 12).
        // p95: rank 0.95 x 11 = 10.45, 1000 + 0.45 x 4000 = 2800 m.
        assert!((s.r95_m - 2800.0).abs() < 1e-9, "{}", s.r95_m);
        // p99: rank 10.89, 1000 + 0.89 x 4000 = 4560 m.
        assert!((s.r99_m - 4560.0).abs() < 1e-9, "{}", s.r99_m);
        // p50: rank 5.5, between 60 and 70 m.
        assert!((s.cep50_target_m - 65.0).abs() < 1e-9);
        // 10 of 12 within 100 m (100 m itself counts), 11 of 12 within 1 km.
        assert_eq!(s.within_100m_fraction, 10.0 / 12.0);
        assert_eq!(s.within_1km_fraction, 11.0 / 12.0);
    }

    #[test]
    fn fraction_within_counts_the_limit_and_is_nan_without_data() {
        let v = [1.0, 2.0, 2.0, 3.0];
        assert_eq!(fraction_within(&v, 0.5), 0.0);
        assert_eq!(fraction_within(&v, 2.0), 0.75);
        assert_eq!(fraction_within(&v, 1e9), 1.0);
        assert!(fraction_within(&[], 1.0).is_nan());
    }

    #[test]
    fn percentile_interpolates_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 50.0), 2.5);
        assert_eq!(percentile(&v, 100.0), 4.0);
        assert_eq!(percentile(&v, 0.0), 1.0);
    }
}
