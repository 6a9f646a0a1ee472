//! `titan-sim scenario show`.

use std::io::Write;
use std::path::Path;

use anyhow::Result;

use crate::input::load_scenario;

/// Prints the resolved scenario as YAML.
pub fn show(file: Option<&Path>) -> Result<()> {
    let scenario = load_scenario(file)?;
    let mut out = std::io::stdout().lock();
    out.write_all(scenario.to_yaml().as_bytes())?;
    Ok(())
}

/// Lists the embedded scenarios with the first comment line of each.
pub fn list() -> Result<()> {
    let mut out = std::io::stdout().lock();
    for (name, yaml) in titan_sim::scenario::EMBEDDED_SCENARIOS {
        let about = yaml
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# "))
            .and_then(|l| l.split_once(": ").map(|(_, rest)| rest))
            .unwrap_or("");
        writeln!(out, "{name:<20} {about}")?;
    }
    Ok(())
}
