//! Validation against Huygens' own descent (docs/physics.md sections 4-5): readers for the public
//! PDS products in `data/huygens/` (built into the binary, [`embedded_huygens`], or read from
//! a folder, [`load_huygens`]) and a replay of the parachute descent through the measured
//! atmosphere and winds, compared with what the probe did.
//!
//! The replay flies the drag-area point mass of [`parafoil_dyn::drogue`] (main canopy
//! m/(C_D A) = 7.1 kg/m^2 until T0 + 900 s, then the stabilizer, 41.6 kg/m^2) through
//! - the HASI descent profile (`HASI_L4_ATMO_PROFILE_DESCEN.TAB`, 146.8 km to 3 m) as a
//!   [`TabulatedAtmosphere`](titan_env::TabulatedAtmosphere),
//! - the Doppler Wind Experiment zonal profile (`ZONALWIND.TAB`, 144 km to the surface) as a
//!   [`TabulatedWind`](titan_env::TabulatedWind) (north 0; the 4.6-13.1 km gap bridged linearly; held above 144 km),
//! - inverse-square gravity,
//!
//! and reports the descent time, the eastward drift and the descent rates next to the measured
//! values ([`replay_huygens`]). Physics crates read no files; this module parses the PDS tables.
//!
//! Choices, each checked against the data (see the tests and the `validate huygens` table):
//! - Start: the first HASI descent row (T0 + 60.5 s, 146.8 km), at terminal speed, moving with
//!   the wind. The probe's first minute (pilot chute at ~157 km and 325 m/s, main canopy
//!   inflation, per the HASI entry and velocity products) is a deceleration the terminal-speed
//!   model does not describe; starting from the first measured state keeps it out of the
//!   comparison and the replay inside the measured density table (the HASI top rows are noisy,
//!   so the table's exponential continuation above 146.8 km would use its 200 km cap for the
//!   scale height instead of Titan's ~40 km).
//! - Drift: the distance flown east at altitude, the integral of the eastward speed over time,
//!   because that is how the published 165.8 km is obtained (the DWE speeds summed over the
//!   descent; [`measured_profile_drift_m`] reproduces it from the files). The arc over the
//!   ground is ~5 km shorter (R / (R + z)) and is reported too.
//! - Wind: the DWE measured the probe's velocity, which trails the air by the parachute's lag
//!   (~40 s under the main canopy at 140 km). Fed to the drag model as the wind, that lag
//!   would be applied twice (+3.5 km of drift), so by default the profile is first turned
//!   back into the air's velocity with the model's own lag length and no fitted parameter
//!   ([`probe_lag_corrected_wind`]); [`WindInput::AsMeasured`] skips this.
//! - Frame: the winds are laid along the local horizontal at the probe, which is 3.7 degrees
//!   of arc from where it started by the end.

mod pds;
mod replay;
mod report;

use std::path::{Path, PathBuf};

pub use pds::{
    DriftMeasure, HasiRow, ZonalWindRow, dwe_wind, hasi_atmosphere, hasi_descent_rate_m_s,
    measured_profile_drift_m, parse_hasi_descent, parse_zonal_wind,
};
pub use replay::{huygens_environment, probe_lag_corrected_wind, replay_huygens};
pub use report::{
    Crossing, RateComparison, ReplayConfig, ReplayResult, StepCheck, WindInput, WindVariant,
};

/// File name of the HASI descent atmosphere profile in the Huygens data folder.
pub const HASI_DESCENT_FILE: &str = "HASI_L4_ATMO_PROFILE_DESCEN.TAB";
/// File name of the DWE zonal wind profile in the Huygens data folder.
pub const ZONAL_WIND_FILE: &str = "ZONALWIND.TAB";

/// Measured parachute descent time from T0 to impact, s (data README: 8869.8 s; docs/physics.md
/// section 5 rounds it to 8870 s).
pub const MEASURED_DESCENT_TIME_S: f64 = 8869.8;
/// Measured eastward drift from the first wind sample (144 km) to impact, m (Bird et al. 2005).
pub const MEASURED_DRIFT_M: f64 = 165_800.0;
/// Measured eastward drift from 144 km down to 40 km, m (docs/physics.md section 5: ~141 km).
pub const MEASURED_DRIFT_ABOVE_40KM_M: f64 = 141_000.0;
/// Altitudes (m) of the published descent rates, with the rates (m/s, down) of docs/physics.md
/// section 5.
pub const MEASURED_DESCENT_RATES: [(f64, f64); 4] = [
    (140_000.0, 50.6),
    (40_000.0, 12.6),
    (10_000.0, 5.6),
    (1_000.0, 4.7),
];
/// Measured impact speed, m/s (docs/physics.md section 5: ~4.5 m/s).
pub const MEASURED_IMPACT_SPEED_M_S: f64 = 4.5;
/// Acceptance: the simulated descent time within this fraction of [`MEASURED_DESCENT_TIME_S`].
pub const TIME_TOLERANCE_FRACTION: f64 = 0.02;
/// Acceptance: the simulated drift within this distance of [`MEASURED_DRIFT_M`], m.
pub const DRIFT_TOLERANCE_M: f64 = 3_000.0;
/// Altitude below which [`ReplayResult::drift_above_40km_m`] stops counting, m.
const DRIFT_SPLIT_ALTITUDE_M: f64 = 40_000.0;
/// Half-width, s, of the time window of the least-squares fit that gives the HASI descent
/// rate: wide enough to average the 1 m altitude quantisation over several 4.7 s samples,
/// short enough that the rate changes by only a few percent across it.
const HASI_RATE_HALF_WINDOW_S: f64 = 30.0;

