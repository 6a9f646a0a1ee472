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
    f.extend(
        [
            r.deploy_north_m,
            r.deploy_east_m,
            r.deploy_altitude_m,
            r.landing_north_m,
            r.landing_east_m,
            r.miss_m,
            r.flight_time_s,
            r.touchdown_vertical_m_s,
            r.touchdown_horizontal_m_s,
            r.mean_abs_delta_a,
            r.final_wind_error_m_s,
            r.final_density_error,
        ]
        .map(|v| v.to_string()),
    );
    // 0/1, so that every column but status and reason reads as a number.
    f.push(u8::from(r.gnc_unreachable).to_string());
    f.push(r.gnc_predicted_miss_m.to_string());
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
            let status = match r[i_status].as_str() {
                "landed" => RunStatus::Landed,
                "unreachable" => RunStatus::Unreachable,
                "diverged" => RunStatus::Diverged,
                "timeout" => RunStatus::Timeout,
                "error" => RunStatus::Error,
                other => return Err(bad(format!("unknown status `{other}`"))),
            };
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
