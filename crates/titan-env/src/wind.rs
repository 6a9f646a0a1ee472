//! Mean wind profiles: the corrected Lorenz logistic (docs/physics.md correction 2) and tabulated
//! profiles such as the Huygens Doppler winds (docs/physics.md section 4).
//!
//! Winds are expressed in the target NED axes (x north, y east, z down). The mean winds are
//! horizontal; their vertical component is zero.

use nalgebra::Vector3;

use crate::error::{EnvError, check_finite, check_positive, check_table_altitudes};

/// A mean wind field that depends on altitude only.
///
/// Implementors provide the value and the gradient together (one exponential or one table
/// search serves both on the sampling hot path); the single-quantity methods derive from it.
pub trait WindField {
    /// Mean wind velocity, m/s, NED, and its derivative with respect to altitude, (m/s)/m,
    /// NED, at altitude `alt_m` (m above the reference sphere). Multiply the gradient by the
    /// climb rate to get the wind rate seen by a moving vehicle.
    fn wind_and_gradient_ned(&self, alt_m: f64) -> (Vector3<f64>, Vector3<f64>);
    /// Mean wind velocity, m/s, NED, at altitude `alt_m` (m).
    #[inline]
    fn wind_ned_m_s(&self, alt_m: f64) -> Vector3<f64> {
        self.wind_and_gradient_ned(alt_m).0
    }
    /// Derivative of [`WindField::wind_ned_m_s`] with respect to altitude, (m/s)/m, NED.
    #[inline]
    fn wind_gradient_ned(&self, alt_m: f64) -> Vector3<f64> {
        self.wind_and_gradient_ned(alt_m).1
    }
}

/// Eastward logistic zonal wind `W = W300 / (1 + exp((z0 - z) / L))` (Lorenz et al. form with
/// the sign of docs/physics.md correction 2).
///
/// Defaults are the docs/physics.md fit to the Huygens Doppler winds 0-60 km: W300 = 46.5 m/s,
/// z0 = 45.2 km, L = 10.7 km (W(40 km) = 17.7, W(10 km) = 1.67, W(5 km) = 1.06 m/s). It cannot
/// represent the 60-100 km reversal layer; use [`TabulatedWind::huygens_zonal`] above 45 km.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogisticZonal {
    /// Asymptotic eastward wind aloft (the paper's "wind at 300 km"), m/s.
    pub w300_m_s: f64,
    /// Altitude of the logistic's midpoint, where W = W300 / 2, m.
    pub z0_m: f64,
    /// Logistic length scale, m.
    pub scale_length_m: f64,
}

impl LogisticZonal {
    /// Logistic profile with asymptote `w300_m_s` (m/s, finite), midpoint `z0_m` (m, finite)
    /// and length scale `scale_length_m` (m, finite and positive).
    pub fn new(w300_m_s: f64, z0_m: f64, scale_length_m: f64) -> Result<Self, EnvError> {
        check_finite("w300_m_s", w300_m_s)?;
        check_finite("z0_m", z0_m)?;
        check_positive("scale_length_m", scale_length_m)?;
        Ok(Self {
            w300_m_s,
            z0_m,
            scale_length_m,
        })
    }

    /// Eastward wind speed, m/s, and its altitude derivative, (m/s)/m, W300 s (1 - s) / L, at
    /// altitude `alt_m` (m), with the sigmoid s = 1 / (1 + exp((z0 - z)/L)) computed so that
    /// exp never overflows: s and 1 - s stay in [0, 1] for any altitude.
    #[inline]
    pub fn eastward_and_gradient(&self, alt_m: f64) -> (f64, f64) {
        let inv_l = 1.0 / self.scale_length_m;
        let x = (alt_m - self.z0_m) * inv_l;
        // exp(-|x|) <= 1: one exponential serves both halves.
        let e = crate::fastmath::exp(-x.abs());
        let inv = 1.0 / (1.0 + e);
        let s = if x >= 0.0 { inv } else { e * inv };
        (self.w300_m_s * s, self.w300_m_s * s * (1.0 - s) * inv_l)
    }

    /// Eastward wind speed, m/s, at altitude `alt_m` (m).
    #[inline]
    pub fn eastward_m_s(&self, alt_m: f64) -> f64 {
        self.eastward_and_gradient(alt_m).0
    }

