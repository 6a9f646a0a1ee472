//! Validation against Huygens' own descent (PHYSICS.md sections 4-5): readers for the public
//! PDS products in `data/huygens/` and a replay of the parachute descent through the measured
//! atmosphere and winds, compared with what the probe did.
//!
//! The replay flies the drag-area point mass of [`parafoil_dyn::drogue`] (main canopy
//! m/(C_D A) = 7.1 kg/m^2 until T0 + 900 s, then the stabilizer, 41.6 kg/m^2) through
//! - the HASI descent profile (`HASI_L4_ATMO_PROFILE_DESCEN.TAB`, 146.8 km to 3 m) as a
//!   [`TabulatedAtmosphere`],
//! - the Doppler Wind Experiment zonal winds (`ZONALWIND.TAB`, 144 km to the surface) as a
//!   [`TabulatedWind`] (north 0; the 4.6-13.1 km gap bridged linearly),
//! - inverse-square gravity,
//!
//! and reports the descent time, the eastward drift and the descent rates next to the measured
//! values. Physics crates read no files; this module is where the PDS tables are parsed.
//!
//! Start: the first HASI descent row (T0 + 60.5 s, 146.8 km), at terminal speed, moving with the
//! wind. The probe's first minute (pilot chute at ~157 km and 325 m/s, main canopy inflation) is
//! a deceleration the terminal-speed model does not describe; starting from the first measured
//! state keeps it out of the comparison, and keeps the replay inside the measured density
//! table (the HASI top rows are noisy, so the table's exponential continuation above 146.8 km
//! would use a 200 km scale height instead of Titan's ~40 km).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use parafoil_dyn::drogue::{
    DrogueParams, DrogueState, HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2,
    HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2, rk4_step,
};
use serde::Serialize;
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{
    AtmosphereModel, AtmosphereRow, EnvError, EnvSample, EnvSampler, Environment, GravityModel,
    TabulatedAtmosphere, TabulatedWind, WindModel, WindProfile, WindRow, frame,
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

/// Eastward ground drift (m) implied by the measurements alone: the DWE wind carried along the
/// HASI time-altitude history, `integral of w(z(t)) R / (R + z) dt` (the factor maps the
/// speed at altitude onto the surface arc), from the time the profile crosses `from_alt_m` down
/// to `to_alt_m` (m; below the last HASI row the last row's rate is held to the ground).
/// Assumes the probe moved with the wind, which it did to within its ~1 m/s response lag.
pub fn measured_profile_drift_m(
    hasi: &[HasiRow],
    wind: &TabulatedWind,
    from_alt_m: f64,
    to_alt_m: f64,
) -> f64 {
    use titan_env::WindField;
    let ground_speed = |z: f64| wind.wind_ned_m_s(z).y * MEAN_RADIUS_M / (MEAN_RADIUS_M + z);
    let mut drift = 0.0;
    for w in hasi.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (hi, lo) = (a.altitude_m.min(from_alt_m), b.altitude_m.max(to_alt_m));
        if hi <= lo || a.altitude_m <= b.altitude_m {
            continue;
        }
        // Time spent between `hi` and `lo` inside this row interval, at its constant rate.
        let rate = (a.altitude_m - b.altitude_m) / (b.time_s - a.time_s);
        let dt = (hi - lo) / rate;
        // Trapezoid over the interval is exact enough at HASI's 4.7 s sampling.
        drift += 0.5 * (ground_speed(hi) + ground_speed(lo)) * dt;
    }
    let last = &hasi[hasi.len() - 1];
    if last.altitude_m > to_alt_m && hasi.len() >= 2 {
        let prev = &hasi[hasi.len() - 2];
        let rate = (prev.altitude_m - last.altitude_m) / (last.time_s - prev.time_s);
        let hi = last.altitude_m.min(from_alt_m);
        if rate > 0.0 && hi > to_alt_m {
            drift += 0.5 * (ground_speed(hi) + ground_speed(to_alt_m)) * (hi - to_alt_m) / rate;
        }
    }
    drift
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

/// A simulated descent rate next to Huygens' at one altitude.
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
    /// Simulated eastward ground drift from the first wind sample altitude to impact, m.
    pub drift_m: f64,
    /// Measured drift, m ([`MEASURED_DRIFT_M`]).
    pub measured_drift_m: f64,
    /// Simulated minus measured drift, m.
    pub drift_error_m: f64,
    /// Simulated drift from the first wind sample altitude down to 40 km, m.
    pub drift_above_40km_m: f64,
    /// Measured drift above 40 km, m ([`MEASURED_DRIFT_ABOVE_40KM_M`]).
    pub measured_drift_above_40km_m: f64,
    /// Drift from the same altitude implied by the HASI timeline and the DWE winds alone
    /// ([`measured_profile_drift_m`]), m: what the data give without the parachute model.
    pub data_drift_m: f64,
    /// Same as `data_drift_m` above 40 km, m.
    pub data_drift_above_40km_m: f64,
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
}

