//! Sensor models (paper eq. 8 and section 8): NED velocity, air data (airspeed, flight-path
//! angle, heading), a radar altimeter, terrain-relative-navigation (TRN) position fixes and the
//! navigation hand-over at deployment.
//!
//! The sensors sit on the truth side of the knowledge boundary: the runner owns a [`Sensors`]
//! built from the run's (dispersed) hardware, measures the truth with it, and hands the
//! [`Measurements`] to the GNC, which knows the sensors only through the models it assumes
//! (its own [`SensorConfig`]).
//!
//! Every sensor draws its noise from its *own* random stream ([`SensorRngs`]), and always the
//! same number of draws per sample whether or not the sample is delivered (out of range, outage),
//! so enabling, disabling or re-configuring one sensor never shifts another sensor's noise, nor
//! its own later draws.

mod config;
mod model;
#[cfg(test)]
mod tests;

pub use config::{AltimeterConfig, HandoverConfig, MAX_PENDING_FIXES, NavFixConfig, SensorConfig};
pub use model::Sensors;

use nalgebra::Vector3;

/// What the sensors observe: the true state of the vehicle at one GNC tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    /// Simulation time, s.
    pub time_s: f64,
    /// Position in the target NED frame, m.
    pub position_ned_m: Vector3<f64>,
    /// Ground-relative velocity in the target NED frame, m/s.
    pub velocity_ned_m_s: Vector3<f64>,
    /// Airspeed (norm of the air-relative velocity), m/s.
    pub airspeed_m_s: f64,
    /// Air-relative flight-path angle, rad (positive climbing).
    pub flight_path_angle_rad: f64,
    /// Air-relative heading (azimuth of the air-relative velocity), rad from north toward east.
    pub heading_rad: f64,
    /// Altitude above Titan's reference sphere, m (the altimeter's range over flat terrain).
    pub altitude_m: f64,
    /// True air density at the vehicle, kg/m^3, for telemetry only (NaN if unknown).
    pub density_kg_m3: f64,
    /// True air-relative velocity, m/s, target NED (the vector airspeed, flight-path angle and
    /// heading were derived from).
    pub air_velocity_ned_m_s: Vector3<f64>,
}

impl TruthSample {
    /// Truth built from the target-NED position (m), ground velocity (m/s) and air-relative
    /// velocity (m/s) at time `time_s` (s), with the true density `density_kg_m3` (kg/m^3, NaN if
    /// unknown). Airspeed, flight-path angle and heading are those of the air-relative velocity in
    /// the target NED axes (within O(distance / R) of the local horizon frame); the altitude is
    /// spherical.
    pub fn from_air_velocity(
        time_s: f64,
        position_ned_m: Vector3<f64>,
        velocity_ned_m_s: Vector3<f64>,
        air_velocity_ned_m_s: Vector3<f64>,
        density_kg_m3: f64,
    ) -> Self {
        let a = &air_velocity_ned_m_s;
        let horizontal2 = a.x * a.x + a.y * a.y;
        let v = (horizontal2 + a.z * a.z).sqrt();
        // asin(-w / V) as atan2(-w, |horizontal|): one square root and one division fewer
        // on the tick's longest dependency chain.
        let gamma = if v > 0.0 {
            titan_env::fastmath::atan2(-a.z, horizontal2.sqrt())
        } else {
            0.0
        };
        Self {
            time_s,
            position_ned_m,
            velocity_ned_m_s,
            airspeed_m_s: v,
            flight_path_angle_rad: gamma,
            heading_rad: titan_env::fastmath::atan2(air_velocity_ned_m_s.y, air_velocity_ned_m_s.x),
            altitude_m: titan_env::frame::altitude_m(&position_ned_m),
            density_kg_m3,
            air_velocity_ned_m_s,
        }
    }

    /// True air-relative velocity in the target NED frame, m/s.
    pub fn air_velocity_ned(&self) -> Vector3<f64> {
        self.air_velocity_ned_m_s
    }

