//! The streamed files of a campaign folder: runs.csv written row by row in run order (each
//! row flushed), a small progress record, and the stop flag that SIGINT and SIGTERM set, so a
//! campaign stopped or killed at any moment leaves a prefix that `mc --resume` continues.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use serde::Serialize;
use titan_sim::campaign::RunRow;
use titan_sim::campaign::output::{run_fields, runs_csv_header, write_text};

/// Set by SIGINT or SIGTERM: no new chunk of runs starts.
static STOP: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_signal(signal: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
    // A second Ctrl-C ends the process at once, as the user then expects.
    // SAFETY: signal() is async-signal-safe (POSIX), and SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
    }
}

/// Installs the handler of SIGINT and SIGTERM and returns the flag it sets.
pub fn stop_on_signals() -> &'static AtomicBool {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic and resets its own disposition, both
    // async-signal-safe.
    unsafe {
        let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
    &STOP
}

/// `progress.json`: how far the campaign in a folder has come (runs.csv is the record; this
/// says it at a glance, and whether the campaign finished).
#[derive(Debug, Serialize)]
struct Progress {
    run_start: u64,
    run_end: u64,
    /// Runs `run_start..next_run` are in runs.csv.
    next_run: u64,
    complete: bool,
}

/// A failed run worth listing in the console table.
#[derive(Debug, Clone)]
pub struct Failure {
    /// Run index.
    pub run: u64,
    /// Its status name.
    pub status: String,
    /// Why.
    pub reason: String,
}

/// How many failed runs the console table lists.
pub const LISTED_FAILURES: usize = 5;

/// Appends the rows of a campaign to its runs.csv as they arrive, in run order.
pub struct RowStream {
    csv: csv::Writer<File>,
    path: PathBuf,
    progress_path: PathBuf,
    baseline: bool,
    run_start: u64,
    run_end: u64,
    next_run: u64,
    last_progress: Instant,
    /// The first few failed runs (for the console).
    pub failures: Vec<Failure>,
}

impl RowStream {
    /// Opens `dir`/runs.csv for the slice `run_start..run_end`: kept up to `keep_bytes`
    /// (the valid prefix read back by a resume, whose rows end before `next_run`) and
    /// appended to, or started afresh with the header when `keep_bytes` is 0.
    pub fn open(
        dir: &Path,
        columns: &[String],
        baseline: bool,
        (run_start, run_end): (u64, u64),
        (keep_bytes, next_run): (u64, u64),
    ) -> Result<Self> {
        let path = dir.join("runs.csv");
        let mut file = OpenOptions::new()
            .create(true)
            .write(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        file.set_len(keep_bytes)
            .and_then(|()| std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0)).map(drop))
            .with_context(|| format!("cannot write {}", path.display()))?;
        if keep_bytes == 0 {
            file.write_all(&runs_csv_header(columns))
                .and_then(|()| file.flush())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        let mut stream = Self {
            csv: csv::Writer::from_writer(file),
            path,
            progress_path: dir.join("progress.json"),
            baseline,
            run_start,
            run_end,
            next_run,
            last_progress: Instant::now(),
            failures: Vec::new(),
        };
        stream.write_progress(false)?;
        Ok(stream)
    }

    /// Writes one row (flushed to the file before returning).
    pub fn write(&mut self, row: &RunRow) -> std::io::Result<()> {
        self.csv.write_record(run_fields(row, self.baseline))?;
        self.csv.flush()?;
        self.next_run = row.run + 1;
        if let Some(reason) = &row.result.reason
            && self.failures.len() < LISTED_FAILURES
        {
            self.failures.push(Failure {
                run: row.run,
                status: row.result.status.as_str().to_owned(),
                reason: reason.clone(),
            });
        }
        // The progress record is rewritten (atomically) about once a second, not per row.
        if self.last_progress.elapsed() >= Duration::from_secs(1) {
            self.write_progress(false).map_err(std::io::Error::other)?;
        }
        Ok(())
    }

    /// The first run not yet in runs.csv.
    pub fn next_run(&self) -> u64 {
        self.next_run
    }

    /// Brings progress.json up to date; `complete` once every run is in runs.csv.
    pub fn write_progress(&mut self, complete: bool) -> Result<()> {
        self.last_progress = Instant::now();
        let p = Progress {
            run_start: self.run_start,
            run_end: self.run_end,
            next_run: self.next_run,
            complete,
        };
        write_text(
            &self.progress_path,
            &(serde_json::to_string_pretty(&p)? + "\n"),
        )?;
        Ok(())
    }

    /// The path of runs.csv.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
