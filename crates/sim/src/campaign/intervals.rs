//! 95% confidence intervals of the campaign statistics (docs/physics.md section 7), in closed
//! form and without random numbers, so that they are as reproducible as the statistics.
//!
//! - Quantiles (CEP50, R90, R95, R99, the reachable CEP50 and R90): the distribution-free
//!   order-statistic interval (Hahn & Meeker, *Statistical Intervals*, 1991, section 5.3;
//!   Meeker, Hahn & Escobar, 2nd ed., 2017, section 5.3). For the p-quantile x_p of n
//!   continuous draws, the count B of draws at or below x_p is Binomial(n, p), and
//!   [x_(l), x_(u)] (order statistics, 1-based) covers x_p with probability
//!   P(l <= B < u) exactly, whatever the distribution. The ranks are grown one at a time from
//!   floor(np), on the side whose next rank is nearer np (as symmetric about np as the ranks
//!   allow), until that probability reaches 95%: the coverage is at least 95%, and no more
//!   than one rank's probability above it. Where the sample allows two finite bounds, a side
//!   that has reached the sample's extreme stops and the other grows on.
//! - Shares (within 100 m, within 1 km, unreachable): the Wilson score interval (Wilson 1927,
//!   "Probable inference, the law of succession, and statistical inference", JASA 22).
//!
//! **Too few samples.** When even the whole sample does not reach 95% on one side (a
//! 95% bound on R99 needs at least 299 draws, R90 29, the median 6), that side is open: its
//! bound is NaN (`null` in summary.json, an empty field in sweep.csv, `open` on the console).
//! The interval is then [x_(l), +inf) or (-inf, x_(u)], still of at least 95% coverage.
//!
//! The binomial probabilities are exact (no normal approximation): the probability
//! function is built outward from its mode by the ratio of neighbouring terms, relative to
//! the mode's, and stopped once a term falls below 1e-18 of it; the mass left out is below
//! 1e-15 of the total. That is O(sqrt(n p (1 - p))) terms, each at most 1 (no overflow, no
//! factorials), so n of 10^6 costs a few thousand multiplications.

/// Confidence level of every interval.
pub const CONFIDENCE: f64 = 0.95;

/// The standard normal quantile of 1 - (1 - [`CONFIDENCE`]) / 2 = 0.975.
pub const Z95: f64 = 1.959_963_984_540_054;

/// A confidence interval `[lower, upper]` in the unit of its statistic; a NaN bound is an
/// open side (too few samples for it).
pub type Interval = [f64; 2];

/// An interval of no data: both sides NaN.
pub const NO_INTERVAL: Interval = [f64::NAN, f64::NAN];

/// The order statistics bracketing a quantile: [x_(lower), x_(upper)], 1-based ranks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankInterval {
    /// Rank of the lower bound, 1..=n; 0 for an open lower side (-inf).
    pub lower: usize,
    /// Rank of the upper bound, 1..=n; n + 1 for an open upper side (+inf).
    pub upper: usize,
    /// P(lower <= Binomial(n, p) < upper): the interval's coverage for any continuous
    /// distribution.
    pub coverage: f64,
}

/// Binomial(n, p) probabilities for k in `start..start + pmf.len()`, normalised over that
/// window, which holds all but 1e-15 of the mass.
struct BinomialWindow {
    start: usize,
    pmf: Vec<f64>,
}

impl BinomialWindow {
    /// Relative terms below this fraction of the mode's end the window.
    const CUTOFF: f64 = 1e-18;

