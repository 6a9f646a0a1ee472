//! `titan-sim mc`, `merge` and `rerun`: Monte Carlo campaigns and their slices.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use titan_sim::Scenario;
use titan_sim::campaign::output::{
    CampaignInfo, RunsPrefix, outcomes_from_csv, read_runs_csv, read_runs_prefix, run_columns,
    run_fields, write_runs_csv, write_summary, write_text,
};
use titan_sim::campaign::sampling::{Design, Sampling};
use titan_sim::campaign::svg::write_dispersion_svg;
use titan_sim::campaign::until::{Until, UntilReport};
use titan_sim::campaign::{
    ArgumentNames, Campaign, Outcome, StreamError, Summary, fly_run_observed, summarize,
};

use super::mc_stream::{Failure, LISTED_FAILURES, RowStream, stop_on_signals};
use super::mc_table::print_table;
use crate::cli::{McArgs, MergeArgs, RerunArgs};
use crate::commands::run::{finish_recorders, open_recorders};
use crate::input::{BadInput, Interrupted, load_scenario};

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
            "{bar:40.cyan/blue} {pos}/{len} runs  {rate}  elapsed {elapsed}  ETA {eta}  {msg}",
        )
        .map(|style| {
            style.with_key(
                "rate",
                |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let rate = format_args!("{:.1} runs/s", state.per_sec());
                    let _ = std::fmt::Write::write_fmt(w, rate);
                },
            )
        })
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

/// What an `mc` flies and where: a new campaign, or the one in a `--resume` folder.
struct Plan {
    scenario: Scenario,
    info: CampaignInfo,
    out: PathBuf,
    /// The complete rows already in runs.csv (a resume) and the bytes they span.
    prefix: RunsPrefix,
}

/// `titan-sim mc`: the runs streamed to runs.csv in run order, then the summary files.
pub fn run(args: &McArgs) -> Result<()> {
    let plan = match &args.resume {
        Some(dir) => resume_plan(dir, args)?,
        None => new_plan(args)?,
    };
    let Plan {
        scenario,
        info,
        out,
        prefix,
    } = plan;
    let baseline = info.baseline;
    let until: Option<Until> = info
        .until
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(|e: String| BadInput(format!("campaign.json: until: {e}")))?;
    let columns = run_columns(&scenario, baseline);
    let csv_path = out.join("runs.csv");
    let RunsPrefix {
        outcomes: prior,
        failures: earlier_failures,
        bytes: prefix_bytes,
    } = prefix;
    let next = info.run_start + prior.len() as u64;
    let mut failures: Vec<Failure> = earlier_failures
        .into_iter()
        .map(|(run, status, reason)| Failure {
            run,
            status,
            reason,
        })
        .collect();
    let mut stream = RowStream::open(
        &out,
        &columns,
        baseline,
        (info.run_start, info.run_end),
        (prefix_bytes, next),
    )?;
    let mut until_report: Option<UntilReport> = None;
    let (outcomes, summary) = if next == info.run_end {
        // Every run was already on disk (killed while writing the summary): summarise them.
        let mut summary = summarize(&scenario.file.name, info.seed, &prior, None);
        summary.sampling = info.sampling;
        (prior, summary)
    } else {
        let campaign = Campaign::new(
            &scenario,
            info.runs.unwrap_or(info.run_end),
            Some(next..info.run_end),
            info.seed,
            baseline,
            args.threads,
            ARGUMENT_NAMES,
        )
        .and_then(|c| c.with_sampling(info.sampling, ARGUMENT_NAMES))
        .map_err(|e| BadInput(e.to_string()))?;
        let stop = stop_on_signals();
        let bar = progress_bar(info.run_end - next, args.quiet);
        let streamed = campaign.run_streamed_until(
            prior,
            &|| bar.inc(1),
            stop,
            &mut |row| stream.write(row),
            until.as_ref(),
        );
        bar.finish_and_clear();
        let streamed = streamed.map_err(|e| match e {
            StreamError::Campaign(e) => anyhow::Error::from(BadInput(e.to_string())),
            StreamError::Sink(e) => anyhow::anyhow!("cannot write {}: {e}", csv_path.display()),
        })?;
        stream.write_progress(false)?;
        let Some(summary) = streamed.summary else {
            eprintln!(
                "stopped: runs {}..{} of {}..{} are in {}; continue with\n  titan-sim mc --resume {}",
                info.run_start,
                stream.next_run(),
                info.run_start,
                info.run_end,
                stream.path().display(),
                out.display()
            );
            return Err(Interrupted.into());
        };
        until_report = streamed.until;
        (streamed.outcomes, summary)
    };
    // An --until that ended the campaign early: the folder holds runs 0..N of it.
    let info = match until_report {
        Some(r) if r.runs < info.run_end => {
            let info = CampaignInfo {
                run_end: r.runs,
                ..info
            };
            write_text(
                &out.join("campaign.json"),
                &(serde_json::to_string_pretty(&info)? + "\n"),
            )?;
            info
        }
        _ => info,
    };
    failures.extend(stream.failures.iter().cloned());
    failures.truncate(LISTED_FAILURES);
    write_summary(&out.join("summary.json"), &summary)?;
    let title = format!(
        "{}: {} runs, seed {}",
        scenario.file.name, summary.runs, summary.seed
    );
    write_dispersion_svg(&out.join("dispersion.svg"), &title, &outcomes, &summary)?;
    stream.write_progress(true)?;
    print_table(&summary, &failures, &out)?;
    if let Some(r) = until_report {
        let why = if r.met {
            format!(
                "met at {} runs: half-width {:.2} m <= {:.2} m",
                r.runs, r.half_width_m, r.tolerance_m
            )
        } else {
            format!(
                "not met by --runs {}: half-width {:.2} m > {:.2} m",
                info.runs.unwrap_or(info.run_end),
                r.half_width_m,
                r.tolerance_m
            )
        };
        println!(
            "  until           {}: {why} (checked every {} runs); {} runs flown",
            r.until,
            titan_sim::campaign::until::CHECKPOINT_RUNS,
            info.run_end
        );
    }
    Ok(())
}

