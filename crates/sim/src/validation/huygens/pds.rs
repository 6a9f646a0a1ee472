//! Readers of the Huygens PDS tables (HASI descent profile, DWE zonal wind), the tables the
//! replay flies through, and what the measurements say on their own (descent rates, drift).

use std::path::Path;

use serde::Serialize;
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{AtmosphereRow, EnvError, TabulatedAtmosphere, TabulatedWind, WindRow};

use super::{HASI_RATE_HALF_WINDOW_S, ValidateError};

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
    at_least_two(rows, path)
}

/// `rows` if a table of them can be interpolated (two rows at least), else the error naming
/// the file at `path`.
fn at_least_two<R>(rows: Vec<R>, path: &Path) -> Result<Vec<R>, ValidateError> {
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
    at_least_two(rows, path)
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
pub(super) fn hasi_crossing_time_s(rows: &[HasiRow], alt_m: f64) -> Option<f64> {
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

/// Altitude (m) of the HASI profile at `time_s` (s after T0), linear between rows, held
/// beyond the ends.
pub(super) fn hasi_altitude_at_m(rows: &[HasiRow], time_s: f64) -> f64 {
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
