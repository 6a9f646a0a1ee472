//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Simulator of guided parafoil descent and precision landing on Titan.
///
/// With no scenario FILE, commands use the embedded default scenario
/// (`scenarios/titan-default.yaml`: the paper's parafoil deployed at 40 km). FILE may also
/// name an embedded scenario: `titan-default`, `titan-full-descent`, `titan-mission` or
/// `titan-shoreline`.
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
    /// The vehicle's mass properties at chosen altitudes: apparent masses and inertias, enclosed air.
    Vehicle(VehicleArgs),
    /// Steady glide or turn of the vehicle at an altitude, with the modes of the linearised dynamics.
    Trim(TrimArgs),
    /// Fly one case from parafoil deployment to touchdown and summarise it.
    Run(RunArgs),
    /// Monte Carlo campaign: landing dispersion of many dispersed descents, in parallel.
    Mc(McArgs),
    /// Trade study: a Monte Carlo campaign at every point of a grid of scenario values.
    Sweep(SweepArgs),
    /// Which dispersions drive the landing point: rank regression or Sobol indices.
    Sensitivity(SensitivityArgs),
    /// Combine campaign slices (`mc --runs-range`) or sweep slices (`sweep --points-range`).
    Merge(MergeArgs),
    /// Replay one run of a campaign bit-identically.
    Rerun(RerunArgs),
    /// List the channels of an MCAP recording (`run --mcap`): schemas, message counts, times.
    Inspect(InspectArgs),
    /// Compare the simulator with flight data.
    Validate(ValidateArgs),
}

/// `titan-sim scenario ...`
#[derive(Debug, Subcommand)]
pub enum ScenarioCommand {
    /// List the scenarios embedded in the binary (usable by name wherever a FILE is taken).
    List,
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

/// `titan-sim vehicle`
#[derive(Debug, Args)]
pub struct VehicleArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// Altitudes above the reference sphere, m, comma-separated.
    #[arg(
        long = "alt",
        value_delimiter = ',',
        allow_negative_numbers = true,
        default_value = "0,5000,10000,20000,30000,40000,60000"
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
    /// Draw the navigation-error plot (true position error by NED axis against the filter's
    /// 3 sigma, over time) to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub nav_plot: Option<PathBuf>,
    /// MCAP recording for Foxglove.
    #[command(flatten)]
    pub mcap: McapArgs,
}

/// `--mcap` options of `run` and `rerun`.
#[derive(Debug, Args)]
pub struct McapArgs {
    /// Record the case (3-D scene, every signal, events) to this MCAP file for Foxglove.
    #[arg(long = "mcap", value_name = "FILE")]
    pub path: Option<PathBuf>,
    /// Recording rate of the MCAP file, Hz of simulation time (default: every 10 Hz GNC tick).
    #[arg(
        long = "mcap-rate-hz",
        value_name = "HZ",
        default_value_t = 10.0,
        allow_negative_numbers = true
    )]
    pub rate_hz: f64,
}

/// `titan-sim inspect`
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// MCAP file written by `run --mcap` or `rerun --mcap`.
    pub file: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// A run range `A..B` (A included, B excluded).
fn parse_range(s: &str) -> Result<std::ops::Range<u64>, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("`{s}` is not a range A..B"))?;
    let a: u64 = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}` is not a run index"))?;
    let b: u64 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}` is not a run index"))?;
    if a >= b {
        return Err(format!("the range {a}..{b} is empty"));
    }
    Ok(a..b)
}

/// `titan-sim mc`
#[derive(Debug, Args)]
pub struct McArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// Number of runs of the campaign (default 1000, or B with `--runs-range A..B`).
    #[arg(long)]
    pub runs: Option<u64>,
    /// Run only this slice A..B of the campaign (for batch jobs; combine with `merge`); B may
    /// not exceed `--runs`.
    #[arg(long, value_parser = parse_range, value_name = "A..B")]
    pub runs_range: Option<std::ops::Range<u64>>,
    /// Campaign seed (default 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output folder (default `titan-mc-<seed>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the stopped or killed campaign in this folder from the runs already in its
    /// runs.csv (scenario, seed, runs and baseline are the folder's; any given must agree).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Also fly each run as a Huygens-like unguided parachute descent, for comparison.
    #[arg(long)]
    pub baseline: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// How the dispersions are sampled (default random): `lhs` a Latin hypercube over the
    /// `--runs` of the campaign, `sobol` a scrambled Sobol sequence. Turbulence, wind
    /// profile and sensor noise stay random.
    #[arg(long, value_name = "random|lhs|sobol")]
    pub sampling: Option<titan_sim::campaign::sampling::Sampling>,
    /// Fly until the 95% interval of STAT (cep50, r90, r95, r99: of every landing, about the
    /// target) has a half-width of at most TOL (`5%` of the statistic, or `2m`), deciding
    /// every 128 runs in run order, or until `--runs` (default 1000).
    #[arg(long, value_name = "STAT:TOL")]
    pub until: Option<titan_sim::campaign::until::Until>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A point range `A..B` of a sweep grid (A included, B excluded).