/// The environment the replay flies through: HASI atmosphere, inverse-square gravity, DWE
/// zonal wind, density scale 1.
pub fn huygens_environment(data: &HuygensData) -> Result<Environment, ValidateError> {
    let table_err = |path: PathBuf| {
        move |e: EnvError| ValidateError::Table {
            path,
            message: e.to_string(),
        }
    };
    let atmosphere =
        hasi_atmosphere(&data.hasi).map_err(table_err(data.dir.join(HASI_DESCENT_FILE)))?;
    let wind = dwe_wind(&data.wind).map_err(table_err(data.dir.join(ZONAL_WIND_FILE)))?;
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

/// Raw outcome of one replay.
struct Flight {
    start_speed_m_s: f64,
    switch_altitude_m: f64,
    impact_time_s: f64,
    impact_position_ned_m: Vector3<f64>,
    impact_vertical_speed_m_s: f64,
    /// Crossings of the requested altitudes, in the order requested (`None` if never crossed).
    crossings: Vec<Option<(f64, Vector3<f64>, f64)>>,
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
        for (mark, slot) in marks.iter().zip(crossings.iter_mut()) {
            if slot.is_none() && alt >= *mark && next_alt < *mark {
                let f = (alt - mark) / (alt - next_alt);
                let p = s.position_ned_m.lerp(&next.position_ned_m, f);
                let v = s.velocity_ned_m_s.lerp(&next.velocity_ned_m_s, f);
                *slot = Some((t + f * h, p, -frame::climb_rate_m_s(&p, &v)));
            }
        }
        if next_alt <= 0.0 {
            let f = alt / (alt - next_alt);
            let p = s.position_ned_m.lerp(&next.position_ned_m, f);
            let v = s.velocity_ned_m_s.lerp(&next.velocity_ned_m_s, f);
            return Ok(Flight {
                start_speed_m_s: vt,
                switch_altitude_m,
                impact_time_s: t + f * h,
                impact_position_ned_m: p,
                impact_vertical_speed_m_s: -frame::climb_rate_m_s(&p, &v),
                crossings,
            });
        }
        s = next;
        alt = next_alt;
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
    let env = huygens_environment(data)?;
    let wind_table = match &env.wind.profile {
        WindProfile::Table(w) => w,
        _ => unreachable!("huygens_environment builds a wind table"),
    };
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
        let from = flight.crossings[0].map_or(Vector3::zeros(), |c| c.1);
        let drift = east_arc_m(&from, &flight.impact_position_ned_m);
        let above_40 = flight.crossings[1].map_or(f64::NAN, |c| east_arc_m(&from, &c.1));
        (drift, above_40)
    };
    let flight = fly_replay(&env, &start, config, &marks)?;
    let (drift_m, drift_above_40km_m) = summarise(&flight);

    let half = ReplayConfig {
        step_s: 0.5 * config.step_s,
        ..*config
    };
    let fine = fly_replay(&env, &start, &half, &marks)?;
    let (fine_drift_m, _) = summarise(&fine);

    let rates = MEASURED_DESCENT_RATES
        .iter()
        .zip(&flight.crossings[2..])
        .map(|(&(z, published), c)| RateComparison {
            altitude_m: z,
            simulated_m_s: c.map_or(f64::NAN, |c| c.2),
            published_m_s: published,
            hasi_m_s: hasi_descent_rate_m_s(&data.hasi, z),
        })
        .collect();

    let time_error_fraction =
        (flight.impact_time_s - MEASURED_DESCENT_TIME_S) / MEASURED_DESCENT_TIME_S;
    let drift_error_m = drift_m - MEASURED_DRIFT_M;
    let time_pass = time_error_fraction.abs() <= TIME_TOLERANCE_FRACTION;
    let drift_pass = drift_error_m.abs() <= DRIFT_TOLERANCE_M;
    Ok(ReplayResult {
        config: *config,
        start_time_s: start.time_s,
        start_altitude_m: start.altitude_m,
        start_speed_m_s: flight.start_speed_m_s,
        switch_altitude_m: flight.switch_altitude_m,
        wind_top_altitude_m,
        descent_time_s: flight.impact_time_s,
        measured_descent_time_s: MEASURED_DESCENT_TIME_S,
        time_error_fraction,
        drift_m,
        measured_drift_m: MEASURED_DRIFT_M,
        drift_error_m,
        drift_above_40km_m,
        measured_drift_above_40km_m: MEASURED_DRIFT_ABOVE_40KM_M,
        data_drift_m: measured_profile_drift_m(&data.hasi, wind_table, drift_from_m, 0.0),
        data_drift_above_40km_m: measured_profile_drift_m(
            &data.hasi,
            wind_table,
            drift_from_m,
            DRIFT_SPLIT_ALTITUDE_M,
        ),
        rates,
        impact_vertical_speed_m_s: flight.impact_vertical_speed_m_s,
        measured_impact_speed_m_s: MEASURED_IMPACT_SPEED_M_S,
        time_pass,
        drift_pass,
        passed: time_pass && drift_pass,
        step_check: StepCheck {
            half_step_s: half.step_s,
            descent_time_change_s: fine.impact_time_s - flight.impact_time_s,
            drift_change_m: fine_drift_m - drift_m,
        },
    })
}
