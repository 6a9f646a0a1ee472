//! The outputs of a sweep: one row of metrics per grid point (`sweep.csv`) and the grid's
//! definition (`sweep.json`), which `merge` checks before joining slices.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::intervals::{Interval, NO_INTERVAL};
use super::output::{OutputError, write_runs_csv};
use super::stats::percentile;
use super::sweep::{PointRun, Sweep, value_text};
use crate::RunStatus;
use crate::record::RecordError;
use crate::scenario::path;

/// `sweep.json`: the grid a sweep folder belongs to and the slice of it that it holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    /// Scenario name.
    pub scenario: String,
    /// Sweep seed (point `p` flies with campaign seed `point_seed(seed, p)`).
    pub seed: u64,
    /// Runs per point.
    pub runs: u64,
    /// Whether the unguided baseline was flown.
    pub baseline: bool,
    /// Whether the grid was flown in the scenario's screening form
    /// ([`crate::scenario::screening`]); false in folders written before it existed.
    #[serde(default)]
    pub screen: bool,
    /// The swept parameters: path and values, as given.
    pub params: Vec<(String, Vec<serde_json::Value>)>,
    /// Per parameter, in order: `truth-only` (the GNC keeps the nominal scenario's knowledge)
    /// or `design-shared` (the GNC knows each point's value), [`path::Knowledge`]; empty in
    /// folders written before it existed.
    #[serde(default)]
    pub knowledge: Vec<String>,
    /// Points of the whole grid.
    pub total_points: usize,
    /// First point of this slice.
    pub point_start: usize,
    /// One past the last point of this slice.
    pub point_end: usize,
    /// titan-sim version that wrote it.
    pub version: String,
}

impl SweepInfo {
    /// The record of `sweep`.
    pub fn of(sweep: &Sweep, scenario: &str) -> Self {
        let points = sweep.points();
        Self {
            scenario: scenario.to_owned(),
            seed: sweep.seed(),
            runs: sweep.runs(),
            baseline: sweep.baseline(),
            screen: false,
            params: sweep
                .params()
                .iter()
                .map(|p| (p.path.clone(), p.values.clone()))
                .collect(),
            knowledge: sweep
                .params()
                .iter()
                .map(|p| path::knowledge(&p.path).label().to_owned())
                .collect(),
            total_points: sweep.total_points(),
            point_start: points.first().map_or(0, |p| p.index),
            point_end: points.last().map_or(0, |p| p.index + 1),
            version: env!("CARGO_PKG_VERSION").to_owned(),
        }
    }
}

/// The metrics of one grid point (a row of `sweep.csv`). Lengths in m, speeds in m/s, times
/// in s; NaN where no run touched down (or no baseline was flown). The `*_ci95` intervals
/// (summary.json's, [`super::intervals`]) are the `_lo` and `_hi` columns after their value;
/// a NaN bound (an open side: too few runs) is an empty field.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointMetrics {
    /// Runs flown.
    pub runs: usize,
    /// Runs that touched down with the target reachable (status `landed`).
    pub landed: usize,
    /// Fraction of the runs that touched down with the GNC judging the target out of reach.
    pub unreachable_fraction: f64,
    /// 95% Wilson interval of the unreachable fraction.
    pub unreachable_fraction_ci95: Interval,
    /// Runs that diverged, timed out or could not start.
    pub failed: usize,
    /// Median miss of every touchdown, m.
    pub cep50_m: f64,
    /// 95% order-statistic interval of the median miss, m.
    pub cep50_m_ci95: Interval,
    /// 90th-percentile miss, m.
    pub r90_m: f64,
    /// 95% interval of the 90th-percentile miss, m.
    pub r90_m_ci95: Interval,
    /// 99th-percentile miss, m.
    pub r99_m: f64,
    /// 95% interval of the 99th-percentile miss, m.
    pub r99_m_ci95: Interval,
    /// Median miss of the reachable landings, m.
    pub cep50_reachable_m: f64,
    /// 95% interval of the reachable landings' median miss, m.
    pub cep50_reachable_m_ci95: Interval,
    /// Full major axis of the 99% landing ellipse, m.
    pub ellipse99_major_m: f64,
    /// Full minor axis of the 99% landing ellipse, m.
    pub ellipse99_minor_m: f64,
    /// 99th percentile of the touchdown vertical speed, m/s.
    pub p99_touchdown_vertical_m_s: f64,
    /// 99th percentile of the touchdown horizontal ground speed, m/s.
    pub p99_touchdown_horizontal_m_s: f64,
    /// Mean time from deployment to touchdown of the runs that touched down, s.
    pub mean_flight_time_s: f64,
    /// With a baseline: median miss of the unguided descents, m.
    pub unguided_cep50_m: f64,
    /// With a baseline: full major axis of the unguided 99% ellipse, m.
    pub unguided_ellipse99_major_m: f64,
    /// With a baseline: unguided median miss minus guided median miss, m.
    pub delivery_error_reduction_m: f64,
}

