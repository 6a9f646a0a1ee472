//! A campaign that hands each finished row on in run order as soon as the rows before it are
//! done, so that its output can be written as it goes and a stopped or killed campaign leaves
//! a valid prefix of its runs behind.
//!
//! Workers take the chunks of runs in order from one counter, so the rows waiting for an
//! earlier chunk are at most a few chunks per thread; a row is dropped once the sink has it.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::clock::CampaignClock;
use super::until::{Until, UntilReport, next_checkpoint};
use super::{
    BATCH_CHUNK_RUNS, Campaign, CampaignError, Outcome, RunRow, Summary, fly_chunk, summarize,
    timing_of_cpu,
};

/// What a streamed campaign delivered: the outcomes of the earlier runs it was given and of
/// the rows the sink accepted (a prefix of the campaign's runs, in run order) and, when every
/// run was delivered, the summary.
#[derive(Debug, Clone)]
pub struct StreamedRun {
    /// Outcomes of the earlier runs (`prior`) and of the rows handed to the sink, in run order.
    pub outcomes: Vec<Outcome>,
    /// The summary of `prior` outcomes and these (with the timing of the runs flown here),
    /// when the campaign was not stopped.
    pub summary: Option<Summary>,
    /// With an `--until` rule: where it ended the campaign and why (when not stopped).
    pub until: Option<UntilReport>,
}

/// Rows waiting for the chunks before them, and the sink they go to.
struct InOrder<'a> {
    next_chunk: u64,
    pending: BTreeMap<u64, Vec<RunRow>>,
    sink: &'a mut (dyn FnMut(&RunRow) -> std::io::Result<()> + Send),
    outcomes: Vec<Outcome>,
    cpu_s: Vec<f64>,
    error: Option<std::io::Error>,
}

