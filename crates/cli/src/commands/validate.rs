//! `titan-sim validate huygens`: the Huygens descent replayed and compared with the probe.

use std::io::Write;
use std::path::Path;

use anyhow::{Result, bail};
use titan_sim::validation::huygens::{
    DRIFT_TOLERANCE_M, ReplayConfig, ReplayResult, TIME_TOLERANCE_FRACTION, ValidateError,
    WindInput, embedded_huygens, load_huygens, replay_huygens,
};

use crate::cli::{HuygensArgs, ValidateArgs, ValidateCase};
use crate::input::BadInput;

/// Runs a validation case.
pub fn run(args: &ValidateArgs) -> Result<()> {
    match &args.case {
        ValidateCase::Huygens(a) => huygens(a),
    }
}

/// Data errors are the user's (exit 2); a replay that cannot finish is internal (exit 1).
fn classify(e: ValidateError) -> anyhow::Error {
    if e.is_input() {
        BadInput(e.to_string()).into()
    } else {
        e.into()
    }
}

fn huygens(args: &HuygensArgs) -> Result<()> {
    if !(args.step.is_finite() && args.step > 0.0 && args.step <= 10.0) {
        return Err(BadInput(format!(
            "--step must be a time step in (0, 10] s, got {}",
            args.step
        ))
        .into());
    }
    // The tables built into the binary unless `--data` names another copy.
    let data = match args.data.as_deref() {
        Some(dir) => load_huygens(dir),
        None => embedded_huygens(),
    }
    .map_err(classify)?;
    let config = ReplayConfig {
        step_s: args.step,
        wind: if args.raw_wind {
            WindInput::AsMeasured
        } else {
            WindInput::ProbeLagCorrected
        },
        ..ReplayConfig::default()
    };
    let r = replay_huygens(&data, &config).map_err(classify)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &r)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &data.dir, data.hasi.len(), data.wind.len(), &r)?;
    }
    out.flush()?;
    if !r.passed {
        bail!(
            "Huygens validation FAILED: descent time {:+.2}% (tolerance {:.0}%), drift {:+.2} km \
             (tolerance {:.0} km)",
            100.0 * r.time_error_fraction,
            100.0 * TIME_TOLERANCE_FRACTION,
            r.drift_error_m / 1000.0,
            DRIFT_TOLERANCE_M / 1000.0
        );
    }
    Ok(())
}

fn pass(ok: bool) -> &'static str {
    if ok { "PASS" } else { "FAIL" }
}

fn wind_name(w: WindInput) -> &'static str {
    match w {
        WindInput::ProbeLagCorrected => "DWE profile corrected for the probe's parachute lag",
        WindInput::AsMeasured => "DWE profile used directly as the wind",
    }
}

/// One table row: label, simulated, measured (published), data-file value.
fn row(
    out: &mut impl Write,
    label: &str,
    sim: f64,
    measured: Option<f64>,
    data: Option<f64>,
    decimals: usize,
) -> std::io::Result<()> {
    let cell = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.decimals$}"));
    let diff = measured.map_or_else(|| "-".to_owned(), |m| format!("{:+.decimals$}", sim - m));
    writeln!(
        out,
        "  {label:<38} {:>10} {:>10} {:>10} {:>10}",
        cell(Some(sim)),
        cell(measured),
        diff,
        cell(data)
    )
}

