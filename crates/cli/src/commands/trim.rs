//! `titan-sim trim`: steady flight and stability modes at an altitude.

use std::io::Write;

use anyhow::Result;
use titan_sim::{TrimReport, trim_report};

use crate::cli::TrimArgs;
use crate::input::load_scenario;

/// Prints the trim and its modes.
pub fn run(args: &TrimArgs) -> Result<()> {
    let scenario = load_scenario(args.file.as_deref())?;
    let report = trim_report(&scenario, args.alt_m, args.delta_a, args.delta_s)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &report)?;
        writeln!(out)?;
    } else {
        write_report(&mut out, &scenario.file.name, &report)?;
    }
    Ok(())
}

fn write_report(out: &mut impl Write, name: &str, r: &TrimReport) -> std::io::Result<()> {
    writeln!(
        out,
        "trim of {name} ({}) at {:.0} m (rho {:.4} kg/m^3, g {:.4} m/s^2), delta_a {:+.3}, delta_s {:.3}",
        r.model, r.alt_m, r.density_kg_m3, r.gravity_m_s2, r.delta_a, r.delta_s
    )?;
    writeln!(out, "  airspeed        {:>9.3} m/s", r.airspeed_m_s)?;
    writeln!(out, "  angle of attack {:>9.3} deg", r.alpha_deg)?;
    writeln!(
        out,
        "  pitch / roll    {:>9.3} / {:.3} deg",
        r.pitch_deg, r.roll_deg
    )?;
    if let Some([roll, pitch, yaw]) = r.relative_rotation_deg {
        writeln!(
            out,
            "  canopy re payload {roll:.3} / {pitch:.3} / {yaw:.3} deg (roll / pitch / yaw)"
        )?;
    }
    writeln!(out, "  glide angle     {:>9.3} deg", r.glide_angle_deg)?;
    writeln!(out, "  sink rate       {:>9.3} m/s", r.sink_rate_m_s)?;
    writeln!(out, "  horizontal      {:>9.3} m/s", r.horizontal_speed_m_s)?;
    writeln!(out, "  glide ratio     {:>9.3}", r.glide_ratio)?;
    writeln!(out, "  turn rate       {:>9.3} deg/s", r.turn_rate_deg_s)?;
    match r.turn_radius_m {
        Some(radius) => writeln!(out, "  turn radius     {radius:>9.1} m")?,
        None => writeln!(out, "  turn radius          (straight)")?,
    }
    writeln!(
        out,
        "  mass ratio      {:>9.3} (m / rho S^1.5)",
        r.mass_ratio
    )?;
    writeln!(out, "  trim residual   {:>9.1e}", r.residual)?;
    writeln!(out, "modes of the linearised dynamics (slowest first):")?;
    // The multibody models' mode names are longer than the rigid body's: one column fits all.
    let w = r
        .modes
        .iter()
        .map(|m| m.name.len())
        .max()
        .unwrap_or(0)
        .max(24);
    writeln!(
        out,
        "  {:<w$} {:>11} {:>11} {:>9} {:>8} {:>11}",
        "mode", "re_1/s", "im_rad/s", "period_s", "damping", "t_half_s"
    )?;
    for m in &r.modes {
        let period = m
            .period_s
            .map_or_else(|| "-".to_owned(), |p| format!("{p:.2}"));
        // A neutral root (the heading) neither halves nor doubles.
        let t_half = if m.re.abs() < 1e-9 {
            "-".to_owned()
        } else {
            format!("{:.2}", m.time_to_half_or_double_s)
        };
        writeln!(
            out,
            "  {:<w$} {:>11.4} {:>11.4} {:>9} {:>8.3} {:>11}",
            m.name, m.re, m.im, period, m.damping_ratio, t_half
        )?;
    }
    Ok(())
}