    /// True wind, m/s NED: ground velocity minus air-relative velocity.
    pub fn wind_ned(&self) -> Vector3<f64> {
        self.velocity_ned_m_s - self.air_velocity_ned()
    }
}

/// Air-relative velocity (m/s, NED) of airspeed `v` (m/s), flight-path angle `gamma` and heading
/// `chi` (rad): `V (cos g cos chi, cos g sin chi, -sin g)`.
#[inline]
pub fn air_velocity(v: f64, gamma: f64, chi: f64) -> Vector3<f64> {
    let fm = titan_env::fastmath::sin_cos;
    velocity_of(v, fm(gamma), fm(chi))
}

/// `V (cos g cos chi, cos g sin chi, -sin g)` from the (sin, cos) pairs of gamma and chi.
#[inline]
fn velocity_of(v: f64, (sg, cg): (f64, f64), (sc, cc): (f64, f64)) -> Vector3<f64> {
    Vector3::new(v * cg * cc, v * cg * sc, -v * sg)
}

/// One random stream per sensor, created by the caller (e.g. one `ChaCha8Rng` per purpose).
#[derive(Debug, Clone)]
pub struct SensorRngs<R> {
    /// Velocity-sensor noise (3 normal draws per tick).
    pub velocity: R,
    /// Air-data noise: airspeed, flight-path angle, heading (3 normal draws per tick).
    pub air_data: R,
    /// Radar-altimeter noise (1 normal draw per tick).
    pub altimeter: R,
    /// TRN fixes: 3 normal draws and 1 uniform (outage) per fix time, plus the hand-over
    /// error (3 normal draws) at the first measurement.
    pub nav_fix: R,
}

/// The measurements of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    /// Time of the measurements, s.
    pub time_s: f64,
    /// Measured ground velocity, m/s NED (eq. 8).
    pub velocity_ned_m_s: Vector3<f64>,
    /// Measured airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Measured air-relative flight-path angle, rad.
    pub flight_path_angle_rad: f64,
    /// Measured air-relative heading, rad.
    pub heading_rad: f64,
    /// Radar-altimeter altitude, m, when the altimeter has lock.
    pub altimeter_m: Option<f64>,
    /// TRN position fix in the target NED frame, m, when one is delivered this tick.
    pub nav_fix_ned_m: Option<Vector3<f64>>,
    /// Time the delivered fix's image was taken, s (NaN without a fix): earlier than
    /// [`Measurements::time_s`] by the TRN latency.
    pub nav_fix_time_s: f64,
    /// The entry navigation's estimate handed over with the first measurements, else None.
    pub handover: Option<NavHandover>,
}

/// The navigation estimate the entry system hands over at parafoil deployment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavHandover {
    /// Estimated north position, m (target NED).
    pub north_m: f64,
    /// Estimated east position, m (target NED).
    pub east_m: f64,
    /// Estimated altitude above Titan's reference sphere, m.
    pub altitude_m: f64,
}

impl Measurements {
    /// Measured air-relative velocity, m/s NED, from airspeed, flight-path angle and heading.
    #[inline]
    pub fn air_velocity_ned(&self) -> Vector3<f64> {
        self.air_kinematics().velocity_ned_m_s
    }

    /// Measured air-relative velocity with the sine and cosine of the flight-path angle
    /// behind it: one evaluation serves every estimator of a tick.
    #[inline]
    pub fn air_kinematics(&self) -> AirKinematics {
        let fm = titan_env::fastmath::sin_cos;
        let gamma = fm(self.flight_path_angle_rad);
        AirKinematics {
            velocity_ned_m_s: velocity_of(self.airspeed_m_s, gamma, fm(self.heading_rad)),
            sin_cos_gamma: gamma,
        }
    }
}

/// The measured air-relative motion of one tick ([`Measurements::air_kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirKinematics {
    /// Air-relative velocity, m/s NED ([`air_velocity`] of the measured air data).
    pub velocity_ned_m_s: Vector3<f64>,
    /// (sin, cos) of the measured air-relative flight-path angle.
    pub sin_cos_gamma: (f64, f64),
}
