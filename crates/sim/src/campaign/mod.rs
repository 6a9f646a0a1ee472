//! Monte Carlo campaigns: many dispersed descents in parallel, reduced in run order.
//!
//! The pipeline: [`draws`] scatters the nominal scenario for each run, [`crate::run`] flies
//! it (in SIMD lanes, [`crate::run::batch`]), [`summary`] and [`stats`] reduce the rows, and
//! [`output`] and [`svg`] write the campaign folder; [`clock`] times it.
//!
//! Runs are independent: run k's scenario and random streams depend only on (seed, k), so a
//! campaign gives bit-identical rows for any thread count and any split into run ranges.
//! Rows are collected in run order and every sum over them is sequential.

pub mod budget;
pub mod clock;
pub mod containment;
pub mod draws;
pub mod intervals;
pub mod output;
pub mod pick_freeze;
pub mod sampling;
pub mod sensitivity;
pub mod stats;
pub mod stream;
pub mod summary;
pub mod svg;
pub mod sweep;
pub mod sweep_table;
pub mod until;

pub use stream::{StreamError, StreamedRun};
pub use summary::{
    BaselineComparison, Outcome, StatusCounts, Summary, Timing, summarize, timing, timing_of_cpu,
};

use std::ops::Range;

use rayon::prelude::*;

use crate::run::descent::{ParachuteLanding, baseline_landing};
use crate::scenario::limits::check_drawn;
use crate::{Observer, RunResult, Scenario, fly};
use clock::{CampaignClock, RunTimer};
use draws::{DispersedInputs, apply, draw_design};
use sampling::{Design, Sampling};

/// One run of a campaign: its dispersed inputs, its result and (with `--baseline`) the
/// unguided parachute descent from the same deployment through the same wind.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Run index within the campaign.
    pub run: u64,
    /// Dispersed inputs.
    pub inputs: DispersedInputs,
    /// The guided (or `gnc: off`) descent.
    pub result: RunResult,
    /// The unguided baseline, when requested and it reached the ground.
    pub baseline: Option<ParachuteLanding>,
    /// CPU time of this run on its thread (machine-dependent: summary only, never in
    /// runs.csv), s; wall time where the platform has no thread CPU clock
    /// ([`clock::RunTimer`]). In a campaign, runs are flown in batches of SIMD
    /// lanes timed as one: each run gets its batch's time in proportion to its
    /// flight time.
    pub cpu_s: f64,
}

/// Options of a campaign.
#[derive(Debug, Clone)]
pub struct CampaignOptions {
    /// Campaign seed.
    pub seed: u64,
    /// Runs to fly (a slice `A..B` of the campaign, or `0..N`).
    pub runs: Range<u64>,
    /// Also fly the Huygens-like unguided baseline of each run.
    pub baseline: bool,
    /// Worker threads (`None`: rayon's default, one per core).
    pub threads: Option<usize>,
    /// How the dispersions are sampled.
    pub sampling: Sampling,
    /// The campaign's total run count (`--runs`), of which `runs` is a slice: the Latin
    /// hypercube's strata.
    pub total_runs: u64,
}

impl CampaignOptions {
    /// The sampling design of the campaign.
    pub fn design(&self) -> Design {
        Design {
            sampling: self.sampling,
            seed: self.seed,
            runs: self.total_runs,
        }
    }
}

/// Error of a campaign as a whole (bad options); a failing run is a row, not an error.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The options are invalid.
    #[error("{0}")]
    Options(String),
    /// The thread pool could not be built.
    #[error("cannot start {threads} worker threads: {message}")]
    Threads {
        /// Requested thread count.
        threads: usize,
        /// Why.
        message: String,
    },
}

/// Flies run `run` of campaign `seed`: dispersions drawn, scenario built, descent flown.
pub fn fly_run(nominal: &Scenario, seed: u64, run: u64, baseline: bool) -> RunRow {
    fly_run_observed(nominal, &Design::random(seed), run, baseline, &mut ())
}

