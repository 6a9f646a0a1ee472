//! Validation against Huygens' own descent (PHYSICS.md sections 4-5): readers for the public
//! PDS products in `data/huygens/` and a replay of the parachute descent through the measured
//! atmosphere and winds, compared with what the probe did.
//!
//! The replay flies the drag-area point mass of [`parafoil_dyn::drogue`] (main canopy
//! m/(C_D A) = 7.1 kg/m^2 until T0 + 900 s, then the stabilizer, 41.6 kg/m^2) through
//! - the HASI descent profile (`HASI_L4_ATMO_PROFILE_DESCEN.TAB`, 146.8 km to 3 m) as a
//!   [`TabulatedAtmosphere`],
//! - the Doppler Wind Experiment zonal profile (`ZONALWIND.TAB`, 144 km to the surface) as a
//!   [`TabulatedWind`] (north 0; the 4.6-13.1 km gap bridged linearly; held above 144 km),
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

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use parafoil_dyn::drogue::{
    DrogueParams, DrogueState, HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2,
    HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2, rk4_step,
};
use serde::Serialize;
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{
    Atmosphere, AtmosphereModel, AtmosphereRow, EnvError, EnvSample, EnvSampler, Environment,
    GravityModel, TabulatedAtmosphere, TabulatedWind, WindModel, WindProfile, WindRow, frame,
};

/// File name of the HASI descent atmosphere profile in the Huygens data folder.
pub const HASI_DESCENT_FILE: &str = "HASI_L4_ATMO_PROFILE_DESCEN.TAB";
/// File name of the DWE zonal wind profile in the Huygens data folder.
pub const ZONAL_WIND_FILE: &str = "ZONALWIND.TAB";

/// Measured parachute descent time from T0 to impact, s (data README: 8869.8 s; PHYSICS.md
/// section 5 rounds it to 8870 s).
pub const MEASURED_DESCENT_TIME_S: f64 = 8869.8;
/// Measured eastward drift from the first wind sample (144 km) to impact, m (Bird et al. 2005).
pub const MEASURED_DRIFT_M: f64 = 165_800.0;
/// Measured eastward drift from 144 km down to 40 km, m (PHYSICS.md section 5: ~141 km).
pub const MEASURED_DRIFT_ABOVE_40KM_M: f64 = 141_000.0;
/// Altitudes (m) of the published descent rates, with the rates (m/s, down) of PHYSICS.md
/// section 5.
pub const MEASURED_DESCENT_RATES: [(f64, f64); 4] = [
    (140_000.0, 50.6),
    (40_000.0, 12.6),
    (10_000.0, 5.6),
    (1_000.0, 4.7),
];
/// Measured impact speed, m/s (PHYSICS.md section 5: ~4.5 m/s).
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

/// One row of the HASI descent profile (HASI_L4_ATMO_PROFILE_DESCEN, data set
/// HP-SSA-HASI-2-3-4-MISSION-V1.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HasiRow {
    /// Time from T0 (start of descent), s (the file has integer milliseconds).
    pub time_s: f64,
    /// Altitude above the surface, m.
    pub altitude_m: f64,
    /// Pressure, Pa.
    pub pressure_pa: f64,
    /// Temperature, K.
    pub temperature_k: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
}

/// One row of the DWE zonal wind profile (ZONALWIND, data set HP-SSA-DWE-2-3-DESCENT-V1.0).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZonalWindRow {
    /// Spacecraft event time, UTC, as written in the file (`YYYY-MM-DDTHH:MM:SS.sss`).
    pub utc: String,
    /// Altitude, m (the file gives km above a 2575 km sphere).
    pub altitude_m: f64,
    /// Zonal wind, m/s, positive eastward.
    pub east_m_s: f64,
    /// Possible systematic error of the zonal wind, m/s (>= 0).
    pub error_m_s: f64,
}

/// The Huygens PDS tables the replay uses.
#[derive(Debug, Clone, PartialEq)]
pub struct HuygensData {
    /// Folder the tables were read from.
    pub dir: PathBuf,
    /// HASI descent profile, in file order (decreasing altitude).
    pub hasi: Vec<HasiRow>,
    /// DWE zonal winds, in file order.
    pub wind: Vec<ZonalWindRow>,
}

fn row_err(path: &Path, line: usize, message: impl Into<String>) -> ValidateError {
    ValidateError::Row {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// A finite real from `field` (column `name`) of line `line`.
fn parse_real(path: &Path, line: usize, name: &str, field: &str) -> Result<f64, ValidateError> {
    let s = field.trim();
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(row_err(
            path,
            line,
            format!("{name} must be finite, got {v}"),
        )),
        Err(_) => Err(row_err(path, line, format!("{name} `{s}` is not a number"))),
    }
}

/// Lines of a PDS table with their 1-based numbers; blank lines (such as a final CR/LF) are
/// skipped.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty())
}

/// Parses the text of HASI_L4_ATMO_PROFILE_DESCEN.TAB: per line (see the `.LBL`), `;`-separated
/// time from T0 (integer ms), altitude (m), pressure (Pa), temperature (K), density (kg/m^3).
/// Times must increase strictly; pressure, temperature and density must be > 0. `path` is only
/// used in error messages, which name it and the 1-based line.
pub fn parse_hasi_descent(text: &str, path: &Path) -> Result<Vec<HasiRow>, ValidateError> {
    let mut rows: Vec<HasiRow> = Vec::new();
    for (line, l) in data_lines(text) {
        let mut fields: Vec<&str> = l.split(';').collect();
        // The PDS ENTRY product ends rows with `;`: tolerate one empty trailing field.
        if fields.len() == 6 && fields[5].trim().is_empty() {
            fields.pop();
        }
        if fields.len() != 5 {
            return Err(row_err(
                path,
                line,
                format!(
                    "expected 5 `;`-separated columns (time ms; altitude m; pressure Pa; \
                     temperature K; density kg/m^3), found {}",
                    fields.len()
                ),
            ));
        }
        let t = fields[0].trim();
        let time_ms: i64 = t
            .parse()
            .map_err(|_| row_err(path, line, format!("time `{t}` is not an integer (ms)")))?;
        let altitude_m = parse_real(path, line, "altitude", fields[1])?;
        let pressure_pa = parse_real(path, line, "pressure", fields[2])?;
        let temperature_k = parse_real(path, line, "temperature", fields[3])?;
        let density_kg_m3 = parse_real(path, line, "density", fields[4])?;
        for (name, v) in [
            ("pressure", pressure_pa),
            ("temperature", temperature_k),
            ("density", density_kg_m3),
        ] {
            if v <= 0.0 {
                return Err(row_err(path, line, format!("{name} must be > 0, got {v}")));
            }
        }
        let time_s = time_ms as f64 / 1000.0;
        if let Some(prev) = rows.last()
            && time_s <= prev.time_s
        {
            return Err(row_err(
                path,
                line,
                format!(
                    "time {time_ms} ms is not after the previous row's {} ms",
                    prev.time_s * 1000.0
                ),
            ));
        }
        rows.push(HasiRow {
            time_s,
            altitude_m,
            pressure_pa,
            temperature_k,
            density_kg_m3,
        });
    }
    if rows.len() < 2 {
        return Err(ValidateError::Table {
            path: path.to_path_buf(),
            message: format!("needs at least 2 rows, found {}", rows.len()),
        });
    }
    Ok(rows)
}

