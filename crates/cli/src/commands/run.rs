//! `titan-sim run`: one descent, summarised.

use std::io::Write;

use std::path::Path;

use anyhow::Result;
use titan_sim::record::{CsvTrajectory, McapRecorder, NavErrorPlot};
use titan_sim::{RunResult, RunStatus, Scenario, fly};

use crate::cli::{McapArgs, RunArgs};
use crate::input::{BadInput, load_scenario};

/// The recorders a run asked for, both opened before the flight so that an unwritable path
/// or a bad rate fails before any work (exit code 2), and both observing the same run.
pub(crate) type Recorders = (Option<CsvTrajectory>, Option<McapRecorder>);

/// Opens the `--csv` and `--mcap` recorders; `scenario` is the one that will be flown.
pub(crate) fn open_recorders(
    csv: Option<&Path>,
    mcap: &McapArgs,
    scenario: &Scenario,
) -> Result<Recorders> {
    let csv = csv
        .map(CsvTrajectory::create)
        .transpose()
        .map_err(|e| BadInput(e.to_string()))?;
    let mcap = match &mcap.path {
        Some(path) => {
            if !(mcap.rate_hz.is_finite() && mcap.rate_hz > 0.0) {
                return Err(BadInput(format!(
                    "--mcap-rate-hz: must be a positive number of Hz, got {}",
                    mcap.rate_hz
                ))
                .into());
            }
            Some(
                McapRecorder::create(path, scenario, mcap.rate_hz)
                    .map_err(|e| BadInput(e.to_string()))?,
            )
        }
        None => None,
    };
    Ok((csv, mcap))
}

/// Completes the recorders' files (renamed into place only now).
pub(crate) fn finish_recorders((csv, mcap): Recorders) -> Result<()> {
    if let Some(csv) = csv {
        csv.finish()?;
    }
    if let Some(mcap) = mcap {
        mcap.finish()?;
    }
    Ok(())
}

/// Flies the case and prints the summary (or JSON); exit code 0 whatever the run's status.
pub fn run(args: &RunArgs) -> Result<()> {
    let scenario = load_scenario(args.file.as_deref())?;
    let recorders = open_recorders(args.csv.as_deref(), &args.mcap, &scenario)?;
    let plot = match &args.nav_plot {
        Some(path) => {
            // Fails before the flight on a folder it cannot write to (exit code 2).
            drop(titan_sim::record::AtomicFile::create(path).map_err(|e| BadInput(e.to_string()))?);
            Some(NavErrorPlot::new())
        }
        None => None,
    };
    let mut observers = (recorders, plot);
    let result = fly(&scenario, args.seed, 0, &mut observers)?;
    let (recorders, plot) = observers;
    if let (Some(plot), Some(path)) = (plot, &args.nav_plot) {
        let title = format!(
            "{}, seed {}: navigation error against the filter's 3 sigma",
            scenario.file.name, args.seed
        );
        plot.write(path, &title)?;
    }
    finish_recorders(recorders)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &result)?;
        writeln!(out)?;
    } else {
        write_summary(&mut out, &scenario.file.name, args.seed, &result)?;
    }
    Ok(())
}

fn write_summary(
    out: &mut impl Write,
    name: &str,
    seed: u64,
    r: &RunResult,
) -> std::io::Result<()> {
    writeln!(out, "{name}, seed {seed}: {}", r.status.as_str())?;
    if let Some(reason) = &r.reason {
        writeln!(out, "  reason             {reason}")?;
    }
    writeln!(
        out,
        "  deployment         {:.0} m N, {:.0} m E, {:.0} m altitude",
        r.deploy_north_m, r.deploy_east_m, r.deploy_altitude_m
    )?;
    // Only a run that touched down has a landing point and touchdown speeds to report.
    if matches!(r.status, RunStatus::Landed | RunStatus::Unreachable) {
        writeln!(
            out,
            "  landing point      {:.1} m N, {:.1} m E of the target",
            r.landing_north_m, r.landing_east_m
        )?;
        writeln!(out, "  miss distance      {:.1} m", r.miss_m)?;
        writeln!(out, "  flight time        {:.1} s", r.flight_time_s)?;
        writeln!(
            out,
            "  touchdown speed    {:.2} m/s vertical, {:.2} m/s horizontal",
            r.touchdown_vertical_m_s, r.touchdown_horizontal_m_s
        )?;
    } else {
        writeln!(
            out,
            // To the reason's precision, so that both give the same time.
            "  no touchdown       the run ended {} after {:.2} s of flight",
            r.status.as_str(),
            r.flight_time_s
        )?;
    }
    writeln!(
        out,
        "  control usage      mean |delta_a| {:.3}, travel {:.1}, saturated {:.1}% of the time",
        r.mean_abs_delta_a,
        r.delta_a_travel,
        100.0 * r.delta_a_saturated_fraction
    )?;
    writeln!(
        out,
        "  final estimates    wind error {:.2} m/s, density error {:+.2}%, navigation error {:.1} m \
         ({} TRN fixes taken, {} rejected)",
        r.final_wind_error_m_s,
        100.0 * r.final_density_error,
        r.final_nav_error_m,
        r.nav_fixes_used,
        r.nav_fixes_rejected
    )?;
    let replans = r
        .events
        .iter()
        .filter(|e| e.kind == titan_sim::EventKind::Replan)
        .count();
    writeln!(out, "  timeline           ({replans} replans not listed)")?;
    for e in r
        .events
        .iter()
        .filter(|e| e.kind != titan_sim::EventKind::Replan)
    {
        writeln!(out, "    {:>9.1} s  {:<12} {}", e.time_s, e.kind, e.detail)?;
    }
    Ok(())
}