fn write_table(
    out: &mut impl Write,
    dir: &Path,
    hasi_rows: usize,
    wind_rows: usize,
    r: &ReplayResult,
) -> std::io::Result<()> {
    let c = &r.config;
    let km = |m: f64| m / 1000.0;
    writeln!(
        out,
        "Huygens parachute descent replay (data: {})",
        dir.display()
    )?;
    writeln!(
        out,
        "  atmosphere  HASI descent profile, {hasi_rows} rows from {:.1} km; inverse-square gravity",
        km(r.start_altitude_m)
    )?;
    writeln!(
        out,
        "  wind        {} ({wind_rows} rows from {:.1} km)",
        wind_name(c.wind),
        km(r.wind_top_altitude_m)
    )?;
    writeln!(
        out,
        "  start       T0 + {:.1} s at {:.3} km (first HASI row), {:.2} m/s down, moving with the wind",
        r.start_time_s,
        km(r.start_altitude_m),
        r.start_speed_m_s
    )?;
    writeln!(
        out,
        "  canopies    main {} kg/m^2 until T0 + {:.0} s ({:.2} km), stabilizer {} kg/m^2 to the ground",
        c.main_mass_per_drag_area_kg_m2,
        c.switch_time_s,
        km(r.switch_altitude_m),
        c.stabilizer_mass_per_drag_area_kg_m2
    )?;
    writeln!(
        out,
        "  step        RK4 {} s; at {} s the time changes by {:+.1e} s and the drift by {:+.1e} m",
        c.step_s,
        r.step_check.half_step_s,
        r.step_check.descent_time_change_s,
        r.step_check.drift_change_m
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "  {:<38} {:>10} {:>10} {:>10} {:>10}",
        "quantity", "simulated", "measured", "sim-meas", "data files"
    )?;
    row(
        out,
        "descent time T0 -> impact [s]",
        r.descent_time_s,
        Some(r.measured_descent_time_s),
        None,
        1,
    )?;
    row(
        out,
        "drift east 144 km -> impact [km]",
        km(r.drift_m),
        Some(km(r.measured_drift_m)),
        Some(km(r.data_drift_m)),
        2,
    )?;
    row(
        out,
        "drift east 144 km -> 40 km [km]",
        km(r.drift_above_40km_m),
        Some(km(r.measured_drift_above_40km_m)),
        Some(km(r.data_drift_above_40km_m)),
        2,
    )?;
    row(
        out,
        "  same over the ground, to impact [km]",
        km(r.ground_drift_m),
        None,
        Some(km(r.data_ground_drift_m)),
        2,
    )?;
    for rate in &r.rates {
        row(
            out,
            &format!("descent rate at {:.0} km [m/s]", km(rate.altitude_m)),
            rate.simulated_m_s,
            Some(rate.published_m_s),
            rate.hasi_m_s,
            2,
        )?;
    }
    for rate in &r.rates {
        row(
            out,
            &format!("time at {:.0} km [s after T0]", km(rate.altitude_m)),
            rate.simulated_time_s,
            None,
            rate.hasi_time_s,
            1,
        )?;
    }
    row(
        out,
        "impact speed [m/s]",
        r.impact_vertical_speed_m_s,
        Some(r.measured_impact_speed_m_s),
        None,
        2,
    )?;
    writeln!(
        out,
        "  measured: data README and PHYSICS.md (Fulchignoni et al. 2005; Bird et al. 2005)"
    )?;
    writeln!(
        out,
        "  data files: HASI time and altitude columns, with the DWE speeds for the drifts"
    )?;
    writeln!(
        out,
        "  drift: distance flown east at altitude (how Bird et al. sum the DWE speeds); over the \
         ground: arc between the points below"
    )?;
    writeln!(out)?;
    writeln!(out, "acceptance")?;
    writeln!(
        out,
        "  descent time within {:.0}% of {} s   {:+.2}%    {}",
        100.0 * TIME_TOLERANCE_FRACTION,
        r.measured_descent_time_s,
        100.0 * r.time_error_fraction,
        pass(r.time_pass)
    )?;
    writeln!(
        out,
        "  drift within {:.0} km of {} km       {:+.2} km  {}",
        km(DRIFT_TOLERANCE_M),
        km(r.measured_drift_m),
        km(r.drift_error_m),
        pass(r.drift_pass)
    )?;
    let o = &r.other_wind;
    writeln!(
        out,
        "  for comparison, {}: time {:.1} s, drift {:.2} km ({:+.2} km), over the ground {:.2} km",
        wind_name(o.wind),
        o.descent_time_s,
        km(o.drift_m),
        km(o.drift_m - r.measured_drift_m),
        km(o.ground_drift_m)
    )?;
    writeln!(out, "RESULT: {}", pass(r.passed))
}
