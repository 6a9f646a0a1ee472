//! Density estimator (paper eq. 12): a first-order fading-memory filter with constant gain
//! `1 - beta` applied to the measured altitude and to an onboard density model evaluated at the
//! measured altitude:
//!
//! ```text
//! h_k   = h_{k-1}   + (1 - beta) (h_measured - h_{k-1})
//! rho_k = rho_{k-1} + (1 - beta) (rho_model(h_measured) - rho_{k-1})
//! ```
//!
//! With white altimeter noise the filter keeps a fraction (1 - beta) / (1 + beta) of the noise
//! variance (beta = 0.8: 1/9, a third of the 1-sigma).

use titan_env::{Atmosphere, Exponential};

use crate::error::{GncError, in_range, positive};

/// The onboard density model the estimator (and the planner) evaluates: the GNC's own
/// configuration, never the run's atmosphere.
#[derive(Debug, Clone, PartialEq)]
pub enum DensityModel {
    /// titan-env's exponential profile `rho0 exp(-h / H)`, evaluated by titan-env. Default: the
    /// corrected paper eq. 2, rho0 = 5.43 kg/m^3 and H = 1000 / 0.0512 m = 19.53 km (docs/physics.md
    /// correction 1; titan-env's own default rounds H to 19.5 km).
    Exponential(Exponential),
    /// Log-linear interpolation in a table (altitudes strictly increasing, m; densities > 0,
    /// kg/m^3); beyond the ends the end segments are extrapolated.
    Table {
        /// Altitudes, m, strictly increasing, at least two.
        altitudes_m: Vec<f64>,
        /// Densities at those altitudes, kg/m^3.
        densities_kg_m3: Vec<f64>,
    },
}

impl Default for DensityModel {
    fn default() -> Self {
        Self::Exponential(Exponential {
            rho0_kg_m3: 5.43,
            scale_height_m: 1000.0 / 0.0512,
        })
    }
}

impl DensityModel {
    /// Density at altitude `altitude_m` (m), kg/m^3. Allocation-free.
    pub fn density_kg_m3(&self, altitude_m: f64) -> f64 {
        match self {
            Self::Exponential(e) => e.density_kg_m3(altitude_m),
            Self::Table {
                altitudes_m,
                densities_kg_m3,
            } => {
                let i = interval(altitudes_m, altitude_m);
                let (h0, h1) = (altitudes_m[i - 1], altitudes_m[i]);
                let (l0, l1) = (densities_kg_m3[i - 1].ln(), densities_kg_m3[i].ln());
                titan_env::fastmath::exp(l0 + (altitude_m - h0) / (h1 - h0) * (l1 - l0))
            }
        }
    }

    /// Inverse of the local density scale height, `-d ln(rho) / dh`, 1/m, at altitude
    /// `altitude_m` (m): `1 / H` of the exponential model, the log-slope of the table segment.
    pub fn inverse_scale_height(&self, altitude_m: f64) -> f64 {
        match self {
            // Without the density titan-env's `density_and_log_slope` would also evaluate.
            Self::Exponential(e) => 1.0 / e.scale_height_m,
            Self::Table {
                altitudes_m,
                densities_kg_m3,
            } => {
                let i = interval(altitudes_m, altitude_m);
                let (h0, h1) = (altitudes_m[i - 1], altitudes_m[i]);
                (densities_kg_m3[i - 1] / densities_kg_m3[i]).ln() / (h1 - h0)
            }
        }
    }

    /// Checks the parameters; `field` paths are under `density.model`.
    pub fn validate(&self) -> Result<(), GncError> {
        match self {
            // The checks of `titan_env::Exponential::new`, reported under their field paths.
            Self::Exponential(e) => {
                positive("density.model.rho0_kg_m3", e.rho0_kg_m3)?;
                positive("density.model.scale_height_m", e.scale_height_m)
            }
            Self::Table {
                altitudes_m,
                densities_kg_m3,
            } => {
                if altitudes_m.len() < 2 || altitudes_m.len() != densities_kg_m3.len() {
                    return Err(GncError::InvalidConfig {
                        field: "density.model.altitudes_m",
                        value: altitudes_m.len() as f64,
                        reason: "need at least two rows and as many densities as altitudes",
                    });
                }
                for w in altitudes_m.windows(2) {
                    if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                        return Err(GncError::InvalidConfig {
                            field: "density.model.altitudes_m",
                            value: w[1],
                            reason: "must be finite and strictly increasing",
                        });
                    }
                }
                for &d in densities_kg_m3 {
                    positive("density.model.densities_kg_m3", d)?;
                }
                Ok(())
            }
        }
    }
}