/// A PDS file or folder could not be used. Every variant but [`ValidateError::Model`] and
/// [`ValidateError::NoImpact`] is a problem with the user's data ([`ValidateError::is_input`]).
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    /// The data folder does not exist.
    #[error("Huygens data folder {} not found", path.display())]
    MissingFolder {
        /// The folder.
        path: PathBuf,
    },
    /// A file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's explanation.
        message: String,
    },
    /// A row of a PDS table is malformed.
    #[error("{}:{line}: {message}", path.display())]
    Row {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A table is valid row by row but unusable as a whole (e.g. too few distinct altitudes).
    #[error("{}: {message}", path.display())]
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The replay configuration was rejected by a model; `field` names the setting.
    #[error("replay setting `{field}`: {message}")]
    Model {
        /// The offending [`ReplayConfig`] field.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The replay did not reach the ground within the time limit.
    #[error("the replay did not reach the ground within {limit_s} s")]
    NoImpact {
        /// The time limit, s after T0.
        limit_s: f64,
    },
}

impl ValidateError {
    /// Whether the error is a problem with the user's data (missing or malformed files) rather
    /// than with the replay itself.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Self::MissingFolder { .. } | Self::Io { .. } | Self::Row { .. } | Self::Table { .. }
        )
    }
}

/// The Huygens PDS tables the replay uses.
#[derive(Debug, Clone, PartialEq)]
pub struct HuygensData {
    /// Folder the tables were read from ([`EMBEDDED_SOURCE`] for the built-in copy).
    pub dir: PathBuf,
    /// HASI descent profile, in file order (decreasing altitude).
    pub hasi: Vec<HasiRow>,
    /// DWE zonal winds, in file order.
    pub wind: Vec<ZonalWindRow>,
}

fn read_text(path: &Path) -> Result<String, ValidateError> {
    std::fs::read_to_string(path).map_err(|e| ValidateError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Reads the HASI descent profile and the DWE zonal winds ([`HASI_DESCENT_FILE`],
/// [`ZONAL_WIND_FILE`]) from the folder `dir`.
pub fn load_huygens(dir: &Path) -> Result<HuygensData, ValidateError> {
    if !dir.is_dir() {
        return Err(ValidateError::MissingFolder {
            path: dir.to_path_buf(),
        });
    }
    // Each file read and parsed before the next, so the first problem is the one reported.
    let hasi_path = dir.join(HASI_DESCENT_FILE);
    let hasi = parse_hasi_descent(&read_text(&hasi_path)?, &hasi_path)?;
    let wind_path = dir.join(ZONAL_WIND_FILE);
    let wind = parse_zonal_wind(&read_text(&wind_path)?, &wind_path)?;
    Ok(HuygensData {
        dir: dir.to_path_buf(),
        hasi,
        wind,
    })
}

/// Where the embedded tables come from, as error messages and reports name it.
pub const EMBEDDED_SOURCE: &str = "<embedded data/huygens>";

/// The text of [`HASI_DESCENT_FILE`] as shipped in the repository's `data/huygens/`, built
/// into the binary so that `validate huygens` needs no file beside it.
pub const EMBEDDED_HASI_DESCENT: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/huygens/HASI_L4_ATMO_PROFILE_DESCEN.TAB"
));

/// The text of [`ZONAL_WIND_FILE`] as shipped in the repository's `data/huygens/`.
pub const EMBEDDED_ZONAL_WIND: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/huygens/ZONALWIND.TAB"
));

/// The Huygens tables built into the binary ([`EMBEDDED_HASI_DESCENT`],
/// [`EMBEDDED_ZONAL_WIND`]), named [`EMBEDDED_SOURCE`] in messages.
pub fn embedded_huygens() -> Result<HuygensData, ValidateError> {
    let dir = Path::new(EMBEDDED_SOURCE);
    Ok(HuygensData {
        hasi: parse_hasi_descent(EMBEDDED_HASI_DESCENT, &dir.join(HASI_DESCENT_FILE))?,
        wind: parse_zonal_wind(EMBEDDED_ZONAL_WIND, &dir.join(ZONAL_WIND_FILE))?,
        dir: dir.to_path_buf(),
    })
}

#[cfg(test)]
mod tests;
