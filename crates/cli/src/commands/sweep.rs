//! `titan-sim sweep`: a Monte Carlo campaign at every point of a grid of scenario values,
//! and `merge` of sweep slices (`--points-range`).

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use titan_sim::campaign::output::{CampaignInfo, read_runs_csv, run_columns, run_fields};
use titan_sim::campaign::sweep::{PointRun, Sweep, SweepParam, describe};
use titan_sim::campaign::sweep_table::{
    SweepInfo, point_dir, read_sweep_info, sweep_columns, sweep_fields, write_sweep_csv,
    write_sweep_plot,
};
use titan_sim::campaign::{Outcome, output::write_text};
use titan_sim::scenario::path::Knowledge;
use titan_sim::scenario::screening::screening;

use super::mc::{prepare_out_dir, progress_bar, write_outputs};
use crate::cli::SweepArgs;
use crate::input::{BadInput, load_scenario};

/// `titan-sim sweep`.
pub fn run(args: &SweepArgs) -> Result<()> {
    let mut scenario = load_scenario(args.file.as_deref())?;
    if args.screen {
        scenario = screening(&scenario).map_err(|e| BadInput(format!("--screen: {e}")))?;
    }
    let params = args
        .params
        .iter()
        .map(|s| SweepParam::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| BadInput(e.to_string()))?;
    let sweep = Sweep::new(
        &scenario,
        params,
        args.runs,
        args.seed,
        args.baseline,
        args.threads,
        args.points_range.clone(),
    )
    .map_err(|e| BadInput(e.to_string()))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("titan-sweep-{}", args.seed).into());
    prepare_out_dir(&out)?;
    let points = sweep.points().len() as u64;
    let bar = progress_bar(points * args.runs, args.quiet);
    let mut written = 0usize;
    let flown = sweep.run(&|| bar.inc(1), |p| {
        written += 1;
        bar.set_message(format!("point {written}/{points}"));
        write_point(&out, p, args.baseline)
    })?;
    bar.finish_and_clear();
    let info = SweepInfo {
        screen: args.screen,
        ..SweepInfo::of(&sweep, &scenario.file.name)
    };
    let paths: Vec<String> = sweep.params().iter().map(|p| p.path.clone()).collect();
    let columns = sweep_columns(&paths);
    let rows: Vec<Vec<String>> = flown.iter().map(sweep_fields).collect();
    write_sweep_files(&out, &info, &columns, &rows)?;
    print_table(&info, &columns, &rows, &out, &flown)?;
    Ok(())
}