    /// d(eastward wind)/d(altitude), (m/s)/m.
    #[inline]
    pub fn eastward_gradient(&self, alt_m: f64) -> f64 {
        self.eastward_and_gradient(alt_m).1
    }
}

impl Default for LogisticZonal {
    /// docs/physics.md section 1 fit: 46.5 m/s, 45 200 m, 10 700 m.
    fn default() -> Self {
        Self {
            w300_m_s: 46.5,
            z0_m: 45_200.0,
            scale_length_m: 10_700.0,
        }
    }
}

impl WindField for LogisticZonal {
    #[inline]
    fn wind_and_gradient_ned(&self, alt_m: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (w, g) = self.eastward_and_gradient(alt_m);
        (Vector3::new(0.0, w, 0.0), Vector3::new(0.0, g, 0.0))
    }
}

/// One row of a tabulated horizontal wind profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindRow {
    /// Altitude above the reference sphere, m.
    pub altitude_m: f64,
    /// Northward (meridional) wind, m/s.
    pub north_m_s: f64,
    /// Eastward (zonal) wind, m/s.
    pub east_m_s: f64,
}

const WIND_TABLE: &str = "wind table";

/// A tabulated horizontal wind profile, interpolated linearly in altitude.
///
/// Outside the table the end rows' winds are held, with zero gradient. The gradient inside
/// an interval is its slope; at a row exactly it is the slope of the interval above.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedWind {
    rows: Vec<WindRow>,
    /// Per interval i: (d north / dz, d east / dz), (m/s)/m.
    slopes: Vec<(f64, f64)>,
}

impl TabulatedWind {
    /// Builds a table from `rows`: at least 2, strictly increasing finite `altitude_m`, finite
    /// winds. Errors name the 0-based row and the field.
    pub fn new(rows: Vec<WindRow>) -> Result<Self, EnvError> {
        check_table_altitudes(WIND_TABLE, &rows, |r| r.altitude_m)?;
        let err = |row, field, reason| EnvError::InvalidRow {
            table: WIND_TABLE,
            row,
            field,
            reason,
        };
        for (i, r) in rows.iter().enumerate() {
            if !r.north_m_s.is_finite() {
                return Err(err(
                    i,
                    "north_m_s",
                    format!("must be finite, got {}", r.north_m_s),
                ));
            }
            if !r.east_m_s.is_finite() {
                return Err(err(
                    i,
                    "east_m_s",
                    format!("must be finite, got {}", r.east_m_s),
                ));
            }
        }
        let slopes = rows
            .windows(2)
            .map(|w| {
                let dz = w[1].altitude_m - w[0].altitude_m;
                (
                    (w[1].north_m_s - w[0].north_m_s) / dz,
                    (w[1].east_m_s - w[0].east_m_s) / dz,
                )
            })
            .collect();
        Ok(Self { rows, slopes })
    }

    /// The Huygens Doppler Wind Experiment zonal profile as tabulated in docs/physics.md section 4
    /// (0-140 km; the 10 km row is skipped because DWE has no data from 4.6 to 13.1 km).
    /// Northward component 0.
    pub fn huygens_zonal() -> Self {
        // (altitude km, eastward wind m/s)
        const HUYGENS: [(f64, f64); 10] = [
            (0.0, 0.5),
            (5.0, -0.7),
            (20.0, 3.8),
            (30.0, 9.0),
            (40.0, 17.6),
            (60.0, 37.2),
            (80.0, 14.7),
            (100.0, 57.1),
            (120.0, 103.6),
            (140.0, 103.1),
        ];
        let rows = HUYGENS
            .iter()
            .map(|&(z_km, east)| WindRow {
                altitude_m: z_km * 1000.0,
                north_m_s: 0.0,
                east_m_s: east,
            })
            .collect();
        // The constant rows above satisfy every check of `new`.
        Self::new(rows).expect("built-in Huygens wind table is valid")
    }

    /// The table's rows, in increasing altitude.
    pub fn rows(&self) -> &[WindRow] {
        &self.rows
    }