/// Density-estimator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DensityEstimatorConfig {
    /// Fading-memory factor beta per sample at the design rate of 10 Hz, 0 <= beta < 1
    /// (default 0.8, paper; [`crate::Gnc`] keeps its memory per second at other rates).
    pub beta: f64,
    /// Onboard density model (default: corrected eq. 2).
    pub model: DensityModel,
}

impl Default for DensityEstimatorConfig {
    fn default() -> Self {
        Self {
            beta: 0.8,
            model: DensityModel::default(),
        }
    }
}

impl DensityEstimatorConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), GncError> {
        in_range(
            "density.beta",
            self.beta,
            0.0,
            0.999_999,
            "must be in [0, 1)",
        )?;
        self.model.validate()
    }
}

/// Fading-memory filter of altitude and density.
#[derive(Debug, Clone)]
pub struct DensityEstimator {
    config: DensityEstimatorConfig,
    altitude_m: f64,
    density_kg_m3: f64,
    initialized: bool,
}

impl DensityEstimator {
    /// Estimator with a validated configuration.
    pub fn new(config: DensityEstimatorConfig) -> Result<Self, GncError> {
        config.validate()?;
        Ok(Self {
            config,
            altitude_m: f64::NAN,
            density_kg_m3: f64::NAN,
            initialized: false,
        })
    }

    /// The onboard density model.
    pub fn model(&self) -> &DensityModel {
        &self.config.model
    }

    /// One filter step with the measured altitude `measured_altitude_m` (m); returns the density
    /// estimate, kg/m^3. The first step initialises both states at the measurement.
    pub fn update(&mut self, measured_altitude_m: f64) -> f64 {
        let rho_meas = self.config.model.density_kg_m3(measured_altitude_m);
        if !self.initialized {
            self.altitude_m = measured_altitude_m;
            self.density_kg_m3 = rho_meas;
            self.initialized = true;
        } else {
            let g = 1.0 - self.config.beta;
            self.altitude_m += g * (measured_altitude_m - self.altitude_m);
            self.density_kg_m3 += g * (rho_meas - self.density_kg_m3);
        }
        self.density_kg_m3
    }

    /// Density estimate, kg/m^3 (NaN before the first update).
    #[inline]
    pub fn density_kg_m3(&self) -> f64 {
        self.density_kg_m3
    }

    /// Filtered altitude h_k of eq. 12, m (NaN before the first update).
    #[inline]
    pub fn filtered_altitude_m(&self) -> f64 {
        self.altitude_m
    }
}

/// Index `i` of the table interval `[altitudes_m[i - 1], altitudes_m[i]]` (m, increasing, at
/// least two rows) that holds `altitude_m` (m), or the end interval beyond the table.
fn interval(altitudes_m: &[f64], altitude_m: f64) -> usize {
    altitudes_m
        .partition_point(|&a| a <= altitude_m)
        .clamp(1, altitudes_m.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_model_is_corrected_eq_2() {
        // 5.43 exp(-0.0512 * 40) = 0.7019 kg/m^3 (docs/physics.md: within ~11% of Huygens' 0.6927).
        let m = DensityModel::default();
        assert!((m.density_kg_m3(40_000.0) - 5.43 * (-2.048f64).exp()).abs() < 1e-12);
        assert!((m.density_kg_m3(40_000.0) / 0.6927 - 1.0).abs() < 0.11);
    }

    #[test]
    fn table_interpolates_log_linearly() {
        let m = DensityModel::Table {
            altitudes_m: vec![0.0, 10_000.0],
            densities_kg_m3: vec![4.0, 1.0],
        };
        assert!(m.validate().is_ok());
        assert!((m.density_kg_m3(5000.0) - 2.0).abs() < 1e-12);
        assert!((m.density_kg_m3(20_000.0) - 0.25).abs() < 1e-12);
        // A factor 4 over 10 km: ln(4) / 10 km; the default exponential: 0.0512 per km.
        assert!((m.inverse_scale_height(3000.0) - 4f64.ln() / 10_000.0).abs() < 1e-15);
        let e = DensityModel::default();
        assert!((e.inverse_scale_height(3000.0) - 0.0512e-3).abs() < 1e-15);
    }

    #[test]
    fn constant_input_converges_geometrically() {
        let mut e = DensityEstimator::new(DensityEstimatorConfig::default()).unwrap();
        e.update(10_000.0);
        for _ in 0..60 {
            e.update(9_000.0);
        }
        // 0.8^60 = 1.5e-6 of the initial offset remains.
        let target = DensityModel::default().density_kg_m3(9_000.0);
        assert!((e.density_kg_m3() / target - 1.0).abs() < 1e-5);
        assert!((e.filtered_altitude_m() - 9_000.0).abs() < 1e-2);
    }
}