/// Whether `s` has the shape `YYYY-MM-DDTHH:MM:SS[.fff]` with plausible field ranges.
fn is_utc(s: &str) -> bool {
    let b = s.as_bytes();
    let digits =
        |r: std::ops::Range<usize>| b.get(r).is_some_and(|d| d.iter().all(u8::is_ascii_digit));
    let num = |r: std::ops::Range<usize>| s[r].parse::<u32>().unwrap_or(u32::MAX);
    let shape = b.len() >= 19
        && digits(0..4)
        && b[4] == b'-'
        && digits(5..7)
        && b[7] == b'-'
        && digits(8..10)
        && b[10] == b'T'
        && digits(11..13)
        && b[13] == b':'
        && digits(14..16)
        && b[16] == b':'
        && digits(17..19)
        && (b.len() == 19 || (b[19] == b'.' && b.len() > 20 && digits(20..b.len())));
    shape
        && (1..=12).contains(&num(5..7))
        && (1..=31).contains(&num(8..10))
        && num(11..13) < 24
        && num(14..16) < 60
        && num(17..19) < 61
}

/// Parses the text of ZONALWIND.TAB: per line (see the `.LBL`), whitespace-separated UTC time,
/// altitude (km), zonal wind (m/s, positive east) and its systematic error (m/s, >= 0). `path`
/// is only used in error messages, which name it and the 1-based line.
pub fn parse_zonal_wind(text: &str, path: &Path) -> Result<Vec<ZonalWindRow>, ValidateError> {
    let mut rows = Vec::new();
    for (line, l) in data_lines(text) {
        let fields: Vec<&str> = l.split_whitespace().collect();
        if fields.len() != 4 {
            return Err(row_err(
                path,
                line,
                format!(
                    "expected 4 columns (UTC, altitude km, zonal wind m/s, error m/s), found {}",
                    fields.len()
                ),
            ));
        }
        if !is_utc(fields[0]) {
            return Err(row_err(
                path,
                line,
                format!(
                    "time `{}` is not a UTC time YYYY-MM-DDTHH:MM:SS.sss",
                    fields[0]
                ),
            ));
        }
        let altitude_km = parse_real(path, line, "altitude", fields[1])?;
        let east_m_s = parse_real(path, line, "zonal wind", fields[2])?;
        let error_m_s = parse_real(path, line, "zonal wind error", fields[3])?;
        if error_m_s < 0.0 {
            return Err(row_err(
                path,
                line,
                format!("zonal wind error must be >= 0, got {error_m_s}"),
            ));
        }
        rows.push(ZonalWindRow {
            utc: fields[0].to_owned(),
            altitude_m: altitude_km * 1000.0,
            east_m_s,
            error_m_s,
        });
    }
    if rows.len() < 2 {
        return Err(ValidateError::Table {
            path: path.to_path_buf(),
            message: format!("needs at least 2 rows, found {}", rows.len()),
        });
    }
    Ok(rows)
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
    let hasi_path = dir.join(HASI_DESCENT_FILE);
    let wind_path = dir.join(ZONAL_WIND_FILE);
    let hasi = parse_hasi_descent(&read_text(&hasi_path)?, &hasi_path)?;
    let wind = parse_zonal_wind(&read_text(&wind_path)?, &wind_path)?;
    Ok(HuygensData {
        dir: dir.to_path_buf(),
        hasi,
        wind,
    })
}

/// The HASI rows as a [`TabulatedAtmosphere`] (density, temperature and pressure): sorted by
/// altitude, keeping the first row (in file order) of any repeated altitude.
pub fn hasi_atmosphere(rows: &[HasiRow]) -> Result<TabulatedAtmosphere, EnvError> {
    let mut sorted: Vec<&HasiRow> = rows.iter().collect();
    // Stable sort: among equal altitudes the first in file order comes first and is kept.
    sorted.sort_by(|a, b| a.altitude_m.total_cmp(&b.altitude_m));
    sorted.dedup_by(|b, a| b.altitude_m == a.altitude_m);
    TabulatedAtmosphere::new(
        sorted
            .into_iter()
            .map(|r| AtmosphereRow {
                altitude_m: r.altitude_m,
                density_kg_m3: r.density_kg_m3,
                temperature_k: Some(r.temperature_k),
                pressure_pa: Some(r.pressure_pa),
            })
            .collect(),
    )
}

/// The DWE rows as a [`TabulatedWind`] (east = zonal wind, north 0): sorted by altitude, the
/// winds of a repeated altitude averaged. (In ZONALWIND.TAB the only repeated altitude is 0 km:
/// the ~960 samples after landing, whose mean, -0.1 m/s, then stands for the surface.)
pub fn dwe_wind(rows: &[ZonalWindRow]) -> Result<TabulatedWind, EnvError> {
    let mut sorted: Vec<(f64, f64)> = rows.iter().map(|r| (r.altitude_m, r.east_m_s)).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<WindRow> = Vec::with_capacity(sorted.len());
    let mut i = 0;
    while i < sorted.len() {
        let z = sorted[i].0;
        let j = i + sorted[i..].iter().take_while(|r| r.0 == z).count();
        let mean = sorted[i..j].iter().map(|r| r.1).sum::<f64>() / (j - i) as f64;
        out.push(WindRow {
            altitude_m: z,
            north_m_s: 0.0,
            east_m_s: mean,
        });
        i = j;
    }
    TabulatedWind::new(out)
}

/// Time (s after T0) at which the HASI profile first reaches `alt_m` (m) going down, linear
/// between rows; `None` if it never does.
fn hasi_crossing_time_s(rows: &[HasiRow], alt_m: f64) -> Option<f64> {
    rows.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        (a.altitude_m >= alt_m && b.altitude_m < alt_m).then(|| {
            let f = (a.altitude_m - alt_m) / (a.altitude_m - b.altitude_m);
            a.time_s + f * (b.time_s - a.time_s)
        })
    })
}

/// Huygens' own descent rate (m/s, positive down) at altitude `alt_m` (m), from the HASI time
/// and altitude columns: the least-squares slope of altitude against time over the rows within
/// 30 s of the moment the profile crosses `alt_m`. `None` if the profile does not cross it.
pub fn hasi_descent_rate_m_s(rows: &[HasiRow], alt_m: f64) -> Option<f64> {
    let tc = hasi_crossing_time_s(rows, alt_m)?;
    let window: Vec<&HasiRow> = rows
        .iter()
        .filter(|r| (r.time_s - tc).abs() <= HASI_RATE_HALF_WINDOW_S)
        .collect();
    if window.len() < 2 {
        // Sparse rows: the secant of the bracketing pair.
        let i = rows
            .windows(2)
            .position(|w| w[0].altitude_m >= alt_m && w[1].altitude_m < alt_m)?;
        let (a, b) = (&rows[i], &rows[i + 1]);
        return Some((a.altitude_m - b.altitude_m) / (b.time_s - a.time_s));
    }
    let n = window.len() as f64;
    let tm = window.iter().map(|r| r.time_s).sum::<f64>() / n;
    let zm = window.iter().map(|r| r.altitude_m).sum::<f64>() / n;
    let (mut stz, mut stt) = (0.0, 0.0);
    for r in &window {
        stz += (r.time_s - tm) * (r.altitude_m - zm);
        stt += (r.time_s - tm) * (r.time_s - tm);
    }
    Some(-stz / stt)
}