/// Writes point `p`'s campaign folder (an `mc` folder: rerun and merge work on it).
fn write_point(out: &Path, p: &PointRun, baseline: bool) -> Result<()> {
    let dir = point_dir(out, p.point.index);
    std::fs::create_dir_all(&dir)?;
    let rows = &p.campaign.rows;
    let outcomes: Vec<Outcome> = rows.iter().map(Outcome::from).collect();
    let info = CampaignInfo {
        scenario: p.point.scenario.file.name.clone(),
        seed: p.point.seed,
        run_start: 0,
        run_end: rows.len() as u64,
        baseline,
        sampling: Default::default(),
        runs: None,
        until: None,
        version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    write_outputs(
        &dir,
        &p.point.scenario,
        &info,
        &run_columns(&p.point.scenario, baseline),
        rows.iter().map(|r| run_fields(r, baseline)),
        &outcomes,
        &p.campaign.summary,
    )
}

/// Writes `sweep.json`, `sweep.csv` and `sweep.svg` of a sweep folder.
fn write_sweep_files(
    out: &Path,
    info: &SweepInfo,
    columns: &[String],
    rows: &[Vec<String>],
) -> Result<()> {
    write_text(
        &out.join("sweep.json"),
        &(serde_json::to_string_pretty(info)? + "\n"),
    )?;
    write_sweep_csv(&out.join("sweep.csv"), columns, rows.iter().cloned())?;
    write_sweep_plot(&out.join("sweep.svg"), info, columns, rows)?;
    Ok(())
}

fn print_table(
    info: &SweepInfo,
    columns: &[String],
    rows: &[Vec<String>],
    out: &Path,
    flown: &[PointRun],
) -> std::io::Result<()> {
    let mut o = std::io::stdout().lock();
    writeln!(
        o,
        "{}: {} of {} grid points, {} runs each (seed {}){}",
        info.scenario,
        rows.len(),
        info.total_points,
        info.runs,
        info.seed,
        if info.screen {
            ", screened: point mass, 1 Hz GNC"
        } else {
            ""
        }
    )?;
    for ((path, _), knowledge) in info.params.iter().zip(&info.knowledge) {
        let meaning = if knowledge == Knowledge::TruthOnly.label() {
            "the GNC keeps the nominal value"
        } else {
            "the GNC knows each point's value"
        };
        writeln!(o, "  {path}: {knowledge} ({meaning})")?;
    }
    let shown = [
        "landed",
        "unreachable_fraction",
        "cep50_m",
        "r90_m",
        "ellipse99_major_m",
        "p99_touchdown_vertical_m_s",
    ];
    let idx: Vec<usize> = shown
        .iter()
        .filter_map(|n| columns.iter().position(|c| c == n))
        .collect();
    let params: Vec<SweepParam> = info
        .params
        .iter()
        .map(|(path, values)| SweepParam {
            path: path.clone(),
            values: values.clone(),
        })
        .collect();
    write!(o, "  {:>5}", "point")?;
    for &i in &idx {
        write!(o, " {:>14}", short(&columns[i]))?;
    }
    writeln!(o, "  values")?;
    for (row, p) in rows.iter().zip(flown) {
        write!(o, "  {:>5}", row[0])?;
        for &i in &idx {
            let v = row[i].parse::<f64>().ok();
            match v {
                Some(v) if columns[i] == "unreachable_fraction" => {
                    write!(o, " {:>13.1}%", v * 100.0)?
                }
                Some(v) => write!(o, " {:>14.1}", v)?,
                None => write!(o, " {:>14}", "-")?,
            }
        }
        writeln!(o, "  {}", describe(&params, &p.point.values))?;
    }
    writeln!(
        o,
        "  outputs         {}/{{sweep.csv, sweep.svg, sweep.json, points/pNNNN/}}",
        out.display()
    )?;
    Ok(())
}

fn short(column: &str) -> &str {
    match column {
        "unreachable_fraction" => "unreachable",
        "ellipse99_major_m" => "99% major m",
        "p99_touchdown_vertical_m_s" => "p99 vz m/s",
        other => other,
    }
}

/// `titan-sim merge` of sweep folders (those holding `sweep.json`): joins their points.
pub fn merge(dirs: &[std::path::PathBuf], out: &Path) -> Result<()> {
    let mut infos: Vec<SweepInfo> = Vec::new();
    let mut header: Option<Vec<String>> = None;
    let mut rows: Vec<Vec<String>> = Vec::new();
    for dir in dirs {
        let info = read_sweep_info(dir).map_err(|e| BadInput(e.to_string()))?;
        if let Some(first) = infos.first() {
            let same = |a: &SweepInfo, b: &SweepInfo| {
                a.scenario == b.scenario
                    && a.seed == b.seed
                    && a.runs == b.runs
                    && a.baseline == b.baseline
                    && a.screen == b.screen
                    && a.params == b.params
                    && a.total_points == b.total_points
            };
            if !same(first, &info) {
                return Err(BadInput(format!(
                    "{}: a different sweep (scenario, seed, runs, baseline, screening or grid) than {}",
                    dir.display(),
                    dirs[0].display()
                ))
                .into());
            }
        }
        let (h, r) = read_runs_csv(&dir.join("sweep.csv")).map_err(|e| BadInput(e.to_string()))?;
        if header.as_ref().is_some_and(|first| *first != h) {
            return Err(BadInput(format!(
                "{}: columns differ from {}",
                dir.join("sweep.csv").display(),
                dirs[0].display()
            ))
            .into());
        }
        header = Some(h);
        rows.extend(r);
        infos.push(info);
    }
    let header = header.ok_or_else(|| BadInput("no sweep folder given".into()))?;
    let point_of = |r: &Vec<String>| r[0].parse::<usize>().unwrap_or(usize::MAX);
    rows.sort_by_key(point_of);
    if let Some(w) = rows.windows(2).find(|w| point_of(&w[0]) == point_of(&w[1])) {
        return Err(BadInput(format!(
            "point {} appears in more than one slice",
            point_of(&w[0])
        ))
        .into());
    }
    prepare_out_dir(out)?;
    for (dir, info) in dirs.iter().zip(&infos) {
        for p in info.point_start..info.point_end {
            copy_dir(&point_dir(dir, p), &point_dir(out, p))?;
        }
    }
    let info = SweepInfo {
        point_start: infos.iter().map(|i| i.point_start).min().unwrap_or(0),
        point_end: infos.iter().map(|i| i.point_end).max().unwrap_or(0),
        ..infos[0].clone()
    };
    write_sweep_files(out, &info, &header, &rows)?;
    println!(
        "merged {} sweep slices: points {}..{} ({} rows) into {}",
        dirs.len(),
        info.point_start,
        info.point_end,
        rows.len(),
        out.display()
    );
    Ok(())
}

fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in
        std::fs::read_dir(from).map_err(|e| BadInput(format!("{}: {e}", from.display())))?
    {
        let entry = entry?;
        std::fs::copy(entry.path(), to.join(entry.file_name()))?;
    }
    Ok(())
}
