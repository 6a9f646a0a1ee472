//! The sensitivity of a campaign's landing point to its dispersions (`titan-sim sensitivity`,
//! docs/physics.md section 30): the rank regression on a campaign's runs, or the Sobol
//! indices of a pick-freeze design flown for them.
//!
//! **The design.** Two independent samples A and B of N rows each are runs 2j and 2j + 1 of
//! the campaign with the same seed (their dispersed inputs from [`draw_inputs`], their random
//! processes from the streams of those run indices), so A and B together are runs 0..2N of
//! `titan-sim mc` with that seed. For each input group i, the run AB_i,j flies row j of A with
//! group i's inputs taken from row j of B. The random processes that are not dispersions (the
//! large-scale wind profile, the turbulence, the sensor noise and navigation fixes, all keyed
//! by the run index) form one more group, [`PROCESSES`]: AB_i,j keeps A's run index (its
//! processes) for every dispersion group, and takes B's for the processes group. The design
//! flies (k + 2) N runs for k groups, the processes included.
//!
//! A row of the design (A_j, B_j and its k runs AB_i,j) with a run that did not touch down is
//! left out of the indices as a whole, and counted.

use rayon::prelude::*;
use serde::Serialize;

use super::draws::{DispersedInputs, apply, draw_inputs, input_columns};
use super::sensitivity::{SensitivityError, Sobol, Srrc, sobol, srrc};
use super::{Outcome, RunRow};
use crate::scenario::dispersion::DispersionsFile;
use crate::scenario::limits::check_drawn_wind;
use crate::{RunResult, RunStatus, Scenario};

/// Name of the input group of the random processes that are not dispersions.
pub const PROCESSES: &str = "random_processes";

/// The outputs whose variance is shared out, m (NED at the target).
pub const OUTPUTS: [&str; 3] = ["north_m", "east_m", "miss_m"];

/// How the indices are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Rank regression on the runs of a plain campaign.
    Srrc,
    /// Sobol indices of a pick-freeze design (with the rank regression on its base runs).
    Sobol,
}

/// A group of input columns dispersed together (a pick-freeze design swaps it as one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputGroup {
    /// Group name: a dispersion's name in the scenario, or [`PROCESSES`].
    pub name: String,
    /// Its runs.csv input columns (none for [`PROCESSES`]).
    pub columns: Vec<&'static str>,
}

/// The groups of a spec's dispersions: the two deployment offsets (drawn together) form
/// `deploy_position`, the two navigation-fix biases `nav_fix_bias_m`, every other input its
/// own; [`PROCESSES`] last.
pub fn input_groups(spec: &DispersionsFile) -> Vec<InputGroup> {
    let mut groups: Vec<InputGroup> = Vec::new();
    for column in input_columns(spec) {
        let name = match column {
            "deploy_offset_north_m" | "deploy_offset_east_m" => "deploy_position",
            "nav_fix_bias_north_m" | "nav_fix_bias_east_m" => "nav_fix_bias_m",
            other => other,
        };
        match groups.iter_mut().find(|g| g.name == name) {
            Some(g) => g.columns.push(column),
            None => groups.push(InputGroup {
                name: name.to_owned(),
                columns: vec![column],
            }),
        }
    }
    groups.push(InputGroup {
        name: PROCESSES.to_owned(),
        columns: Vec::new(),
    });
    groups
}

/// The indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputSensitivity {
    /// Output: `north_m`, `east_m` (the landing point) or `miss_m` (its distance to the target).
    pub output: &'static str,
    /// Its standard deviation over the runs regressed, m.
    pub std_m: f64,
    /// Rank regression on the input columns (of the base runs, for a Sobol design).
    pub srrc: Srrc,
    /// Sobol indices of the groups (method `sobol`).
    pub sobol: Option<Sobol>,
}

/// `summary.json`'s `sensitivity`: which dispersions drive the landing point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// Estimator.
    pub method: Method,
    /// Campaign seed.
    pub seed: u64,
    /// Runs of the campaign (`srrc`) or base rows N of the design (`sobol`).
    pub base_rows: u64,
    /// Runs flown: the campaign's, or (k + 2) N for the design's k groups.
    pub runs_flown: u64,
    /// The input groups of the Sobol design (`sobol`; processes last), else empty.
    pub groups: Vec<InputGroup>,
    /// Bootstrap resamples behind each interval.
    pub bootstrap: usize,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// Runs (`srrc`) or design rows (`sobol`) left out because a run did not touch down.
    pub dropped: usize,
    /// North, east and miss, in that order.
    pub outputs: Vec<OutputSensitivity>,
}

