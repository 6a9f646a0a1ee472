//! `titan-sim sensitivity`: which dispersions drive the landing point (docs/sensitivity.md).

use std::path::PathBuf;

use anyhow::Result;
use serde::Serialize;
use titan_sim::campaign::draws::input_columns;
use titan_sim::campaign::output::write_text;
use titan_sim::campaign::pick_freeze::{
    Sensitivity, input_groups, pick_freeze, runs_per_row, srrc_of_rows,
};
use titan_sim::campaign::svg::write_tornado_svg;
use titan_sim::campaign::{ArgumentNames, Campaign, Summary, summarize};

use super::mc::{prepare_out_dir, progress_bar};
use super::sensitivity_table::{markdown, print_table};
use crate::cli::{SensitivityArgs, SensitivityMethod};
use crate::input::{BadInput, load_scenario};

/// summary.json: the campaign summary of the runs regressed (a Sobol design's base runs),
/// with the indices under `sensitivity`.
#[derive(Serialize)]
struct SummaryWithSensitivity<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    sensitivity: &'a Sensitivity,
}

/// `titan-sim sensitivity`.
pub fn run(args: &SensitivityArgs) -> Result<()> {
    let scenario = load_scenario(args.file.as_deref())?;
    let spec = &scenario.dispersions;
    let columns = input_columns(spec);
    if columns.is_empty() {
        return Err(BadInput(format!(
            "{}: no dispersions to rank (the scenario's `dispersions` section is empty)",
            scenario.file.name
        ))
        .into());
    }
    if args.bootstrap < 100 {
        return Err(BadInput(format!(
            "--bootstrap {}: at least 100 resamples are needed for a 95% interval",
            args.bootstrap
        ))
        .into());
    }
    if args.threads == Some(0) {
        return Err(BadInput("--threads: must be at least 1".to_owned()).into());
    }
    let runs = args.runs.unwrap_or(match args.method {
        SensitivityMethod::Srrc => 400,
        SensitivityMethod::Sobol => 64,
    });
    let needed = match args.method {
        // The regression's k coefficients, its intercept, and one degree of freedom left.
        SensitivityMethod::Srrc => columns.len() as u64 + 3,
        // The 2N base runs carry the same regression.
        SensitivityMethod::Sobol => (columns.len() as u64 + 3).div_ceil(2).max(3),
    };
    if runs < needed {
        return Err(BadInput(format!(
            "--runs {runs}: {} of {} inputs needs at least {needed}",
            match args.method {
                SensitivityMethod::Srrc => "the rank regression",
                SensitivityMethod::Sobol => "the design",
            },
            columns.len()
        ))
        .into());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("titan-sensitivity-{}", args.seed)));
    prepare_out_dir(&out)?;
    for stale in ["summary.json", "tornado.svg", "sensitivity.md"] {
        match std::fs::remove_file(out.join(stale)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(BadInput(format!("--out {}: {e}", out.display())).into());
            }
            _ => {}
        }
    }
    let bad = |e: titan_sim::campaign::sensitivity::SensitivityError| BadInput(e.to_string());
    let (summary, sensitivity) = match args.method {
        SensitivityMethod::Srrc => {
            let campaign = Campaign::new(
                &scenario,
                runs,
                None,
                args.seed,
                false,
                args.threads,
                ARGUMENT_NAMES,
            )
            .map_err(|e| BadInput(e.to_string()))?;
            let bar = progress_bar(runs, args.quiet);
            let flown = campaign.run(&|| bar.inc(1));
            bar.finish_and_clear();
            let flown = flown.map_err(|e| BadInput(e.to_string()))?;
            let s = srrc_of_rows(spec, &flown.rows, args.seed, args.bootstrap).map_err(bad)?;
            (flown.summary, s)
        }
        SensitivityMethod::Sobol => {
            let total = runs * runs_per_row(spec);
            if !args.quiet {
                eprintln!(
                    "pick-freeze design: {} input groups, ({} + 2) x {runs} = {total} runs",
                    input_groups(spec).len(),
                    input_groups(spec).len()
                );
            }
            let bar = progress_bar(total, args.quiet);
            let flown = pick_freeze(
                &scenario,
                args.seed,
                runs,
                args.bootstrap,
                args.threads,
                &|| bar.inc(1),
            );
            bar.finish_and_clear();
            let flown = flown.map_err(bad)?;
            let summary = summarize(&scenario.file.name, args.seed, &flown.base, None);
            (summary, flown.sensitivity)
        }
    };
    let text = serde_json::to_string_pretty(&SummaryWithSensitivity {
        summary: &summary,
        sensitivity: &sensitivity,
    })?;
    write_text(&out.join("summary.json"), &(text + "\n"))?;
    let title = format!(
        "{}: which dispersion drives the landing point",
        scenario.file.name
    );
    write_tornado_svg(&out.join("tornado.svg"), &title, &sensitivity)?;
    write_text(
        &out.join("sensitivity.md"),
        &markdown(&scenario.file.name, &sensitivity),
    )?;
    print_table(&scenario.file.name, &sensitivity, &out)?;
    Ok(())
}

const ARGUMENT_NAMES: ArgumentNames = ArgumentNames {
    runs: "--runs",
    run_range: "--runs-range",
    threads: "--threads",
};