/// How a drift is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DriftMeasure {
    /// Distance flown east at the flight altitude, the integral of the eastward speed over time:
    /// how Bird et al. (2005) add up the DWE profile to 165.8 km.
    AtAltitude,
    /// Arc on the reference sphere between the points below: each metre flown at altitude z
    /// covers R / (R + z) metres of ground, 3-5% less above 80 km.
    Ground,
}

/// Eastward drift (m) implied by the measurements alone: the DWE zonal speed carried along the
/// HASI time-altitude history, `integral of u(z(t)) dt` (times R / (R + z) for
/// [`DriftMeasure::Ground`]), from the time the profile crosses `from_alt_m` down to `to_alt_m`
/// (m; below the last HASI row its last rate is held to the ground).
pub fn measured_profile_drift_m(
    hasi: &[HasiRow],
    wind: &TabulatedWind,
    from_alt_m: f64,
    to_alt_m: f64,
    measure: DriftMeasure,
) -> f64 {
    use titan_env::WindField;
    let speed = |z: f64| {
        let u = wind.wind_ned_m_s(z).y;
        match measure {
            DriftMeasure::AtAltitude => u,
            DriftMeasure::Ground => u * MEAN_RADIUS_M / (MEAN_RADIUS_M + z),
        }
    };
    // Time spent between `hi` and `lo` at `rate` (m/s down), trapezoid in altitude: exact
    // enough at HASI's 4.7 s sampling.
    let leg = |hi: f64, lo: f64, rate: f64| 0.5 * (speed(hi) + speed(lo)) * (hi - lo) / rate;
    let mut drift = 0.0;
    for w in hasi.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (hi, lo) = (a.altitude_m.min(from_alt_m), b.altitude_m.max(to_alt_m));
        if hi > lo && a.altitude_m > b.altitude_m {
            drift += leg(
                hi,
                lo,
                (a.altitude_m - b.altitude_m) / (b.time_s - a.time_s),
            );
        }
    }
    if let [.., prev, last] = hasi {
        let rate = (prev.altitude_m - last.altitude_m) / (last.time_s - prev.time_s);
        let hi = last.altitude_m.min(from_alt_m);
        if rate > 0.0 && hi > to_alt_m {
            drift += leg(hi, to_alt_m, rate);
        }
    }
    drift
}

/// What the replay uses as the wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WindInput {
    /// The DWE profile with the probe's parachute lag removed ([`probe_lag_corrected_wind`]).
    /// The DWE measured the probe's horizontal velocity (the Doppler shift of its radio
    /// signal), which trails the air by the very lag the drag model adds again; using the
    /// profile as the wind counts that lag twice.
    ProbeLagCorrected,
    /// The DWE profile used directly as the wind.
    AsMeasured,
}

impl WindInput {
    /// The other choice.
    pub fn other(self) -> Self {
        match self {
            Self::ProbeLagCorrected => Self::AsMeasured,
            Self::AsMeasured => Self::ProbeLagCorrected,
        }
    }
}

/// Settings of the Huygens replay; [`Default`] is the documented probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplayConfig {
    /// Suspended mass, kg: the descent module, ~200 kg (the 319 kg probe less its front shield
    /// and back cover). Without buoyancy only the mass per drag area shapes the trajectory.
    pub mass_kg: f64,
    /// Mass per drag area under the main canopy, kg/m^2.
    pub main_mass_per_drag_area_kg_m2: f64,
    /// Mass per drag area under the stabilizer, kg/m^2.
    pub stabilizer_mass_per_drag_area_kg_m2: f64,
    /// Main canopy release (stabilizer takes over), s after T0.
    pub switch_time_s: f64,
    /// Fixed RK4 step, s.
    pub step_s: f64,
    /// Give up after this time, s after T0.
    pub max_time_s: f64,
    /// Wind: the DWE profile corrected for the probe's lag, or as measured.
    pub wind: WindInput,
}

impl Default for ReplayConfig {
    /// PHYSICS.md section 5: 7.1 kg/m^2 until T0 + 900 s, then 41.6 kg/m^2; 200 kg; 0.2 s step.
    fn default() -> Self {
        Self {
            mass_kg: 200.0,
            main_mass_per_drag_area_kg_m2: HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2,
            stabilizer_mass_per_drag_area_kg_m2: HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2,
            switch_time_s: 900.0,
            // The velocity relaxes to terminal in v_t / g ~ 4-40 s; halving 0.2 s changes the
            // descent time by well under 0.01 s (see `ReplayResult::step_check`).
            step_s: 0.2,
            max_time_s: 20_000.0,
            wind: WindInput::ProbeLagCorrected,
        }
    }
}

/// State of the replay as it crossed an altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    /// The altitude, m.
    pub altitude_m: f64,
    /// Time, s after T0.
    pub time_s: f64,
    /// Descent rate, m/s (positive down).
    pub descent_rate_m_s: f64,
    /// Eastward ground distance from the start point, m (arc on the reference sphere).
    pub east_m: f64,
}

/// The simulated descent rate and time next to Huygens' at one altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RateComparison {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Simulated descent rate, m/s (positive down).
    pub simulated_m_s: f64,
    /// Published rate (PHYSICS.md section 5), m/s.
    pub published_m_s: f64,
    /// Rate from the HASI time and altitude columns ([`hasi_descent_rate_m_s`]), m/s.
    pub hasi_m_s: Option<f64>,
    /// Simulated time at this altitude, s after T0.
    pub simulated_time_s: f64,
    /// HASI time at this altitude, s after T0.
    pub hasi_time_s: Option<f64>,
}

/// The replay flown with the other [`WindInput`], for comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindVariant {
    /// The wind input of this replay.
    pub wind: WindInput,
    /// Descent time from T0 to impact, s.
    pub descent_time_s: f64,
    /// Drift at altitude from the first wind sample altitude to impact, m.
    pub drift_m: f64,
    /// Drift at altitude down to 40 km, m.
    pub drift_above_40km_m: f64,
    /// Drift over the ground to impact, m.
    pub ground_drift_m: f64,
}

/// Sensitivity of the replay to its step: the same replay at half the step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepCheck {
    /// The halved step, s.
    pub half_step_s: f64,
    /// Descent time at the halved step minus the nominal one, s.
    pub descent_time_change_s: f64,
    /// Drift at the halved step minus the nominal one, m.
    pub drift_change_m: f64,
}

