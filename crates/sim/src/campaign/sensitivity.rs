//! Which dispersion drives the landing point: the estimators of docs/physics.md section 30.
//!
//! - [`srrc`]: standardised rank regression coefficients (Saltelli et al., *Sensitivity
//!   Analysis in Practice*, 2004, section 5.2; Iman & Conover 1979) of an output on the
//!   dispersed inputs of plain Monte Carlo runs, with the R^2 of the rank regression. For
//!   independent inputs an SRRC squared is the share of the output's *rank* variance that
//!   input explains linearly; 1 - R^2 is what no monotone additive model of the inputs explains
//!   (interactions, non-monotone effects, and the random processes that are not inputs).
//! - [`sobol`]: variance-based first-order and total indices from a pick-freeze design
//!   (Saltelli et al. 2010, "Variance based sensitivity analysis of model output", Comput.
//!   Phys. Commun. 181: the first-order estimator of their table 2 (b), Jansen's total).
//!   S_i is the share of Var(Y) input i explains alone, S_Ti the share it has a hand in
//!   (alone or with others).
//!
//! Every interval is a 95% percentile bootstrap over the runs (Efron & Tibshirani 1993,
//! chapter 13): resample b draws its row indices from the stream keyed by (campaign seed, b,
//! [`BOOTSTRAP_STREAM`]), and the resamples are reduced in order, so the intervals are as
//! bit-reproducible as the campaign. A resample re-ranks its rows (the rank transform is part
//! of the estimator).

use rand::Rng;
use serde::Serialize;

use super::intervals::{CONFIDENCE, Interval, NO_INTERVAL};
use super::stats::percentile;
use crate::run::rng::named_stream;

/// Name of the bootstrap's random stream ([`named_stream`]): no dispersion has it.
pub const BOOTSTRAP_STREAM: &str = "sensitivity_bootstrap";

/// Why an index cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// Fewer usable rows than the estimator needs.
    #[error("{got} usable runs, at least {needed} needed for {what}")]
    TooFewRuns {
        /// What needs them.
        what: String,
        /// Rows needed.
        needed: usize,
        /// Rows there are.
        got: usize,
    },
    /// The worker threads could not be started.
    #[error("cannot start {0}")]
    Threads(String),
    /// The output does not vary over the runs.
    #[error("{0} does not vary over the runs: no variance to share out")]
    NoVariance(String),
}

/// One input's standardised rank regression coefficient.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SrrcRow {
    /// Input (a runs.csv input column).
    pub input: String,
    /// SRRC: the change of the output's standardised rank per unit of the input's, signed.
    pub srrc: f64,
    /// 95% bootstrap interval of `srrc`.
    pub srrc_ci95: Interval,
    /// `srrc` squared: the share of the output's rank variance the input explains linearly.
    pub rank_variance_share: f64,
}

/// The rank regression of one output on the inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Srrc {
    /// Rows regressed.
    pub rows: usize,
    /// R^2 of the rank regression: the share of the rank variance the inputs explain together.
    pub r2: f64,
    /// 95% bootstrap interval of `r2`.
    pub r2_ci95: Interval,
    /// One row per input, the largest |SRRC| first.
    pub inputs: Vec<SrrcRow>,
}

/// One input group's Sobol indices.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolRow {
    /// Input group.
    pub input: String,
    /// First-order index S_i: the share of Var(Y) explained by the group alone.
    pub first_order: f64,
    /// 95% bootstrap interval of `first_order`.
    pub first_order_ci95: Interval,
    /// Total index S_Ti: the share of Var(Y) the group takes part in (alone or interacting).
    pub total: f64,
    /// 95% bootstrap interval of `total`.
    pub total_ci95: Interval,
}

/// The Sobol indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sobol {
    /// Base rows N (each with its 2 + k runs).
    pub rows: usize,
    /// Var(Y) over the (k + 2) N runs of the design, in the output's unit squared.
    pub variance: f64,
    /// Sum of the first-order indices (1 for an additive model; less with interactions).
    pub sum_first_order: f64,
    /// One row per group, the largest total index first.
    pub inputs: Vec<SobolRow>,
}

/// Average ranks (1-based, ties sharing their mean rank) of `v`.
pub fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]).then(a.cmp(&b)));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        let mean = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            r[k] = mean;
        }
        i = j + 1;
    }
    r
}

/// `v` centred and scaled to unit sample standard deviation; `None` when it is constant.
fn standardised(v: &[f64]) -> Option<Vec<f64>> {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let ss: f64 = v.iter().map(|x| (x - mean) * (x - mean)).sum();
    let sd = (ss / (n - 1.0)).sqrt();
    (sd > 0.0 && sd.is_finite()).then(|| v.iter().map(|x| (x - mean) / sd).collect())
}