    /// Index of the interval containing `alt_m` and the height above its lower row, or `None`
    /// outside the table (with the row to hold).
    #[inline]
    fn locate(&self, alt_m: f64) -> Result<(usize, f64), usize> {
        let n = self.rows.len();
        if alt_m >= self.rows[n - 1].altitude_m {
            Err(n - 1)
        } else if alt_m >= self.rows[0].altitude_m {
            let i = self.rows.partition_point(|r| r.altitude_m <= alt_m) - 1;
            Ok((i, alt_m - self.rows[i].altitude_m))
        } else if alt_m < self.rows[0].altitude_m {
            Err(0)
        } else {
            // NaN altitude: propagate it.
            Ok((0, f64::NAN))
        }
    }
}

impl WindField for TabulatedWind {
    #[inline]
    fn wind_and_gradient_ned(&self, alt_m: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self.locate(alt_m) {
            Ok((i, dz)) => {
                let r = &self.rows[i];
                let (sn, se) = self.slopes[i];
                (
                    Vector3::new(r.north_m_s + sn * dz, r.east_m_s + se * dz, 0.0),
                    // `dz * 0` keeps NaN altitudes NaN.
                    Vector3::new(sn + dz * 0.0, se + dz * 0.0, 0.0),
                )
            }
            Err(i) => (
                Vector3::new(self.rows[i].north_m_s, self.rows[i].east_m_s, 0.0),
                Vector3::zeros(),
            ),
        }
    }
}

/// The altitude profile of the mean wind, dispatched statically.
#[derive(Debug, Clone, PartialEq)]
pub enum WindProfile {
    /// No mean wind.
    Calm,
    /// Eastward logistic.
    Logistic(LogisticZonal),
    /// Tabulated north/east profile.
    Table(TabulatedWind),
}

/// The mean wind for a run: an altitude profile plus a constant northward (meridional) wind.
///
/// The paper treats the meridional wind as a 1-2 m/s disturbance; a constant here, random
/// variations in [`crate::perturbation`].
#[derive(Debug, Clone, PartialEq)]
pub struct WindModel {
    /// Altitude profile.
    pub profile: WindProfile,
    /// Constant northward wind added at every altitude, m/s.
    pub meridional_m_s: f64,
}

impl Default for WindModel {
    /// [`LogisticZonal::default`], no meridional wind.
    fn default() -> Self {
        Self {
            profile: WindProfile::Logistic(LogisticZonal::default()),
            meridional_m_s: 0.0,
        }
    }
}

impl WindModel {
    /// Checks the public parameters (tables are checked when built).
    pub fn validate(&self) -> Result<(), EnvError> {
        check_finite("meridional_m_s", self.meridional_m_s)?;
        if let WindProfile::Logistic(l) = &self.profile {
            LogisticZonal::new(l.w300_m_s, l.z0_m, l.scale_length_m)?;
        }
        Ok(())
    }
}

