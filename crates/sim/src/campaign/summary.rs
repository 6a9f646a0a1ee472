//! The campaign summary (`summary.json`): counts by status, landing statistics, the unguided
//! comparison and the machine-dependent timing, reduced from the rows in run order.

use serde::Serialize;

use super::RunRow;
use super::clock::CampaignClock;
use super::containment::EmpiricalEllipse;
use super::intervals::{Interval, wilson};
use super::stats::{Ellipse, LandingStats, landing_stats, percentile};
use crate::RunStatus;

/// Counts of runs by status.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StatusCounts {
    /// Landed (target reachable).
    pub landed: usize,
    /// Landed after guidance found the target out of reach.
    pub unreachable: usize,
    /// Diverged.
    pub diverged: usize,
    /// Timed out.
    pub timeout: usize,
    /// Could not start.
    pub error: usize,
}

/// Machine-dependent timing of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    /// Wall time of the whole campaign, s.
    pub wall_s: f64,
    /// Worker threads used.
    pub threads: usize,
    /// Mean CPU time per run, s.
    pub cpu_per_run_mean_s: f64,
    /// 95th percentile of the CPU time per run, s.
    pub cpu_per_run_p95_s: f64,
    /// Sum of per-run CPU time / (wall time x threads): below 1 when threads wait, or when
    /// the host takes CPU time from a virtual machine (see `steal_fraction`).
    pub parallel_efficiency: f64,
    /// Share of the machine's CPU time its hypervisor stole during the campaign (Linux
    /// `/proc/stat`; `None` elsewhere): the wall time of a campaign on a busy host grows by
    /// about 1 / (1 - steal).
    pub steal_fraction: Option<f64>,
}

/// Guided-versus-unguided comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineComparison {
    /// Statistics of the unguided landings.
    pub unguided: LandingStats,
    /// Median miss of the unguided descents minus that of the guided ones, m: the reduction
    /// of the delivery error (the paper's goal: at least 100 km from a Huygens-like entry).
    pub delivery_error_reduction_m: f64,
    /// 99th-percentile miss, unguided minus guided, m.
    pub r99_reduction_m: f64,
    /// 95th percentile of the unguided miss distance from the target, m (`unguided.r95_m`).
    pub p95_miss_m: f64,
    /// 95% interval of `p95_miss_m`, m (`unguided.r95_m_ci95`).
    pub p95_miss_m_ci95: Interval,
    /// 99th percentile of the unguided miss distance from the target, m (`unguided.r99_m`).
    pub p99_miss_m: f64,
    /// 95% interval of `p99_miss_m`, m (`unguided.r99_m_ci95`).
    pub p99_miss_m_ci95: Interval,
    /// Fraction of the unguided landings within 100 m of the target.
    pub within_100m_fraction: f64,
    /// 95% Wilson interval of `within_100m_fraction`.
    pub within_100m_fraction_ci95: Interval,
    /// Fraction of the unguided landings within 1 km of the target.
    pub within_1km_fraction: f64,
    /// 95% Wilson interval of `within_1km_fraction`.
    pub within_1km_fraction_ci95: Interval,
}

