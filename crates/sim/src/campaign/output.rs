//! Campaign output files: runs.csv, summary.json, campaign.json, scenario.yaml
//! (dispersion.svg in [`super::svg`]).
//!
//! Every file is written under a temporary name and renamed when complete. runs.csv holds
//! nothing machine-dependent, so it is a pure function of scenario, seed and run range.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::draws::input_columns;
use super::{Outcome, RunRow, Summary};
use crate::record::{AtomicFile, RecordError};
use crate::{RunStatus, Scenario};

/// `campaign.json`: what is needed, with `scenario.yaml`, to replay or merge a campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignInfo {
    /// Scenario name.
    pub scenario: String,
    /// Campaign seed.
    pub seed: u64,
    /// First run index of this slice.
    pub run_start: u64,
    /// One past the last run index of this slice.
    pub run_end: u64,
    /// Whether the unguided baseline was flown.
    pub baseline: bool,
    /// How the dispersions are sampled (absent: `random`).
    #[serde(default, skip_serializing_if = "super::sampling::Sampling::is_random")]
    pub sampling: super::sampling::Sampling,
    /// The campaign's total run count (`--runs`) when the runs depend on it (an `lhs`
    /// design's strata) or `--until` may end it early; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runs: Option<u64>,
    /// The `--until STAT:TOL` rule ([`super::until`]), if any: `run_end` is where it ended
    /// the campaign once it has, `runs` the most it may fly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<String>,
    /// titan-sim version that wrote it.
    pub version: String,
}