fn p99(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    percentile(&v, 99.0)
}

impl PointMetrics {
    /// The metrics of a flown point.
    pub fn of(point: &PointRun) -> Self {
        let s = &point.campaign.summary;
        let touched: Vec<_> = point
            .campaign
            .rows
            .iter()
            .map(|r| &r.result)
            .filter(|r| matches!(r.status, RunStatus::Landed | RunStatus::Unreachable))
            .collect();
        let nan = f64::NAN;
        let e99 = s.ellipse_99;
        let b = s.baseline.as_ref();
        Self {
            runs: s.runs,
            landed: s.status_counts.landed,
            unreachable_fraction: s.unreachable_fraction,
            unreachable_fraction_ci95: s.unreachable_fraction_ci95,
            failed: s.status_counts.diverged + s.status_counts.timeout + s.status_counts.error,
            cep50_m: s.cep50_target_m.unwrap_or(nan),
            cep50_m_ci95: s.cep50_target_m_ci95.unwrap_or(NO_INTERVAL),
            r90_m: s.landing.as_ref().map_or(nan, |l| l.r90_m),
            r90_m_ci95: s.landing.as_ref().map_or(NO_INTERVAL, |l| l.r90_m_ci95),
            r99_m: s.p99_miss_m.unwrap_or(nan),
            r99_m_ci95: s.p99_miss_m_ci95.unwrap_or(NO_INTERVAL),
            cep50_reachable_m: s.cep50_reachable_m.unwrap_or(nan),
            cep50_reachable_m_ci95: s.cep50_reachable_m_ci95.unwrap_or(NO_INTERVAL),
            ellipse99_major_m: e99.map_or(nan, |e| 2.0 * e.semi_major_m),
            ellipse99_minor_m: e99.map_or(nan, |e| 2.0 * e.semi_minor_m),
            p99_touchdown_vertical_m_s: p99(touched
                .iter()
                .map(|r| r.touchdown_vertical_m_s)
                .collect()),
            p99_touchdown_horizontal_m_s: p99(touched
                .iter()
                .map(|r| r.touchdown_horizontal_m_s)
                .collect()),
            mean_flight_time_s: if touched.is_empty() {
                nan
            } else {
                touched.iter().map(|r| r.flight_time_s).sum::<f64>() / touched.len() as f64
            },
            unguided_cep50_m: b.map_or(nan, |b| b.unguided.cep50_target_m),
            unguided_ellipse99_major_m: b
                .map_or(nan, |b| 2.0 * b.unguided.ellipses[3].semi_major_m),
            delivery_error_reduction_m: b.map_or(nan, |b| b.delivery_error_reduction_m),
        }
    }

    /// Number of metric columns.
    pub const COUNT: usize = 26;

    /// The metric columns of `sweep.csv` (after the point, its parameters and its seed),
    /// with their values as [`PointMetrics::values`] gives them.
    pub const COLUMNS: [&'static str; Self::COUNT] = [
        "runs",
        "landed",
        "unreachable_fraction",
        "unreachable_fraction_lo",
        "unreachable_fraction_hi",
        "failed",
        "cep50_m",
        "cep50_m_lo",
        "cep50_m_hi",
        "r90_m",
        "r90_m_lo",
        "r90_m_hi",
        "r99_m",
        "r99_m_lo",
        "r99_m_hi",
        "cep50_reachable_m",
        "cep50_reachable_m_lo",
        "cep50_reachable_m_hi",
        "ellipse99_major_m",
        "ellipse99_minor_m",
        "p99_touchdown_vertical_m_s",
        "p99_touchdown_horizontal_m_s",
        "mean_flight_time_s",
        "unguided_cep50_m",
        "unguided_ellipse99_major_m",
        "delivery_error_reduction_m",
    ];

    /// The values in [`PointMetrics::COLUMNS`] order (NaN as an empty field).
    pub fn values(&self) -> [f64; Self::COUNT] {
        let [ur_lo, ur_hi] = self.unreachable_fraction_ci95;
        let [c_lo, c_hi] = self.cep50_m_ci95;
        let [r90_lo, r90_hi] = self.r90_m_ci95;
        let [r99_lo, r99_hi] = self.r99_m_ci95;
        let [cr_lo, cr_hi] = self.cep50_reachable_m_ci95;
        [
            self.runs as f64,
            self.landed as f64,
            self.unreachable_fraction,
            ur_lo,
            ur_hi,
            self.failed as f64,
            self.cep50_m,
            c_lo,
            c_hi,
            self.r90_m,
            r90_lo,
            r90_hi,
            self.r99_m,
            r99_lo,
            r99_hi,
            self.cep50_reachable_m,
            cr_lo,
            cr_hi,
            self.ellipse99_major_m,
            self.ellipse99_minor_m,
            self.p99_touchdown_vertical_m_s,
            self.p99_touchdown_horizontal_m_s,
            self.mean_flight_time_s,
            self.unguided_cep50_m,
            self.unguided_ellipse99_major_m,
            self.delivery_error_reduction_m,
        ]
    }
}

