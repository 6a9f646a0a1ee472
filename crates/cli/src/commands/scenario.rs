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
