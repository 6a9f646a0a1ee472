//! Ellipses that hold what they say (docs/physics.md section 24), and the intervals of the
//! Gaussian ellipses' axes.
//!
//! - **Empirical containment ellipses.** The shape is a robust covariance of the landing
//!   points: the minimum-covariance-determinant estimate reached by concentration steps
//!   (Rousseeuw & Van Driessen, "A fast algorithm for the minimum covariance determinant
//!   estimator", Technometrics 41, 1999) from the sample mean and covariance, keeping the
//!   75% of the points nearest in Mahalanobis distance, so that a few far outliers neither
//!   stretch nor turn it. The p-ellipse is that shape about the robust centre scaled to the
//!   ceil(p n)-th smallest Mahalanobis radius of the points: it holds at least p of them and
//!   fewer than p + 1/n (ties aside). Its scale is an order statistic of the radii, so it has
//!   the distribution-free order-statistic interval of the p-quantile
//!   ([`super::intervals::quantile_interval`]); the interval takes the shape as known (the
//!   shape's own sampling error is not in it).
//! - **Gaussian ellipse axes.** The semi-axes are k sqrt(lambda), lambda the sample variance
//!   along a principal axis. Their 95% interval is the asymptotic, distribution-free one of a
//!   variance on the log scale: ln lambda +- z sqrt((kappa - 1) / n), kappa the sample
//!   kurtosis of the projections on that axis (3 for a Gaussian, where it is the
//!   normal-theory 2/n; heavy tails widen it). It neglects the rotation of the axes, a
//!   second-order effect unless the two variances are nearly equal.

use nalgebra::{Matrix2, SymmetricEigen, Vector2};
use serde::Serialize;

use super::intervals::{Interval, NO_INTERVAL, Z95, quantile_interval};

/// Share of the points the robust shape is fitted to.
pub const ROBUST_SHARE: f64 = 0.75;

/// An empirical containment ellipse: the robust shape scaled to hold a share of the points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmpiricalEllipse {
    /// Share of the points it is scaled to hold.
    pub probability: f64,
    /// Centre, m north (the robust centre).
    pub centre_north_m: f64,
    /// Centre, m east.
    pub centre_east_m: f64,
    /// Scale: the semi-axes are k sigma of the robust shape (its Mahalanobis radius).
    pub k: f64,
    /// 95% order-statistic interval of `k`.
    pub k_ci95: Interval,
    /// Semi-major axis, m.
    pub semi_major_m: f64,
    /// 95% interval of the semi-major axis (from `k_ci95`), m.
    pub semi_major_m_ci95: Interval,
    /// Semi-minor axis, m.
    pub semi_minor_m: f64,
    /// 95% interval of the semi-minor axis (from `k_ci95`), m.
    pub semi_minor_m_ci95: Interval,
    /// Azimuth of the major axis, degrees clockwise from north, in [0, 180).
    pub azimuth_deg: f64,
    /// Fraction of the landing points inside (on the boundary counts).
    pub fraction_inside: f64,
}

/// Mean and covariance (divided by n - 1; zero for one point) of the points at `idx`.
fn moments(points: &[(f64, f64)], idx: &[usize]) -> (Vector2<f64>, Matrix2<f64>) {
    let nf = idx.len() as f64;
    let (sn, se) = idx
        .iter()
        .fold((0.0, 0.0), |(a, b), &i| (a + points[i].0, b + points[i].1));
    let mean = Vector2::new(sn / nf, se / nf);
    let mut c = Matrix2::zeros();
    for &i in idx {
        let d = Vector2::new(points[i].0, points[i].1) - mean;
        c += d * d.transpose();
    }
    if idx.len() > 1 {
        c /= nf - 1.0;
    }
    (mean, c)
}