fn landing_of(r: &RunResult) -> Option<(f64, f64)> {
    matches!(r.status, RunStatus::Landed | RunStatus::Unreachable)
        .then_some((r.landing_north_m, r.landing_east_m))
        .filter(|(n, e)| n.is_finite() && e.is_finite())
}

fn output_values(points: &[(f64, f64)]) -> [Vec<f64>; 3] {
    [
        points.iter().map(|p| p.0).collect(),
        points.iter().map(|p| p.1).collect(),
        points.iter().map(|p| p.0.hypot(p.1)).collect(),
    ]
}

fn std_of(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// SRRC of the three outputs on the input columns of `rows` (runs that touched down).
fn srrc_table(
    columns: &[&'static str],
    rows: &[(&DispersedInputs, (f64, f64))],
    seed: u64,
    bootstrap: usize,
) -> Result<Vec<(Srrc, f64)>, SensitivityError> {
    let x: Vec<Vec<f64>> = columns
        .iter()
        .map(|c| {
            rows.iter()
                .map(|(i, _)| i.get(c).unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let points: Vec<(f64, f64)> = rows.iter().map(|r| r.1).collect();
    output_values(&points)
        .iter()
        .zip(OUTPUTS)
        .map(|(y, name)| Ok((srrc(name, columns, &x, y, seed, bootstrap)?, std_of(y))))
        .collect()
}

/// The rank regression of a flown campaign's rows (method `srrc`).
pub fn srrc_of_rows(
    spec: &DispersionsFile,
    rows: &[RunRow],
    seed: u64,
    bootstrap: usize,
) -> Result<Sensitivity, SensitivityError> {
    let columns = input_columns(spec);
    let landed: Vec<(&DispersedInputs, (f64, f64))> = rows
        .iter()
        .filter_map(|r| Some((&r.inputs, landing_of(&r.result)?)))
        .collect();
    let table = srrc_table(&columns, &landed, seed, bootstrap)?;
    Ok(Sensitivity {
        method: Method::Srrc,
        seed,
        base_rows: rows.len() as u64,
        runs_flown: rows.len() as u64,
        groups: Vec::new(),
        bootstrap,
        confidence: super::intervals::CONFIDENCE,
        dropped: rows.len() - landed.len(),
        outputs: table
            .into_iter()
            .zip(OUTPUTS)
            .map(|((srrc, std_m), output)| OutputSensitivity {
                output,
                std_m,
                srrc,
                sobol: None,
            })
            .collect(),
    })
}

/// Runs of the design per base row: A, B and one per group.
pub fn runs_per_row(spec: &DispersionsFile) -> u64 {
    input_groups(spec).len() as u64 + 2
}

/// The jobs (process run index, inputs) of design row j, in the order A, B, AB_1..AB_k.
fn row_jobs(
    spec: &DispersionsFile,
    groups: &[InputGroup],
    seed: u64,
    j: u64,
) -> Vec<(u64, DispersedInputs)> {
    let (ra, rb) = (2 * j, 2 * j + 1);
    let a = draw_inputs(spec, seed, ra);
    let b = draw_inputs(spec, seed, rb);
    let mut jobs = vec![(ra, a.clone()), (rb, b.clone())];
    for g in groups {
        if g.name == PROCESSES {
            jobs.push((rb, a.clone()));
            continue;
        }
        let mixed = DispersedInputs {
            values: a
                .values
                .iter()
                .map(|&(name, v)| {
                    let from_b = g.columns.contains(&name);
                    (name, if from_b { b.get(name).unwrap_or(v) } else { v })
                })
                .collect(),
        };
        jobs.push((ra, mixed));
    }
    jobs
}

/// Flies `jobs` (process run index, inputs) of `nominal` with campaign seed `seed` in SIMD
/// batches, in parallel; the results in job order, whatever the thread count.
fn fly_jobs(
    nominal: &Scenario,
    seed: u64,
    jobs: &[(u64, DispersedInputs)],
    progress: &(dyn Fn() + Sync),
) -> Vec<RunResult> {
    const CHUNK: usize = 8;
    jobs.par_chunks(CHUNK)
        .map(|chunk| {
            let scenarios: Vec<(u64, Scenario)> = chunk
                .iter()
                .map(|(run, inputs)| (*run, apply(nominal, inputs)))
                .collect();
            let mut results: Vec<Option<RunResult>> = vec![None; chunk.len()];
            let mut flown = Vec::with_capacity(chunk.len());
            for (i, (_, s)) in scenarios.iter().enumerate() {
                match check_drawn_wind(s) {
                    Ok(()) => flown.push(scenarios[i].clone()),
                    Err(e) => {
                        results[i] = Some(RunResult::error(s, &e));
                        progress();
                    }
                }
            }
            let index: Vec<usize> = (0..chunk.len()).filter(|&i| results[i].is_none()).collect();
            crate::run::batch::fly_batch(&flown, seed, |k, r| {
                let i = index[k];
                results[i] = Some(r.unwrap_or_else(|e| RunResult::error(&scenarios[i].1, &e)));
                progress();
            });
            results
                .into_iter()
                .map(|r| r.expect("every run of the batch ends"))
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .collect()
}

/// A flown pick-freeze design: its indices and the outcomes of its base runs (runs 0..2N of
/// the campaign, in run order, for the campaign summary).
#[derive(Debug, Clone)]
pub struct PickFreezeRun {
    /// The indices.
    pub sensitivity: Sensitivity,
    /// Outcomes of runs 0..2N (A_j is run 2j, B_j run 2j + 1).
    pub base: Vec<Outcome>,
}

/// Flies the pick-freeze design of `base_rows` rows of `nominal`'s dispersions with campaign
/// seed `seed` on `threads` worker threads (`None`: one per core), calling `progress` once
/// per finished run, and estimates the Sobol indices of every group and the rank regression
/// on the base runs.
pub fn pick_freeze(
    nominal: &Scenario,
    seed: u64,
    base_rows: u64,
    bootstrap: usize,
    threads: Option<usize>,
    progress: &(dyn Fn() + Sync),
) -> Result<PickFreezeRun, SensitivityError> {
    let spec = &nominal.dispersions;
    let groups = input_groups(spec);
    let per_row = groups.len() + 2;
    let jobs: Vec<(u64, DispersedInputs)> = (0..base_rows)
        .flat_map(|j| row_jobs(spec, &groups, seed, j))
        .collect();
    let results = match threads {
        None => fly_jobs(nominal, seed, &jobs, progress),
        Some(threads) => rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| SensitivityError::Threads(format!("{threads} worker threads: {e}")))?
            .install(|| fly_jobs(nominal, seed, &jobs, progress)),
    };
    let mut base = Vec::with_capacity(2 * base_rows as usize);
    let mut base_landed: Vec<(&DispersedInputs, (f64, f64))> = Vec::new();
    let mut design: Vec<Vec<(f64, f64)>> = Vec::new();
    for (row_jobs, row) in jobs.chunks(per_row).zip(results.chunks(per_row)) {
        for k in 0..2 {
            let r = &row[k];
            base.push(Outcome {
                run: row_jobs[k].0,
                status: r.status,
                landing: (r.landing_north_m, r.landing_east_m),
                baseline: None,
            });
            if let Some(p) = landing_of(r) {
                base_landed.push((&row_jobs[k].1, p));
            }
        }
        if let Some(points) = row.iter().map(landing_of).collect::<Option<Vec<_>>>() {
            design.push(points);
        }
    }
    let columns = input_columns(spec);
    let table = srrc_table(&columns, &base_landed, seed, bootstrap)?;
    let names: Vec<&str> = groups.iter().map(|g| g.name.as_str()).collect();
    let column = |k: usize| -> [Vec<f64>; 3] {
        output_values(&design.iter().map(|r| r[k]).collect::<Vec<_>>())
    };
    let (f_a, f_b) = (column(0), column(1));
    let f_ab: Vec<[Vec<f64>; 3]> = (0..groups.len()).map(|i| column(i + 2)).collect();
    let mut outputs = Vec::new();
    for (o, ((srrc, std_m), output)) in table.into_iter().zip(OUTPUTS).enumerate() {
        let ab: Vec<Vec<f64>> = f_ab.iter().map(|c| c[o].clone()).collect();
        let s = sobol(output, &names, &f_a[o], &f_b[o], &ab, seed, bootstrap)?;
        outputs.push(OutputSensitivity {
            output,
            std_m,
            srrc,
            sobol: Some(s),
        });
    }
    let rows = base_rows;
    Ok(PickFreezeRun {
        sensitivity: Sensitivity {
            method: Method::Sobol,
            seed,
            base_rows: rows,
            runs_flown: jobs.len() as u64,
            groups,
            bootstrap,
            confidence: super::intervals::CONFIDENCE,
            dropped: rows as usize - design.len(),
            outputs,
        },
        base,
    })
}
