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

/// Rebuilds the summary inputs from runs.csv rows.
pub fn outcomes_from_csv(
    path: &Path,
    header: &[String],
    rows: &[Vec<String>],
) -> Result<Vec<Outcome>, OutputError> {
    let col = |name: &str| header.iter().position(|h| h == name);
    let need = |name: &str| {
        col(name).ok_or_else(|| OutputError::Read {
            path: path.to_path_buf(),
            message: format!("missing column `{name}`"),
        })
    };
    let (i_run, i_status, i_n, i_e) = (
        need("run")?,
        need("status")?,
        need("landing_north_m")?,
        need("landing_east_m")?,
    );
    let (i_bn, i_be) = (col("baseline_north_m"), col("baseline_east_m"));
    let num = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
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
            let status = RunStatus::from_name(&r[i_status])
                .ok_or_else(|| bad(format!("unknown status `{}`", r[i_status])))?;
            let baseline = match (i_bn, i_be) {
                (Some(a), Some(b)) if !r[a].is_empty() => Some((num(&r[a]), num(&r[b]))),
                _ => None,
            };
            Ok(Outcome {
                run: r[i_run]
                    .parse()
                    .map_err(|_| bad(format!("bad run index `{}`", r[i_run])))?,
                status,
                landing: (num(&r[i_n]), num(&r[i_e])),
                baseline,
            })
        })
        .collect()
}

/// Writes summary.json.
pub fn write_summary(path: &Path, summary: &Summary) -> Result<(), RecordError> {
    let text = serde_json::to_string_pretty(summary).map_err(|e| write_err(path, e))?;
    write_text(path, &(text + "\n"))
}

/// The part of a runs.csv that a stopped or killed campaign left complete: the rows (in run
/// order from the slice's first run) and the length in bytes of the file up to the end of
/// the last of them. A row cut short by the kill, and anything after it, is not part of it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunsPrefix {
    /// The complete rows, as strings, runs `run_start`, `run_start + 1`, ...
    pub rows: Vec<Vec<String>>,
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

/// Reads the complete prefix of the runs.csv at `path` that a campaign of the slice
/// `run_start..run_end` with `columns` was writing (a missing file is an empty prefix).
///
/// # Errors
/// The file cannot be read, or it holds the rows of another campaign (other columns).
pub fn read_runs_prefix(
    path: &Path,
    columns: &[String],
    run_start: u64,
    run_end: u64,
) -> Result<RunsPrefix, OutputError> {
    let data = match std::fs::read(path) {
        Ok(d) => d,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => {
            return Err(OutputError::Read {
                path: path.to_path_buf(),
                message: e.to_string(),
            });
        }
    };
    let header = runs_csv_header(columns);
    if !data.starts_with(&header) {
        if header.starts_with(&data) {
            return Ok(RunsPrefix {
                rows: Vec::new(),
                bytes: 0,
            });
        }
        return Err(OutputError::Read {
            path: path.to_path_buf(),
            message: "its columns are not this campaign's (another scenario or version)".into(),
        });
    }
    // Every row the writer finishes ends in a newline: what follows the last one is cut short.
    let body = &data[header.len()..];
    let cut = body.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(&body[..cut]);
    let mut rows = Vec::new();
    let mut end = 0u64;
    let mut record = csv::StringRecord::new();
    while (rows.len() as u64) < run_end.saturating_sub(run_start) {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) | Err(_) => break,
        }
        let expected_run = run_start + rows.len() as u64;
        let whole = record.len() == columns.len()
            && record.get(0) == Some(expected_run.to_string().as_str())
            && record
                .get(1)
                .is_some_and(|s| RunStatus::from_name(s).is_some());
        if !whole {
            break;
        }
        rows.push(record.iter().map(String::from).collect());
        end = reader.position().byte();
    }
    Ok(RunsPrefix {
        rows,
        bytes: header.len() as u64 + end,
    })
}
