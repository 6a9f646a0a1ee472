//! `titan-sim mc`, `merge` and `rerun`: Monte Carlo campaigns and their slices.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use titan_sim::Scenario;
use titan_sim::campaign::output::{
    CampaignInfo, outcomes_from_csv, read_runs_csv, run_columns, run_fields, write_runs_csv,
    write_summary, write_text,
};
use titan_sim::campaign::svg::write_dispersion_svg;
use titan_sim::campaign::{
    ArgumentNames, Campaign, CampaignRun, Outcome, RunRow, Summary, fly_run_observed, summarize,
};

use crate::cli::{McArgs, MergeArgs, RerunArgs};
use crate::commands::run::{finish_recorders, open_recorders};
use crate::input::{BadInput, load_scenario};

/// Makes `dir` (and checks it is writable) before any work, so a bad `--out` fails at once.
pub(crate) fn prepare_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| BadInput(format!("--out {}: {e}", dir.display())))?;
    let probe = dir.join(".titan-sim-write-test");
    std::fs::write(&probe, b"")
        .map_err(|e| BadInput(format!("--out {}: not writable: {e}", dir.display())))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

pub(crate) fn progress_bar(runs: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::with_draw_target(Some(runs), ProgressDrawTarget::hidden());
    }
    let bar = ProgressBar::new(runs);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} runs  {per_sec}  elapsed {elapsed}  ETA {eta}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// Writes every output of a campaign into `dir`.
pub(crate) fn write_outputs(
    dir: &Path,
    scenario: &Scenario,
    info: &CampaignInfo,
    columns: &[String],
    fields: impl Iterator<Item = Vec<String>>,
    outcomes: &[Outcome],
    summary: &Summary,
) -> Result<()> {
    write_text(&dir.join("scenario.yaml"), &scenario.to_yaml())?;
    write_text(
        &dir.join("campaign.json"),
        &(serde_json::to_string_pretty(info)? + "\n"),
    )?;
    write_runs_csv(&dir.join("runs.csv"), columns, fields)?;
    write_summary(&dir.join("summary.json"), summary)?;
    let title = format!(
        "{}: {} runs, seed {}",
        scenario.file.name, summary.runs, summary.seed
    );
    write_dispersion_svg(&dir.join("dispersion.svg"), &title, outcomes, summary)?;
    Ok(())
}

/// `titan-sim mc`.
pub fn run(args: &McArgs) -> Result<()> {
    let scenario = load_scenario(args.file.as_deref())?;
    let campaign = Campaign::new(
        &scenario,
        args.runs,
        args.runs_range.clone(),
        args.seed,
        args.baseline,
        args.threads,
        ArgumentNames {
            runs: "--runs",
            run_range: "--runs-range",
            threads: "--threads",
        },
    )
    .map_err(|e| BadInput(e.to_string()))?;
    let range = campaign.options().runs.clone();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("titan-mc-{}", args.seed)));
    prepare_out_dir(&out)?;
    let bar = progress_bar(range.end - range.start, args.quiet);
    let CampaignRun { rows, summary } = campaign
        .run(&|| bar.inc(1))
        .map_err(|e| BadInput(e.to_string()))?;
    bar.finish_and_clear();
    let outcomes: Vec<Outcome> = rows.iter().map(Outcome::from).collect();
    let info = CampaignInfo {
        scenario: scenario.file.name.clone(),
        seed: args.seed,
        run_start: range.start,
        run_end: range.end,
        baseline: args.baseline,
        version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    write_outputs(
        &out,
        &scenario,
        &info,
        &run_columns(&scenario, args.baseline),
        rows.iter().map(|r| run_fields(r, args.baseline)),
        &outcomes,
        &summary,
    )?;
    print_table(&summary, &rows, &out)?;
    Ok(())
}