/// The header of `sweep.csv` for parameters `paths`.
pub fn sweep_columns(paths: &[String]) -> Vec<String> {
    let mut c = vec!["point".to_owned()];
    c.extend(paths.iter().cloned());
    c.push("seed".to_owned());
    c.extend(PointMetrics::COLUMNS.iter().map(|s| (*s).to_owned()));
    c
}

/// The `sweep.csv` row of a flown point.
pub fn sweep_fields(point: &PointRun) -> Vec<String> {
    let mut f = vec![point.point.index.to_string()];
    f.extend(point.point.values.iter().map(value_text));
    f.push(point.point.seed.to_string());
    f.extend(PointMetrics::of(point).values().iter().map(|v| {
        if v.is_finite() {
            // Shortest round-trip form: the file is a pure function of the inputs.
            format!("{v}")
        } else {
            String::new()
        }
    }));
    f
}

/// Writes `sweep.csv` atomically.
pub fn write_sweep_csv(
    path: &Path,
    columns: &[String],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<(), RecordError> {
    write_runs_csv(path, columns, rows)
}

/// The folder of point `index` inside a sweep folder `dir`.
pub fn point_dir(dir: &Path, index: usize) -> PathBuf {
    dir.join("points").join(format!("p{index:04}"))
}

/// Reads `sweep.json` of a sweep folder.
pub fn read_sweep_info(dir: &Path) -> Result<SweepInfo, OutputError> {
    let path = dir.join("sweep.json");
    let text = std::fs::read_to_string(&path).map_err(|e| OutputError::Read {
        path: path.clone(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| OutputError::Read {
        path,
        message: e.to_string(),
    })
}

/// A metric of one sweep.csv row.
type PointValue<'a> = Box<dyn Fn(&[String]) -> f64 + 'a>;

/// Writes `sweep.svg` of a sweep folder from its `sweep.csv` rows (`columns`, `rows`): the
/// reachable share, accuracy, ellipse, touchdown speed and flight time of each point, against
/// the parameter (one axis) or as heat maps (two); points outside the rows (a slice of the
/// grid) are left blank.
pub fn write_sweep_plot(
    path: &Path,
    info: &SweepInfo,
    columns: &[String],
    rows: &[Vec<String>],
) -> Result<(), RecordError> {
    use super::svg::{SweepAxis, SweepMetric, write_sweep_svg};
    let axes: Vec<SweepAxis> = info
        .params
        .iter()
        .map(|(path, values)| SweepAxis {
            name: path.clone(),
            // A value that is not a number (a model name) is plotted at its index.
            values: values
                .iter()
                .enumerate()
                .map(|(i, v)| v.as_f64().unwrap_or(i as f64))
                .collect(),
        })
        .collect();
    let column = |name: &str| columns.iter().position(|c| c == name);
    let value = |row: &[String], name: &str| {
        column(name)
            .and_then(|j| row.get(j))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    let mut shown: Vec<(&str, &str, PointValue<'_>)> = vec![
        (
            "reachable",
            "%",
            Box::new(|r| 100.0 * value(r, "landed") / value(r, "runs")),
        ),
        (
            "cep50_reachable",
            "m",
            Box::new(|r| value(r, "cep50_reachable_m")),
        ),
        ("r90", "m", Box::new(|r| value(r, "r90_m"))),
        (
            "ellipse99_major",
            "km",
            Box::new(|r| value(r, "ellipse99_major_m") / 1000.0),
        ),
        (
            "p99_touchdown_vertical",
            "m/s",
            Box::new(|r| value(r, "p99_touchdown_vertical_m_s")),
        ),
        (
            "mean_flight_time",
            "h",
            Box::new(|r| value(r, "mean_flight_time_s") / 3600.0),
        ),
    ];
    if info.baseline {
        shown.push((
            "delivery_error_reduction",
            "km",
            Box::new(|r| value(r, "delivery_error_reduction_m") / 1000.0),
        ));
    }
    let metrics: Vec<SweepMetric> = shown
        .iter()
        .map(|(name, unit, f)| {
            let mut values = vec![f64::NAN; info.total_points];
            for row in rows {
                if let Some(slot) = row
                    .first()
                    .and_then(|p| p.parse::<usize>().ok())
                    .and_then(|p| values.get_mut(p))
                {
                    *slot = f(row);
                }
            }
            SweepMetric {
                name: (*name).to_owned(),
                unit: (*unit).to_owned(),
                values,
            }
        })
        .collect();
    let title = format!(
        "{}: {} runs per point, seed {}",
        info.scenario, info.runs, info.seed
    );
    write_sweep_svg(path, &title, &axes, &metrics)
}
