//! Titan atmosphere models: the corrected exponential fit and tabulated profiles (PHYSICS.md
//! sections 1 and 4).

use crate::error::{EnvError, check_positive, check_table_altitudes};

/// Density, temperature and pressure of the atmosphere as functions of altitude.
///
/// Altitude is in metres above Titan's reference sphere. Implementations must be cheap and
/// allocation-free: the integrator evaluates them several times per step.
pub trait Atmosphere {
    /// Air density, kg/m^3, at altitude `alt_m` (m).
    fn density_kg_m3(&self, alt_m: f64) -> f64;
    /// Air density, kg/m^3, and its logarithmic altitude derivative d ln(rho) / d alt, 1/m
    /// (minus one over the local scale height), at altitude `alt_m` (m): what a first-order
    /// expansion of the environment about a point needs ([`crate::LocalEnv`]).
    fn density_and_log_slope(&self, alt_m: f64) -> (f64, f64);
    /// Air temperature, K, at altitude `alt_m` (m), if the model knows it.
    fn temperature_k(&self, alt_m: f64) -> Option<f64>;
    /// Air pressure, Pa, at altitude `alt_m` (m), if the model knows it.
    fn pressure_pa(&self, alt_m: f64) -> Option<f64>;
}

/// Exponential density profile `rho = rho0 exp(-alt / H)`.
///
/// The default is the paper's eq. 2 with PHYSICS.md correction 1: 5.43 kg/m^3 and a 19.5 km
/// scale height (0.0512 per km, a fit to Huygens densities 0-60 km). It is within ~11% of
/// Huygens up to 45 km and poor above; prefer [`TabulatedAtmosphere::huygens`] there.
/// No temperature or pressure. Below the surface the density keeps growing with the formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponential {
    /// Density at zero altitude, kg/m^3.
    pub rho0_kg_m3: f64,
    /// Density scale height, m.
    pub scale_height_m: f64,
}

impl Exponential {
    /// Exponential profile with surface density `rho0_kg_m3` (kg/m^3) and scale height
    /// `scale_height_m` (m); both must be finite and positive.
    pub fn new(rho0_kg_m3: f64, scale_height_m: f64) -> Result<Self, EnvError> {
        check_positive("rho0_kg_m3", rho0_kg_m3)?;
        check_positive("scale_height_m", scale_height_m)?;
        Ok(Self {
            rho0_kg_m3,
            scale_height_m,
        })
    }
}

impl Default for Exponential {
    /// Corrected Yelle fit of PHYSICS.md correction 1: 5.43 kg/m^3, H = 19 500 m.
    fn default() -> Self {
        Self {
            rho0_kg_m3: 5.43,
            scale_height_m: 19_500.0,
        }
    }
}

impl Atmosphere for Exponential {
    #[inline]
    fn density_kg_m3(&self, alt_m: f64) -> f64 {
        self.rho0_kg_m3 * crate::fastmath::exp(-alt_m / self.scale_height_m)
    }
    #[inline]
    fn density_and_log_slope(&self, alt_m: f64) -> (f64, f64) {
        (self.density_kg_m3(alt_m), -1.0 / self.scale_height_m)
    }
    #[inline]
    fn temperature_k(&self, _alt_m: f64) -> Option<f64> {
        None
    }
    #[inline]
    fn pressure_pa(&self, _alt_m: f64) -> Option<f64> {
        None
    }
}

/// One row of a tabulated atmosphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereRow {
    /// Altitude above the reference sphere, m.
    pub altitude_m: f64,
    /// Air density, kg/m^3.
    pub density_kg_m3: f64,
    /// Air temperature, K (all rows or none).
    pub temperature_k: Option<f64>,
    /// Air pressure, Pa (all rows or none).
    pub pressure_pa: Option<f64>,
}