    fn new(n: usize, p: f64) -> Self {
        let q = 1.0 - p;
        let mode = (((n + 1) as f64 * p).floor() as usize).min(n);
        // Downward: P(k - 1) / P(k) = k q / ((n - k + 1) p).
        let mut below = Vec::new();
        let (mut k, mut w) = (mode, 1.0_f64);
        while k > 0 {
            w *= k as f64 * q / ((n - k + 1) as f64 * p);
            if w < Self::CUTOFF {
                break;
            }
            below.push(w);
            k -= 1;
        }
        // Upward: P(k + 1) / P(k) = (n - k) p / ((k + 1) q).
        let mut above = Vec::new();
        let (mut k, mut w) = (mode, 1.0_f64);
        while k < n {
            w *= (n - k) as f64 * p / ((k + 1) as f64 * q);
            if w < Self::CUTOFF {
                break;
            }
            above.push(w);
            k += 1;
        }
        let start = mode - below.len();
        let mut pmf: Vec<f64> = below.into_iter().rev().collect();
        pmf.push(1.0);
        pmf.extend(above);
        let total: f64 = pmf.iter().sum();
        for v in &mut pmf {
            *v /= total;
        }
        Self { start, pmf }
    }

    /// P(B = k) (0 outside the window).
    fn at(&self, k: usize) -> f64 {
        k.checked_sub(self.start)
            .and_then(|i| self.pmf.get(i))
            .copied()
            .unwrap_or(0.0)
    }
}

/// The ranks of the [`CONFIDENCE`] interval of the p-quantile (0 < p < 1) of n samples;
/// `None` for no samples or p outside (0, 1).
pub fn quantile_ranks(n: usize, p: f64) -> Option<RankInterval> {
    if n == 0 || !(p > 0.0 && p < 1.0) {
        return None;
    }
    let b = BinomialWindow::new(n, p);
    let mean = n as f64 * p;
    // B-interval [lo, hi] = [l, u - 1], grown from floor(np).
    let (mut lo, mut hi) = {
        let k = (mean.floor() as usize).min(n);
        (k, k)
    };
    let mut coverage = b.at(lo);
    // Whether [x_(1), x_(n)] reaches 95%: then neither side is opened (B = 0 or n taken in),
    // however lopsided the ranks must grow; otherwise the ranks grow by distance alone.
    let closable = 1.0 - b.at(0) - b.at(n) >= CONFIDENCE;
    while coverage < CONFIDENCE && (lo > 0 || hi < n) {
        let nearer_below = mean - (lo - 1) as f64 <= (hi + 1) as f64 - mean;
        let (can_down, can_up) = if closable {
            (lo > 1, hi + 1 < n)
        } else {
            (lo > 0, hi < n)
        };
        let down = if can_down && can_up {
            nearer_below
        } else if can_down || can_up {
            can_down
        } else {
            // Only when closable and [lo, hi] = [1, n - 1], which already holds 95%.
            lo > 0
        };
        if down {
            lo -= 1;
            coverage += b.at(lo);
        } else {
            hi += 1;
            coverage += b.at(hi);
        }
    }
    Some(RankInterval {
        lower: lo,
        upper: hi + 1,
        coverage: coverage.min(1.0),
    })
}

/// The [`CONFIDENCE`] interval of the p-quantile (0 < p < 1, a fraction, not a percentage)
/// of `sorted` data, in its unit; NaN on an open side, [`NO_INTERVAL`] without data.
pub fn quantile_interval(sorted: &[f64], p: f64) -> Interval {
    let n = sorted.len();
    quantile_ranks(n, p).map_or(NO_INTERVAL, |r| {
        let at = |rank: usize| {
            if (1..=n).contains(&rank) {
                sorted[rank - 1]
            } else {
                f64::NAN
            }
        };
        [at(r.lower), at(r.upper)]
    })
}

/// The Wilson score [`CONFIDENCE`] interval of a share of `k` successes in `n` trials (a
/// fraction in [0, 1]); [`NO_INTERVAL`] for no trials.
pub fn wilson(k: usize, n: usize) -> Interval {
    if n == 0 {
        return NO_INTERVAL;
    }
    let (nf, z2) = (n as f64, Z95 * Z95);
    let share = k.min(n) as f64 / nf;
    let d = 1.0 + z2 / nf;
    let centre = (share + z2 / (2.0 * nf)) / d;
    let half = Z95 * (share * (1.0 - share) / nf + z2 / (4.0 * nf * nf)).sqrt() / d;
    // At k = 0 and k = n a bound is 0 or 1 exactly (centre -+ half, rounded).
    let lower = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let upper = if k >= n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [lower, upper]
}