/// Error of an output file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be written.
    #[error(transparent)]
    Write(#[from] RecordError),
    /// A campaign folder could not be read back (for merge or rerun).
    #[error("{}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> RecordError {
    RecordError {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), RecordError> {
    let mut f = AtomicFile::create(path)?;
    f.writer()
        .write_all(text.as_bytes())
        .map_err(|e| write_err(path, e))?;
    f.commit()
}

/// Columns of runs.csv for a scenario (and with/without baseline).
pub fn run_columns(scenario: &Scenario, baseline: bool) -> Vec<String> {
    let mut cols: Vec<String> = ["run", "status", "reason"].map(String::from).to_vec();
    cols.extend(
        input_columns(&scenario.dispersions)
            .into_iter()
            .map(String::from),
    );
    cols.extend(
        [
            "deploy_north_m",
            "deploy_east_m",
            "deploy_altitude_m",
            "landing_north_m",
            "landing_east_m",
            "miss_m",
            "flight_time_s",
            "touchdown_vertical_m_s",
            "touchdown_horizontal_m_s",
            "mean_abs_delta_a",
            "final_wind_error_m_s",
            "final_density_error",
            "gnc_unreachable",
            "gnc_predicted_miss_m",
            "final_nav_error_m",
            "nav_fixes_used",
            "nav_fixes_rejected",
            "brake_fault_detected_s",
            "brake_fault_line",
        ]
        .map(String::from),
    );
    if baseline {
        cols.extend(
            [
                "baseline_north_m",
                "baseline_east_m",
                "baseline_miss_m",
                "baseline_flight_time_s",
            ]
            .map(String::from),
        );
    }
    cols
}

/// The runs.csv fields of one row (shortest round-trip float formatting: deterministic).
pub fn run_fields(row: &RunRow, baseline: bool) -> Vec<String> {
    let r = &row.result;
    let mut f = vec![
        row.run.to_string(),
        r.status.as_str().to_owned(),
        r.reason.clone().unwrap_or_default(),
    ];
    f.extend(row.inputs.values.iter().map(|(_, v)| v.to_string()));
    // A run that did not reach the ground has no landing, miss or touchdown speed: those
    // fields are empty, not the state it ended in.
    let landed = |v: f64| {
        if r.status.touched_down() {
            v.to_string()
        } else {
            String::new()
        }
    };
    f.extend([r.deploy_north_m, r.deploy_east_m, r.deploy_altitude_m].map(|v| v.to_string()));
    f.extend([r.landing_north_m, r.landing_east_m, r.miss_m].map(landed));
    f.push(r.flight_time_s.to_string());
    f.extend([r.touchdown_vertical_m_s, r.touchdown_horizontal_m_s].map(landed));
    f.extend(
        [
            r.mean_abs_delta_a,
            r.final_wind_error_m_s,
            r.final_density_error,
        ]
        .map(|v| v.to_string()),
    );
    // 0/1, so that every column but status and reason reads as a number.
    f.push(u8::from(r.gnc_unreachable).to_string());
    f.push(r.gnc_predicted_miss_m.to_string());
    f.push(r.final_nav_error_m.to_string());
    f.push(r.nav_fixes_used.to_string());
    f.push(r.nav_fixes_rejected.to_string());
    f.push(r.brake_fault_detected_s.to_string());
    f.push(r.brake_fault_line.unwrap_or_default().to_owned());
    if baseline {
        match row.baseline {
            Some(b) => {
                f.extend([b.north_m, b.east_m, b.miss_m, b.flight_time_s].map(|v| v.to_string()))
            }
            None => f.extend(std::iter::repeat_n(String::new(), 4)),
        }
    }
    f
}

/// Writes runs.csv.
pub fn write_runs_csv(
    path: &Path,
    columns: &[String],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<(), RecordError> {
    let mut file = AtomicFile::create(path)?;
    {
        let mut w = csv::Writer::from_writer(file.writer());
        w.write_record(columns).map_err(|e| write_err(path, e))?;
        for fields in rows {
            w.write_record(&fields).map_err(|e| write_err(path, e))?;
        }
        w.flush().map_err(|e| write_err(path, e))?;
    }
    file.commit()
}

/// Reads a campaign folder's runs.csv: the header and the rows as strings.
pub fn read_runs_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), OutputError> {
    let read_err = |m: String| OutputError::Read {
        path: path.to_path_buf(),
        message: m,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| read_err(e.to_string()))?;
    let header: Vec<String> = r
        .headers()
        .map_err(|e| read_err(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| read_err(e.to_string()))?;
        rows.push(rec.iter().map(String::from).collect());
    }
    Ok((header, rows))
}

/// Where the summary's inputs are among the columns of a runs.csv.
struct OutcomeColumns {
    run: usize,
    status: usize,
    north: usize,
    east: usize,
    baseline: Option<(usize, usize)>,
}

impl OutcomeColumns {
    fn of(path: &Path, header: &[String]) -> Result<Self, OutputError> {
        let col = |name: &str| header.iter().position(|h| h == name);
        let need = |name: &str| {
            col(name).ok_or_else(|| OutputError::Read {
                path: path.to_path_buf(),
                message: format!("missing column `{name}`"),
            })
        };
        Ok(Self {
            run: need("run")?,
            status: need("status")?,
            north: need("landing_north_m")?,
            east: need("landing_east_m")?,
            baseline: col("baseline_north_m").zip(col("baseline_east_m")),
        })
    }

    /// The outcome of a row whose fields `f(i)` are whole (as many as the columns).
    fn outcome<'a>(&self, f: impl Fn(usize) -> &'a str) -> Result<Outcome, String> {
        let num = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
        let status = RunStatus::from_name(f(self.status))
            .ok_or_else(|| format!("unknown status `{}`", f(self.status)))?;
        let baseline = match self.baseline {
            Some((a, b)) if !f(a).is_empty() => Some((num(f(a)), num(f(b)))),
            _ => None,
        };
        Ok(Outcome {
            run: f(self.run)
                .parse()
                .map_err(|_| format!("bad run index `{}`", f(self.run)))?,
            status,
            landing: (num(f(self.north)), num(f(self.east))),
            baseline,
        })
    }
}

/// Rebuilds the summary inputs from runs.csv rows.
pub fn outcomes_from_csv(
    path: &Path,
    header: &[String],
    rows: &[Vec<String>],
) -> Result<Vec<Outcome>, OutputError> {
    let cols = OutcomeColumns::of(path, header)?;
    rows.iter()
        .enumerate()
        .map(|(line, r)| {
            let bad = |m: String| OutputError::Read {
                path: path.to_path_buf(),
                message: format!("row {}: {m}", line + 2),
            };
            if r.len() != header.len() {
                return Err(bad(format!(
                    "{} fields for {} columns",
                    r.len(),
                    header.len()
                )));
            }
            cols.outcome(|i| r[i].as_str()).map_err(bad)
        })
        .collect()
}

/// Writes summary.json.
pub fn write_summary(path: &Path, summary: &Summary) -> Result<(), RecordError> {
    let text = serde_json::to_string_pretty(summary).map_err(|e| write_err(path, e))?;
    write_text(path, &(text + "\n"))
}