const ARGUMENT_NAMES: ArgumentNames = ArgumentNames {
    runs: "--runs",
    run_range: "--runs-range",
    threads: "--threads",
};

/// A new campaign: its arguments checked, then its folder started with the files a resume
/// needs (scenario.yaml, campaign.json), written atomically before the first run.
fn new_plan(args: &McArgs) -> Result<Plan> {
    let scenario = load_scenario(args.file.as_deref())?;
    let seed = args.seed.unwrap_or(1);
    let sampling = args.sampling.unwrap_or_default();
    if args.until.is_some() && args.runs_range.is_some() {
        return Err(BadInput(
            "--until: decides on the runs from run 0, so it cannot fly a --runs-range slice"
                .to_owned(),
        )
        .into());
    }
    let runs = args
        .runs
        .unwrap_or_else(|| args.runs_range.as_ref().map_or(1000, |r| r.end));
    let campaign = Campaign::new(
        &scenario,
        runs,
        args.runs_range.clone(),
        seed,
        args.baseline,
        args.threads,
        ARGUMENT_NAMES,
    )
    .and_then(|c| c.with_sampling(sampling, ARGUMENT_NAMES))
    .map_err(|e| BadInput(e.to_string()))?;
    let range = campaign.options().runs.clone();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("titan-mc-{seed}")));
    prepare_out_dir(&out)?;
    let info = CampaignInfo {
        scenario: scenario.file.name.clone(),
        seed,
        run_start: range.start,
        run_end: range.end,
        baseline: args.baseline,
        sampling,
        runs: (sampling != Sampling::Random || args.until.is_some()).then_some(runs),
        until: args.until.map(|u| u.to_string()),
        version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    // A finished campaign's summary must not sit beside the runs of a new one.
    for stale in ["summary.json", "dispersion.svg", "progress.json"] {
        match std::fs::remove_file(out.join(stale)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(BadInput(format!("--out {}: {e}", out.display())).into());
            }
            _ => {}
        }
    }
    write_text(&out.join("scenario.yaml"), &scenario.to_yaml())?;
    write_text(
        &out.join("campaign.json"),
        &(serde_json::to_string_pretty(&info)? + "\n"),
    )?;
    Ok(Plan {
        scenario,
        info,
        out,
        prefix: RunsPrefix {
            outcomes: Vec::new(),
            failures: Vec::new(),
            bytes: 0,
        },
    })
}

