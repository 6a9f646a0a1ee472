//! Sensor-suite settings: what each sensor measures, how noisy and biased it is, when it
//! delivers. The same types describe the hardware a run flies (the truth, dispersable per run)
//! and the models the GNC assumes (fixed, from the scenario file).

use crate::error::{GncError, in_range, non_negative, positive};

/// Radar altimeter model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltimeterConfig {
    /// Highest altitude with lock, m. Default 34 km: Huygens' altimeter held lock from 34 km
    /// (designed for 60 km; docs/physics.md correction 8).
    pub max_range_m: f64,
    /// Lowest altitude with lock, m. Default 150 m (Huygens' lower limit); 0 keeps it to the
    /// ground.
    pub min_range_m: f64,
    /// Relative 1-sigma noise above [`AltimeterConfig::switch_altitude_m`] (default 0.05, paper
    /// eq. 12).
    pub relative_sigma_high: f64,
    /// Relative 1-sigma noise below [`AltimeterConfig::switch_altitude_m`] (default 0.02).
    pub relative_sigma_low: f64,
    /// Altitude separating the two noise levels, m (default 5000).
    pub switch_altitude_m: f64,
    /// Relative bias, dimensionless (default 0; Huygens' altimeter error was 2.4%, the paper's
    /// section on navigation; paper eq. 12's "x 1.05" is a bias of 0.05).
    pub relative_bias: f64,
}

impl Default for AltimeterConfig {
    fn default() -> Self {
        Self {
            max_range_m: 34_000.0,
            min_range_m: 150.0,
            relative_sigma_high: 0.05,
            relative_sigma_low: 0.02,
            switch_altitude_m: 5000.0,
            relative_bias: 0.0,
        }
    }
}

impl AltimeterConfig {
    /// Relative 1-sigma noise at altitude `altitude_m` (m).
    #[inline]
    pub fn relative_sigma(&self, altitude_m: f64) -> f64 {
        if altitude_m > self.switch_altitude_m {
            self.relative_sigma_high
        } else {
            self.relative_sigma_low
        }
    }

    /// 1-sigma of a measurement `measured_m` (m) under this model, m (at least 1 m).
    #[inline]
    pub fn sigma_m(&self, measured_m: f64) -> f64 {
        (self.relative_sigma(measured_m) * measured_m.abs()).max(1.0)
    }
}

/// Most TRN fixes that can be in flight (taken, not yet delivered) at once.
pub const MAX_PENDING_FIXES: usize = 8;

/// Terrain-relative-navigation position fixes: descent images matched to a map.
#[derive(Debug, Clone, PartialEq)]
pub struct NavFixConfig {
    /// Fix rate, Hz (default 1).
    pub rate_hz: f64,
    /// 1-sigma noise per NED axis, m (default 15).
    pub sigma_m: f64,
    /// Bias of every fix, m (north, east, down; default zero): a map-tie error.
    pub bias_ned_m: [f64; 3],
    /// Highest altitude at which the camera sees the surface well enough for a fix, m (default
    /// 40 km: the paper's "altitudes up to 40 km, where proven descent camera technology could
    /// see the surface").
    pub max_altitude_m: f64,
    /// Time from taking an image to delivering its fix, s (default 0). At most
    /// [`MAX_PENDING_FIXES`] - 1 fix periods. The fix carries the time its image was taken.
    pub latency_s: f64,
    /// Altitude band `(low, high)` in m where no fix is delivered (default none): e.g. a haze
    /// layer hiding the surface.
    pub outage_altitude_band_m: Option<(f64, f64)>,
    /// Windows `(start, end)` of time since the hand-over (parafoil deployment), s, in which no
    /// image is matched (default none).
    pub outage_windows_s: Vec<(f64, f64)>,
    /// Probability that any one fix is lost, 0..1 (default 0): failed image matches.
    pub outage_probability: f64,
}

impl Default for NavFixConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1.0,
            sigma_m: 15.0,
            bias_ned_m: [0.0; 3],
            max_altitude_m: 40_000.0,
            latency_s: 0.0,
            outage_altitude_band_m: None,
            outage_windows_s: Vec::new(),
            outage_probability: 0.0,
        }
    }
}

/// The navigation state the entry system hands over at parafoil deployment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandoverConfig {
    /// 1-sigma error of the horizontal position, m per axis (default 100).
    pub position_sigma_m: f64,
    /// 1-sigma error of the altitude, m (default 100).
    pub altitude_sigma_m: f64,
}

impl Default for HandoverConfig {
    fn default() -> Self {
        Self {
            position_sigma_m: 100.0,
            altitude_sigma_m: 100.0,
        }
    }
}