/// Smallest scale height, m, used to extrapolate beyond a table: keeps a steep pair of end rows
/// from sending the density to extremes within a few hundred metres.
const MIN_EXTRAPOLATION_SCALE_HEIGHT_M: f64 = 1_000.0;
/// Largest scale height, m, used to extrapolate beyond a table; also used when the end rows do
/// not decrease with altitude, so the extrapolation still decreases upward (gently).
const MAX_EXTRAPOLATION_SCALE_HEIGHT_M: f64 = 200_000.0;
/// Below the table the density grows at most by e^5 (~148x) over the bottom row.
const MAX_GROWTH_EXPONENT: f64 = 5.0;
/// Above the table the density falls at most by e^-300 under the top row, which stays a
/// normal, positive f64.
const MAX_DECAY_EXPONENT: f64 = 300.0;

/// Exponential continuation of a positive quantity beyond the table ends.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EndExtrapolation {
    /// 1 / scale height of the two bottom rows, 1/m.
    inv_h_bottom: f64,
    /// 1 / scale height of the two top rows, 1/m.
    inv_h_top: f64,
}

impl EndExtrapolation {
    fn new(alts: (f64, f64, f64, f64), values: (f64, f64, f64, f64)) -> Self {
        let (z0, z1, zm, zn) = alts;
        let (v0, v1, vm, vn) = values;
        Self {
            inv_h_bottom: 1.0 / clamped_scale_height(z1 - z0, v0, v1),
            inv_h_top: 1.0 / clamped_scale_height(zn - zm, vm, vn),
        }
    }

    #[inline]
    fn below(&self, value_bottom: f64, depth_below_m: f64) -> f64 {
        value_bottom
            * (depth_below_m * self.inv_h_bottom)
                .min(MAX_GROWTH_EXPONENT)
                .exp()
    }

    /// d ln(value) / d alt, 1/m, below the table at `depth_below_m` (0 where the growth cap
    /// holds the value).
    #[inline]
    fn log_slope_below(&self, depth_below_m: f64) -> f64 {
        if depth_below_m * self.inv_h_bottom < MAX_GROWTH_EXPONENT {
            -self.inv_h_bottom
        } else {
            0.0
        }
    }

    /// d ln(value) / d alt, 1/m, above the table at `height_above_m` (0 where the decay cap
    /// holds the value).
    #[inline]
    fn log_slope_above(&self, height_above_m: f64) -> f64 {
        if height_above_m * self.inv_h_top < MAX_DECAY_EXPONENT {
            -self.inv_h_top
        } else {
            0.0
        }
    }

    #[inline]
    fn above(&self, value_top: f64, height_above_m: f64) -> f64 {
        value_top
            * (-height_above_m * self.inv_h_top)
                .max(-MAX_DECAY_EXPONENT)
                .exp()
    }
}

/// Scale height, m, of a quantity going from `lower` to `upper` over `dz` metres, clamped to
/// [`MIN_EXTRAPOLATION_SCALE_HEIGHT_M`, `MAX_EXTRAPOLATION_SCALE_HEIGHT_M`].
fn clamped_scale_height(dz: f64, lower: f64, upper: f64) -> f64 {
    let ln_ratio = (lower / upper).ln();
    if ln_ratio > 0.0 {
        (dz / ln_ratio).clamp(
            MIN_EXTRAPOLATION_SCALE_HEIGHT_M,
            MAX_EXTRAPOLATION_SCALE_HEIGHT_M,
        )
    } else {
        MAX_EXTRAPOLATION_SCALE_HEIGHT_M
    }
}

/// Where an altitude falls relative to a table.
enum Locate {
    Below(f64),
    Inside(usize, f64),
    Above(f64),
}

/// A tabulated atmosphere: density (and optionally temperature and pressure) at increasing
/// altitudes.
///
/// Inside the table density and pressure are interpolated log-linearly (exact for an
/// isothermal layer) and temperature linearly. Outside the table:
/// - density and pressure continue exponentially with the scale height of the two end rows,
///   clamped to 1-200 km (200 km if the end rows do not decrease upward); the continuation is
///   capped at e^5 times the bottom row below the table and at e^-300 times the top row above,
///   so any finite altitude gives a finite, positive value, non-increasing with altitude when
///   the table's densities are;
/// - temperature is held at the end row's value.
///
/// A NaN altitude gives NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedAtmosphere {
    rows: Vec<AtmosphereRow>,
    /// Per interval i: d ln(rho) / dz between rows i and i+1, 1/m.
    density_log_slope: Vec<f64>,
    /// Per interval i: d ln(p) / dz, 1/m; empty if the table has no pressure.
    pressure_log_slope: Vec<f64>,
    /// Per interval i: dT / dz, K/m; empty if the table has no temperature.
    temperature_slope: Vec<f64>,
    density_ends: EndExtrapolation,
    pressure_ends: Option<EndExtrapolation>,
}

