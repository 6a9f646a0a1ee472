//! Trade studies: a Monte Carlo campaign at every point of a grid of scenario values
//! (`titan-sim sweep`, `titan_sim.sweep`).
//!
//! A grid is the product of its parameters, each a dotted scenario path
//! ([`crate::scenario::path`]) with its values; the first parameter varies slowest. Point
//! `p` of a sweep of campaign seed `S` is an ordinary campaign of the scenario with the
//! point's values set, flown with the campaign seed [`point_seed`]`(S, p)`: its runs draw
//! from streams keyed by (seed, point, run), so a point's rows do not depend on which other
//! points are flown with it (`--points-range`), and its folder can be rerun and merged like
//! any `mc` folder.

use std::ops::Range;

use serde_json::Value;

use super::{ArgumentNames, Campaign, CampaignError, CampaignRun};
use crate::Scenario;
use crate::error::ScenarioError;
use crate::run::rng::point_seed;
use crate::scenario::path;

/// Largest number of points a grid may have (a typo in a range's step should not start a
/// million campaigns).
pub const MAX_POINTS: usize = 10_000;

/// One swept parameter: a dotted scenario path and its values, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParam {
    /// Dotted scenario path, e.g. `mission.drogue.parafoil_deploy_altitude_m` (units those of
    /// the field, degrees where its name says `_deg`).
    pub path: String,
    /// The values, as the scenario file would hold them.
    pub values: Vec<Value>,
}

/// Error of a sweep definition (a bad `--param`, an empty or huge grid, a bad point range).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A parameter specification is malformed; `spec` is the text given.
    #[error("--param {spec}: {message}")]
    Param {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        message: String,
    },
    /// A grid point's scenario is invalid (the field and value named).
    #[error("point {point} ({values}): {source}")]
    Point {
        /// Point index.
        point: usize,
        /// The point's values, `path=value` joined by `, `.
        values: String,
        /// The scenario's complaint.
        source: ScenarioError,
    },
    /// The options are invalid.
    #[error(transparent)]
    Options(#[from] CampaignError),
}

fn param_err(spec: &str, message: impl Into<String>) -> SweepError {
    SweepError::Param {
        spec: spec.to_owned(),
        message: message.into(),
    }
}

/// A list item as a scenario value: a number when it reads as one, `true`/`false`/`null`,
/// else a string (e.g. `point_mass`).
fn scalar(text: &str) -> Value {
    let t = text.trim();
    if let Ok(v) = t.parse::<f64>()
        && let Some(n) = serde_json::Number::from_f64(v)
    {
        // Integers stay integers, so that integer fields accept them.
        return match t.parse::<i64>() {
            Ok(i) => Value::from(i),
            Err(_) => Value::Number(n),
        };
    }
    match t {
        "true" => Value::Bool(true),
        "false" => Value::Bool(false),
        "null" | "~" => Value::Null,
        _ => Value::String(t.to_owned()),
    }
}

impl SweepParam {
    /// Parses `PATH=START:STOP:STEP` (START, START + STEP, ... up to STOP inclusive, to a
    /// millionth of a step) or `PATH=v1,v2,...`.
    pub fn parse(spec: &str) -> Result<Self, SweepError> {
        let (path, values) = spec
            .split_once('=')
            .ok_or_else(|| param_err(spec, "expected PATH=START:STOP:STEP or PATH=v1,v2,..."))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(str::is_empty) {
            return Err(param_err(spec, "the path is empty or has an empty part"));
        }
        let values = if values.contains(':') {
            let parts: Vec<&str> = values.split(':').collect();
            let nums: Vec<f64> = parts
                .iter()
                .map(|p| p.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| param_err(spec, "START:STOP:STEP must be three numbers"))?;
            let [start, stop, step] = nums[..] else {
                return Err(param_err(spec, "START:STOP:STEP must be three numbers"));
            };
            if !(start.is_finite() && stop.is_finite() && step.is_finite()) {
                return Err(param_err(spec, "START, STOP and STEP must be finite"));
            }
            if step <= 0.0 {
                return Err(param_err(spec, "STEP must be > 0"));
            }
            if stop < start {
                return Err(param_err(spec, "STOP must not be below START"));
            }
            let n = ((stop - start) / step * (1.0 + 1e-12) + 1e-6).floor() + 1.0;
            if n > MAX_POINTS as f64 {
                return Err(param_err(
                    spec,
                    format!("{n:.0} values, more than {MAX_POINTS}"),
                ));
            }
            (0..n as usize)
                .map(|i| {
                    // Twelve significant digits drop the sum's rounding (0.1 + 2 x 0.1).
                    let v = start + i as f64 * step;
                    let v: f64 = format!("{v:.11e}").parse().unwrap_or(v);
                    scalar(&format!("{v}"))
                })
                .collect()
        } else {
            values.split(',').map(scalar).collect::<Vec<_>>()
        };
        if values.is_empty() || values.iter().any(|v| v.as_str() == Some("")) {
            return Err(param_err(spec, "an empty value"));
        }
        Ok(Self {
            path: path.to_owned(),
            values,
        })
    }
}

