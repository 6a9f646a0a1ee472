//! Campaign output files: runs.csv, summary.json, campaign.json, scenario.yaml, dispersion.svg.
//!
//! Every file is written under a temporary name and renamed when complete. runs.csv holds
//! nothing machine-dependent, so it is a pure function of scenario, seed and run range.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::Scenario;
use crate::dispersion::input_columns;
use crate::mc::{Outcome, RunRow, Summary};
use crate::record::{AtomicFile, RecordError};
use crate::runner::RunStatus;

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

/// Writes dispersion.svg: landing points, target, 50% and 99% ellipses (probability written on
/// each) and, when given, the unguided landings; axes east/north in km.
pub fn write_dispersion_svg(
    path: &Path,
    title: &str,
    outcomes: &[Outcome],
    summary: &Summary,
) -> Result<(), RecordError> {
    let guided: Vec<(f64, f64)> = outcomes
        .iter()
        .filter(|o| matches!(o.status, RunStatus::Landed | RunStatus::Unreachable))
        .map(|o| o.landing)
        .collect();
    let unguided: Vec<(f64, f64)> = outcomes.iter().filter_map(|o| o.baseline).collect();
    // Plot extent in km (east on x, north on y), square, with the target included.
    let mut xs: Vec<f64> = vec![0.0];
    let mut ys: Vec<f64> = vec![0.0];
    for &(n, e) in guided.iter().chain(&unguided) {
        xs.push(e / 1000.0);
        ys.push(n / 1000.0);
    }
    if let Some(l) = &summary.landing {
        for el in &l.ellipses {
            let r = el.semi_major_m / 1000.0;
            xs.extend([l.mean_east_m / 1000.0 - r, l.mean_east_m / 1000.0 + r]);
            ys.extend([l.mean_north_m / 1000.0 - r, l.mean_north_m / 1000.0 + r]);
        }
    }
    let (xmin, xmax) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let (ymin, ymax) = ys
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let span = (xmax - xmin).max(ymax - ymin).max(0.02) * 1.1;
    let (cx, cy) = ((xmin + xmax) / 2.0, (ymin + ymax) / 2.0);
    let (x0, y0) = (cx - span / 2.0, cy - span / 2.0);
    let (w, h, m) = (640.0, 640.0, 70.0);
    let sx = |e_km: f64| m + (e_km - x0) / span * (w - 2.0 * m);
    let sy = |n_km: f64| h - m - (n_km - y0) / span * (h - 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
        w / 2.0,
        xml_escape(title)
    );
    // Axes with ticks.
    let _ = writeln!(
        s,
        r#"<rect x="{m}" y="{m}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        w - 2.0 * m,
        h - 2.0 * m
    );
    let step = nice_step(span / 6.0);
    let mut t = (x0 / step).ceil() * step;
    while t <= x0 + span {
        let x = sx(t);
        let _ = writeln!(
            s,
            r#"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="black"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"#,
            h - m,
            h - m + 5.0,
            h - m + 18.0,
            fmt_tick(t, step)
        );
        t += step;
    }
    let mut t = (y0 / step).ceil() * step;
    while t <= y0 + span {
        let y = sy(t);
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{y:.1}" x2="{m}" y2="{y:.1}" stroke="black"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"#,
            m - 5.0,
            m - 8.0,
            y + 4.0,
            fmt_tick(t, step)
        );
        t += step;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">east of target [km]</text>"#,
        w / 2.0,
        h - 25.0
    );
    let _ = writeln!(
        s,
        r#"<text x="20" y="{}" text-anchor="middle" transform="rotate(-90 20 {})">north of target [km]</text>"#,
        h / 2.0,
        h / 2.0
    );
    for &(n, e) in &unguided {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="2" fill="#d62728" fill-opacity="0.5"/>"##,
            sx(e / 1000.0),
            sy(n / 1000.0)
        );
    }
    if let Some(l) = &summary.landing {
        for el in l
            .ellipses
            .iter()
            .filter(|e| e.probability == 0.5 || e.probability == 0.99)
        {
            let px_per_km = (w - 2.0 * m) / span;
            let (rx, ry) = (
                el.semi_major_m / 1000.0 * px_per_km,
                el.semi_minor_m / 1000.0 * px_per_km,
            );
            let (ex, ey) = (sx(l.mean_east_m / 1000.0), sy(l.mean_north_m / 1000.0));
            // Major axis at azimuth from north: in screen coordinates (x east, y down) the
            // rotation from the +x axis is azimuth - 90 deg.
            let rot = el.azimuth_deg - 90.0;
            let _ = writeln!(
                s,
                r##"<ellipse cx="{ex:.1}" cy="{ey:.1}" rx="{rx:.2}" ry="{ry:.2}" transform="rotate({rot:.2} {ex:.1} {ey:.1})" fill="none" stroke="#2ca02c" stroke-width="1.5"/>"##
            );
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" fill="#2ca02c">{:.0}% ellipse (semi-axes {:.0} x {:.0} m)</text>"##,
                ex + rx.max(ry).min(w) * 0.3 + 6.0,
                if el.probability > 0.9 {
                    ey - 10.0
                } else {
                    ey + 18.0
                },
                el.probability * 100.0,
                el.semi_major_m,
                el.semi_minor_m
            );
        }
    }
    for &(n, e) in &guided {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#1f77b4" fill-opacity="0.7"/>"##,
            sx(e / 1000.0),
            sy(n / 1000.0)
        );
    }
    let (tx, ty) = (sx(0.0), sy(0.0));
    let _ = writeln!(
        s,
        r#"<path d="M {} {ty:.1} L {} {ty:.1} M {tx:.1} {} L {tx:.1} {}" stroke="black" stroke-width="2"/><text x="{}" y="{}">target</text>"#,
        tx - 8.0,
        tx + 8.0,
        ty - 8.0,
        ty + 8.0,
        tx + 10.0,
        ty + 14.0
    );
    let _ = writeln!(
        s,
        r##"<circle cx="{}" cy="46" r="4" fill="#1f77b4"/><text x="{}" y="50">guided landings ({})</text>"##,
        m + 10.0,
        m + 20.0,
        guided.len()
    );
    if !unguided.is_empty() {
        let _ = writeln!(
            s,
            r##"<circle cx="{}" cy="46" r="4" fill="#d62728"/><text x="{}" y="50">unguided parachute ({})</text>"##,
            m + 230.0,
            m + 240.0,
            unguided.len()
        );
    }
    let _ = writeln!(s, "</svg>");
    write_text(path, &s)
}

fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    mag * if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!(
        "{:.*}",
        decimals,
        if v.abs() < step * 1e-6 { 0.0 } else { v }
    )
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
