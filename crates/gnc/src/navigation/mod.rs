//! The navigation filter: an error-state Kalman filter (ESKF) of the vehicle's position,
//! velocity and attitude, propagated by the strapdown IMU and corrected by the camera TRN, the
//! radar altimeter and the pitot airspeed (docs/physics.md section 20).
//!
//! The nominal state (position and velocity in the target NED frame, the body -> NED attitude
//! quaternion, the IMU biases, the horizontal wind, the TRN map-registration error and the
//! altimeter's relative bias) is integrated at every GNC tick from the IMU's increments; the
//! 22-element error state's covariance is propagated, and the measurements processed, on the
//! filter's own slower clock ([`NavConfig::update_interval_s`], default 2 s), which keeps a
//! run's cost within 1.5 times that of the velocity-sensor navigation it replaced. The error state:
//!
//! ```text
//! dx = [dp (3, m NED), dv (3, m/s NED), dth (3, rad, NED-frame small angles), dba (3, m/s^2
//!       body), dbg (3, rad/s body), dw (2, m/s north/east), db_trn (2, m), dk_alt (1),
//!       dalpha (1, rad: the angle-of-attack offset from the nominal trim), dw_z (1, m/s down:
//!       the vertical wind, first-order Gauss-Markov)]
//! ```
//!
//! Measurements: TRN fixes of the north-east position at their image time (a latency is
//! handled by carrying the residual forward with the filter's own integrated motion since
//! then), the altimeter's range to the terrain `(h - h_terrain)(1 + k_alt)`, the pitot's
//! airspeed `|v - w|`, and the pseudo-measurements that the air flows along the nominal trim
//! direction in body axes (no sideslip within `sideslip_sigma_rad`, the trim angle of attack
//! within `angle_of_attack_sigma_rad`), which tie the wind and the vertical velocity to the
//! attitude. Each is gated by its normalised innovation.

mod eskf;
mod observe;

pub use eskf::{NavFilter, NavSolution, STATE_DIM};

use crate::error::{GncError, in_range, non_negative, positive};

/// Navigation-filter settings (the sensor models it assumes come from
/// [`crate::SensorConfig`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavConfig {
    /// Interval of the covariance propagation and the measurement updates, s (default 2; at
    /// least one GNC period). The TRN fixes delivered in between are queued and each is
    /// processed at its image time.
    pub update_interval_s: f64,
    /// Random walk of each horizontal wind component, m/s/sqrt(s) (default 0.1: the
    /// shear met in a 5-10 m/s descent and the turbulence the pitot sees).
    pub wind_walk_m_s_rt_s: f64,
    /// 1-sigma of the initial wind, m/s per axis (default 15).
    pub initial_wind_sigma_m_s: f64,
    /// 1-sigma of the vertical wind, m/s (default 0.3: the turbulence aloft of the nominal
    /// environment model), a first-order Gauss-Markov filter state.
    pub vertical_wind_sigma_m_s: f64,
    /// Correlation length of the vertical wind along the air path, m (default 533.4: the
    /// Dryden length scale aloft); its correlation time is this over the airspeed.
    pub vertical_wind_length_m: f64,
    /// 1-sigma of the sideslip pseudo-measurement, rad (default 0.2): the air-relative
    /// velocity lies along the nominal trim direction in body axes within this angle.
    pub sideslip_sigma_rad: f64,
    /// 1-sigma of the angle-of-attack pseudo-measurement, rad (default 0.07): the air flows
    /// in the body's symmetry plane at the trim direction turned by the vehicle's offset
    /// within this angle (the body's pitch oscillations, the brakes, the turns).
    pub angle_of_attack_sigma_rad: f64,
    /// 1-sigma of the vehicle's constant angle-of-attack offset from the nominal trim, rad
    /// (default 0.05: an aerodynamics unlike the nominal trims elsewhere), a filter state.
    pub angle_of_attack_offset_sigma_rad: f64,
    /// Extra velocity process noise, m/s/sqrt(s) (default 0: the accelerometers' errors are
    /// in the IMU model the filter assumes; raise it for dynamics the strapdown integration
    /// at the GNC rate does not follow).
    pub velocity_walk_m_s_rt_s: f64,
    /// Extra vertical-velocity process noise, m/s/sqrt(s) (default 0.003): the sink rate's
    /// changes with the brakes and the turns, which the angle-of-attack constraint does not
    /// follow.
    pub vertical_velocity_walk_m_s_rt_s: f64,
    /// Extra attitude process noise, rad/sqrt(s) (default 1e-5): the gyros' scale factor and
    /// misalignment during turns (100 ppm of a 0.1 rad/s turn).
    pub attitude_walk_rad_rt_s: f64,
    /// Extra pitot noise, m/s (default 0.5): turbulence the wind model does not follow.
    pub airspeed_extra_sigma_m_s: f64,
    /// Normalised-innovation gate: a measurement whose squared normalised innovation exceeds
    /// this times its dimension is rejected (default 16, i.e. 4 sigma per axis).
    pub gate: f64,
    /// The nominal vehicle's air-relative velocity direction in body axes at trim (unit vector,
    /// forward-right-down; default a 10 deg angle of attack): set from the nominal design.
    pub trim_air_direction_body: [f64; 3],
}