/// [`wilson`] of a share given as a fraction of `n` (as the statistics store it).
pub fn wilson_of_fraction(fraction: f64, n: usize) -> Interval {
    if !fraction.is_finite() {
        return NO_INTERVAL;
    }
    wilson((fraction * n as f64).round() as usize, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// P(lower <= Bin(n, p) < upper) by exact rational sums (small n only).
    fn exact_coverage(n: u64, p: f64, lower: usize, upper: usize) -> f64 {
        let mut c = 1.0_f64; // n choose k, k = 0
        let mut s = 0.0;
        for k in 0..=n {
            if (lower as u64..upper as u64).contains(&k) {
                s += c * p.powi(k as i32) * (1.0 - p).powi((n - k) as i32);
            }
            c = c * (n - k) as f64 / (k + 1) as f64;
        }
        s
    }

    #[test]
    fn ranks_match_the_exact_binomial_and_the_python_table() {
        for (n, p) in [(20, 0.5), (60, 0.9), (100, 0.99), (200, 0.5), (400, 0.5)] {
            let r = quantile_ranks(n, p).unwrap();
            let exact = exact_coverage(n as u64, p, r.lower, r.upper);
            assert!((r.coverage - exact).abs() < 1e-12, "{n} {p}: {r:?} {exact}");
            assert!(r.coverage >= CONFIDENCE, "{n} {p}: {r:?}");
        }
        // The same ranks as an independent computation (Python, lgamma): n = 200 median
        // [x_(86), x_(114)] at 95.20%; n = 1000, p = 0.99: [x_(984), x_(997)] at 96.35%.
        let r = quantile_ranks(200, 0.5).unwrap();
        assert_eq!((r.lower, r.upper), (86, 114));
        assert!((r.coverage - 0.951_998_5).abs() < 1e-6, "{r:?}");
        let r = quantile_ranks(1000, 0.99).unwrap();
        assert_eq!((r.lower, r.upper), (984, 997));
        assert!((r.coverage - 0.963_536_3).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn too_few_samples_open_a_side() {
        // Median of 5: even [x_(1), x_(5)] holds only 1 - 2/32 = 93.75%.
        let r = quantile_ranks(5, 0.5).unwrap();
        assert_eq!(r.lower, 0);
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        let i = quantile_interval(&v, 0.5);
        assert!(i[0].is_nan() && i[1] == 5.0, "{i:?}");
        // Median of 6: the sample range, 1 - 2/64.
        assert_eq!(quantile_ranks(6, 0.5).unwrap().upper, 6);
        // R99 of 200 draws: no upper bound (P(all below x_0.99) = 0.99^200 = 13%), and the
        // lower one where the ranks from np reach 95%, not the sample's minimum.
        let r = quantile_ranks(200, 0.99).unwrap();
        assert_eq!((r.lower, r.upper), (195, 201));
        assert!(r.coverage >= CONFIDENCE);
        // Two finite bounds from 299 draws on (1 - 0.99^299 - 0.01^299 = 95.05%), R90 29.
        for (n, p) in [(299, 0.99), (29, 0.9), (6, 0.5)] {
            let closed = |n| {
                let r = quantile_ranks(n, p).unwrap();
                r.lower >= 1 && r.upper <= n
            };
            assert!(closed(n) && !closed(n - 1), "{n} {p}");
        }
        let r = quantile_ranks(300, 0.99).unwrap();
        assert_eq!((r.lower, r.upper), (290, 300));
        assert!(quantile_interval(&[], 0.5)[0].is_nan());
        assert!(quantile_ranks(10, 1.0).is_none());
    }

    #[test]
    fn a_million_samples_are_cheap_and_finite() {
        for p in [0.5, 0.9, 0.99] {
            let r = quantile_ranks(1_000_000, p).unwrap();
            let centre = 1e6 * p;
            let half = Z95 * (1e6 * p * (1.0 - p)).sqrt();
            // Close to the normal approximation's ranks, np +- 1.96 sqrt(np(1-p)).
            assert!((r.lower as f64 - (centre - half)).abs() < 3.0, "{p} {r:?}");
            assert!((r.upper as f64 - (centre + half)).abs() < 3.0, "{p} {r:?}");
            assert!(r.coverage >= CONFIDENCE && r.coverage < CONFIDENCE + 1e-3);
        }
    }

    /// Rayleigh(sigma = 10 m) misses by inversion: r = sigma sqrt(-2 ln(1 - u)).
    fn rayleigh(rng: &mut impl Rng, n: usize) -> Vec<f64> {
        let mut v: Vec<f64> = (0..n)
            .map(|_| 10.0 * (-2.0 * (1.0 - rng.random::<f64>()).ln()).sqrt())
            .collect();
        v.sort_by(f64::total_cmp);
        v
    }

    /// Share of 1000 repetitions whose interval of the p-quantile of n Rayleigh misses holds
    /// the true quantile, sigma sqrt(-2 ln(1 - p)).
    fn quantile_coverage(n: usize, p: f64, seed: u64) -> f64 {
        let truth = 10.0 * (-2.0 * (1.0 - p).ln()).sqrt();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let hits = (0..1000)
            .filter(|_| {
                let [lo, hi] = quantile_interval(&rayleigh(&mut rng, n), p);
                lo <= truth && truth <= hi
            })
            .count();
        hits as f64 / 1000.0
    }

    #[test]
    fn order_statistic_intervals_cover_known_quantiles() {
        // 1000 repetitions: the share covered is within 3 sd (0.7%) of the exact coverage
        // and inside the 93-97% of the floor. R99 needs n >= 299 for a two-sided interval,
        // so its check draws 1000 misses a repetition.
        for (n, p, seed) in [(200, 0.5, 1), (200, 0.9, 2), (1000, 0.99, 3)] {
            let expected = quantile_ranks(n, p).unwrap().coverage;
            let got = quantile_coverage(n, p, seed);
            let sd = (expected * (1.0 - expected) / 1000.0).sqrt();
            assert!(
                (got - expected).abs() < 3.0 * sd,
                "{n} {p}: {got} vs {expected}"
            );
            assert!((0.93..=0.97).contains(&got), "{n} {p}: {got}");
        }
    }

    #[test]
    fn a_too_narrow_interval_fails_the_coverage_check() {
        // The check can fail: the interval of the 49% quantile, taken for the median's,
        // misses the true median far more often than 5%.
        let truth = 10.0 * (2.0_f64.ln() * 2.0).sqrt();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let hits = (0..1000)
            .filter(|_| {
                let [lo, hi] = quantile_interval(&rayleigh(&mut rng, 2000), 0.45);
                lo <= truth && truth <= hi
            })
            .count();
        assert!(hits < 900, "{hits}");
    }

    #[test]
    fn wilson_covers_a_known_share() {
        // 1000 repetitions of 200 Bernoulli(0.1) trials.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let hits = (0..1000)
            .filter(|_| {
                let k = (0..200).filter(|_| rng.random::<f64>() < 0.1).count();
                let [lo, hi] = wilson(k, 200);
                lo <= 0.1 && 0.1 <= hi
            })
            .count();
        let got = hits as f64 / 1000.0;
        assert!((0.93..=0.97).contains(&got), "{got}");
    }

    #[test]
    fn wilson_of_known_counts() {
        // 400 of 400: (99.05%, 100%), as the README states "99-100%".
        let [lo, hi] = wilson(400, 400);
        assert!((lo - 0.990_487).abs() < 1e-5 && hi == 1.0, "{lo} {hi}");
        let [lo, hi] = wilson(0, 10);
        assert!(lo == 0.0 && (hi - 0.277_52).abs() < 1e-4, "{hi}");
        // 50 of 100: 0.5 +- 0.0962 (Wilson's centre is the share itself).
        let [lo, hi] = wilson(50, 100);
        assert!((lo - 0.403_832).abs() < 1e-5 && (hi - 0.596_168).abs() < 1e-5);
        assert!(wilson(1, 0)[0].is_nan());
        assert_eq!(wilson_of_fraction(0.75, 8), wilson(6, 8));
    }
}