/// The simulated Huygens descent next to the measured one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayResult {
    /// The settings flown.
    pub config: ReplayConfig,
    /// Start time (first HASI row), s after T0.
    pub start_time_s: f64,
    /// Start altitude (first HASI row), m.
    pub start_altitude_m: f64,
    /// Terminal (start) descent speed under the main canopy, m/s.
    pub start_speed_m_s: f64,
    /// Altitude at the main canopy release, m.
    pub switch_altitude_m: f64,
    /// Altitude of the first (highest) DWE wind sample, where the drift starts counting, m.
    pub wind_top_altitude_m: f64,
    /// Simulated descent time from T0 to impact, s.
    pub descent_time_s: f64,
    /// Measured descent time, s ([`MEASURED_DESCENT_TIME_S`]).
    pub measured_descent_time_s: f64,
    /// (simulated - measured) / measured descent time.
    pub time_error_fraction: f64,
    /// Simulated eastward drift from the first wind sample altitude to impact, m, flown at
    /// altitude ([`DriftMeasure::AtAltitude`], as the measured value is defined).
    pub drift_m: f64,
    /// Measured drift, m ([`MEASURED_DRIFT_M`]).
    pub measured_drift_m: f64,
    /// Simulated minus measured drift, m.
    pub drift_error_m: f64,
    /// Simulated drift at altitude from the first wind sample altitude down to 40 km, m.
    pub drift_above_40km_m: f64,
    /// Measured drift above 40 km, m ([`MEASURED_DRIFT_ABOVE_40KM_M`]).
    pub measured_drift_above_40km_m: f64,
    /// Simulated drift over the ground ([`DriftMeasure::Ground`]) to impact, m: how far east
    /// of the point below the 144 km crossing the probe landed.
    pub ground_drift_m: f64,
    /// Drift at altitude implied by the HASI timeline and the DWE speeds alone
    /// ([`measured_profile_drift_m`]), m: the measured drift recomputed from the data files.
    pub data_drift_m: f64,
    /// Same as `data_drift_m`, above 40 km, m.
    pub data_drift_above_40km_m: f64,
    /// Same as `data_drift_m`, over the ground, m.
    pub data_ground_drift_m: f64,
    /// Descent rates at the published altitudes.
    pub rates: Vec<RateComparison>,
    /// Simulated vertical speed at impact, m/s (down).
    pub impact_vertical_speed_m_s: f64,
    /// Measured impact speed, m/s ([`MEASURED_IMPACT_SPEED_M_S`]).
    pub measured_impact_speed_m_s: f64,
    /// Whether the descent time is within [`TIME_TOLERANCE_FRACTION`] of the measured one.
    pub time_pass: bool,
    /// Whether the drift is within [`DRIFT_TOLERANCE_M`] of the measured one.
    pub drift_pass: bool,
    /// Both acceptance checks pass.
    pub passed: bool,
    /// The same replay at half the step.
    pub step_check: StepCheck,
    /// The same replay with the other wind input.
    pub other_wind: WindVariant,
}

/// Altitude (m) of the HASI profile at `time_s` (s after T0), linear between rows, held
/// beyond the ends.
fn hasi_altitude_at_m(rows: &[HasiRow], time_s: f64) -> f64 {
    let i = rows.partition_point(|r| r.time_s <= time_s);
    match (i, rows.len()) {
        (0, _) => rows[0].altitude_m,
        (i, n) if i >= n => rows[n - 1].altitude_m,
        (i, _) => {
            let (a, b) = (&rows[i - 1], &rows[i]);
            a.altitude_m
                + (b.altitude_m - a.altitude_m) * (time_s - a.time_s) / (b.time_s - a.time_s)
        }
    }
}

/// The air's velocity recovered from a parachute's measured horizontal velocity.
///
/// A drag body falling at vertical airspeed V relaxes toward the wind with the time constant
/// `tau = 2 (m / C_D A) / (rho V)` (the linearised drag on a small horizontal airspeed), so
/// while it descends through a shear its velocity `u` trails the wind `w`:
/// `du/dt = (w - u) / tau`, and with `du/dt = -V du/dz`,
///
/// ```text
/// w(z) = u(z) - L(z) du/dz,    L = V tau = 2 (m / C_D A) / rho,
/// ```
///
/// a lag *length* independent of the descent rate (L is 2.3 km under Huygens' main canopy at
/// 144 km, 5 km under the stabilizer at 110 km, 120 m at 40 km, 20 m near the ground). The
/// derivative is the central difference of `probe` over L itself, which also keeps the sample
/// noise from being amplified: `w(z) = u(z) - u(z + L/2) + u(z - L/2)`. `lag_length_m(z)` gives
/// L (m) at altitude z (m). The rows are `probe`'s altitudes; north and east alike.
pub fn probe_lag_corrected_wind(
    probe: &TabulatedWind,
    lag_length_m: impl Fn(f64) -> f64,
) -> Result<TabulatedWind, EnvError> {
    use titan_env::WindField;
    let rows = probe
        .rows()
        .iter()
        .map(|r| {
            let half = 0.5 * lag_length_m(r.altitude_m);
            let above = probe.wind_ned_m_s(r.altitude_m + half);
            let below = probe.wind_ned_m_s(r.altitude_m - half);
            WindRow {
                altitude_m: r.altitude_m,
                north_m_s: r.north_m_s - above.x + below.x,
                east_m_s: r.east_m_s - above.y + below.y,
            }
        })
        .collect();
    TabulatedWind::new(rows)
}

/// The environment the replay flies through: HASI atmosphere, inverse-square gravity, the DWE
/// zonal wind (corrected for the probe's lag unless `config.wind` is
/// [`WindInput::AsMeasured`]), density scale 1.
pub fn huygens_environment(
    data: &HuygensData,
    config: &ReplayConfig,
) -> Result<Environment, ValidateError> {
    let table_err = |path: PathBuf| {
        move |e: EnvError| ValidateError::Table {
            path,
            message: e.to_string(),
        }
    };
    let hasi_path = data.dir.join(HASI_DESCENT_FILE);
    let wind_path = data.dir.join(ZONAL_WIND_FILE);
    let atmosphere = hasi_atmosphere(&data.hasi).map_err(table_err(hasi_path))?;
    let probe = dwe_wind(&data.wind).map_err(table_err(wind_path.clone()))?;
    let wind = match config.wind {
        WindInput::AsMeasured => probe,
        WindInput::ProbeLagCorrected => {
            // Huygens' own canopy at each altitude: the main above where HASI was at the
            // release time, the stabilizer below.
            let release_alt_m = hasi_altitude_at_m(&data.hasi, config.switch_time_s);
            let lag = |z: f64| {
                let m_per_cda = if z > release_alt_m {
                    config.main_mass_per_drag_area_kg_m2
                } else {
                    config.stabilizer_mass_per_drag_area_kg_m2
                };
                2.0 * m_per_cda / atmosphere.density_kg_m3(z)
            };
            probe_lag_corrected_wind(&probe, lag).map_err(table_err(wind_path))?
        }
    };
    Ok(Environment {
        atmosphere: AtmosphereModel::Table(atmosphere),
        gravity: GravityModel::default(),
        wind: WindModel {
            profile: WindProfile::Table(wind),
            meridional_m_s: 0.0,
        },
        density_scale: 1.0,
    })
}

