//! The complete GNC configuration: the mode and every part's settings, validated together.

use parafoil_dyn::point_mass::{PointMassParams, spherical_gravity_m_s2};
use titan_env::constants::MEAN_RADIUS_M;

use crate::brake_monitor::BrakeMonitorConfig;
use crate::calibration::GlideCalibrationConfig;
use crate::controller::ControllerConfig;
use crate::density_estimator::DensityEstimatorConfig;
use crate::error::{GncError, in_range};
use crate::guidance::GuidanceConfig;
use crate::navigation::NavConfig;
use crate::sensors::SensorConfig;
use crate::wind_estimator::WindEstimatorConfig;

/// Guided flight, or fixed controls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GncMode {
    /// Full guidance and control.
    Guided,
    /// "GNC off": hold these controls (fractions of full deflection); the sensors and
    /// estimators still run for the telemetry.
    Off {
        /// Asymmetric brake, -1..1 (positive turns right).
        delta_a: f64,
        /// Symmetric brake, 0..1.
        delta_s: f64,
    },
}

/// Complete GNC configuration; every part has documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct GncConfig {
    /// Guided or fixed controls (default guided).
    pub mode: GncMode,
    /// Rate at which the runner calls [`crate::Gnc::tick`], Hz (default 10). The wind estimator takes
    /// one sample per tick; its window, the density filter's memory and the heading tracker's
    /// gains are designed per sample at 10 Hz and keep their time behaviour at other rates
    /// ([`crate::rate`]).
    pub rate_hz: f64,
    /// Point-mass model of the vehicle used for planning (default: approximate trim of the
    /// paper vehicle; replace with the 6-DOF trim's C_L, C_D).
    pub vehicle: PointMassParams,
    /// The sensor models the GNC assumes (noise levels for its filters, the TRN rate for its
    /// outage detection, the altimeter's noise model): the nominal design, never a run's
    /// hardware.
    pub sensors: SensorConfig,
    /// Navigation filter.
    pub navigation: NavConfig,
    /// Wind estimator.
    pub wind: WindEstimatorConfig,
    /// Density estimator (and the onboard density model the planner uses).
    pub density: DensityEstimatorConfig,
    /// Guidance and planning.
    pub guidance: GuidanceConfig,
    /// Heading controller.
    pub control: ControllerConfig,
    /// In-flight calibration of the planning model's glide ratio and force coefficient.
    pub calibration: GlideCalibrationConfig,
    /// Brake-line fault detection and recovery (`crate::brake_monitor`).
    pub fault_detection: BrakeMonitorConfig,
}

impl Default for GncConfig {
    fn default() -> Self {
        Self {
            mode: GncMode::Guided,
            rate_hz: 10.0,
            vehicle: PointMassParams::default(),
            sensors: SensorConfig::default(),
            navigation: NavConfig::default(),
            wind: WindEstimatorConfig::default(),
            density: DensityEstimatorConfig::default(),
            guidance: GuidanceConfig::default(),
            control: ControllerConfig::default(),
            calibration: GlideCalibrationConfig::default(),
            fault_detection: BrakeMonitorConfig::default(),
        }
    }
}

impl GncConfig {
    /// Checks every part; the error names the offending field by its dotted path.
    pub fn validate(&self) -> Result<(), GncError> {
        in_range(
            "rate_hz",
            self.rate_hz,
            0.1,
            1000.0,
            "must be in [0.1, 1000] Hz",
        )?;
        if let GncMode::Off { delta_a, delta_s } = self.mode {
            in_range("mode.delta_a", delta_a, -1.0, 1.0, "must be in [-1, 1]")?;
            in_range("mode.delta_s", delta_s, 0.0, 1.0, "must be in [0, 1]")?;
        }
        self.vehicle.validate()?;
        self.sensors.validate()?;
        self.navigation.validate()?;
        self.wind.validate()?;
        self.density.validate()?;
        self.guidance.validate()?;
        self.control.validate()?;
        self.calibration.validate()?;
        self.fault_detection.validate()?;
        // The planning model must glide at the densest air it can meet.
        let rho = self.density.model.density_kg_m3(-1000.0);
        self.vehicle
            .steady_glide(rho, spherical_gravity_m_s2(MEAN_RADIUS_M))?;
        Ok(())
    }
}