/// `summary.json` of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Campaign seed.
    pub seed: u64,
    /// How the dispersions were sampled ([`super::sampling`]).
    pub sampling: super::sampling::Sampling,
    /// First run index.
    pub run_start: u64,
    /// One past the last run index.
    pub run_end: u64,
    /// Number of runs.
    pub runs: usize,
    /// Runs that touched down with the target reachable (status `landed`).
    pub ok: usize,
    /// Runs by status.
    pub status_counts: StatusCounts,
    /// Statistics of every landing point (status `landed` and `unreachable`).
    pub landing: Option<LandingStats>,
    /// Median distance from the target, m (the same as `landing.cep50_target_m`).
    pub cep50_target_m: Option<f64>,
    /// 95% order-statistic interval of `cep50_target_m`, m ([`super::intervals`]).
    pub cep50_target_m_ci95: Option<Interval>,
    /// The 99% ellipse of the Gaussian fit (the same as `landing.ellipses[3]`).
    pub ellipse_99: Option<Ellipse>,
    /// The empirical 99% containment ellipse, which holds 99% of the landings (the same as
    /// `landing.empirical_ellipses[3]`).
    pub empirical_ellipse_99: Option<EmpiricalEllipse>,
    /// 95th percentile of the miss distance of the runs that touched down, m (the same as
    /// `landing.r95_m`).
    pub p95_miss_m: Option<f64>,
    /// 95% interval of `p95_miss_m`, m.
    pub p95_miss_m_ci95: Option<Interval>,
    /// 99th percentile of the miss distance of the runs that touched down, m (the same as
    /// `landing.r99_m`).
    pub p99_miss_m: Option<f64>,
    /// 95% interval of `p99_miss_m`, m.
    pub p99_miss_m_ci95: Option<Interval>,
    /// Fraction of the runs that touched down within 100 m of the target.
    pub within_100m_fraction: Option<f64>,
    /// 95% Wilson interval of `within_100m_fraction`.
    pub within_100m_fraction_ci95: Option<Interval>,
    /// Fraction of the runs that touched down within 1 km of the target.
    pub within_1km_fraction: Option<f64>,
    /// 95% Wilson interval of `within_1km_fraction`.
    pub within_1km_fraction_ci95: Option<Interval>,
    /// Fraction of all runs (whatever their status) that touched down with the GNC judging
    /// the target out of reach (status `unreachable`); 0 for no runs.
    pub unreachable_fraction: f64,
    /// 95% Wilson interval of `unreachable_fraction` (NaN, `null`, for no runs).
    pub unreachable_fraction_ci95: Interval,
    /// Statistics of the landings the GNC judged reachable to the end (status `landed`): what
    /// guidance achieves where its own estimates say it can, the floor a scenario's accuracy
    /// is stated on.
    pub landing_reachable: Option<LandingStats>,
    /// Median miss of the reachable landings, m (`landing_reachable.cep50_target_m`).
    pub cep50_reachable_m: Option<f64>,
    /// 95% interval of `cep50_reachable_m`, m.
    pub cep50_reachable_m_ci95: Option<Interval>,
    /// 90th percentile of the miss of the reachable landings, m (`landing_reachable.r90_m`).
    pub r90_reachable_m: Option<f64>,
    /// 95% interval of `r90_reachable_m`, m.
    pub r90_reachable_m_ci95: Option<Interval>,
    /// With `--baseline`: the unguided comparison.
    pub baseline: Option<BaselineComparison>,
    /// Timing (absent from merged results' reproducibility checks).
    pub timing: Option<Timing>,
}

/// What the summary needs of a run (also rebuilt from runs.csv when merging slices).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Run index.
    pub run: u64,
    /// Status.
    pub status: RunStatus,
    /// Landing point (north, east), m.
    pub landing: (f64, f64),
    /// Baseline landing point (north, east), m.
    pub baseline: Option<(f64, f64)>,
}

impl From<&RunRow> for Outcome {
    fn from(r: &RunRow) -> Self {
        Self {
            run: r.run,
            status: r.result.status,
            landing: (r.result.landing_north_m, r.result.landing_east_m),
            baseline: r.baseline.map(|b| (b.north_m, b.east_m)),
        }
    }
}