/// The environment sample with its wind turned into the local horizontal plane.
///
/// `Environment` gives winds in the target's NED axes, which are horizontal only near the
/// target. Huygens drifts 166 km, 3.7 degrees of Titan's arc, where a 100 m/s "east" wind in
/// target axes would have a 6 m/s vertical part: a spurious climb or sink that is a tenth of
/// the descent rate. The wind's north and east parts are laid along the local north and east
/// (the target axes projected onto the local horizontal), as the DWE measured them.
#[inline]
fn with_local_horizontal_wind(mut e: EnvSample, position_ned_m: &Vector3<f64>) -> EnvSample {
    let up = -frame::local_down_ned(position_ned_m);
    let horizontal = |axis: Vector3<f64>| (axis - up * axis.dot(&up)).normalize();
    let w = e.wind_ned_m_s;
    e.wind_ned_m_s = horizontal(Vector3::x()) * w.x + horizontal(Vector3::y()) * w.y + up * (-w.z);
    e
}

/// Signed eastward arc (m) on the reference sphere from `a` to `b` (target NED positions, m).
fn east_arc_m(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let c = frame::centre_ned_m();
    let (ra, rb) = ((a - c).normalize(), (b - c).normalize());
    let angle = ra.cross(&rb).norm().atan2(ra.dot(&rb));
    let sign = if (b - a).y >= 0.0 { 1.0 } else { -1.0 };
    sign * MEAN_RADIUS_M * angle
}

/// The replay's state as it crossed an altitude (or the ground).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Mark {
    /// Time, s after T0.
    time_s: f64,
    /// Position, target NED, m.
    position_ned_m: Vector3<f64>,
    /// Descent rate, m/s (down).
    descent_rate_m_s: f64,
    /// Eastward distance flown at altitude since the start, m: the integral of the velocity
    /// along the local east.
    path_east_m: f64,
}

/// Simulated drifts, m east, from the first wind sample altitude.
#[derive(Debug, Clone, Copy)]
struct Drifts {
    /// Flown at altitude, to impact.
    at_altitude_m: f64,
    /// Flown at altitude, to 40 km.
    above_40km_m: f64,
    /// Arc on the surface, to impact.
    ground_m: f64,
}

/// Raw outcome of one replay.
struct Flight {
    start_speed_m_s: f64,
    switch_altitude_m: f64,
    impact: Mark,
    /// Crossings of the requested altitudes, in the order requested (`None` if never crossed).
    crossings: Vec<Option<Mark>>,
}

/// Unit vector of the local east at `position_ned_m` (m): the target's east axis laid into the
/// local horizontal plane.
#[inline]
fn local_east_ned(position_ned_m: &Vector3<f64>) -> Vector3<f64> {
    let up = -frame::local_down_ned(position_ned_m);
    let y = Vector3::y();
    (y - up * y.dot(&up)).normalize()
}

#[inline]
fn east_speed_m_s(s: &DrogueState) -> f64 {
    s.velocity_ned_m_s.dot(&local_east_ned(&s.position_ned_m))
}

fn model_err(field: &'static str) -> impl Fn(parafoil_dyn::drogue::DrogueError) -> ValidateError {
    move |e| ValidateError::Model {
        field,
        message: e.to_string(),
    }
}

/// Flies the replay and records (time, position, descent rate) at each of `marks` (m).
fn fly_replay(
    env: &Environment,
    start: &HasiRow,
    config: &ReplayConfig,
    marks: &[f64],
) -> Result<Flight, ValidateError> {
    if !(config.step_s.is_finite() && config.step_s > 0.0) {
        return Err(ValidateError::Model {
            field: "step_s",
            message: format!("must be finite and > 0, got {}", config.step_s),
        });
    }
    let main =
        DrogueParams::from_mass_per_drag_area(config.mass_kg, config.main_mass_per_drag_area_kg_m2)
            .map_err(model_err("main_mass_per_drag_area_kg_m2"))?;
    let stabilizer = DrogueParams::from_mass_per_drag_area(
        config.mass_kg,
        config.stabilizer_mass_per_drag_area_kg_m2,
    )
    .map_err(model_err("stabilizer_mass_per_drag_area_kg_m2"))?;

    let sampler = env.sampler(None);
    let sample = |t: f64, p: &Vector3<f64>, v: &Vector3<f64>| {
        with_local_horizontal_wind(sampler.sample(t, p, v), p)
    };
    // Above the target: only the sphere matters, the origin of the drift is arbitrary.
    let p0 = Vector3::new(0.0, 0.0, -start.altitude_m);
    let e0 = sample(start.time_s, &p0, &Vector3::zeros());
    let params_at = |t: f64| {
        if t < config.switch_time_s {
            &main
        } else {
            &stabilizer
        }
    };
    let vt =
        params_at(start.time_s).terminal_speed_m_s(e0.density_kg_m3, e0.gravity_ned_m_s2.norm());
    let mut s = DrogueState {
        position_ned_m: p0,
        velocity_ned_m_s: e0.wind_ned_m_s + frame::local_down_ned(&p0) * vt,
    };
    let mut t = start.time_s;
    let mut alt = start.altitude_m;
    let mut path_east_m = 0.0;
    let mut switch_altitude_m = f64::NAN;
    let mut crossings = vec![None; marks.len()];
    while t < config.max_time_s {
        // Land a step exactly on the canopy release so each step sees one parachute.
        let mut h = config.step_s;
        if t < config.switch_time_s && t + h > config.switch_time_s {
            h = config.switch_time_s - t;
        }
        let params = params_at(t);
        let next = rk4_step(params, &s, t, h, sample);
        let next_alt = frame::altitude_m(&next.position_ned_m);
        if !next_alt.is_finite() {
            return Err(ValidateError::NoImpact {
                limit_s: config.max_time_s,
            });
        }
        // Trapezoid: second order like the linear interpolation of the crossings below.
        let next_path_east_m = path_east_m + 0.5 * h * (east_speed_m_s(&s) + east_speed_m_s(&next));
        let mark_at = |z: f64| {
            let f = (alt - z) / (alt - next_alt);
            let p = s.position_ned_m.lerp(&next.position_ned_m, f);
            let v = s.velocity_ned_m_s.lerp(&next.velocity_ned_m_s, f);
            Mark {
                time_s: t + f * h,
                position_ned_m: p,
                descent_rate_m_s: -frame::climb_rate_m_s(&p, &v),
                path_east_m: path_east_m + f * (next_path_east_m - path_east_m),
            }
        };
        for (z, slot) in marks.iter().zip(crossings.iter_mut()) {
            if slot.is_none() && alt >= *z && next_alt < *z {
                *slot = Some(mark_at(*z));
            }
        }
        if next_alt <= 0.0 {
            return Ok(Flight {
                start_speed_m_s: vt,
                switch_altitude_m,
                impact: mark_at(0.0),
                crossings,
            });
        }
        s = next;
        alt = next_alt;
        path_east_m = next_path_east_m;
        t += h;
        if switch_altitude_m.is_nan() && t >= config.switch_time_s {
            switch_altitude_m = alt;
        }
    }
    Err(ValidateError::NoImpact {
        limit_s: config.max_time_s,
    })
}