const ATMO_TABLE: &str = "atmosphere table";

fn row_error(row: usize, field: &'static str, reason: String) -> EnvError {
    EnvError::InvalidRow {
        table: ATMO_TABLE,
        row,
        field,
        reason,
    }
}

/// Checks an optional positive column that must be present in all rows or none.
fn check_optional_column(
    rows: &[AtmosphereRow],
    field: &'static str,
    get: impl Fn(&AtmosphereRow) -> Option<f64>,
) -> Result<bool, EnvError> {
    let present = get(&rows[0]).is_some();
    for (i, r) in rows.iter().enumerate() {
        match get(r) {
            Some(v) if !(v.is_finite() && v > 0.0) => {
                return Err(row_error(
                    i,
                    field,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
            Some(_) if !present => {
                return Err(row_error(
                    i,
                    field,
                    "is given but row 0 has none (all rows or none)".into(),
                ));
            }
            None if present => {
                return Err(row_error(
                    i,
                    field,
                    "is missing but row 0 has one (all rows or none)".into(),
                ));
            }
            _ => {}
        }
    }
    Ok(present)
}

impl TabulatedAtmosphere {
    /// Builds a table from `rows` (at least 2, strictly increasing `altitude_m`, finite
    /// positive density; temperature and pressure finite positive and given in all rows or
    /// none). Errors name the 0-based row and the field.
    pub fn new(rows: Vec<AtmosphereRow>) -> Result<Self, EnvError> {
        check_table_altitudes(ATMO_TABLE, &rows, |r| r.altitude_m)?;
        for (i, r) in rows.iter().enumerate() {
            if !(r.density_kg_m3.is_finite() && r.density_kg_m3 > 0.0) {
                return Err(row_error(
                    i,
                    "density_kg_m3",
                    format!("must be finite and > 0, got {}", r.density_kg_m3),
                ));
            }
        }
        let has_t = check_optional_column(&rows, "temperature_k", |r| r.temperature_k)?;
        let has_p = check_optional_column(&rows, "pressure_pa", |r| r.pressure_pa)?;

        let slopes = |get: &dyn Fn(&AtmosphereRow) -> f64, log: bool| -> Vec<f64> {
            rows.windows(2)
                .map(|w| {
                    let dz = w[1].altitude_m - w[0].altitude_m;
                    if log {
                        (get(&w[1]) / get(&w[0])).ln() / dz
                    } else {
                        (get(&w[1]) - get(&w[0])) / dz
                    }
                })
                .collect()
        };
        let density_log_slope = slopes(&|r| r.density_kg_m3, true);
        let pressure_log_slope = if has_p {
            slopes(&|r| r.pressure_pa.unwrap_or(1.0), true)
        } else {
            Vec::new()
        };
        let temperature_slope = if has_t {
            slopes(&|r| r.temperature_k.unwrap_or(0.0), false)
        } else {
            Vec::new()
        };

        let n = rows.len();
        let alts = (
            rows[0].altitude_m,
            rows[1].altitude_m,
            rows[n - 2].altitude_m,
            rows[n - 1].altitude_m,
        );
        let ends = |get: &dyn Fn(&AtmosphereRow) -> f64| {
            EndExtrapolation::new(
                alts,
                (
                    get(&rows[0]),
                    get(&rows[1]),
                    get(&rows[n - 2]),
                    get(&rows[n - 1]),
                ),
            )
        };
        let density_ends = ends(&|r| r.density_kg_m3);
        let pressure_ends = has_p.then(|| ends(&|r| r.pressure_pa.unwrap_or(1.0)));

        Ok(Self {
            rows,
            density_log_slope,
            pressure_log_slope,
            temperature_slope,
            density_ends,
            pressure_ends,
        })
    }

    /// The Huygens/HASI descent profile at 0-140 km (PHYSICS.md section 4): density (kg/m^3)
    /// and temperature (K) as tabulated there, pressure (Pa) read off the same product.
    ///
    /// Pressures come from the PDS product HASI_L4_ATMO_PROFILE_DESCEN (data set
    /// HP-SSA-HASI-2-3-4-MISSION-V1.1, Fulchignoni et al. 2005), interpolated log-linearly
    /// between the two samples bracketing each altitude (5 and 40 km fall on samples; 0 km is
    /// continued from the 3 m and 24 m samples) and rounded to the product's 1 Pa resolution.
    pub fn huygens() -> Self {
        // (altitude km, density kg/m^3, temperature K, pressure Pa)
        const HUYGENS: [(f64, f64, f64, f64); 11] = [
            (0.0, 5.345, 93.5, 146_659.0),
            (5.0, 4.385, 88.2, 114_124.0),
            (10.0, 3.525, 83.9, 87_505.0),
            (20.0, 2.181, 77.2, 49_742.0),
            (30.0, 1.266, 72.3, 27_213.0),
            (40.0, 0.6927, 70.5, 14_533.0),
            (60.0, 0.1853, 75.8, 4_212.0),
            (80.0, 0.0477, 125.8, 1_779.0),
            (100.0, 0.0227, 141.9, 951.0),
            (120.0, 0.01186, 155.7, 540.0),
            (140.0, 0.00682, 161.4, 322.0),
        ];
        let rows = HUYGENS
            .iter()
            .map(|&(z_km, rho, t, p)| AtmosphereRow {
                altitude_m: z_km * 1000.0,
                density_kg_m3: rho,
                temperature_k: Some(t),
                pressure_pa: Some(p),
            })
            .collect();
        // The constant rows above satisfy every check of `new`.
        Self::new(rows).expect("built-in Huygens atmosphere table is valid")
    }

    /// The table's rows, in increasing altitude.
    pub fn rows(&self) -> &[AtmosphereRow] {
        &self.rows
    }

    #[inline]
    fn locate(&self, alt_m: f64) -> Locate {
        let first = &self.rows[0];
        let last = &self.rows[self.rows.len() - 1];
        if alt_m < first.altitude_m {
            Locate::Below(first.altitude_m - alt_m)
        } else if alt_m >= last.altitude_m {
            Locate::Above(alt_m - last.altitude_m)
        } else if alt_m >= first.altitude_m {
            // rows[i].altitude <= alt < rows[i+1].altitude; i in 0..n-1 given the checks above.
            let i = self.rows.partition_point(|r| r.altitude_m <= alt_m) - 1;
            Locate::Inside(i, alt_m - self.rows[i].altitude_m)
        } else {
            // NaN altitude: propagate it.
            Locate::Inside(0, f64::NAN)
        }
    }
}

impl Atmosphere for TabulatedAtmosphere {
    #[inline]
    fn density_kg_m3(&self, alt_m: f64) -> f64 {
        match self.locate(alt_m) {
            Locate::Below(d) => self.density_ends.below(self.rows[0].density_kg_m3, d),
            Locate::Above(h) => self
                .density_ends
                .above(self.rows[self.rows.len() - 1].density_kg_m3, h),
            Locate::Inside(i, dz) => {
                self.rows[i].density_kg_m3 * crate::fastmath::exp(self.density_log_slope[i] * dz)
            }
        }
    }

    #[inline]
    fn density_and_log_slope(&self, alt_m: f64) -> (f64, f64) {
        let rho = self.density_kg_m3(alt_m);
        let slope = match self.locate(alt_m) {
            Locate::Below(d) => self.density_ends.log_slope_below(d),
            Locate::Above(h) => self.density_ends.log_slope_above(h),
            Locate::Inside(i, dz) => {
                if dz.is_nan() {
                    f64::NAN
                } else {
                    self.density_log_slope[i]
                }
            }
        };
        (rho, slope)
    }

    #[inline]
    fn temperature_k(&self, alt_m: f64) -> Option<f64> {
        if self.temperature_slope.is_empty() {
            return None;
        }
        let n = self.rows.len();
        match self.locate(alt_m) {
            Locate::Below(_) => self.rows[0].temperature_k,
            Locate::Above(_) => self.rows[n - 1].temperature_k,
            Locate::Inside(i, dz) => self.rows[i]
                .temperature_k
                .map(|t| t + self.temperature_slope[i] * dz),
        }
    }

    #[inline]
    fn pressure_pa(&self, alt_m: f64) -> Option<f64> {
        let ends = self.pressure_ends.as_ref()?;
        let n = self.rows.len();
        match self.locate(alt_m) {
            Locate::Below(d) => self.rows[0].pressure_pa.map(|p| ends.below(p, d)),
            Locate::Above(h) => self.rows[n - 1].pressure_pa.map(|p| ends.above(p, h)),
            Locate::Inside(i, dz) => self.rows[i]
                .pressure_pa
                .map(|p| p * (self.pressure_log_slope[i] * dz).exp()),
        }
    }
}

/// The atmosphere model chosen for a run, dispatched statically.
#[derive(Debug, Clone, PartialEq)]
pub enum AtmosphereModel {
    /// Exponential fit.
    Exponential(Exponential),
    /// Tabulated profile.
    Table(TabulatedAtmosphere),
}

impl Default for AtmosphereModel {
    /// The corrected exponential fit, [`Exponential::default`].
    fn default() -> Self {
        Self::Exponential(Exponential::default())
    }
}

impl Atmosphere for AtmosphereModel {
    #[inline]
    fn density_kg_m3(&self, alt_m: f64) -> f64 {
        match self {
            Self::Exponential(m) => m.density_kg_m3(alt_m),
            Self::Table(m) => m.density_kg_m3(alt_m),
        }
    }
    #[inline]
    fn density_and_log_slope(&self, alt_m: f64) -> (f64, f64) {
        match self {
            Self::Exponential(m) => m.density_and_log_slope(alt_m),
            Self::Table(m) => m.density_and_log_slope(alt_m),
        }
    }
    #[inline]
    fn temperature_k(&self, alt_m: f64) -> Option<f64> {
        match self {
            Self::Exponential(m) => m.temperature_k(alt_m),
            Self::Table(m) => m.temperature_k(alt_m),
        }
    }
    #[inline]
    fn pressure_pa(&self, alt_m: f64) -> Option<f64> {
        match self {
            Self::Exponential(m) => m.pressure_pa(alt_m),
            Self::Table(m) => m.pressure_pa(alt_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(z: f64, rho: f64) -> AtmosphereRow {
        AtmosphereRow {
            altitude_m: z,
            density_kg_m3: rho,
            temperature_k: None,
            pressure_pa: None,
        }
    }

    #[test]
    fn log_slope_is_the_derivative_of_ln_density() {
        // Central differences of ln(rho) over +-1 m, away from the table's rows (kinks) and
        // the extrapolation caps; exact for the exponential (-1 / H) and for log-linear rows.
        let table = AtmosphereModel::Table(TabulatedAtmosphere::huygens());
        let exp = AtmosphereModel::default();
        for (m, z) in [
            (&exp, 12_345.0),
            (&exp, -50.0),
            (&table, 12_345.0),
            (&table, 123_456.0),
            (&table, -20.0),
            (&table, 1.0e7),
            (&table, 1.0e9),
        ] {
            let (rho, k) = m.density_and_log_slope(z);
            assert_eq!(rho, m.density_kg_m3(z));
            let fd = (m.density_kg_m3(z + 1.0).ln() - m.density_kg_m3(z - 1.0).ln()) / 2.0;
            assert!(
                (k - fd).abs() <= 1e-9 * k.abs().max(1e-6),
                "z {z}: {k} vs {fd}"
            );
        }
        assert_eq!(exp.density_and_log_slope(0.0).1, -1.0 / 19_500.0);
        // Far above the table the decay cap holds the density: zero slope.
        let (_, k) = table.density_and_log_slope(1.0e9);
        assert_eq!(k, 0.0);
        assert!(table.density_and_log_slope(20_000.0).1 < -1.0 / 60_000.0);
    }

    #[test]
    fn exponential_matches_formula() {
        // Hand calculation of 5.43 exp(-z / 19.5 km) (PHYSICS.md correction 1).
        let m = Exponential::default();
        assert_eq!(m.density_kg_m3(0.0), 5.43);
        let at_h = 5.43 / std::f64::consts::E; // 1.99760 at one scale height
        assert!((m.density_kg_m3(19_500.0) - at_h).abs() < 1e-12);
        // 5.43 exp(-40/19.5) = 5.43 * 0.128568 = 0.698127
        assert!((m.density_kg_m3(40_000.0) - 0.698_127).abs() < 1e-5);
        assert!(m.temperature_k(0.0).is_none() && m.pressure_pa(0.0).is_none());
    }

    #[test]
    fn exponential_rejects_bad_values() {
        let e = Exponential::new(5.43, 0.0).unwrap_err();
        assert!(e.to_string().contains("scale_height_m"), "{e}");
        let e = Exponential::new(f64::NAN, 19_500.0).unwrap_err();
        assert!(e.to_string().contains("rho0_kg_m3"), "{e}");
        assert!(Exponential::new(5.0, 20_000.0).is_ok());
    }

    #[test]
    fn exponential_within_11_percent_of_huygens_rows_to_40_km() {
        // PHYSICS.md section 4: "within about 11% of Huygens up to 45 km".
        let m = Exponential::default();
        for r in TabulatedAtmosphere::huygens().rows() {
            if r.altitude_m <= 45_000.0 {
                let rel = m.density_kg_m3(r.altitude_m) / r.density_kg_m3 - 1.0;
                assert!(rel.abs() < 0.11, "z = {} rel = {rel}", r.altitude_m);
            }
        }
    }

    #[test]
    fn table_reproduces_rows_exactly() {
        let t = TabulatedAtmosphere::huygens();
        for r in t.rows() {
            assert_eq!(t.density_kg_m3(r.altitude_m), r.density_kg_m3);
            assert_eq!(t.temperature_k(r.altitude_m), r.temperature_k);
            assert_eq!(t.pressure_pa(r.altitude_m), r.pressure_pa);
        }
    }

    #[test]
    fn table_interpolates_log_linearly_at_midpoint() {
        let t = TabulatedAtmosphere::huygens();
        // Midpoint of 10 and 20 km: geometric mean sqrt(3.525 * 2.181) = 2.772729 kg/m^3;
        // temperature the arithmetic mean (83.9 + 77.2) / 2 = 80.55 K;
        // pressure sqrt(87505 * 49742) = 65974.80 Pa.
        assert!((t.density_kg_m3(15_000.0) - 2.772_729).abs() < 1e-6);
        assert!((t.temperature_k(15_000.0).unwrap() - 80.55).abs() < 1e-9);
        assert!((t.pressure_pa(15_000.0).unwrap() - 65_974.80).abs() < 0.01);
        // A quarter of the way from 40 to 60 km: 0.6927 (0.1853/0.6927)^0.25 = 0.498170.
        assert!((t.density_kg_m3(45_000.0) - 0.498_170).abs() < 1e-6);
    }

    #[test]
    fn extrapolation_is_finite_positive_and_monotone() {
        let t = TabulatedAtmosphere::huygens();
        let mut prev = f64::INFINITY;
        let mut z = -1.0e7;
        while z < 1.0e8 {
            let rho = t.density_kg_m3(z);
            let p = t.pressure_pa(z).unwrap();
            let temp = t.temperature_k(z).unwrap();
            assert!(rho.is_finite() && rho > 0.0, "rho({z}) = {rho}");
            assert!(p.is_finite() && p > 0.0, "p({z}) = {p}");
            assert!(rho <= prev, "density increased at {z}");
            // Linear interpolation and held ends stay within the table's 70.5-161.4 K.
            assert!((70.5..=161.4).contains(&temp), "T({z}) = {temp}");
            prev = rho;
            z += if z.abs() < 300_000.0 { 250.0 } else { 1.0e5 };
        }
        // Held temperatures at the ends.
        assert_eq!(t.temperature_k(-500.0), Some(93.5));
        assert_eq!(t.temperature_k(300_000.0), Some(161.4));
        // Above 140 km the continuation uses the 120-140 km scale height:
        // H = 20 km / ln(0.01186 / 0.00682) = 36.15 km, so rho(150 km) = 0.00682 exp(-10/36.15).
        let h = 20_000.0 / (0.01186_f64 / 0.00682).ln();
        let expected = 0.00682 * (-10_000.0 / h).exp();
        assert!((t.density_kg_m3(150_000.0) - expected).abs() < 1e-12);
    }

    #[test]
    fn extrapolation_of_rising_end_rows_still_decreases_upward() {
        // End rows that increase with altitude: the continuation falls with the 200 km cap.
        let t = TabulatedAtmosphere::new(vec![row(0.0, 1.0), row(1000.0, 2.0)]).unwrap();
        assert!(t.density_kg_m3(5_000.0) < 2.0);
        assert!(t.density_kg_m3(-5_000.0) > 1.0);
        assert!(t.density_kg_m3(-1.0e9).is_finite());
        assert!(t.density_kg_m3(1.0e12) > 0.0);
    }

    #[test]
    fn validation_names_row_and_field() {
        let e = TabulatedAtmosphere::new(vec![row(0.0, 1.0)]).unwrap_err();
        assert!(matches!(e, EnvError::TooFewRows { rows: 1, .. }), "{e}");

        let e = TabulatedAtmosphere::new(vec![row(0.0, 1.0), row(10.0, 0.9), row(10.0, 0.8)])
            .unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 2,
                    field: "altitude_m",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("row 2"), "{e}");

        let e = TabulatedAtmosphere::new(vec![row(0.0, 1.0), row(f64::NAN, 0.9)]).unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 1,
                    field: "altitude_m",
                    ..
                }
            ),
            "{e}"
        );

        let e = TabulatedAtmosphere::new(vec![row(0.0, 1.0), row(10.0, -0.9)]).unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 1,
                    field: "density_kg_m3",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("density_kg_m3"), "{e}");

        let e = TabulatedAtmosphere::new(vec![row(0.0, f64::NAN), row(10.0, 0.9)]).unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 0,
                    field: "density_kg_m3",
                    ..
                }
            ),
            "{e}"
        );

        let mut rows = vec![row(0.0, 1.0), row(10.0, 0.9), row(20.0, 0.8)];
        rows[0].temperature_k = Some(90.0);
        rows[1].temperature_k = Some(89.0);
        let e = TabulatedAtmosphere::new(rows.clone()).unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 2,
                    field: "temperature_k",
                    ..
                }
            ),
            "{e}"
        );
        rows[2].temperature_k = Some(88.0);
        rows[1].pressure_pa = Some(-3.0);
        let e = TabulatedAtmosphere::new(rows).unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 1,
                    field: "pressure_pa",
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn table_without_optional_columns_returns_none() {
        let t = TabulatedAtmosphere::new(vec![row(0.0, 1.0), row(1000.0, 0.5)]).unwrap();
        assert!(t.temperature_k(500.0).is_none());
        assert!(t.pressure_pa(500.0).is_none());
        // Log-linear midpoint: sqrt(1 * 0.5).
        assert!((t.density_kg_m3(500.0) - 0.5_f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn model_enum_dispatches() {
        let e = AtmosphereModel::default();
        assert_eq!(
            e.density_kg_m3(1234.0),
            Exponential::default().density_kg_m3(1234.0)
        );
        let t = AtmosphereModel::Table(TabulatedAtmosphere::huygens());
        assert_eq!(t.density_kg_m3(40_000.0), 0.6927);
        assert_eq!(t.temperature_k(40_000.0), Some(70.5));
        assert_eq!(t.pressure_pa(40_000.0), Some(14_533.0));
    }
}