/// The part of a runs.csv that a stopped or killed campaign left complete: what the summary
/// needs of its rows (in run order from the slice's first run), the first few failed rows,
/// and the length in bytes of the file up to the end of the last of them. A row cut short by
/// the kill, and anything after it, is not part of it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunsPrefix {
    /// The summary inputs of the complete rows, runs `run_start`, `run_start + 1`, ...
    pub outcomes: Vec<Outcome>,
    /// The first rows with a reason, as (run, status, reason), at most as many as asked.
    pub failures: Vec<(u64, String, String)>,
    /// Bytes of the header and those rows (0 when not even the header is whole).
    pub bytes: u64,
}

/// The header line of runs.csv exactly as [`write_runs_csv`] writes it.
pub fn runs_csv_header(columns: &[String]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to memory cannot fail.
    let _ = w.write_record(columns);
    w.into_inner().unwrap_or_default()
}

/// The offset just past the last newline of `file` at or after `from` (`from` if none).
fn after_last_newline(file: &mut std::fs::File, from: u64, len: u64) -> std::io::Result<u64> {
    use std::io::{Read, Seek, SeekFrom};
    let mut end = len;
    let mut buf = vec![0u8; 64 * 1024];
    while end > from {
        let start = end.saturating_sub(buf.len() as u64).max(from);
        let chunk = &mut buf[..(end - start) as usize];
        file.seek(SeekFrom::Start(start))?;
        file.read_exact(chunk)?;
        if let Some(i) = chunk.iter().rposition(|&b| b == b'\n') {
            return Ok(start + i as u64 + 1);
        }
        end = start;
    }
    Ok(from)
}

/// Reads the complete prefix of the runs.csv at `path` that a campaign of the slice
/// `run_start..run_end` with `columns` was writing (a missing file is an empty prefix),
/// keeping the first `max_failures` failed rows. The file is read row by row: only the
/// outcomes are held, one per row.
///
/// # Errors
/// The file cannot be read, or it holds the rows of another campaign (other columns).
pub fn read_runs_prefix(
    path: &Path,
    columns: &[String],
    run_start: u64,
    run_end: u64,
    max_failures: usize,
) -> Result<RunsPrefix, OutputError> {
    use std::io::{BufReader, Read, Seek, SeekFrom};
    let read_err = |e: std::io::Error| OutputError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let empty = RunsPrefix {
        outcomes: Vec::new(),
        failures: Vec::new(),
        bytes: 0,
    };
    let mut file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(empty),
        Err(e) => return Err(read_err(e)),
    };
    let len = file.metadata().map_err(read_err)?.len();
    let header = runs_csv_header(columns);
    let mut head = vec![0u8; header.len().min(len as usize)];
    file.read_exact(&mut head).map_err(read_err)?;
    if head != header[..head.len()] {
        return Err(OutputError::Read {
            path: path.to_path_buf(),
            message: "its columns are not this campaign's (another scenario or version)".into(),
        });
    }
    if head.len() < header.len() {
        return Ok(empty);
    }
    let start = header.len() as u64;
    // Every row the writer finishes ends in a newline: what follows the last one is cut short.
    let cut = after_last_newline(&mut file, start, len).map_err(read_err)?;
    file.seek(SeekFrom::Start(start)).map_err(read_err)?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(BufReader::new(file).take(cut - start));
    let cols = OutcomeColumns::of(path, columns)?;
    let mut prefix = empty;
    prefix.bytes = start;
    // Room for the whole slice at once, so that a resume's runs join these without a copy.
    let slice = usize::try_from(run_end.saturating_sub(run_start)).unwrap_or(usize::MAX);
    prefix
        .outcomes
        .try_reserve_exact(slice)
        .map_err(|e| OutputError::Read {
            path: path.to_path_buf(),
            message: format!("cannot hold the outcomes of {slice} runs: {e}"),
        })?;
    let mut record = csv::StringRecord::new();
    while (prefix.outcomes.len() as u64) < run_end.saturating_sub(run_start) {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) | Err(_) => break,
        }
        let expected_run = run_start + prefix.outcomes.len() as u64;
        let whole = record.len() == columns.len()
            && record.get(0) == Some(expected_run.to_string().as_str());
        let Some(outcome) = whole.then(|| cols.outcome(|i| &record[i]).ok()).flatten() else {
            break;
        };
        let reason = &record[2];
        if !reason.is_empty() && prefix.failures.len() < max_failures {
            prefix
                .failures
                .push((outcome.run, record[1].to_owned(), reason.to_owned()));
        }
        prefix.outcomes.push(outcome);
        prefix.bytes = start + reader.position().byte();
    }
    Ok(prefix)
}