/// Replays Huygens' parachute descent through the measured atmosphere and winds and compares
/// it with the measurements (module docs give the set-up). Also flies it at half the step.
pub fn replay_huygens(
    data: &HuygensData,
    config: &ReplayConfig,
) -> Result<ReplayResult, ValidateError> {
    let env = huygens_environment(data, config)?;
    // The DWE profile as measured, for the drift the data imply on their own.
    let wind_table = dwe_wind(&data.wind).map_err(|e| ValidateError::Table {
        path: data.dir.join(ZONAL_WIND_FILE),
        message: e.to_string(),
    })?;
    let wind_table = &wind_table;
    let wind_top_altitude_m = wind_table.rows().last().map_or(f64::NAN, |r| r.altitude_m);
    let start = data
        .hasi
        .iter()
        .max_by(|a, b| a.altitude_m.total_cmp(&b.altitude_m))
        .copied()
        .ok_or_else(|| ValidateError::Table {
            path: data.dir.join(HASI_DESCENT_FILE),
            message: "no rows".into(),
        })?;
    // Drift counts from the first wind sample; if the start is below it, from the start.
    let drift_from_m = wind_top_altitude_m.min(start.altitude_m);
    let mut marks = vec![drift_from_m, DRIFT_SPLIT_ALTITUDE_M];
    marks.extend(MEASURED_DESCENT_RATES.iter().map(|r| r.0));

    let summarise = |flight: &Flight| {
        let from = flight.crossings[0].unwrap_or(flight.impact);
        let to_40 = flight.crossings[1].unwrap_or(flight.impact);
        Drifts {
            at_altitude_m: flight.impact.path_east_m - from.path_east_m,
            above_40km_m: to_40.path_east_m - from.path_east_m,
            ground_m: east_arc_m(&from.position_ned_m, &flight.impact.position_ned_m),
        }
    };
    let flight = fly_replay(&env, &start, config, &marks)?;
    let drifts = summarise(&flight);

    let half = ReplayConfig {
        step_s: 0.5 * config.step_s,
        ..*config
    };
    let fine = fly_replay(&env, &start, &half, &marks)?;
    let fine_drifts = summarise(&fine);

    let other_config = ReplayConfig {
        wind: config.wind.other(),
        ..*config
    };
    let other = fly_replay(
        &huygens_environment(data, &other_config)?,
        &start,
        &other_config,
        &marks,
    )?;
    let other_drifts = summarise(&other);

    let rates = MEASURED_DESCENT_RATES
        .iter()
        .zip(&flight.crossings[2..])
        .map(|(&(z, published), c)| RateComparison {
            altitude_m: z,
            simulated_m_s: c.map_or(f64::NAN, |c| c.descent_rate_m_s),
            published_m_s: published,
            hasi_m_s: hasi_descent_rate_m_s(&data.hasi, z),
            simulated_time_s: c.map_or(f64::NAN, |c| c.time_s),
            hasi_time_s: hasi_crossing_time_s(&data.hasi, z),
        })
        .collect();

    let time_error_fraction =
        (flight.impact.time_s - MEASURED_DESCENT_TIME_S) / MEASURED_DESCENT_TIME_S;
    let drift_error_m = drifts.at_altitude_m - MEASURED_DRIFT_M;
    let time_pass = time_error_fraction.abs() <= TIME_TOLERANCE_FRACTION;
    let drift_pass = drift_error_m.abs() <= DRIFT_TOLERANCE_M;
    let data_drift = |to_m: f64, measure: DriftMeasure| {
        measured_profile_drift_m(&data.hasi, wind_table, drift_from_m, to_m, measure)
    };
    Ok(ReplayResult {
        config: *config,
        start_time_s: start.time_s,
        start_altitude_m: start.altitude_m,
        start_speed_m_s: flight.start_speed_m_s,
        switch_altitude_m: flight.switch_altitude_m,
        wind_top_altitude_m,
        descent_time_s: flight.impact.time_s,
        measured_descent_time_s: MEASURED_DESCENT_TIME_S,
        time_error_fraction,
        drift_m: drifts.at_altitude_m,
        measured_drift_m: MEASURED_DRIFT_M,
        drift_error_m,
        drift_above_40km_m: drifts.above_40km_m,
        measured_drift_above_40km_m: MEASURED_DRIFT_ABOVE_40KM_M,
        ground_drift_m: drifts.ground_m,
        data_drift_m: data_drift(0.0, DriftMeasure::AtAltitude),
        data_drift_above_40km_m: data_drift(DRIFT_SPLIT_ALTITUDE_M, DriftMeasure::AtAltitude),
        data_ground_drift_m: data_drift(0.0, DriftMeasure::Ground),
        rates,
        impact_vertical_speed_m_s: flight.impact.descent_rate_m_s,
        measured_impact_speed_m_s: MEASURED_IMPACT_SPEED_M_S,
        time_pass,
        drift_pass,
        passed: time_pass && drift_pass,
        step_check: StepCheck {
            half_step_s: half.step_s,
            descent_time_change_s: fine.impact.time_s - flight.impact.time_s,
            drift_change_m: fine_drifts.at_altitude_m - drifts.at_altitude_m,
        },
        other_wind: WindVariant {
            wind: other_config.wind,
            descent_time_s: other.impact.time_s,
            drift_m: other_drifts.at_altitude_m,
            drift_above_40km_m: other_drifts.above_40km_m,
            ground_drift_m: other_drifts.ground_m,
        },
    })
}

#[cfg(test)]
mod tests {
    use titan_env::{Exponential, WindField};

    use super::*;