/// Reduces outcomes (in run order) to the campaign summary.
pub fn summarize(
    scenario_name: &str,
    seed: u64,
    rows: &[Outcome],
    timing: Option<Timing>,
) -> Summary {
    let mut counts = StatusCounts::default();
    for r in rows {
        match r.status {
            RunStatus::Landed => counts.landed += 1,
            RunStatus::Unreachable => counts.unreachable += 1,
            RunStatus::Diverged => counts.diverged += 1,
            RunStatus::Timeout => counts.timeout += 1,
            RunStatus::Error => counts.error += 1,
        }
    }
    // One set of points at a time, each dropped once reduced, so that a long campaign's
    // summary holds at most one copy of its landings beside the outcomes.
    let stats_of = |points: Vec<(f64, f64)>| landing_stats(&points);
    let landing = stats_of(
        rows.iter()
            .filter(|r| matches!(r.status, RunStatus::Landed | RunStatus::Unreachable))
            .map(|r| r.landing)
            .collect(),
    );
    let landing_reachable = stats_of(
        rows.iter()
            .filter(|r| r.status == RunStatus::Landed)
            .map(|r| r.landing)
            .collect(),
    );
    let baseline =
        stats_of(rows.iter().filter_map(|r| r.baseline).collect()).and_then(|unguided| {
            let guided = landing.as_ref()?;
            Some(BaselineComparison {
                delivery_error_reduction_m: unguided.cep50_target_m - guided.cep50_target_m,
                r99_reduction_m: unguided.r99_m - guided.r99_m,
                p95_miss_m: unguided.r95_m,
                p95_miss_m_ci95: unguided.r95_m_ci95,
                p99_miss_m: unguided.r99_m,
                p99_miss_m_ci95: unguided.r99_m_ci95,
                within_100m_fraction: unguided.within_100m_fraction,
                within_100m_fraction_ci95: unguided.within_100m_fraction_ci95,
                within_1km_fraction: unguided.within_1km_fraction,
                within_1km_fraction_ci95: unguided.within_1km_fraction_ci95,
                unguided,
            })
        });
    Summary {
        scenario: scenario_name.to_owned(),
        seed,
        sampling: super::sampling::Sampling::Random,
        run_start: rows.first().map_or(0, |r| r.run),
        run_end: rows.last().map_or(0, |r| r.run + 1),
        runs: rows.len(),
        ok: counts.landed,
        cep50_target_m: landing.as_ref().map(|l| l.cep50_target_m),
        cep50_target_m_ci95: landing.as_ref().map(|l| l.cep50_target_m_ci95),
        ellipse_99: landing.as_ref().map(|l| l.ellipses[3]),
        empirical_ellipse_99: landing.as_ref().map(|l| l.empirical_ellipses[3]),
        p95_miss_m: landing.as_ref().map(|l| l.r95_m),
        p95_miss_m_ci95: landing.as_ref().map(|l| l.r95_m_ci95),
        p99_miss_m: landing.as_ref().map(|l| l.r99_m),
        p99_miss_m_ci95: landing.as_ref().map(|l| l.r99_m_ci95),
        within_100m_fraction: landing.as_ref().map(|l| l.within_100m_fraction),
        within_100m_fraction_ci95: landing.as_ref().map(|l| l.within_100m_fraction_ci95),
        within_1km_fraction: landing.as_ref().map(|l| l.within_1km_fraction),
        within_1km_fraction_ci95: landing.as_ref().map(|l| l.within_1km_fraction_ci95),
        unreachable_fraction: if rows.is_empty() {
            0.0
        } else {
            counts.unreachable as f64 / rows.len() as f64
        },
        unreachable_fraction_ci95: wilson(counts.unreachable, rows.len()),
        cep50_reachable_m: landing_reachable.as_ref().map(|l| l.cep50_target_m),
        cep50_reachable_m_ci95: landing_reachable.as_ref().map(|l| l.cep50_target_m_ci95),
        r90_reachable_m: landing_reachable.as_ref().map(|l| l.r90_m),
        r90_reachable_m_ci95: landing_reachable.as_ref().map(|l| l.r90_m_ci95),
        landing_reachable,
        landing,
        status_counts: counts,
        baseline,
        timing,
    }
}

/// Timing of a campaign from its rows and the clock started before it.
pub fn timing(rows: &[RunRow], clock: &CampaignClock, threads: usize) -> Timing {
    timing_of_cpu(rows.iter().map(|r| r.cpu_s).collect(), clock, threads)
}

