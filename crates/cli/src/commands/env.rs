//! `titan-sim env`: the environment models of a scenario at chosen altitudes.

use std::io::Write;

use anyhow::Result;
use titan_sim::{EnvRow, env_profile};

use crate::cli::EnvArgs;
use crate::input::{BadInput, load_scenario};

/// Prints the environment table (or JSON) for the requested altitudes.
pub fn run(args: &EnvArgs) -> Result<()> {
    if let Some(bad) = args.altitudes_m.iter().find(|a| !a.is_finite()) {
        return Err(BadInput(format!("--alt: {bad} is not a finite altitude in metres")).into());
    }
    let scenario = load_scenario(args.file.as_deref())?;
    let rows = env_profile(&scenario, &args.altitudes_m);
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &rows)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &scenario.file.name, &rows)?;
    }
    Ok(())
}

fn opt(v: Option<f64>, scale: f64, width: usize, precision: usize) -> String {
    match v {
        Some(x) => format!("{:>width$.precision$}", x * scale),
        None => format!("{:>width$}", "-"),
    }
}

fn write_table(out: &mut impl Write, name: &str, rows: &[EnvRow]) -> std::io::Result<()> {
    writeln!(out, "scenario: {name} (mean wind, no perturbations)")?;
    writeln!(
        out,
        "{:>9} {:>12} {:>8} {:>12} {:>9} {:>8} {:>8} {:>8}",
        "alt_km", "rho_kg_m3", "T_K", "p_hPa", "g_m_s2", "wN_m_s", "wE_m_s", "wD_m_s"
    )?;
    for r in rows {
        writeln!(
            out,
            "{:>9.3} {:>12.5e} {} {} {:>9.5} {:>8.2} {:>8.2} {:>8.2}",
            r.alt_m / 1000.0,
            r.density_kg_m3,
            opt(r.temperature_k, 1.0, 8, 1),
            opt(r.pressure_pa, 0.01, 12, 3),
            r.gravity_m_s2,
            r.wind_north_m_s,
            r.wind_east_m_s,
            r.wind_down_m_s,
        )?;
    }
    Ok(())
}