impl WindField for WindModel {
    #[inline]
    fn wind_and_gradient_ned(&self, alt_m: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (base, gradient) = match &self.profile {
            WindProfile::Calm => (Vector3::zeros(), Vector3::zeros()),
            WindProfile::Logistic(m) => m.wind_and_gradient_ned(alt_m),
            WindProfile::Table(m) => m.wind_and_gradient_ned(alt_m),
        };
        (base + Vector3::new(self.meridional_m_s, 0.0, 0.0), gradient)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logistic_matches_physics_md_values() {
        // docs/physics.md section 1: W(40 km) = 17.7, W(10 km) = 1.67, W(5 km) = 1.06 m/s.
        let w = LogisticZonal::default();
        for (z, expected) in [(40_000.0, 17.7), (10_000.0, 1.67), (5_000.0, 1.06)] {
            let got = w.wind_ned_m_s(z);
            assert!((got.y - expected).abs() < 0.02, "W({z}) = {}", got.y);
            assert_eq!(got.x, 0.0);
            assert_eq!(got.z, 0.0);
        }
        // Midpoint: W(z0) = W300 / 2 exactly.
        assert!((w.eastward_m_s(45_200.0) - 23.25).abs() < 1e-12);
    }

    #[test]
    fn logistic_is_monotone_increasing_0_to_150_km() {
        let w = LogisticZonal::default();
        let mut prev = w.eastward_m_s(0.0);
        for k in 1..=1500 {
            let v = w.eastward_m_s(k as f64 * 100.0);
            assert!(v > prev, "not increasing at {} m", k * 100);
            prev = v;
        }
    }

    #[test]
    fn logistic_gradient_matches_central_difference() {
        let w = LogisticZonal::default();
        let h = 1.0;
        for z in [0.0, 5_000.0, 20_000.0, 45_200.0, 80_000.0, 150_000.0] {
            let fd = (w.eastward_m_s(z + h) - w.eastward_m_s(z - h)) / (2.0 * h);
            let an = w.wind_gradient_ned(z).y;
            // Central difference error ~ h^2 W''' / 6, negligible at h = 1 m with L = 10.7 km.
            assert!(
                (fd - an).abs() < 1e-9 + 1e-6 * an.abs(),
                "z {z}: {fd} vs {an}"
            );
        }
    }

    #[test]
    fn logistic_is_safe_at_extreme_altitudes() {
        let w = LogisticZonal::default();
        for z in [-1.0e12, -1.0e7, 1.0e7, 1.0e12, f64::MAX, -f64::MAX] {
            let v = w.eastward_m_s(z);
            let g = w.eastward_gradient(z);
            assert!(v.is_finite() && g.is_finite(), "z {z}: {v} {g}");
            assert!((0.0..=46.5).contains(&v));
        }
    }

    #[test]
    fn logistic_validation() {
        assert!(
            LogisticZonal::new(46.5, 45_200.0, 0.0)
                .unwrap_err()
                .to_string()
                .contains("scale_length_m")
        );
        assert!(
            LogisticZonal::new(f64::NAN, 45_200.0, 1.0)
                .unwrap_err()
                .to_string()
                .contains("w300_m_s")
        );
    }

    #[test]
    fn table_interpolates_and_holds() {
        let t = TabulatedWind::huygens_zonal();
        // Rows exactly.
        assert_eq!(t.wind_ned_m_s(40_000.0).y, 17.6);
        // Linear between 5 km (-0.7) and 20 km (3.8): at 10 km, -0.7 + 4.5 / 3 = 0.8 m/s.
        assert!((t.wind_ned_m_s(10_000.0).y - 0.8).abs() < 1e-12);
        assert!((t.wind_gradient_ned(10_000.0).y - 4.5 / 15_000.0).abs() < 1e-15);
        // Held outside with zero gradient.
        assert_eq!(t.wind_ned_m_s(200_000.0).y, 103.1);
        assert_eq!(t.wind_ned_m_s(-50.0).y, 0.5);
        assert_eq!(t.wind_gradient_ned(200_000.0), Vector3::zeros());
        assert_eq!(t.wind_ned_m_s(70_000.0).x, 0.0);
    }

    #[test]
    fn table_validation_names_row_and_field() {
        let r = |z: f64, e: f64| WindRow {
            altitude_m: z,
            north_m_s: 0.0,
            east_m_s: e,
        };
        let e = TabulatedWind::new(vec![r(0.0, 1.0), r(0.0, 2.0)]).unwrap_err();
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
        let e = TabulatedWind::new(vec![r(0.0, 1.0), r(10.0, f64::NAN)]).unwrap_err();
        assert!(
            matches!(
                e,
                EnvError::InvalidRow {
                    row: 1,
                    field: "east_m_s",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("row 1"));
        let e = TabulatedWind::new(vec![r(0.0, 1.0)]).unwrap_err();
        assert!(matches!(e, EnvError::TooFewRows { .. }));
    }

    #[test]
    fn wind_model_adds_meridional() {
        let m = WindModel {
            profile: WindProfile::Calm,
            meridional_m_s: 1.5,
        };
        assert_eq!(m.wind_ned_m_s(1000.0), Vector3::new(1.5, 0.0, 0.0));
        assert_eq!(m.wind_gradient_ned(1000.0), Vector3::zeros());
        let d = WindModel::default();
        assert_eq!(
            d.wind_ned_m_s(40_000.0),
            LogisticZonal::default().wind_ned_m_s(40_000.0)
        );
        let bad = WindModel {
            profile: WindProfile::Calm,
            meridional_m_s: f64::INFINITY,
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("meridional")
        );
    }
}