/// Solves `a x = b` for a symmetric positive definite `a` (row-major k x k) by Cholesky;
/// `None` when `a` is not positive definite (collinear inputs).
fn solve_spd(mut a: Vec<f64>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let k = b.len();
    for j in 0..k {
        let mut d = a[j * k + j];
        for p in 0..j {
            d -= a[j * k + p] * a[j * k + p];
        }
        if d <= 1e-12 {
            return None;
        }
        let d = d.sqrt();
        a[j * k + j] = d;
        for i in j + 1..k {
            let mut s = a[i * k + j];
            for p in 0..j {
                s -= a[i * k + p] * a[j * k + p];
            }
            a[i * k + j] = s / d;
        }
    }
    for i in 0..k {
        for p in 0..i {
            b[i] -= a[i * k + p] * b[p];
        }
        b[i] /= a[i * k + i];
    }
    for i in (0..k).rev() {
        for p in i + 1..k {
            b[i] -= a[p * k + i] * b[p];
        }
        b[i] /= a[i * k + i];
    }
    Some(b)
}

/// Standardised regression coefficients and R^2 of `y` on the columns `x` (raw values: the
/// caller ranks them); `None` where a column or `y` is constant or the columns are collinear.
pub fn standardised_regression(x: &[Vec<f64>], y: &[f64]) -> Option<(Vec<f64>, f64)> {
    let n = y.len();
    let zy = standardised(y)?;
    let zx: Vec<Vec<f64>> = x.iter().map(|c| standardised(c)).collect::<Option<_>>()?;
    let k = zx.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let scale = 1.0 / (n as f64 - 1.0);
    let mut corr = vec![0.0; k * k];
    for i in 0..k {
        for j in 0..=i {
            let c = dot(&zx[i], &zx[j]) * scale;
            corr[i * k + j] = c;
            corr[j * k + i] = c;
        }
    }
    let rxy: Vec<f64> = zx.iter().map(|c| dot(c, &zy) * scale).collect();
    let beta = solve_spd(corr, rxy.clone())?;
    let r2 = dot(&beta, &rxy);
    Some((beta, r2))
}

/// Row indices of bootstrap resample `b` of `n` rows.
fn resample(seed: u64, b: usize, n: usize) -> Vec<usize> {
    let mut rng = named_stream(seed, b as u64, BOOTSTRAP_STREAM);
    (0..n).map(|_| rng.random_range(0..n)).collect()
}

/// The equal-tailed 95% percentile interval of the bootstrap replicates (NaN ones, from a
/// degenerate resample, left out; no interval when fewer than half remain).
fn percentile_interval(mut reps: Vec<f64>) -> Interval {
    let total = reps.len();
    reps.retain(|v| v.is_finite());
    if reps.len() * 2 < total || reps.is_empty() {
        return NO_INTERVAL;
    }
    reps.sort_by(f64::total_cmp);
    let tail = 100.0 * (1.0 - CONFIDENCE) / 2.0;
    [percentile(&reps, tail), percentile(&reps, 100.0 - tail)]
}

/// SRRC of `y` (named `output`) on the inputs `x` (one column per name of `names`, the rows
/// of `y`), with `bootstrap` resamples keyed by `seed`. A constant input explains nothing:
/// it is kept out of the regression and reported with SRRC 0.
pub fn srrc(
    output: &str,
    names: &[&str],
    x: &[Vec<f64>],
    y: &[f64],
    seed: u64,
    bootstrap: usize,
) -> Result<Srrc, SensitivityError> {
    let n = y.len();
    let varying: Vec<usize> = (0..x.len())
        .filter(|&i| standardised(&x[i]).is_some())
        .collect();
    let needed = varying.len() + 3;
    if n < needed {
        return Err(SensitivityError::TooFewRuns {
            what: format!(
                "the rank regression of {output} on {} inputs",
                varying.len()
            ),
            needed,
            got: n,
        });
    }
    let fit = |rows: &[usize]| -> Option<(Vec<f64>, f64)> {
        let cols: Vec<Vec<f64>> = varying
            .iter()
            .map(|&i| ranks(&rows.iter().map(|&r| x[i][r]).collect::<Vec<_>>()))
            .collect();
        standardised_regression(
            &cols,
            &ranks(&rows.iter().map(|&r| y[r]).collect::<Vec<_>>()),
        )
    };
    let all: Vec<usize> = (0..n).collect();
    let (beta, r2) = fit(&all).ok_or_else(|| SensitivityError::NoVariance(output.to_owned()))?;
    let mut reps = vec![Vec::with_capacity(bootstrap); varying.len() + 1];
    for b in 0..bootstrap {
        let fitted = fit(&resample(seed, b, n));
        for (i, rep) in reps.iter_mut().enumerate() {
            rep.push(fitted.as_ref().map_or(
                f64::NAN,
                |(beta, r2)| {
                    if i < beta.len() { beta[i] } else { *r2 }
                },
            ));
        }
    }
    let mut intervals: Vec<Interval> = reps.into_iter().map(percentile_interval).collect();
    let r2_ci95 = intervals.pop().unwrap_or(NO_INTERVAL);
    let mut rows: Vec<SrrcRow> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let (s, ci) = match varying.iter().position(|&v| v == i) {
                Some(p) => (beta[p], intervals[p]),
                None => (0.0, [0.0, 0.0]),
            };
            SrrcRow {
                input: (*name).to_owned(),
                srrc: s,
                srrc_ci95: ci,
                rank_variance_share: s * s,
            }
        })
        .collect();
    rows.sort_by(|a, b| b.srrc.abs().total_cmp(&a.srrc.abs()));
    Ok(Srrc {
        rows: n,
        r2,
        r2_ci95,
        inputs: rows,
    })
}

