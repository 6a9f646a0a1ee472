//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Simulator of guided parafoil descent and precision landing on Titan.
///
/// With no scenario FILE, commands use the embedded default scenario
/// (`scenarios/titan-default.yaml`: the paper's parafoil deployed at 40 km).
#[derive(Debug, Parser)]
#[command(name = "titan-sim", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Inspect scenario files.
    #[command(subcommand)]
    Scenario(ScenarioCommand),
    /// Print the environment (density, temperature, pressure, gravity, mean wind) at altitudes.
    Env(EnvArgs),
    /// Steady glide or turn of the vehicle at an altitude, with the modes of the linearised dynamics.
    Trim(TrimArgs),
    /// Fly one case from parafoil deployment to touchdown and summarise it.
    Run(RunArgs),
}

/// `titan-sim scenario ...`
#[derive(Debug, Subcommand)]
pub enum ScenarioCommand {
    /// Print the fully resolved scenario (every default filled in) as YAML.
    Show {
        /// Scenario file (YAML); the embedded default when omitted.
        file: Option<PathBuf>,
    },
}

/// `titan-sim env`
#[derive(Debug, Args)]
pub struct EnvArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// Altitudes above the reference sphere, m, comma-separated.
    #[arg(
        long = "alt",
        value_delimiter = ',',
        allow_negative_numbers = true,
        default_value = "0,5000,10000,20000,30000,40000,60000,80000,100000,120000,140000"
    )]
    pub altitudes_m: Vec<f64>,
    /// Print a JSON array of objects instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `titan-sim trim`
#[derive(Debug, Args)]
pub struct TrimArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// Altitude above the reference sphere, m.
    #[arg(long = "alt", default_value_t = 0.0, allow_negative_numbers = true)]
    pub alt_m: f64,
    /// Asymmetric deflection, fraction of full in [-1, 1] (positive turns right).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub delta_a: f64,
    /// Symmetric deflection (brakes), fraction of full in [0, 1].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub delta_s: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `titan-sim run`
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// Seed of the random streams (turbulence, sensor noise).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the result as JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory (one row per GNC tick) to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}