/// A value as it reads in tables and messages: numbers shortest, strings bare.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// One grid point: its index, values (one per parameter) and campaign seed.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// Index in the grid (row-major, first parameter slowest).
    pub index: usize,
    /// The parameters' values at this point, in parameter order.
    pub values: Vec<Value>,
    /// The point's campaign seed ([`point_seed`]).
    pub seed: u64,
    /// The nominal scenario with the point's values set.
    pub scenario: Scenario,
}

/// A checked sweep: the grid's scenarios built and validated before anything flies.
#[derive(Debug, Clone)]
pub struct Sweep {
    params: Vec<SweepParam>,
    points: Vec<SweepPoint>,
    total_points: usize,
    runs: u64,
    seed: u64,
    baseline: bool,
    threads: Option<usize>,
}

/// A flown point: the point and its campaign.
#[derive(Debug, Clone)]
pub struct PointRun {
    /// The grid point.
    pub point: SweepPoint,
    /// Its campaign's rows and summary.
    pub campaign: CampaignRun,
}

impl Sweep {
    /// The sweep of `nominal` over the grid of `params` (points `points_range` only, when
    /// given), `runs` runs per point, campaign `seed`, with the unguided `baseline` if asked,
    /// on `threads` worker threads (`None`: one per core). Every point's scenario is built
    /// and validated here, so a bad path or value fails before any run (the error names the
    /// field and the point).
    pub fn new(
        nominal: &Scenario,
        params: Vec<SweepParam>,
        runs: u64,
        seed: u64,
        baseline: bool,
        threads: Option<usize>,
        points_range: Option<Range<usize>>,
    ) -> Result<Self, SweepError> {
        if params.is_empty() {
            return Err(CampaignError::Options("--param: give at least one".into()).into());
        }
        for (i, p) in params.iter().enumerate() {
            if params[..i].iter().any(|q| q.path == p.path) {
                return Err(param_err(&p.path, "this path is swept twice"));
            }
        }
        let total = params
            .iter()
            .try_fold(1usize, |n, p| n.checked_mul(p.values.len()))
            .filter(|&n| n <= MAX_POINTS)
            .ok_or_else(|| {
                CampaignError::Options(format!("the grid has more than {MAX_POINTS} points"))
            })?;
        let range = points_range.unwrap_or(0..total);
        if range.is_empty() || range.end > total {
            return Err(CampaignError::Options(format!(
                "--points-range: {}..{} is not a non-empty part of the grid's 0..{total}",
                range.start, range.end
            ))
            .into());
        }
        // The options are checked once, on the nominal scenario.
        Campaign::new(nominal, runs, None, seed, baseline, threads, names())?;
        let points = range
            .map(|index| {
                let values = grid_values(&params, index);
                let settings = params.iter().zip(&values);
                let scenario =
                    path::set_all(nominal, settings.map(|(p, v)| (p.path.as_str(), v.clone())))
                        .map_err(|source| SweepError::Point {
                            point: index,
                            values: describe(&params, &values),
                            source,
                        })?;
                Ok(SweepPoint {
                    index,
                    values,
                    seed: point_seed(seed, index as u64),
                    scenario,
                })
            })
            .collect::<Result<Vec<_>, SweepError>>()?;
        Ok(Self {
            params,
            points,
            total_points: total,
            runs,
            seed,
            baseline,
            threads,
        })
    }

