//! `mc --until STAT:TOL`: fly until a statistic's 95% interval is narrow enough.
//!
//! The decision is taken only at fixed checkpoints in run order, every [`CHECKPOINT_RUNS`]
//! runs counted from run 0 (and at the campaign's `--runs`, where it ends anyway), on the
//! runs 0..checkpoint: it depends on those runs' outcomes alone, never on the threads or on
//! which runs happened to finish first. 128 is a power of two, so a Sobol campaign stops on a
//! balanced prefix of its sequence (an LHS one stops with its strata incomplete: its
//! stratification is over `--runs`). Stopping when an interval first looks narrow enough
//! makes it a little optimistic (the statistic is looked at up to runs/128 times); the
//! checkpoints' spacing keeps the looks few.

use serde::Serialize;

use super::Summary;
use super::intervals::Interval;

/// Runs between two checkpoints.
pub const CHECKPOINT_RUNS: u64 = 128;

/// The statistic an `--until` watches (of every landing, about the target).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum UntilStat {
    /// Median miss.
    Cep50,
    /// 90th percentile of the miss.
    R90,
    /// 95th percentile of the miss.
    R95,
    /// 99th percentile of the miss.
    R99,
}

/// The tolerance on the interval's half-width.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Tolerance {
    /// A fraction of the statistic (`5%` is 0.05).
    Relative(f64),
    /// Metres.
    Metres(f64),
}

/// An `--until STAT:TOL` stopping rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Until {
    /// The statistic.
    pub stat: UntilStat,
    /// Its tolerance.
    pub tolerance: Tolerance,
}

impl std::str::FromStr for Until {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (stat, tol) = s
            .split_once(':')
            .ok_or_else(|| format!("`{s}`: expected STAT:TOL, e.g. cep50:5% or r99:2m"))?;
        let stat = match stat.to_ascii_lowercase().as_str() {
            "cep50" => UntilStat::Cep50,
            "r90" => UntilStat::R90,
            "r95" => UntilStat::R95,
            "r99" => UntilStat::R99,
            _ => return Err(format!("`{stat}`: expected cep50, r90, r95 or r99")),
        };
        let number = |t: &str| -> Result<f64, String> {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| format!("`{tol}`: the tolerance must be a number > 0"))
        };
        let tolerance = if let Some(p) = tol.strip_suffix('%') {
            Tolerance::Relative(number(p)? / 100.0)
        } else if let Some(m) = tol.strip_suffix('m') {
            Tolerance::Metres(number(m)?)
        } else {
            return Err(format!(
                "`{tol}`: give the tolerance in % or m, e.g. 5% or 2m"
            ));
        };
        Ok(Self { stat, tolerance })
    }
}

impl std::fmt::Display for Until {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let stat = match self.stat {
            UntilStat::Cep50 => "cep50",
            UntilStat::R90 => "r90",
            UntilStat::R95 => "r95",
            UntilStat::R99 => "r99",
        };
        match self.tolerance {
            Tolerance::Relative(r) => write!(f, "{stat}:{}%", r * 100.0),
            Tolerance::Metres(m) => write!(f, "{stat}:{m}m"),
        }
    }
}

/// Where an `--until` campaign stopped and why.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UntilReport {
    /// The rule.
    pub until: Until,
    /// Runs flown (from run 0).
    pub runs: u64,
    /// Whether the tolerance was met (else `--runs` was reached first).
    pub met: bool,
    /// The statistic, m (NaN without landings).
    pub value_m: f64,
    /// Half the width of its 95% interval, m (NaN while a side is open).
    pub half_width_m: f64,
    /// The tolerance in metres at that value.
    pub tolerance_m: f64,
}

impl Until {
    /// The statistic, its 95% interval and the tolerance in metres, of `summary`.
    fn measure(&self, summary: &Summary) -> (f64, Interval, f64) {
        let Some(l) = &summary.landing else {
            return (f64::NAN, [f64::NAN; 2], f64::NAN);
        };
        let (value, ci) = match self.stat {
            UntilStat::Cep50 => (l.cep50_target_m, l.cep50_target_m_ci95),
            UntilStat::R90 => (l.r90_m, l.r90_m_ci95),
            UntilStat::R95 => (l.r95_m, l.r95_m_ci95),
            UntilStat::R99 => (l.r99_m, l.r99_m_ci95),
        };
        let tol = match self.tolerance {
            Tolerance::Relative(r) => r * value,
            Tolerance::Metres(m) => m,
        };
        (value, ci, tol)
    }

    /// The decision at a checkpoint of `runs` runs summarised by `summary`: met when the
    /// interval's half-width is at most the tolerance (an open side never meets it).
    pub fn check(&self, summary: &Summary, runs: u64) -> UntilReport {
        let (value_m, [lo, hi], tolerance_m) = self.measure(summary);
        let half_width_m = 0.5 * (hi - lo);
        UntilReport {
            until: *self,
            runs,
            met: half_width_m <= tolerance_m,
            value_m,
            half_width_m,
            tolerance_m,
        }
    }
}

/// The end of the segment of runs that starts at `next`, below `end`: the next checkpoint.
pub fn next_checkpoint(next: u64, end: u64) -> u64 {
    ((next / CHECKPOINT_RUNS + 1) * CHECKPOINT_RUNS).min(end)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RunStatus;
    use crate::campaign::{Outcome, summarize};

    #[test]
    fn rules_parse_and_bad_ones_say_why() {
        let u: Until = "cep50:5%".parse().unwrap();
        assert_eq!(u.stat, UntilStat::Cep50);
        assert_eq!(u.tolerance, Tolerance::Relative(0.05));
        assert_eq!(u.to_string(), "cep50:5%");
        let u: Until = "R99:2m".parse().unwrap();
        assert_eq!(
            (u.stat, u.tolerance),
            (UntilStat::R99, Tolerance::Metres(2.0))
        );
        assert!("cep50".parse::<Until>().unwrap_err().contains("STAT:TOL"));
        assert!("cep70:5%".parse::<Until>().unwrap_err().contains("cep70"));
        assert!("r99:5".parse::<Until>().unwrap_err().contains("% or m"));
        assert!("r99:-5%".parse::<Until>().unwrap_err().contains("> 0"));
        assert!("r99:nanm".parse::<Until>().unwrap_err().contains("> 0"));
    }

    #[test]
    fn checkpoints_are_fixed_in_run_order() {
        assert_eq!(next_checkpoint(0, 1000), 128);
        assert_eq!(next_checkpoint(100, 1000), 128);
        assert_eq!(next_checkpoint(128, 1000), 256);
        assert_eq!(next_checkpoint(900, 1000), 1000);
    }

    #[test]
    fn the_decision_compares_the_half_width() {
        // Misses 1..=200 m: met just above the median's half-width, not just below it.
        let rows: Vec<Outcome> = (0..200)
            .map(|k| Outcome {
                run: k,
                status: RunStatus::Landed,
                landing: ((k + 1) as f64, 0.0),
                baseline: None,
            })
            .collect();
        let s = summarize("t", 1, &rows, None);
        let [lo, hi] = s.cep50_target_m_ci95.unwrap();
        let half = 0.5 * (hi - lo);
        let loose: Until = format!("cep50:{}m", half + 0.01).parse().unwrap();
        let tight: Until = format!("cep50:{}m", half - 0.01).parse().unwrap();
        assert!(loose.check(&s, 200).met && !tight.check(&s, 200).met);
        // R99 of 200 has an open upper side: never met.
        let r99: Until = "r99:1000%".parse().unwrap();
        assert!(!r99.check(&s, 200).met);
    }
}