/// [`timing`] from the runs' CPU times, s (of the runs flown under `clock`).
pub fn timing_of_cpu(mut cpu: Vec<f64>, clock: &CampaignClock, threads: usize) -> Timing {
    let wall_s = clock.wall_s();
    let total: f64 = cpu.iter().sum();
    cpu.sort_by(f64::total_cmp);
    Timing {
        wall_s,
        threads,
        cpu_per_run_mean_s: total / cpu.len().max(1) as f64,
        cpu_per_run_p95_s: percentile(&cpu, 95.0),
        parallel_efficiency: total / (wall_s * threads as f64),
        steal_fraction: clock.steal_fraction(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(run: u64, status: RunStatus, miss_m: f64) -> Outcome {
        Outcome {
            run,
            status,
            landing: (0.0, miss_m),
            baseline: miss_m.is_finite().then_some((miss_m * 1000.0, 0.0)),
        }
    }

    #[test]
    fn tail_keys_of_known_runs() {
        // Ten runs: six landed (misses 10-60 m), two unreachable (500 m, 2 km), one
        // diverged, one timed out (no landing point: NaN, like a failed row).
        let rows = [
            outcome(0, RunStatus::Landed, 10.0),
            outcome(1, RunStatus::Landed, 20.0),
            outcome(2, RunStatus::Unreachable, 500.0),
            outcome(3, RunStatus::Landed, 30.0),
            outcome(4, RunStatus::Diverged, f64::NAN),
            outcome(5, RunStatus::Landed, 40.0),
            outcome(6, RunStatus::Unreachable, 2000.0),
            outcome(7, RunStatus::Landed, 50.0),
            outcome(8, RunStatus::Timeout, f64::NAN),
            outcome(9, RunStatus::Landed, 60.0),
        ];
        let s = summarize("t", 1, &rows, None);
        // Touched down: 10 20 30 40 50 60 500 2000 (n = 8).
        assert_eq!(s.landing.as_ref().unwrap().count, 8);
        // p95: rank 0.95 x 7 = 6.65, 500 + 0.65 x 1500 = 1475 m; p99: rank 6.93, 1895 m.
        assert!((s.p95_miss_m.unwrap() - 1475.0).abs() < 1e-9);
        assert!((s.p99_miss_m.unwrap() - 1895.0).abs() < 1e-9);
        assert_eq!(s.within_100m_fraction, Some(6.0 / 8.0));
        assert_eq!(s.within_1km_fraction, Some(7.0 / 8.0));
        // Over all ten runs, diverged and timed out included.
        assert_eq!(s.unreachable_fraction, 0.2);
        // Reachable: the six landed runs; median 35 m, p90 rank 4.5: 55 m.
        assert_eq!(s.landing_reachable.as_ref().unwrap().count, 6);
        assert!((s.cep50_reachable_m.unwrap() - 35.0).abs() < 1e-9);
        assert!((s.r90_reachable_m.unwrap() - 55.0).abs() < 1e-9);
        // Intervals: Wilson of 2 in 10; the median of six between the extremes (the sample
        // range holds 1 - 2/64 = 96.9%); eight misses bound no p99 from above.
        assert_eq!(s.unreachable_fraction_ci95, wilson(2, 10));
        assert_eq!(s.cep50_reachable_m_ci95, Some([10.0, 60.0]));
        let [lo, hi] = s.p99_miss_m_ci95.unwrap();
        assert!(lo <= 2000.0 && hi.is_nan(), "{lo} {hi}");
        let [lo, hi] = s.within_100m_fraction_ci95.unwrap();
        assert!(lo < 0.75 && 0.75 < hi);
        // Baseline: the eight runs that have one, 1000 x the guided miss.
        let b = s.baseline.unwrap();
        assert_eq!(b.unguided.count, 8);
        assert_eq!(b.within_100m_fraction, 0.0);
        assert_eq!(b.within_1km_fraction, 0.0);
        assert_eq!(b.p99_miss_m, b.unguided.r99_m);
    }

    #[test]
    fn no_runs_no_fractions() {
        let s = summarize("t", 1, &[], None);
        assert_eq!(s.unreachable_fraction, 0.0);
        assert!(s.p95_miss_m.is_none() && s.within_1km_fraction.is_none());
        assert!(s.landing_reachable.is_none());
        assert!(s.unreachable_fraction_ci95.iter().all(|v| v.is_nan()));
        assert!(s.cep50_target_m_ci95.is_none());
    }
}