impl Campaign<'_> {
    /// Flies the runs in parallel and hands every row to `sink` in run order, as soon as the
    /// rows before it are done; `progress` is called once per finished run (from worker
    /// threads). Once `stop` is set (a signal handler, or a failing sink) no new chunk of runs
    /// starts; the rows already handed on form a prefix of the runs. `prior` are the outcomes
    /// of the runs before this slice that a resumed campaign read back from disk: the outcomes
    /// of this slice are appended to them (each held once) and the summary covers them all.
    ///
    /// # Errors
    /// The thread pool cannot be built, or the sink failed (its first error).
    pub fn run_streamed(
        &self,
        prior: Vec<Outcome>,
        progress: &(dyn Fn() + Sync),
        stop: &AtomicBool,
        sink: &mut (dyn FnMut(&RunRow) -> std::io::Result<()> + Send),
    ) -> Result<StreamedRun, StreamError> {
        self.run_streamed_until(prior, progress, stop, sink, None)
    }

    /// [`Self::run_streamed`] that, with an `until` rule ([`super::until`]), flies the runs
    /// in segments ending at the rule's checkpoints and ends the campaign at the first
    /// checkpoint where the rule is met; `prior` must then be the runs from run 0. The
    /// summary covers the runs up to there.
    ///
    /// # Errors
    /// As [`Self::run_streamed`].
    pub fn run_streamed_until(
        &self,
        prior: Vec<Outcome>,
        progress: &(dyn Fn() + Sync),
        stop: &AtomicBool,
        sink: &mut (dyn FnMut(&RunRow) -> std::io::Result<()> + Send),
        until: Option<&Until>,
    ) -> Result<StreamedRun, StreamError> {
        let clock = CampaignClock::start();
        let o = &self.options;
        let (start, end) = (o.runs.start, o.runs.end);
        // Sized once: a doubling vector would hold up to twice the campaign's outcomes. A
        // count [`Campaign::new`] let through can still meet a machine short of memory: that
        // is an error, not an abort.
        let (mut outcomes, mut cpu_s) = (prior, Vec::new());
        let earlier = outcomes.len();
        let n = usize::try_from(end - start).unwrap_or(usize::MAX);
        outcomes
            .try_reserve_exact(n)
            .and_then(|()| cpu_s.try_reserve_exact(n))
            .map_err(|e| {
                CampaignError::Options(format!("cannot hold the records of {n} runs: {e}"))
            })?;
        let order = Mutex::new(InOrder {
            next_chunk: 0,
            pending: BTreeMap::new(),
            sink,
            outcomes,
            cpu_s,
            error: None,
        });
        // The segment flying now, [first run, end), and its next chunk.
        let segment = Mutex::new((start, end));
        let next = AtomicU64::new(0);
        let worker = || {
            let (seg_start, seg_end) = *segment
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let chunks = (seg_end - seg_start).div_ceil(BATCH_CHUNK_RUNS);
            loop {
                let c = next.fetch_add(1, Ordering::Relaxed);
                if c >= chunks || stop.load(Ordering::Relaxed) {
                    return;
                }
                let first = seg_start + c * BATCH_CHUNK_RUNS;
                let runs = first..(first + BATCH_CHUNK_RUNS).min(seg_end);
                let rows = fly_chunk(self.scenario, &o.design(), runs, o.baseline, progress);
                // A panic elsewhere must not hide the rows already delivered.
                let mut q = order
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                q.pending.insert(c, rows);
                q.deliver(stop);
            }
        };
        let work = || {
            let threads = rayon::current_num_threads();
            rayon::scope(|s| {
                for _ in 0..threads {
                    s.spawn(|_| worker());
                }
            });
            threads
        };
        let pool = match o.threads {
            None => None,
            Some(threads) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| {
                        StreamError::Campaign(CampaignError::Threads {
                            threads,
                            message: e.to_string(),
                        })
                    })?,
            ),
        };
        let fly_segment = || match &pool {
            None => work(),
            Some(pool) => pool.install(work),
        };
        // The outcomes held are the earlier runs' and this slice's, from run 0 with a rule.
        let decide = |outcomes: &[Outcome], runs: u64| {
            until.map(|u| u.check(&summarize("", o.seed, outcomes, None), runs))
        };
        let mut threads = 1;
        let mut report = None;
        let mut seg_start = start;
        // A resumed campaign that was killed right after a checkpoint decides there first.
        if until.is_some() && start > 0 && next_checkpoint(start - 1, end) == start {
            let q = order
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            report = decide(&q.outcomes, start).filter(|r| r.met);
        }
        while report.is_none() && seg_start < end && !stop.load(Ordering::Relaxed) {
            let seg_end = if until.is_some() {
                next_checkpoint(seg_start, end)
            } else {
                end
            };
            *segment
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner) = (seg_start, seg_end);
            next.store(0, Ordering::Relaxed);
            {
                let mut q = order
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                q.next_chunk = 0;
            }
            threads = fly_segment();
            let q = order
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if q.error.is_some() || (q.outcomes.len() - earlier) as u64 != seg_end - start {
                break;
            }
            let checked = decide(&q.outcomes, seg_end);
            drop(q);
            seg_start = seg_end;
            report = checked.filter(|r| r.met || seg_end == end);
        }
        let q = order
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(e) = q.error {
            return Err(StreamError::Sink(e));
        }
        let flown_to = start + (q.outcomes.len() - earlier) as u64;
        let complete = flown_to == end || report.is_some_and(|r| r.met && r.runs == flown_to);
        // Summarised in place: a copy of every landing would double the memory it needs.
        let summary = complete.then(|| {
            let mut summary = summarize(
                &self.scenario.file.name,
                o.seed,
                &q.outcomes,
                Some(timing_of_cpu(q.cpu_s, &clock, threads)),
            );
            summary.sampling = o.sampling;
            summary
        });
        Ok(StreamedRun {
            outcomes: q.outcomes,
            summary,
            until: if complete { report } else { None },
        })
    }
}

impl InOrder<'_> {
    /// Hands on every row whose chunks before it are all done.
    fn deliver(&mut self, stop: &AtomicBool) {
        while let Some(rows) = self.pending.remove(&self.next_chunk) {
            self.next_chunk += 1;
            for row in &rows {
                if self.error.is_some() {
                    return;
                }
                match (self.sink)(row) {
                    Ok(()) => {
                        self.outcomes.push(Outcome::from(row));
                        self.cpu_s.push(row.cpu_s);
                    }
                    Err(e) => {
                        self.error = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
        }
    }
}

/// Error of a streamed campaign.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The campaign could not start.
    #[error(transparent)]
    Campaign(#[from] CampaignError),
    /// The sink could not take a row (e.g. the disk is full).
    #[error("cannot write a row: {0}")]
    Sink(std::io::Error),
}