fn parse_point_range(s: &str) -> Result<std::ops::Range<usize>, String> {
    let r = parse_range(s)?;
    Ok(usize::try_from(r.start).map_err(|e| e.to_string())?
        ..usize::try_from(r.end).map_err(|e| e.to_string())?)
}

/// `titan-sim sweep`
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// A swept parameter: `PATH=START:STOP:STEP` (STOP included) or `PATH=v1,v2,...`, PATH a
    /// dotted scenario path such as `mission.drogue.parafoil_deploy_altitude_m`. Repeat for a
    /// grid (the product; the first parameter varies slowest).
    #[arg(long = "param", value_name = "PATH=VALUES", required = true)]
    pub params: Vec<String>,
    /// Runs per grid point.
    #[arg(long, default_value_t = 200)]
    pub runs: u64,
    /// Sweep seed (point p flies with a campaign seed derived from it and p).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Fly only the points A..B of the grid (for batch jobs; combine with `merge`).
    #[arg(long, value_parser = parse_point_range, value_name = "A..B")]
    pub points_range: Option<std::ops::Range<usize>>,
    /// Output folder (default `titan-sweep-<seed>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also fly each run's unguided parachute descent (delivery-error reduction per point).
    #[arg(long)]
    pub baseline: bool,
    /// Screen the grid cheaply: fly every point with the point mass and a 1 Hz GNC
    /// (`vehicle.model: point_mass`, `gnc.rate_hz: 1`, 1 s steps for it and the drogue, the
    /// turbulence clock at 1 s, the planner at twice its steps), then confirm the chosen point
    /// with the 6-DOF.
    #[arg(long)]
    pub screen: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Estimator of `titan-sim sensitivity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SensitivityMethod {
    /// Standardised rank regression coefficients on the runs of a plain campaign (the runs
    /// of `mc` with the same seed).
    Srrc,
    /// Sobol first-order and total indices by a pick-freeze design of (k + 2) x N runs for
    /// k input groups (the random processes one of them), with the rank regression on its
    /// 2N base runs.
    Sobol,
}

/// `titan-sim sensitivity`
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// Scenario file (YAML); the embedded default when omitted.
    pub file: Option<PathBuf>,
    /// Estimator.
    #[arg(long, value_enum, default_value = "srrc")]
    pub method: SensitivityMethod,
    /// `srrc`: runs of the campaign (default 400). `sobol`: base rows N of the design, which
    /// flies (k + 2) x N runs (default 64).
    #[arg(long)]
    pub runs: Option<u64>,
    /// Campaign seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Bootstrap resamples behind each 95% interval (at least 100).
    #[arg(long, default_value_t = 1000)]
    pub bootstrap: usize,
    /// Output folder (default `titan-sensitivity-<seed>`): summary.json (with `sensitivity`),
    /// tornado.svg and sensitivity.md.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `titan-sim merge`
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Campaign folders written by `mc --runs-range` with the same scenario and seed, or sweep
    /// folders written by `sweep --points-range` of the same sweep.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// `titan-sim rerun`
#[derive(Debug, Args)]
pub struct RerunArgs {
    /// Campaign folder written by `mc`.
    pub dir: PathBuf,
    /// Run index to replay.
    #[arg(long)]
    pub run: u64,
    /// Write the replayed trajectory to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// MCAP recording for Foxglove.
    #[command(flatten)]
    pub mcap: McapArgs,
}

/// `titan-sim validate ...`
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Which validation case.
    #[command(subcommand)]
    pub case: ValidateCase,
}

/// The validation cases.
#[derive(Debug, Subcommand)]
pub enum ValidateCase {
    /// Replay Huygens' parachute descent (2005-01-14) through the measured HASI atmosphere and
    /// DWE winds and compare time, drift and descent rates with the probe's.
    /// Exit code 0 when it passes, 1 when it fails, 2 for bad input.
    Huygens(HuygensArgs),
}

/// `titan-sim validate huygens`
#[derive(Debug, Args)]
pub struct HuygensArgs {
    /// Folder holding HASI_L4_ATMO_PROFILE_DESCEN.TAB and ZONALWIND.TAB (PDS products) to
    /// replay instead of the copy of the repository's `data/huygens/` built into the binary.
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// RK4 step, s.
    #[arg(long, default_value_t = 0.2)]
    pub step: f64,
    /// Use the DWE profile directly as the wind, without removing the probe's parachute lag.
    #[arg(long)]
    pub raw_wind: bool,
    /// Print the result as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}