impl Default for NavConfig {
    fn default() -> Self {
        let a = 10f64.to_radians();
        Self {
            update_interval_s: 2.0,
            wind_walk_m_s_rt_s: 0.1,
            initial_wind_sigma_m_s: 15.0,
            vertical_wind_sigma_m_s: 0.3,
            vertical_wind_length_m: 533.4,
            sideslip_sigma_rad: 0.2,
            angle_of_attack_sigma_rad: 0.07,
            angle_of_attack_offset_sigma_rad: 0.05,
            velocity_walk_m_s_rt_s: 0.0,
            vertical_velocity_walk_m_s_rt_s: 0.003,
            attitude_walk_rad_rt_s: 1e-5,
            airspeed_extra_sigma_m_s: 0.5,
            gate: 16.0,
            trim_air_direction_body: [a.cos(), 0.0, a.sin()],
        }
    }
}

impl NavConfig {
    /// Checks every field; the error names the first bad one by its path under `navigation.`.
    pub fn validate(&self) -> Result<(), GncError> {
        in_range(
            "navigation.update_interval_s",
            self.update_interval_s,
            1e-3,
            10.0,
            "must be in [0.001, 10] s",
        )?;
        for (field, v) in [
            ("navigation.wind_walk_m_s_rt_s", self.wind_walk_m_s_rt_s),
            (
                "navigation.velocity_walk_m_s_rt_s",
                self.velocity_walk_m_s_rt_s,
            ),
            (
                "navigation.vertical_velocity_walk_m_s_rt_s",
                self.vertical_velocity_walk_m_s_rt_s,
            ),
            (
                "navigation.attitude_walk_rad_rt_s",
                self.attitude_walk_rad_rt_s,
            ),
            (
                "navigation.airspeed_extra_sigma_m_s",
                self.airspeed_extra_sigma_m_s,
            ),
        ] {
            non_negative(field, v)?;
        }
        positive(
            "navigation.initial_wind_sigma_m_s",
            self.initial_wind_sigma_m_s,
        )?;
        non_negative(
            "navigation.vertical_wind_sigma_m_s",
            self.vertical_wind_sigma_m_s,
        )?;
        positive(
            "navigation.vertical_wind_length_m",
            self.vertical_wind_length_m,
        )?;
        in_range(
            "navigation.sideslip_sigma_rad",
            self.sideslip_sigma_rad,
            1e-3,
            1.0,
            "must be in [0.001, 1] rad",
        )?;
        in_range(
            "navigation.angle_of_attack_sigma_rad",
            self.angle_of_attack_sigma_rad,
            1e-3,
            1.0,
            "must be in [0.001, 1] rad",
        )?;
        in_range(
            "navigation.gate",
            self.gate,
            1.0,
            1e6,
            "must be in [1, 1e6]",
        )?;
        let d = self.trim_air_direction_body;
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        in_range(
            "navigation.trim_air_direction_body",
            n,
            0.99,
            1.01,
            "must be a unit vector",
        )?;
        in_range(
            "navigation.trim_air_direction_body",
            d[0],
            0.5,
            1.0,
            "must point forward (x >= 0.5)",
        )
    }
}