/// [`fly_run`] of a campaign of any sampling `design`, reporting the guided descent to
/// `observer` (for `rerun --csv`).
pub fn fly_run_observed<O: Observer + ?Sized>(
    nominal: &Scenario,
    design: &Design,
    run: u64,
    baseline: bool,
    observer: &mut O,
) -> RunRow {
    let seed = design.seed;
    let timer = RunTimer::start();
    let inputs = draw_design(&nominal.dispersions, design, run);
    let scenario = apply(nominal, &inputs);
    let result = check_drawn(&scenario, &inputs)
        .and_then(|()| fly(&scenario, seed, run, observer))
        .unwrap_or_else(|e| RunResult::error(&scenario, &e));
    let baseline = baseline
        .then(|| baseline_landing(&scenario, seed, run))
        .flatten();
    RunRow {
        run,
        inputs,
        result,
        baseline,
        cpu_s: timer.elapsed_s(),
    }
}

/// Runs per unit of parallel work: each is flown two at a time in SIMD lanes
/// ([`crate::run::batch`]), and enough units remain to balance the threads.
const BATCH_CHUNK_RUNS: u64 = 8;

/// Flies `runs` of campaign `seed` in one batch ([`crate::run::batch`]), calling `progress` as
/// each ends; the rows in run order. A batch has one CPU clock: each row gets the batch's
/// CPU time in proportion to its flight time (its share of the integration steps).
fn fly_chunk(
    nominal: &Scenario,
    design: &Design,
    runs: Range<u64>,
    baseline: bool,
    progress: &(dyn Fn() + Sync),
) -> Vec<RunRow> {
    let seed = design.seed;
    let timer = RunTimer::start();
    let prepared: Vec<(DispersedInputs, (u64, Scenario))> = runs
        .map(|run| {
            let inputs = draw_design(&nominal.dispersions, design, run);
            let scenario = apply(nominal, &inputs);
            (inputs, (run, scenario))
        })
        .collect();
    let (inputs, jobs): (Vec<_>, Vec<_>) = prepared.into_iter().unzip();
    let mut results: Vec<Option<RunResult>> = vec![None; jobs.len()];
    // A run whose draws left the physical limits ends at once with its error; the rest fly.
    let mut flown = Vec::with_capacity(jobs.len());
    for (i, (_, scenario)) in jobs.iter().enumerate() {
        match check_drawn(scenario, &inputs[i]) {
            Ok(()) => flown.push(i),
            Err(e) => {
                results[i] = Some(RunResult::error(scenario, &e));
                progress();
            }
        }
    }
    let batch: std::borrow::Cow<'_, [(u64, Scenario)]> = if flown.len() == jobs.len() {
        (&jobs[..]).into()
    } else {
        flown.iter().map(|&i| jobs[i].clone()).collect()
    };
    crate::run::batch::fly_batch(&batch, seed, |k, r| {
        let i = flown[k];
        results[i] = Some(r.unwrap_or_else(|e| RunResult::error(&jobs[i].1, &e)));
        progress();
    });
    let mut rows: Vec<RunRow> = jobs
        .iter()
        .zip(inputs)
        .zip(results)
        .map(|(((run, scenario), inputs), result)| RunRow {
            run: *run,
            inputs,
            result: result.expect("every run of the batch ends"),
            baseline: baseline
                .then(|| baseline_landing(scenario, seed, *run))
                .flatten(),
            cpu_s: 0.0,
        })
        .collect();
    let cpu_s = timer.elapsed_s();
    let weight = |r: &RunRow| r.result.flight_time_s.max(1.0);
    let total: f64 = rows.iter().map(weight).sum();
    for row in &mut rows {
        row.cpu_s = cpu_s * weight(row) / total;
    }
    rows
}

/// A Monte Carlo campaign of one scenario, its arguments checked: what the CLI (`mc`) and
/// the Python bindings (`monte_carlo`) both fly, so that they check, time and summarise it
/// the same way.
#[derive(Debug, Clone)]
pub struct Campaign<'s> {
    scenario: &'s Scenario,
    options: CampaignOptions,
}

/// How a front end names its campaign arguments in error messages (`--runs` or `runs`).
#[derive(Debug, Clone, Copy)]
pub struct ArgumentNames {
    /// The run count.
    pub runs: &'static str,
    /// The run slice.
    pub run_range: &'static str,
    /// The thread count.
    pub threads: &'static str,
}

/// A flown campaign: its rows in run order and its summary (with the timing).
#[derive(Debug, Clone)]
pub struct CampaignRun {
    /// One row per run, in run order.
    pub rows: Vec<RunRow>,
    /// The reduction of the rows, with the machine-dependent timing.
    pub summary: Summary,
}