    fn data_dir() -> Option<PathBuf> {
        let d = PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/huygens"
        ));
        if d.is_dir() {
            Some(d)
        } else {
            eprintln!("skipped: Huygens data folder {} is absent", d.display());
            None
        }
    }

    const HASI_SAMPLE: &str = "   60545; 146797.0;   275.00000; 167.0835; 0.0056589\r\n\
                               65226; 146527.0;   276.00000; 166.5414; 0.0056572\r\n\
                               69906; 146260.0;   278.00000; 165.6781; 0.0057393\r\n";

    fn hasi_err(text: &str) -> (usize, String) {
        match parse_hasi_descent(text, Path::new("H.TAB")).unwrap_err() {
            ValidateError::Row { line, message, .. } => (line, message),
            e => panic!("expected a row error, got {e}"),
        }
    }

    #[test]
    fn reads_hasi_rows_with_units() {
        let rows = parse_hasi_descent(HASI_SAMPLE, Path::new("H.TAB")).unwrap();
        assert_eq!(rows.len(), 3);
        // The file's first row, converted: ms -> s.
        assert_eq!(rows[0].time_s, 60.545);
        assert_eq!(rows[0].altitude_m, 146_797.0);
        assert_eq!(rows[0].pressure_pa, 275.0);
        assert_eq!(rows[0].temperature_k, 167.0835);
        assert_eq!(rows[0].density_kg_m3, 0.0056589);
    }

    #[test]
    fn malformed_hasi_rows_name_the_line() {
        let bad = HASI_SAMPLE.replace("65226; 146527.0;", "65226; 146527.0; 1.0;");
        let (line, msg) = hasi_err(&bad);
        assert_eq!(line, 2);
        assert!(msg.contains("5") && msg.contains("columns"), "{msg}");
        let (line, msg) = hasi_err(&HASI_SAMPLE.replace("165.6781", "hot"));
        assert_eq!(line, 3);
        assert!(msg.contains("temperature") && msg.contains("hot"), "{msg}");
        let (line, msg) = hasi_err(&HASI_SAMPLE.replace("0.0057393", "-0.0057393"));
        assert_eq!(line, 3);
        assert!(msg.contains("density"), "{msg}");
        let (line, msg) = hasi_err(&HASI_SAMPLE.replace("69906", "60000"));
        assert_eq!(line, 3);
        assert!(msg.contains("time"), "{msg}");
        let (line, _) = hasi_err(&HASI_SAMPLE.replace("65226", "65.2"));
        assert_eq!(line, 2);
        // The message names the file and the line.
        let e = parse_hasi_descent(&HASI_SAMPLE.replace("65226", "x"), Path::new("H.TAB"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("H.TAB:2:"), "{e}");
        assert!(e.contains("time `x`"), "{e}");
    }

    #[test]
    fn reads_zonal_wind_and_rejects_bad_rows() {
        let text = "2005-01-14T09:12:20.596           144.03633            98.00738             0.77428\r\n\
                    2005-01-14T11:39:14.142             0.00000             0.05486             0.09049\r\n";
        let rows = parse_zonal_wind(text, Path::new("Z.TAB")).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].utc, "2005-01-14T09:12:20.596");
        assert!((rows[0].altitude_m - 144_036.33).abs() < 1e-6);
        assert_eq!(rows[0].east_m_s, 98.00738);
        assert_eq!(rows[1].error_m_s, 0.09049);
        for (broken, what) in [
            (text.replace("09:12:20.596", "09:72:20.596"), "UTC"),
            (text.replace("98.00738", "98.00738 1.0"), "4 columns"),
            (text.replace("0.77428", "-0.77428"), "error"),
            (text.replace("144.03633", "NaN"), "finite"),
        ] {
            match parse_zonal_wind(&broken, Path::new("Z.TAB")).unwrap_err() {
                ValidateError::Row { line, message, .. } => {
                    assert_eq!(line, 1, "{message}");
                    assert!(message.contains(what), "{message} lacks {what}");
                }
                e => panic!("expected a row error, got {e}"),
            }
        }
        assert!(matches!(
            parse_zonal_wind(text.lines().next().unwrap(), Path::new("Z.TAB")),
            Err(ValidateError::Table { .. })
        ));
    }

    fn wind_row(z_m: f64, east: f64) -> ZonalWindRow {
        ZonalWindRow {
            utc: "2005-01-14T10:00:00.000".into(),
            altitude_m: z_m,
            east_m_s: east,
            error_m_s: 0.0,
        }
    }

    #[test]
    fn wind_table_sorts_and_averages_repeated_altitudes() {
        let rows = [
            wind_row(1000.0, 4.0),
            wind_row(0.0, 1.0),
            wind_row(0.0, -0.5),
            wind_row(0.0, 0.5),
        ];
        let w = dwe_wind(&rows).unwrap();
        // Hand calculation: (1 - 0.5 + 0.5) / 3 = 1/3 at 0 m; halfway to 4 m/s at 500 m.
        assert_eq!(w.rows().len(), 2);
        assert!((w.rows()[0].east_m_s - 1.0 / 3.0).abs() < 1e-12);
        assert!((w.wind_ned_m_s(500.0).y - (1.0 / 3.0 + 4.0) / 2.0).abs() < 1e-12);
        assert_eq!(w.wind_ned_m_s(500.0).x, 0.0);
    }

    fn hasi_row(t: f64, z: f64) -> HasiRow {
        HasiRow {
            time_s: t,
            altitude_m: z,
            pressure_pa: 1000.0,
            temperature_k: 100.0,
            density_kg_m3: 0.01 + 1e-6 * (10_000.0 - z),
        }
    }

    #[test]
    fn atmosphere_table_sorts_and_keeps_the_first_of_repeats() {
        let mut rows = vec![
            hasi_row(0.0, 300.0),
            hasi_row(1.0, 200.0),
            hasi_row(2.0, 100.0),
        ];
        let mut repeat = hasi_row(3.0, 200.0);
        repeat.density_kg_m3 = 1.0;
        rows.push(repeat);
        let atm = hasi_atmosphere(&rows).unwrap();
        let alts: Vec<f64> = atm.rows().iter().map(|r| r.altitude_m).collect();
        assert_eq!(alts, [100.0, 200.0, 300.0]);
        assert_eq!(atm.rows()[1].density_kg_m3, rows[1].density_kg_m3);
    }

    #[test]
    fn hasi_rate_and_data_drift_on_a_hand_profile() {
        // 10 m/s down from 10 km, one row every 5 s.
        let rows: Vec<HasiRow> = (0..=200)
            .map(|i| hasi_row(5.0 * i as f64, 10_000.0 - 50.0 * i as f64))
            .collect();
        for z in [9_000.0, 5_000.0, 120.0] {
            let rate = hasi_descent_rate_m_s(&rows, z).unwrap();
            assert!((rate - 10.0).abs() < 1e-9, "{rate}");
        }
        assert!(hasi_descent_rate_m_s(&rows, 20_000.0).is_none());
        // Constant 20 m/s east: 8 km -> 2 km takes 600 s, so 12 km at altitude; over the
        // ground the mean of R / (R + z) over 2-8 km is R ln((R + 8 km) / (R + 2 km)) / 6 km.
        let wind = TabulatedWind::new(vec![
            WindRow {
                altitude_m: 0.0,
                north_m_s: 0.0,
                east_m_s: 20.0,
            },
            WindRow {
                altitude_m: 20_000.0,
                north_m_s: 0.0,
                east_m_s: 20.0,
            },
        ])
        .unwrap();
        let at_alt =
            measured_profile_drift_m(&rows, &wind, 8_000.0, 2_000.0, DriftMeasure::AtAltitude);
        assert!((at_alt - 12_000.0).abs() < 1e-6, "{at_alt}");
        let ground = measured_profile_drift_m(&rows, &wind, 8_000.0, 2_000.0, DriftMeasure::Ground);
        let r = MEAN_RADIUS_M;
        let expected = 12_000.0 * r * ((r + 8_000.0) / (r + 2_000.0)).ln() / 6_000.0;
        assert!((ground - expected).abs() < 0.01, "{ground} vs {expected}");
    }

    #[test]
    fn lag_correction_of_a_linear_profile_is_a_shift_by_the_lag_length() {
        // u = 2 + 0.01 z: w = u - L du/dz = u - 0.01 L exactly (central difference of a line).
        let probe = TabulatedWind::new(
            [0.0, 1_000.0, 2_000.0, 3_000.0]
                .iter()
                .map(|&z| WindRow {
                    altitude_m: z,
                    north_m_s: 0.0,
                    east_m_s: 2.0 + 0.01 * z,
                })
                .collect(),
        )
        .unwrap();
        let w = probe_lag_corrected_wind(&probe, |_| 200.0).unwrap();
        for (r, p) in w.rows()[1..3].iter().zip(&probe.rows()[1..3]) {
            assert!((r.east_m_s - (p.east_m_s - 2.0)).abs() < 1e-9, "{r:?}");
            assert_eq!(r.north_m_s, 0.0);
        }
    }

    /// A drogue in a uniform shear lags by the lag length L = 2 (m / C_D A) / rho that
    /// `probe_lag_corrected_wind` removes: it carries the wind from L above, so between two
    /// altitudes it drifts `b L dz / V` further than the air it falls through.
    #[test]
    fn drogue_lags_a_shear_by_the_lag_length() {
        let (rho, m_per_cda, b) = (0.01, 7.1, 0.005);
        let lag_length = 2.0 * m_per_cda / rho; // 1420 m
        let env = Environment {
            // A 1e12 m scale height: uniform density for this purpose.
            atmosphere: AtmosphereModel::Exponential(Exponential::new(rho, 1e12).unwrap()),
            gravity: GravityModel::constant(1.35).unwrap(),
            wind: WindModel {
                profile: WindProfile::Table(
                    TabulatedWind::new(
                        [0.0, 30_000.0]
                            .iter()
                            .map(|&z| WindRow {
                                altitude_m: z,
                                north_m_s: 0.0,
                                east_m_s: b * z,
                            })
                            .collect(),
                    )
                    .unwrap(),
                ),
                meridional_m_s: 0.0,
            },
            density_scale: 1.0,
        };
        let config = ReplayConfig {
            main_mass_per_drag_area_kg_m2: m_per_cda,
            switch_time_s: 1e9,
            ..ReplayConfig::default()
        };
        let start = hasi_row(0.0, 20_000.0);
        let (z1, z2) = (15_000.0, 5_000.0);
        let f = fly_replay(&env, &start, &config, &[z1, z2]).unwrap();
        let (a, c) = (f.crossings[0].unwrap(), f.crossings[1].unwrap());
        let v = (z1 - z2) / (c.time_s - a.time_s);
        // The air's own drift along the same timeline: integral of b z dt = b (z1^2 - z2^2) / 2V.
        let air = b * (z1 * z1 - z2 * z2) / (2.0 * v);
        let excess = (c.path_east_m - a.path_east_m) - air;
        let expected = b * lag_length * (z1 - z2) / v; // ~1.6 km
        // 2%: the horizontal airspeed (~7 m/s of ~44) adds ~1.3% to |v_r|, shortening the lag.
        assert!(
            ((excess - expected) / expected).abs() < 0.02,
            "excess {excess} m, expected {expected} m"
        );
    }

    #[test]
    fn wind_is_laid_into_the_local_horizontal_and_arcs_follow_the_sphere() {
        // 3 degrees east of the target at 100 km.
        let theta = 3.0_f64.to_radians();
        let r = MEAN_RADIUS_M + 100_000.0;
        let p = frame::centre_ned_m() + Vector3::new(0.0, theta.sin(), -theta.cos()) * r;
        let e = EnvSample {
            density_kg_m3: 0.02,
            gravity_ned_m_s2: Vector3::zeros(),
            wind_ned_m_s: Vector3::new(0.0, 100.0, 0.0),
            wind_rate_ned_m_s2: Vector3::zeros(),
        };
        let w = with_local_horizontal_wind(e, &p).wind_ned_m_s;
        let up = -frame::local_down_ned(&p);
        assert!(w.dot(&up).abs() < 1e-9, "vertical part {}", w.dot(&up));
        assert!((w.norm() - 100.0).abs() < 1e-9);
        // Hand calculation: arc = R theta on the reference sphere, whatever the altitudes.
        let above_target = Vector3::new(0.0, 0.0, -50_000.0);
        assert!((east_arc_m(&above_target, &p) - MEAN_RADIUS_M * theta).abs() < 1e-6);
        assert!((east_arc_m(&p, &above_target) + MEAN_RADIUS_M * theta).abs() < 1e-6);
    }

    #[test]
    fn missing_folder_and_bad_settings_are_classified() {
        let e = load_huygens(Path::new("/nonexistent/huygens")).unwrap_err();
        assert!(e.is_input());
        assert!(e.to_string().contains("/nonexistent/huygens"));
        let data = HuygensData {
            dir: PathBuf::from("."),
            hasi: vec![
                hasi_row(0.0, 2_000.0),
                hasi_row(100.0, 1_000.0),
                hasi_row(200.0, 0.0),
            ],
            wind: vec![wind_row(0.0, 1.0), wind_row(2_000.0, 2.0)],
        };
        let config = ReplayConfig {
            stabilizer_mass_per_drag_area_kg_m2: -1.0,
            ..ReplayConfig::default()
        };
        let e = replay_huygens(&data, &config).unwrap_err();
        assert!(
            matches!(
                e,
                ValidateError::Model {
                    field: "stabilizer_mass_per_drag_area_kg_m2",
                    ..
                }
            ),
            "{e}"
        );
        assert!(!e.is_input());
    }

    /// The data files alone reproduce the published drift: Bird et al.'s 165.8 km is the DWE
    /// speed summed at altitude along the descent (not the ground arc, ~5 km shorter).
    #[test]
    fn data_files_reproduce_the_published_drift() {
        let Some(dir) = data_dir() else { return };
        let data = load_huygens(&dir).unwrap();
        assert_eq!(data.hasi.len(), 1816); // .LBL: ROWS = 1816
        assert_eq!(data.wind.len(), 2915); // .LBL: ROWS = 2915
        let wind = dwe_wind(&data.wind).unwrap();
        let top = wind.rows().last().unwrap().altitude_m;
        let d = measured_profile_drift_m(&data.hasi, &wind, top, 0.0, DriftMeasure::AtAltitude);
        assert!((d - MEASURED_DRIFT_M).abs() < 1_000.0, "{d}");
        let g = measured_profile_drift_m(&data.hasi, &wind, top, 0.0, DriftMeasure::Ground);
        assert!(d - g > 4_000.0 && d - g < 7_000.0, "{d} vs {g}");
        // HASI's own descent rates agree with the published ones to their last digit.
        for (z, published) in MEASURED_DESCENT_RATES {
            let rate = hasi_descent_rate_m_s(&data.hasi, z).unwrap();
            assert!(
                (rate - published).abs() < 0.06,
                "{z}: {rate} vs {published}"
            );
        }
    }

    #[test]
    fn replay_matches_huygens_and_the_step_is_converged() {
        let Some(dir) = data_dir() else { return };
        let data = load_huygens(&dir).unwrap();
        let r = replay_huygens(&data, &ReplayConfig::default()).unwrap();
        // Acceptance (data README 8869.8 s within 2%; Bird et al. 165.8 km within 3 km).
        assert!(
            r.time_error_fraction.abs() <= 0.02,
            "{}",
            r.time_error_fraction
        );
        assert!(r.drift_error_m.abs() <= 3_000.0, "{}", r.drift_error_m);
        assert!(r.passed);
        // The main canopy is released at T0 + 900 s near 111 km (PHYSICS.md section 5).
        assert!((r.switch_altitude_m - 111_000.0).abs() < 1_000.0);
        // The replay follows the HASI timeline: within 30 s at every published altitude.
        for rate in &r.rates {
            let hasi = rate.hasi_time_s.unwrap();
            assert!((rate.simulated_time_s - hasi).abs() < 30.0, "{rate:?}");
        }
        // Halving the 0.2 s step changes nothing at the scale of the comparison.
        assert!(r.step_check.descent_time_change_s.abs() < 0.01);
        assert!(r.step_check.drift_change_m.abs() < 1.0);
    }
}