fn print_table(summary: &Summary, rows: &[RunRow], out: &Path) -> std::io::Result<()> {
    let mut o = std::io::stdout().lock();
    let c = &summary.status_counts;
    writeln!(
        o,
        "{}: {} runs (seed {}, runs {}..{})",
        summary.scenario, summary.runs, summary.seed, summary.run_start, summary.run_end
    )?;
    writeln!(
        o,
        "  status          landed {}, unreachable {}, diverged {}, timeout {}, error {}",
        c.landed, c.unreachable, c.diverged, c.timeout, c.error
    )?;
    if let Some(l) = &summary.landing {
        writeln!(
            o,
            "  mean landing    {:.1} m N, {:.1} m E",
            l.mean_north_m, l.mean_east_m
        )?;
        writeln!(
            o,
            "  CEP50           {:.1} m about the target, {:.1} m about the mean",
            l.cep50_target_m, l.cep50_mean_m
        )?;
        writeln!(
            o,
            "  R90 / R95 / R99 {:.1} / {:.1} / {:.1} m",
            l.r90_m, l.r95_m, l.r99_m
        )?;
        writeln!(
            o,
            "  p95 / p99 miss  {:.1} / {:.1} m; within 100 m {:.1}%, within 1 km {:.1}% of landings",
            l.r95_m,
            l.r99_m,
            l.within_100m_fraction * 100.0,
            l.within_1km_fraction * 100.0
        )?;
        for e in &l.ellipses {
            writeln!(
                o,
                "  {:>3.0}% ellipse     {:.1} x {:.1} m (semi-axes), major axis at {:.1} deg from north, holds {:.1}% of runs",
                e.probability * 100.0,
                e.semi_major_m,
                e.semi_minor_m,
                e.azimuth_deg,
                e.fraction_inside * 100.0
            )?;
        }
    }
    writeln!(
        o,
        "  unreachable     {:.1}% of all runs touched down with the GNC judging the target out of reach",
        summary.unreachable_fraction * 100.0
    )?;
    if let Some(r) = &summary.landing_reachable {
        writeln!(
            o,
            "  reachable       {} landings: CEP50 {:.1} m, R90 {:.1} m, p99 {:.1} m",
            r.count, r.cep50_target_m, r.r90_m, r.r99_m
        )?;
    }
    if let Some(b) = &summary.baseline {
        writeln!(
            o,
            "  unguided        CEP50 {:.1} km about the target, p95 / p99 {:.1} / {:.1} km, 99% ellipse {:.1} x {:.1} km",
            b.unguided.cep50_target_m / 1000.0,
            b.p95_miss_m / 1000.0,
            b.p99_miss_m / 1000.0,
            b.unguided.ellipses[3].semi_major_m / 1000.0,
            b.unguided.ellipses[3].semi_minor_m / 1000.0
        )?;
        writeln!(
            o,
            "  delivery error  reduced by {:.1} km (median miss, unguided minus guided)",
            b.delivery_error_reduction_m / 1000.0
        )?;
    }
    if let Some(t) = &summary.timing {
        writeln!(
            o,
            "  timing          {:.1} s wall on {} thread{}, {:.1} ms CPU per run (p95 {:.1} ms), parallel efficiency {:.0}%{}",
            t.wall_s,
            t.threads,
            if t.threads == 1 { "" } else { "s" },
            t.cpu_per_run_mean_s * 1e3,
            t.cpu_per_run_p95_s * 1e3,
            t.parallel_efficiency * 100.0,
            match t.steal_fraction {
                // Below half a percent the host's share is noise, not worth a word.
                Some(s) if s >= 0.005 => format!(", host stole {:.0}% of the CPU time", s * 100.0),
                _ => String::new(),
            }
        )?;
    }
    let failed: Vec<&RunRow> = rows
        .iter()
        .filter(|r| r.result.reason.is_some())
        .take(5)
        .collect();
    for r in failed {
        writeln!(
            o,
            "  run {} {}: {}",
            r.run,
            r.result.status.as_str(),
            r.result.reason.as_deref().unwrap_or("")
        )?;
    }
    writeln!(
        o,
        "  outputs         {}/{{runs.csv, summary.json, dispersion.svg, scenario.yaml, campaign.json}}",
        out.display()
    )?;
    Ok(())
}

fn read_info(dir: &Path) -> Result<CampaignInfo> {
    let path = dir.join("campaign.json");
    let text =
        std::fs::read_to_string(&path).map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| BadInput(format!("{}: {e}", path.display())).into())
}

