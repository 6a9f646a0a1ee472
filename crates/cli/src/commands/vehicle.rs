//! `titan-sim vehicle`: the nominal vehicle's air-dependent mass properties at chosen altitudes.

use std::io::Write;

use anyhow::Result;
use titan_sim::{VehicleRow, vehicle_profile};

use crate::cli::VehicleArgs;
use crate::input::{BadInput, load_scenario};

/// Prints the mass-property table (or JSON) for the requested altitudes.
pub fn run(args: &VehicleArgs) -> Result<()> {
    if let Some(bad) = args.altitudes_m.iter().find(|a| !a.is_finite()) {
        return Err(BadInput(format!("--alt: {bad} is not a finite altitude in metres")).into());
    }
    let scenario = load_scenario(args.file.as_deref())?;
    let rows = vehicle_profile(&scenario, &args.altitudes_m)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &rows)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &scenario.file.name, &rows)?;
    }
    Ok(())
}

fn write_table(out: &mut impl Write, name: &str, rows: &[VehicleRow]) -> std::io::Result<()> {
    if let Some(r) = rows.first() {
        writeln!(
            out,
            "scenario: {name}, solid mass {:.3} kg; apparent masses A (chord), B (span), \
             C (normal) in kg and inertias I_A, I_B, I_C in kg m^2, canopy frame",
            r.solid_mass_kg
        )?;
    }
    writeln!(
        out,
        "{:>9} {:>11} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>8}",
        "alt_km", "rho_kg_m3", "A", "B", "C", "I_A", "I_B", "I_C", "air_kg", "m_ratio"
    )?;
    for r in rows {
        writeln!(
            out,
            "{:>9.3} {:>11.5} {:>9.4} {:>9.4} {:>9.3} {:>9.3} {:>9.4} {:>9.4} {:>10.3} {:>8.2}",
            r.alt_m / 1000.0,
            r.density_kg_m3,
            r.apparent_mass_a_kg,
            r.apparent_mass_b_kg,
            r.apparent_mass_c_kg,
            r.apparent_inertia_a_kg_m2,
            r.apparent_inertia_b_kg_m2,
            r.apparent_inertia_c_kg_m2,
            r.enclosed_air_kg,
            r.mass_ratio,
        )?;
    }
    Ok(())
}
