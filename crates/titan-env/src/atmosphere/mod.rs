//! Titan atmosphere models: the corrected exponential fit and tabulated profiles (docs/physics.md
//! sections 1 and 4).

use crate::error::{EnvError, check_positive};

mod table;

pub use table::{AtmosphereRow, TabulatedAtmosphere};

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
/// The default is the paper's eq. 2 with docs/physics.md correction 1: 5.43 kg/m^3 and a 19.5 km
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
    /// Corrected Yelle fit of docs/physics.md correction 1: 5.43 kg/m^3, H = 19 500 m.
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
        // Hand calculation of 5.43 exp(-z / 19.5 km) (docs/physics.md correction 1).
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
        // docs/physics.md section 4: "within about 11% of Huygens up to 45 km".
        let m = Exponential::default();
        for r in TabulatedAtmosphere::huygens().rows() {
            if r.altitude_m <= 45_000.0 {
                let rel = m.density_kg_m3(r.altitude_m) / r.density_kg_m3 - 1.0;
                assert!(rel.abs() < 0.11, "z = {} rel = {rel}", r.altitude_m);
            }
        }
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