/// The campaign in `dir` to continue; every argument given must agree with it.
fn resume_plan(dir: &Path, args: &McArgs) -> Result<Plan> {
    let bad = |m: String| -> anyhow::Error {
        BadInput(format!("--resume {}: {m}", dir.display())).into()
    };
    if let Some(out) = &args.out
        && out.as_path() != dir
    {
        return Err(bad(format!(
            "writes into its own folder, not --out {}",
            out.display()
        )));
    }
    let info = read_info(dir)?;
    let yaml_path = dir.join("scenario.yaml");
    let yaml = std::fs::read_to_string(&yaml_path)
        .map_err(|e| BadInput(format!("{}: {e}", yaml_path.display())))?;
    let scenario = Scenario::from_yaml_str(&yaml, &yaml_path.display().to_string(), None)?;
    if let Some(file) = &args.file {
        let given = load_scenario(Some(file))?;
        if given.to_yaml() != yaml {
            return Err(bad(format!(
                "the campaign flies the scenario in {}, not {}",
                yaml_path.display(),
                file.display()
            )));
        }
    }
    if let Some(seed) = args.seed
        && seed != info.seed
    {
        return Err(bad(format!(
            "the campaign has seed {}, not --seed {seed}",
            info.seed
        )));
    }
    if let Some(r) = &args.runs_range
        && (r.start, r.end) != (info.run_start, info.run_end)
    {
        return Err(bad(format!(
            "the campaign flies runs {}..{}, not --runs-range {}..{}",
            info.run_start, info.run_end, r.start, r.end
        )));
    }
    if let Some(runs) = args.runs
        && match info.runs {
            Some(total) => total != runs,
            None => {
                runs < info.run_end
                    || (args.runs_range.is_none() && info.run_start == 0 && runs != info.run_end)
            }
        }
    {
        return Err(bad(format!(
            "the campaign flies runs {}..{} of {}, not --runs {runs}",
            info.run_start,
            info.run_end,
            info.runs.unwrap_or(info.run_end)
        )));
    }
    if let Some(u) = &args.until
        && info.until.as_deref() != Some(u.to_string().as_str())
    {
        return Err(bad(format!(
            "the campaign was started with {}, not --until {u}",
            info.until
                .as_ref()
                .map_or("no --until".to_owned(), |t| format!("--until {t}"))
        )));
    }
    if let Some(sampling) = args.sampling
        && sampling != info.sampling
    {
        return Err(bad(format!(
            "the campaign samples its dispersions by {}, not --sampling {}",
            info.sampling.as_str(),
            sampling.as_str()
        )));
    }
    if args.baseline && !info.baseline {
        return Err(bad("the campaign was started without --baseline".to_owned()));
    }
    if info.run_start >= info.run_end {
        return Err(bad(format!(
            "campaign.json: empty run range {}..{}",
            info.run_start, info.run_end
        )));
    }
    let columns = run_columns(&scenario, info.baseline);
    let prefix = read_runs_prefix(
        &dir.join("runs.csv"),
        &columns,
        info.run_start,
        info.run_end,
        LISTED_FAILURES,
    )
    .map_err(|e| BadInput(e.to_string()))?;
    Ok(Plan {
        scenario,
        info,
        out: dir.to_path_buf(),
        prefix,
    })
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
        // A stopped campaign's folder holds only a prefix of its slice: resume it first.
        let complete = rows.len() as u64 == info.run_end.saturating_sub(info.run_start)
            && rows
                .iter()
                .zip(info.run_start..)
                .all(|(r, k)| r.first().is_some_and(|f| *f == k.to_string()));
        if !complete {
            return Err(BadInput(format!(
                "{}: does not hold exactly runs {}..{} of its campaign.json (a stopped campaign? \
                 finish it with `titan-sim mc --resume {}`)",
                dir.join("runs.csv").display(),
                info.run_start,
                info.run_end,
                dir.display()
            ))
            .into());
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
    if let Some(other) = infos
        .iter()
        .find(|i| i.sampling != first.sampling || i.runs != first.runs)
    {
        let total = |i: &CampaignInfo| i.runs.map_or("-".to_owned(), |r| r.to_string());
        bail!(BadInput(format!(
            "slices differ: sampling {} of {} runs versus sampling {} of {} runs",
            first.sampling.as_str(),
            total(first),
            other.sampling.as_str(),
            total(other)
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
    let mut summary = summarize(&scenario.file.name, first.seed, &outcomes, None);
    summary.sampling = first.sampling;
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
    let design = Design {
        sampling: info.sampling,
        seed: info.seed,
        runs: info.runs.unwrap_or(info.run_end),
    };
    // The MCAP scene shows the vehicle of this run: the dispersed scenario it flies.
    let flown = titan_sim::campaign::draws::apply(
        &scenario,
        &titan_sim::campaign::draws::draw_design(&scenario.dispersions, &design, args.run),
    );
    let mut recorders = open_recorders(args.csv.as_deref(), &args.mcap, &flown)?;
    let row = fly_run_observed(&scenario, &design, args.run, info.baseline, &mut recorders);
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