/// All sensor settings. Defaults are representative, not flight-qualified values: the paper
/// gives none for the velocity and air-data noise (docs/physics.md, navigation and sensors).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorConfig {
    /// 1-sigma white noise of each NED ground-velocity component, m/s (default 0.1; IMU-aided).
    pub velocity_sigma_m_s: f64,
    /// 1-sigma airspeed noise, m/s (default 0.2).
    pub airspeed_sigma_m_s: f64,
    /// 1-sigma flight-path-angle noise, rad (default 0.5 deg).
    pub flight_path_sigma_rad: f64,
    /// 1-sigma heading noise, rad (default 1 deg).
    pub heading_sigma_rad: f64,
    /// Radar altimeter.
    pub altimeter: AltimeterConfig,
    /// TRN position fixes.
    pub nav_fix: NavFixConfig,
    /// Navigation hand-over error at deployment.
    pub handover: HandoverConfig,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            velocity_sigma_m_s: 0.1,
            airspeed_sigma_m_s: 0.2,
            flight_path_sigma_rad: 0.5_f64.to_radians(),
            heading_sigma_rad: 1.0_f64.to_radians(),
            altimeter: AltimeterConfig::default(),
            nav_fix: NavFixConfig::default(),
            handover: HandoverConfig::default(),
        }
    }
}

fn invalid(field: &'static str, value: f64, reason: &'static str) -> GncError {
    GncError::InvalidConfig {
        field,
        value,
        reason,
    }
}

impl SensorConfig {
    /// Checks every field; the error names the first bad one by its path under `sensors.`.
    pub fn validate(&self) -> Result<(), GncError> {
        non_negative("sensors.velocity_sigma_m_s", self.velocity_sigma_m_s)?;
        non_negative("sensors.airspeed_sigma_m_s", self.airspeed_sigma_m_s)?;
        non_negative("sensors.flight_path_sigma_rad", self.flight_path_sigma_rad)?;
        non_negative("sensors.heading_sigma_rad", self.heading_sigma_rad)?;
        let a = &self.altimeter;
        non_negative("sensors.altimeter.max_range_m", a.max_range_m)?;
        in_range(
            "sensors.altimeter.min_range_m",
            a.min_range_m,
            0.0,
            a.max_range_m,
            "must be in [0, max_range_m]",
        )?;
        for (field, v) in [
            (
                "sensors.altimeter.relative_sigma_high",
                a.relative_sigma_high,
            ),
            ("sensors.altimeter.relative_sigma_low", a.relative_sigma_low),
        ] {
            in_range(field, v, 0.0, 0.5, "must be in [0, 0.5]")?;
        }
        in_range(
            "sensors.altimeter.relative_bias",
            a.relative_bias,
            -0.5,
            0.5,
            "must be in [-0.5, 0.5]",
        )?;
        non_negative("sensors.altimeter.switch_altitude_m", a.switch_altitude_m)?;
        let f = &self.nav_fix;
        in_range(
            "sensors.nav_fix.rate_hz",
            f.rate_hz,
            1e-3,
            1000.0,
            "must be in [0.001, 1000] Hz",
        )?;
        positive("sensors.nav_fix.sigma_m", f.sigma_m)?;
        for b in f.bias_ned_m {
            in_range(
                "sensors.nav_fix.bias_ned_m",
                b,
                -1e5,
                1e5,
                "must be within 100 km",
            )?;
        }
        if f.max_altitude_m.is_nan() {
            return Err(invalid(
                "sensors.nav_fix.max_altitude_m",
                f.max_altitude_m,
                "must be a number",
            ));
        }
        non_negative("sensors.nav_fix.latency_s", f.latency_s)?;
        if f.latency_s * f.rate_hz > (MAX_PENDING_FIXES - 1) as f64 {
            return Err(invalid(
                "sensors.nav_fix.latency_s",
                f.latency_s,
                "must be at most 7 fix periods",
            ));
        }
        in_range(
            "sensors.nav_fix.outage_probability",
            f.outage_probability,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        if let Some((lo, hi)) = f.outage_altitude_band_m {
            check_window("sensors.nav_fix.outage_altitude_band_m", lo, hi)?;
        }
        for &(lo, hi) in &f.outage_windows_s {
            check_window("sensors.nav_fix.outage_windows_s", lo, hi)?;
        }
        non_negative(
            "sensors.handover.position_sigma_m",
            self.handover.position_sigma_m,
        )?;
        non_negative(
            "sensors.handover.altitude_sigma_m",
            self.handover.altitude_sigma_m,
        )
    }
}

fn check_window(field: &'static str, lo: f64, hi: f64) -> Result<(), GncError> {
    if !lo.is_finite() {
        return Err(invalid(field, lo, "lower bound must be finite"));
    }
    if !(hi.is_finite() && hi >= lo) {
        return Err(invalid(
            field,
            hi,
            "upper bound must be finite and >= the lower bound",
        ));
    }
    Ok(())
}
