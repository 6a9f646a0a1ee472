//! Tabulated atmospheres: log-linear interpolation inside the table, bounded exponential
//! continuation beyond its ends, and the built-in Huygens/HASI profile.

use super::Atmosphere;
use crate::error::{EnvError, check_table_altitudes};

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

    /// The Huygens/HASI descent profile at 0-140 km (docs/physics.md section 4): density (kg/m^3)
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
}