    /// The swept parameters.
    pub fn params(&self) -> &[SweepParam] {
        &self.params
    }

    /// The points this sweep flies (all, or the `points_range` slice).
    pub fn points(&self) -> &[SweepPoint] {
        &self.points
    }

    /// Number of points of the whole grid.
    pub fn total_points(&self) -> usize {
        self.total_points
    }

    /// Runs per point.
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The sweep's seed (each point's campaign seed is derived from it).
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Whether each run's unguided baseline is flown.
    pub fn baseline(&self) -> bool {
        self.baseline
    }

    /// Flies the points one after the other (each point's runs in parallel), calling
    /// `progress` once per finished run and `done` with each point as it ends (to write it
    /// out: an error there stops the sweep).
    pub fn run<E: From<SweepError>>(
        &self,
        progress: &(dyn Fn() + Sync),
        mut done: impl FnMut(&PointRun) -> Result<(), E>,
    ) -> Result<Vec<PointRun>, E> {
        let mut out = Vec::with_capacity(self.points.len());
        for point in &self.points {
            let campaign = Campaign::new(
                &point.scenario,
                self.runs,
                None,
                point.seed,
                self.baseline,
                self.threads,
                names(),
            )
            .and_then(|c| c.run(progress))
            .map_err(SweepError::from)?;
            let run = PointRun {
                point: point.clone(),
                campaign,
            };
            done(&run)?;
            out.push(run);
        }
        Ok(out)
    }
}

fn names() -> ArgumentNames {
    ArgumentNames {
        runs: "--runs",
        run_range: "--runs-range",
        threads: "--threads",
    }
}

/// The values of grid point `index` (row-major, first parameter slowest).
fn grid_values(params: &[SweepParam], mut index: usize) -> Vec<Value> {
    let mut values = vec![Value::Null; params.len()];
    for (slot, p) in values.iter_mut().zip(params).rev() {
        let n = p.values.len();
        *slot = p.values[index % n].clone();
        index /= n;
    }
    values
}

/// `path=value, ...` of a point, for messages.
pub fn describe(params: &[SweepParam], values: &[Value]) -> String {
    params
        .iter()
        .zip(values)
        .map(|(p, v)| format!("{}={}", p.path, value_text(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_their_end_and_lists_keep_their_types() {
        let p = SweepParam::parse("mission.drogue.parafoil_deploy_altitude_m=10000:60000:12500")
            .unwrap();
        assert_eq!(p.values.len(), 5);
        assert_eq!(p.values[4], Value::from(60000));
        let p = SweepParam::parse("a.b=0.1:0.3:0.1").unwrap();
        assert_eq!(p.values.len(), 3, "{:?}", p.values);
        let p = SweepParam::parse("vehicle.model=rigid_6dof, point_mass").unwrap();
        assert_eq!(p.values[1], Value::String("point_mass".into()));
        for bad in [
            "nopath", "=1,2", "a..b=1", "a=1:2", "a=1:0:1", "a=0:1:0", "a=1,,2",
        ] {
            assert!(SweepParam::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_first_parameter_varies_slowest() {
        let params = vec![
            SweepParam::parse("a=1,2").unwrap(),
            SweepParam::parse("b=10,20,30").unwrap(),
        ];
        let v: Vec<String> = (0..6)
            .map(|i| describe(&params, &grid_values(&params, i)))
            .collect();
        assert_eq!(v[0], "a=1, b=10");
        assert_eq!(v[2], "a=1, b=30");
        assert_eq!(v[3], "a=2, b=10");
        assert_eq!(v[5], "a=2, b=30");
    }
}