/// (first-order, total) indices of every group, and Var(Y), from the rows `rows` of the
/// pick-freeze outputs: `f_a`, `f_b` and `f_ab[i]` (A with group i taken from B).
fn sobol_point(
    f_a: &[f64],
    f_b: &[f64],
    f_ab: &[Vec<f64>],
    rows: &[usize],
) -> (Vec<(f64, f64)>, f64) {
    let m = rows.len() as f64;
    // Var(Y) over every run of the rows: each run of the design, AB ones included, is a draw
    // of Y, so a heavy tail weighs as much in the variance as in the estimators' sums (from
    // A and B alone, a far landing among the AB runs can push S_T far beyond 1). The pooled
    // variance of the pairs is that of Janon et al. 2014; centring on the mean f0 frees the
    // estimators of the output's offset (Saltelli et al. 2010 subtract f0 likewise).
    let runs = (2 + f_ab.len()) as f64 * m;
    let all = || {
        rows.iter().flat_map(move |&j| {
            [f_a[j], f_b[j]]
                .into_iter()
                .chain(f_ab.iter().map(move |c| c[j]))
        })
    };
    let f0 = all().sum::<f64>() / runs;
    let var = all().map(|v| (v - f0).powi(2)).sum::<f64>() / (runs - 1.0);
    let idx = f_ab
        .iter()
        .map(|ab| {
            let (mut first, mut total) = (0.0, 0.0);
            for &j in rows {
                let (a, b, c) = (f_a[j] - f0, f_b[j] - f0, ab[j] - f0);
                first += b * (c - a);
                total += (a - c) * (a - c);
            }
            (first / m / var, total / (2.0 * m) / var)
        })
        .collect();
    (idx, var)
}

/// Sobol first-order and total indices of `output` for the groups `names` from the outputs
/// of a pick-freeze design over N base rows: `f_a[j]`, `f_b[j]` and `f_ab[i][j]` (row j of A
/// with group i's inputs from row j of B), with `bootstrap` resamples of the rows keyed by
/// `seed`.
pub fn sobol(
    output: &str,
    names: &[&str],
    f_a: &[f64],
    f_b: &[f64],
    f_ab: &[Vec<f64>],
    seed: u64,
    bootstrap: usize,
) -> Result<Sobol, SensitivityError> {
    let n = f_a.len();
    if n < 3 {
        return Err(SensitivityError::TooFewRuns {
            what: format!("the Sobol indices of {output}"),
            needed: 3,
            got: n,
        });
    }
    let all: Vec<usize> = (0..n).collect();
    let (point, variance) = sobol_point(f_a, f_b, f_ab, &all);
    if !(variance > 0.0 && variance.is_finite()) {
        return Err(SensitivityError::NoVariance(output.to_owned()));
    }
    let mut reps = vec![(Vec::new(), Vec::new()); names.len()];
    for b in 0..bootstrap {
        let (idx, _) = sobol_point(f_a, f_b, f_ab, &resample(seed, b, n));
        for (rep, (s, st)) in reps.iter_mut().zip(idx) {
            rep.0.push(s);
            rep.1.push(st);
        }
    }
    let mut inputs: Vec<SobolRow> = names
        .iter()
        .zip(point)
        .zip(reps)
        .map(|((name, (s, st)), (rs, rst))| SobolRow {
            input: (*name).to_owned(),
            first_order: s,
            first_order_ci95: percentile_interval(rs),
            total: st,
            total_ci95: percentile_interval(rst),
        })
        .collect();
    let sum_first_order = inputs.iter().map(|r| r.first_order).sum();
    inputs.sort_by(|a, b| b.total.total_cmp(&a.total));
    Ok(Sobol {
        rows: n,
        variance,
        sum_first_order,
        inputs,
    })
}