/// Squared Mahalanobis radius of `p` about `centre` under `inv` (the inverse shape).
fn radius2(p: (f64, f64), centre: &Vector2<f64>, inv: &Matrix2<f64>) -> f64 {
    let d = Vector2::new(p.0, p.1) - centre;
    (d.transpose() * inv * d)[(0, 0)]
}

/// The robust centre and shape of `points` (module docs); `None` when no shape is invertible
/// (fewer than three distinct points, or all on a line).
pub fn robust_shape(points: &[(f64, f64)]) -> Option<(Vector2<f64>, Matrix2<f64>)> {
    let n = points.len();
    let all: Vec<usize> = (0..n).collect();
    let (mut centre, mut shape) = moments(points, &all);
    let mut inv = shape.try_inverse()?;
    let h = ((ROBUST_SHARE * n as f64).ceil() as usize).clamp(3.min(n), n);
    let mut subset: Vec<usize> = Vec::new();
    // Each concentration step lowers the subset's covariance determinant; they stop when the
    // subset repeats (in practice after a few steps).
    for _ in 0..50 {
        let r: Vec<f64> = points.iter().map(|&p| radius2(p, &centre, &inv)).collect();
        let mut order = all.clone();
        // A stable sort: ties keep run order, so the subset is reproducible.
        order.sort_by(|&a, &b| r[a].total_cmp(&r[b]));
        order.truncate(h);
        order.sort_unstable();
        if order == subset {
            break;
        }
        let (c, s) = moments(points, &order);
        match s.try_inverse() {
            Some(i) => (centre, shape, inv) = (c, s, i),
            None => break,
        }
        subset = order;
    }
    Some((centre, shape))
}

/// Semi-axis sigmas (major, minor) and azimuth of the major axis (degrees from north, in
/// [0, 180)) of a covariance, with the unit eigenvectors (major, minor).
pub fn principal_axes(c: &Matrix2<f64>) -> ((f64, f64), f64, [Vector2<f64>; 2]) {
    let eig = SymmetricEigen::new(*c);
    let (i_major, i_minor) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let major: Vector2<f64> = eig.eigenvectors.column(i_major).into();
    let minor: Vector2<f64> = eig.eigenvectors.column(i_minor).into();
    let azimuth = major[1].atan2(major[0]).to_degrees().rem_euclid(180.0);
    (
        (
            eig.eigenvalues[i_major].max(0.0).sqrt(),
            eig.eigenvalues[i_minor].max(0.0).sqrt(),
        ),
        azimuth,
        [major, minor],
    )
}

/// The empirical containment ellipses of `points` for each probability (module docs); NaN
/// sizes (`null` in JSON) when the points have no invertible shape.
pub fn empirical_ellipses(points: &[(f64, f64)], probabilities: &[f64]) -> Vec<EmpiricalEllipse> {
    let n = points.len();
    let Some((centre, shape)) = robust_shape(points) else {
        return probabilities
            .iter()
            .map(|&p| EmpiricalEllipse {
                probability: p,
                centre_north_m: f64::NAN,
                centre_east_m: f64::NAN,
                k: f64::NAN,
                k_ci95: NO_INTERVAL,
                semi_major_m: f64::NAN,
                semi_major_m_ci95: NO_INTERVAL,
                semi_minor_m: f64::NAN,
                semi_minor_m_ci95: NO_INTERVAL,
                azimuth_deg: f64::NAN,
                fraction_inside: f64::NAN,
            })
            .collect();
    };
    let inv = shape
        .try_inverse()
        .expect("robust_shape returns an invertible shape");
    let ((s_major, s_minor), azimuth, _) = principal_axes(&shape);
    let mut radii: Vec<f64> = points
        .iter()
        .map(|&p| radius2(p, &centre, &inv).max(0.0).sqrt())
        .collect();
    radii.sort_by(f64::total_cmp);
    probabilities
        .iter()
        .map(|&p| {
            let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
            let k = radii[rank - 1];
            let k_ci95 = quantile_interval(&radii, p);
            EmpiricalEllipse {
                probability: p,
                centre_north_m: centre.x,
                centre_east_m: centre.y,
                k,
                k_ci95,
                semi_major_m: k * s_major,
                semi_major_m_ci95: k_ci95.map(|v| v * s_major),
                semi_minor_m: k * s_minor,
                semi_minor_m_ci95: k_ci95.map(|v| v * s_minor),
                azimuth_deg: azimuth,
                fraction_inside: radii.partition_point(|&r| r <= k) as f64 / n as f64,
            }
        })
        .collect()
}