impl<'s> Campaign<'s> {
    /// A campaign of `runs` runs of `scenario` with campaign `seed` (only the slice
    /// `run_range` when given), with the unguided `baseline` of each run if asked, on
    /// `threads` worker threads (`None`: one per core). `names` names the arguments in the
    /// messages of [`CampaignError::Options`]; a slice reaching beyond `runs` is refused.
    pub fn new(
        scenario: &'s Scenario,
        runs: u64,
        run_range: Option<Range<u64>>,
        seed: u64,
        baseline: bool,
        threads: Option<usize>,
        names: ArgumentNames,
    ) -> Result<Self, CampaignError> {
        if runs == 0 {
            return Err(CampaignError::Options(format!(
                "{}: must be at least 1",
                names.runs
            )));
        }
        if threads == Some(0) {
            return Err(CampaignError::Options(format!(
                "{}: must be at least 1",
                names.threads
            )));
        }
        let range = run_range.clone().unwrap_or(0..runs);
        if range.is_empty() {
            return Err(CampaignError::Options(format!(
                "{}: {}..{} is empty",
                names.run_range, range.start, range.end
            )));
        }
        if range.end > runs {
            return Err(CampaignError::Options(format!(
                "{}: {}..{} reaches beyond the campaign's {} runs ({} {runs})",
                names.run_range, range.start, range.end, runs, names.runs
            )));
        }
        let label = match &run_range {
            Some(r) => format!("{} {}..{}", names.run_range, r.start, r.end),
            None => format!("{} {runs}", names.runs),
        };
        budget::check_runs_fit(
            range.end - range.start,
            budget::SUMMARY_BYTES_PER_RUN,
            &budget::memory_limit(),
            &label,
            "the summary's records",
        )?;
        Ok(Self {
            scenario,
            options: CampaignOptions {
                seed,
                runs: range,
                baseline,
                threads,
                sampling: Sampling::Random,
                total_runs: runs,
            },
        })
    }

    /// The campaign with its dispersions sampled by `sampling` (default `random`).
    ///
    /// # Errors
    /// A designed sampling of more runs than [`sampling::MAX_DESIGN_RUNS`].
    pub fn with_sampling(
        mut self,
        sampling: Sampling,
        names: ArgumentNames,
    ) -> Result<Self, CampaignError> {
        if sampling != Sampling::Random && self.options.total_runs > sampling::MAX_DESIGN_RUNS {
            return Err(CampaignError::Options(format!(
                "{}: {} sampling indexes at most {} runs",
                names.runs,
                sampling.as_str(),
                sampling::MAX_DESIGN_RUNS
            )));
        }
        self.options.sampling = sampling;
        Ok(self)
    }

    /// The campaign's options.
    pub fn options(&self) -> &CampaignOptions {
        &self.options
    }

    /// Flies the runs in parallel, calling `progress` once per finished run (from worker
    /// threads), and summarises them with the campaign's clock.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<CampaignRun, CampaignError> {
        let clock = CampaignClock::start();
        let (rows, threads) = run_campaign(self.scenario, &self.options, progress)?;
        let outcomes: Vec<Outcome> = rows.iter().map(Outcome::from).collect();
        let mut summary = summarize(
            &self.scenario.file.name,
            self.options.seed,
            &outcomes,
            Some(timing(&rows, &clock, threads)),
        );
        summary.sampling = self.options.sampling;
        Ok(CampaignRun { rows, summary })
    }
}

/// Flies the campaign's runs in parallel and returns the rows in run order with the number
/// of worker threads that flew them. `progress` is called once per finished run (from worker
/// threads).
fn run_campaign(
    scenario: &Scenario,
    options: &CampaignOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<(Vec<RunRow>, usize), CampaignError> {
    let (start, end) = (options.runs.start, options.runs.end);
    let chunks = (end - start).div_ceil(BATCH_CHUNK_RUNS);
    let work = || {
        let rows = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let first = start + c * BATCH_CHUNK_RUNS;
                let runs = first..(first + BATCH_CHUNK_RUNS).min(end);
                fly_chunk(
                    scenario,
                    &options.design(),
                    runs,
                    options.baseline,
                    progress,
                )
            })
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect::<Vec<_>>();
        (rows, rayon::current_num_threads())
    };
    match options.threads {
        None => Ok(work()),
        Some(threads) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| CampaignError::Threads {
                    threads,
                    message: e.to_string(),
                })?;
            Ok(pool.install(work))
        }
    }
}