/// `titan-sim merge`.
pub fn merge(args: &MergeArgs) -> Result<()> {
    let mut infos = Vec::new();
    let mut header: Option<Vec<String>> = None;
    let mut all_rows: Vec<Vec<String>> = Vec::new();
    let mut scenario_text: Option<String> = None;
    for dir in &args.dirs {
        let info = read_info(dir)?;
        let yaml_path = dir.join("scenario.yaml");
        let yaml = std::fs::read_to_string(&yaml_path)
            .map_err(|e| BadInput(format!("{}: {e}", yaml_path.display())))?;
        match &scenario_text {
            None => scenario_text = Some(yaml),
            Some(first) if *first != yaml => {
                return Err(BadInput(format!(
                    "{}: a different scenario than {}",
                    yaml_path.display(),
                    args.dirs[0].display()
                ))
                .into());
            }
            Some(_) => {}
        }
        let (h, rows) =
            read_runs_csv(&dir.join("runs.csv")).map_err(|e| BadInput(e.to_string()))?;
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => {
                return Err(BadInput(format!(
                    "{}: columns differ from {}",
                    dir.join("runs.csv").display(),
                    args.dirs[0].display()
                ))
                .into());
            }
            Some(_) => {}
        }
        all_rows.extend(rows);
        infos.push(info);
    }
    let first = &infos[0];
    if let Some(other) = infos
        .iter()
        .find(|i| i.seed != first.seed || i.baseline != first.baseline)
    {
        bail!(BadInput(format!(
            "slices differ: seed {} / baseline {} versus seed {} / baseline {}",
            first.seed, first.baseline, other.seed, other.baseline
        )));
    }
    let header = header.context("no campaign folder given")?;
    let run_of = |r: &Vec<String>| r[0].parse::<u64>().unwrap_or(u64::MAX);
    all_rows.sort_by_key(run_of);
    if let Some(w) = all_rows.windows(2).find(|w| run_of(&w[0]) == run_of(&w[1])) {
        bail!(BadInput(format!(
            "run {} appears in more than one slice",
            run_of(&w[0])
        )));
    }
    let scenario_yaml = scenario_text.context("no scenario")?;
    let scenario = Scenario::from_yaml_str(&scenario_yaml, "scenario.yaml", None)?;
    let csv_path = args.dirs[0].join("runs.csv");
    let outcomes =
        outcomes_from_csv(&csv_path, &header, &all_rows).map_err(|e| BadInput(e.to_string()))?;
    let summary = summarize(&scenario.file.name, first.seed, &outcomes, None);
    let info = CampaignInfo {
        run_start: infos.iter().map(|i| i.run_start).min().unwrap_or(0),
        run_end: infos.iter().map(|i| i.run_end).max().unwrap_or(0),
        ..first.clone()
    };
    prepare_out_dir(&args.out)?;
    write_outputs(
        &args.out,
        &scenario,
        &info,
        &header,
        all_rows.into_iter(),
        &outcomes,
        &summary,
    )?;
    println!(
        "merged {} slices: runs {}..{} ({} rows) into {}",
        args.dirs.len(),
        info.run_start,
        info.run_end,
        summary.runs,
        args.out.display()
    );
    Ok(())
}

/// `titan-sim rerun`.
pub fn rerun(args: &RerunArgs) -> Result<()> {
    let info = read_info(&args.dir)?;
    let scenario = Scenario::from_path(&args.dir.join("scenario.yaml"))?;
    if !(info.run_start..info.run_end).contains(&args.run) {
        return Err(BadInput(format!(
            "--run {}: the campaign in {} holds runs {}..{}",
            args.run,
            args.dir.display(),
            info.run_start,
            info.run_end
        ))
        .into());
    }
    // The MCAP scene shows the vehicle of this run: the dispersed scenario it flies.
    let flown = titan_sim::campaign::draws::apply(
        &scenario,
        &titan_sim::campaign::draws::draw_inputs(&scenario.dispersions, info.seed, args.run),
    );
    let mut recorders = open_recorders(args.csv.as_deref(), &args.mcap, &flown)?;
    let row = fly_run_observed(
        &scenario,
        info.seed,
        args.run,
        info.baseline,
        &mut recorders,
    );
    finish_recorders(recorders)?;
    let fields = run_fields(&row, info.baseline);
    let (header, rows) =
        read_runs_csv(&args.dir.join("runs.csv")).map_err(|e| BadInput(e.to_string()))?;
    let recorded = rows.iter().find(|r| r[0] == args.run.to_string());
    let mut o = std::io::stdout().lock();
    for (name, value) in header.iter().zip(&fields) {
        writeln!(o, "{name:>26}  {value}")?;
    }
    match recorded {
        Some(r) if *r == fields => {
            writeln!(
                o,
                "identical to run {} of {}/runs.csv",
                args.run,
                args.dir.display()
            )?;
            Ok(())
        }
        Some(_) => bail!(
            "run {} differs from {}/runs.csv: the campaign was written by another version or the files were edited",
            args.run,
            args.dir.display()
        ),
        None => {
            writeln!(
                o,
                "(run {} is not in {}/runs.csv)",
                args.run,
                args.dir.display()
            )?;
            Ok(())
        }
    }
}