/// 95% intervals of the standard deviations along the principal `axes` (unit vectors) of
/// `points` about `mean` (module docs), as factors [lower, upper] on the estimate; NaN below
/// four points.
pub fn axis_sigma_factors(
    points: &[(f64, f64)],
    mean: &Vector2<f64>,
    axes: &[Vector2<f64>; 2],
) -> [Interval; 2] {
    let n = points.len();
    axes.map(|v| {
        if n < 4 {
            return NO_INTERVAL;
        }
        let (m2, m4) = points.iter().fold((0.0, 0.0), |(a, b), &(x, y)| {
            let t = v.dot(&(Vector2::new(x, y) - mean));
            let t2 = t * t;
            (a + t2, b + t2 * t2)
        });
        let nf = n as f64;
        let (m2, m4) = (m2 / nf, m4 / nf);
        if m2 <= 0.0 {
            return NO_INTERVAL;
        }
        let kurtosis = m4 / (m2 * m2);
        // Half the log-variance's standard error: the sigma is the variance's square root.
        let half = 0.5 * Z95 * ((kurtosis - 1.0).max(0.0) / nf).sqrt();
        [(-half).exp(), half.exp()]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::intervals::quantile_ranks;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    /// A Gaussian of sigma 3000 m along azimuth 30 deg and 800 m across, about (100, -50) m.
    fn gaussian(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> Vec<(f64, f64)> {
        let az = 30.0_f64.to_radians();
        (0..n)
            .map(|_| {
                let a: f64 = StandardNormal.sample(rng);
                let b: f64 = StandardNormal.sample(rng);
                let (u, v) = (3000.0 * a, 800.0 * b);
                (
                    100.0 + u * az.cos() - v * az.sin(),
                    -50.0 + u * az.sin() + v * az.cos(),
                )
            })
            .collect()
    }

    /// Heavy tails: a Gaussian core with 5% of the points 20 times wider, the shape of the
    /// landings the issue measured (a Gaussian fit's 99% ellipse held 95%).
    fn contaminated(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> Vec<(f64, f64)> {
        let mut pts = gaussian(rng, n);
        for p in pts.iter_mut().step_by(20) {
            *p = (p.0 * 20.0, p.1 * 20.0);
        }
        pts
    }

    #[test]
    fn empirical_ellipses_hold_their_share_where_the_gaussian_fit_does_not() {
        // The floor: the 99% ellipse holds 99% +- 0.5% of the points it was fitted to; by
        // construction it holds ceil(0.99 n) / n, within 1/n above 99%.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for n in [200, 1000, 5000] {
            let pts = contaminated(&mut rng, n);
            let e = empirical_ellipses(&pts, &[0.5, 0.9, 0.95, 0.99]);
            for e in &e {
                assert!(
                    e.fraction_inside >= e.probability
                        && e.fraction_inside < e.probability + 1.0 / n as f64 + 1e-12,
                    "n {n}: {e:?}"
                );
            }
            assert!((e[3].fraction_inside - 0.99).abs() <= 0.005);
            let [lo, hi] = e[3].semi_major_m_ci95;
            assert!(lo <= e[3].semi_major_m && (hi.is_nan() || e[3].semi_major_m <= hi));
        }
        // The robust shape keeps the core's orientation, 30 deg, with the 5% outliers in.
        let pts = contaminated(&mut rng, 5000);
        let e = empirical_ellipses(&pts, &[0.5]);
        assert!(
            (e[0].azimuth_deg - 30.0).abs() < 2.0,
            "{}",
            e[0].azimuth_deg
        );
        // And its aspect: ratio of the axes 3000 / 800 within 5%.
        assert!((e[0].semi_major_m / e[0].semi_minor_m / 3.75 - 1.0).abs() < 0.05);
    }

    /// Mass of a fixed Gaussian inside the ellipse (centre, inverse shape, scale k), counted
    /// over a large reference sample.
    fn mass(reference: &[(f64, f64)], centre: &Vector2<f64>, inv: &Matrix2<f64>, k: f64) -> f64 {
        reference
            .iter()
            .filter(|&&p| radius2(p, centre, inv) <= k * k)
            .count() as f64
            / reference.len() as f64
    }

    /// Coverage of the empirical ellipse's scale interval: on 1000 Gaussian samples of 500
    /// points, [k_lo, k_hi] covers the scale that holds 90% of the true distribution (for the
    /// fitted shape) as often as the order-statistic interval says, within 2.5 points (3.4
    /// binomial sigma of 1000 repetitions, plus the shape's own error, which the interval
    /// leaves out).
    #[test]
    fn empirical_scale_interval_covers_the_true_containment_scale() {
        let (n, p, reps) = (500, 0.9, 1000);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let reference = gaussian(&mut rng, 40_000);
        let mut covered = 0;
        for _ in 0..reps {
            let pts = gaussian(&mut rng, n);
            let (centre, shape) = robust_shape(&pts).unwrap();
            let inv = shape.try_inverse().unwrap();
            let e = empirical_ellipses(&pts, &[p])[0];
            let [lo, hi] = e.k_ci95;
            if mass(&reference, &centre, &inv, lo) <= p && p <= mass(&reference, &centre, &inv, hi)
            {
                covered += 1;
            }
        }
        let expected = quantile_ranks(n, p).unwrap().coverage;
        let observed = f64::from(covered) / f64::from(reps);
        assert!(
            (observed - expected).abs() < 0.025,
            "{observed} vs {expected}"
        );
    }

    /// Coverage of the Gaussian axes' interval: on 1000 Gaussian samples of 200 points the
    /// 95% interval of each sigma covers the truth (3000 m, 800 m) 93-97% of the time (the
    /// issue's floor; 1000 repetitions give a binomial sigma of 0.7 points).
    #[test]
    fn gaussian_axis_interval_covers_the_true_sigma() {
        let (n, reps) = (200, 1000);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let mut covered = [0u32; 2];
        for _ in 0..reps {
            let pts = gaussian(&mut rng, n);
            let all: Vec<usize> = (0..n).collect();
            let (mean, c) = moments(&pts, &all);
            let ((s_major, s_minor), _, axes) = principal_axes(&c);
            let f = axis_sigma_factors(&pts, &mean, &axes);
            for (i, (s, truth)) in [(s_major, 3000.0), (s_minor, 800.0)].iter().enumerate() {
                if s * f[i][0] <= *truth && *truth <= s * f[i][1] {
                    covered[i] += 1;
                }
            }
        }
        for c in covered {
            let share = f64::from(c) / f64::from(reps);
            assert!((0.93..=0.97).contains(&share), "{share}");
        }
    }

    #[test]
    fn degenerate_points_have_no_ellipse() {
        let line: Vec<(f64, f64)> = (0..10).map(|i| (f64::from(i), 0.0)).collect();
        assert!(robust_shape(&line).is_none());
        let e = empirical_ellipses(&line, &[0.5]);
        assert!(e[0].k.is_nan() && e[0].fraction_inside.is_nan());
        let mean = Vector2::new(0.0, 0.0);
        let axes = [Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)];
        assert!(axis_sigma_factors(&line[..3], &mean, &axes)[0][0].is_nan());
    }
}
