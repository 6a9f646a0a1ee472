//! Sensor models (paper eq. 8 and section 8): NED velocity, air data (airspeed, flight-path
//! angle, heading), a radar altimeter and terrain-relative-navigation (TRN) position fixes.
//!
//! Every sensor draws its noise from its *own* random stream ([`SensorRngs`]), and always the
//! same number of draws per sample whether or not the sample is delivered (out of range, outage),
//! so enabling, disabling or re-configuring one sensor never shifts another sensor's noise, nor
//! its own later draws.

use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{GncError, in_range, non_negative, positive};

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
    let (sg, cg) = titan_env::fastmath::sin_cos(gamma);
    let (sc, cc) = titan_env::fastmath::sin_cos(chi);
    Vector3::new(v * cg * cc, v * cg * sc, -v * sg)
}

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
    /// Relative bias, dimensionless (default 0; paper eq. 12's "x 1.05" is a bias of 0.05).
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
}

/// Terrain-relative-navigation position fixes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavFixConfig {
    /// Fix rate, Hz (default 1).
    pub rate_hz: f64,
    /// 1-sigma noise per NED axis, m (default 15).
    pub sigma_m: f64,
    /// Altitude band `(low, high)` in m where no fix is delivered (default none): e.g. a haze
    /// layer hiding the surface.
    pub outage_altitude_band_m: Option<(f64, f64)>,
    /// Probability that any one fix is lost, 0..1 (default 0): failed image matches.
    pub outage_probability: f64,
}

impl Default for NavFixConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1.0,
            sigma_m: 15.0,
            outage_altitude_band_m: None,
            outage_probability: 0.0,
        }
    }
}

/// All sensor settings. Defaults are representative, not flight-qualified values: the paper
/// gives none for the velocity and air-data noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// 1-sigma white noise of each NED velocity component, m/s (default 0.1; IMU-aided).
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
        }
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
        in_range(
            "sensors.altimeter.relative_sigma_high",
            a.relative_sigma_high,
            0.0,
            0.5,
            "must be in [0, 0.5]",
        )?;
        in_range(
            "sensors.altimeter.relative_sigma_low",
            a.relative_sigma_low,
            0.0,
            0.5,
            "must be in [0, 0.5]",
        )?;
        non_negative("sensors.altimeter.switch_altitude_m", a.switch_altitude_m)?;
        in_range(
            "sensors.altimeter.relative_bias",
            a.relative_bias,
            -0.5,
            0.5,
            "must be in [-0.5, 0.5]",
        )?;
        let f = &self.nav_fix;
        positive("sensors.nav_fix.rate_hz", f.rate_hz)?;
        positive("sensors.nav_fix.sigma_m", f.sigma_m)?;
        in_range(
            "sensors.nav_fix.outage_probability",
            f.outage_probability,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        if let Some((lo, hi)) = f.outage_altitude_band_m {
            if !lo.is_finite() {
                return Err(GncError::InvalidConfig {
                    field: "sensors.nav_fix.outage_altitude_band_m",
                    value: lo,
                    reason: "lower bound must be finite",
                });
            }
            if !(hi.is_finite() && hi >= lo) {
                return Err(GncError::InvalidConfig {
                    field: "sensors.nav_fix.outage_altitude_band_m",
                    value: hi,
                    reason: "upper bound must be finite and >= the lower bound",
                });
            }
        }
        Ok(())
    }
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
    /// TRN fixes: 3 normal draws and 1 uniform (outage) per fix time, plus the initial
    /// navigation error (3 normal draws) at the first tick.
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
    /// 1-sigma of the altimeter measurement, m (NaN without lock).
    pub altimeter_sigma_m: f64,
    /// TRN position fix in the target NED frame, m, when one is delivered this tick.
    pub nav_fix_ned_m: Option<Vector3<f64>>,
}

impl Measurements {
    /// Measured air-relative velocity, m/s NED, from airspeed, flight-path angle and heading.
    #[inline]
    pub fn air_velocity_ned(&self) -> Vector3<f64> {
        air_velocity(
            self.airspeed_m_s,
            self.flight_path_angle_rad,
            self.heading_rad,
        )
    }
}

#[inline]
fn normal<R: Rng>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// The sensor suite: configuration plus the TRN fix clock.
#[derive(Debug, Clone)]
pub struct Sensors {
    config: SensorConfig,
    next_fix_time_s: Option<f64>,
}

impl Sensors {
    /// Sensors with a validated configuration.
    pub fn new(config: SensorConfig) -> Result<Self, GncError> {
        config.validate()?;
        Ok(Self {
            config,
            next_fix_time_s: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Samples every sensor for the true state `truth`, drawing noise from `rngs`. The first
    /// call delivers a TRN fix (unless in outage); later fixes follow at the configured rate.
    pub fn measure<R: Rng>(
        &mut self,
        truth: &TruthSample,
        rngs: &mut SensorRngs<R>,
    ) -> Measurements {
        let c = &self.config;
        let v = truth.velocity_ned_m_s;
        let velocity = Vector3::new(
            v.x + c.velocity_sigma_m_s * normal(&mut rngs.velocity),
            v.y + c.velocity_sigma_m_s * normal(&mut rngs.velocity),
            v.z + c.velocity_sigma_m_s * normal(&mut rngs.velocity),
        );
        let airspeed = truth.airspeed_m_s + c.airspeed_sigma_m_s * normal(&mut rngs.air_data);
        let gamma =
            truth.flight_path_angle_rad + c.flight_path_sigma_rad * normal(&mut rngs.air_data);
        let heading = truth.heading_rad + c.heading_sigma_rad * normal(&mut rngs.air_data);

        let a = &c.altimeter;
        let n_alt = normal(&mut rngs.altimeter);
        let h = truth.altitude_m;
        let (altimeter_m, altimeter_sigma_m) = if h <= a.max_range_m && h >= a.min_range_m {
            let rel = a.relative_sigma(h);
            let meas = h * (1.0 + a.relative_bias + rel * n_alt);
            (Some(meas), (rel * meas.abs()).max(1.0))
        } else {
            (None, f64::NAN)
        };

        let t = truth.time_s;
        let period = 1.0 / c.nav_fix.rate_hz;
        let due = match self.next_fix_time_s {
            None => true,
            Some(next) => t >= next - 1e-9,
        };
        let nav_fix_ned_m = if due {
            // Keep the clock on its grid; after a long gap restart it from now.
            let next = self.next_fix_time_s.map_or(t, |n| n) + period;
            self.next_fix_time_s = Some(if next <= t { t + period } else { next });
            let f = &c.nav_fix;
            let noise = Vector3::new(
                normal(&mut rngs.nav_fix),
                normal(&mut rngs.nav_fix),
                normal(&mut rngs.nav_fix),
            ) * f.sigma_m;
            let u: f64 = rngs.nav_fix.random();
            let in_band = f
                .outage_altitude_band_m
                .is_some_and(|(lo, hi)| h >= lo && h <= hi);
            if in_band || u < f.outage_probability {
                None
            } else {
                Some(truth.position_ned_m + noise)
            }
        } else {
            None
        };

        Measurements {
            time_s: t,
            velocity_ned_m_s: velocity,
            airspeed_m_s: airspeed,
            flight_path_angle_rad: gamma,
            heading_rad: heading,
            altimeter_m,
            altimeter_sigma_m,
            nav_fix_ned_m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn rngs(seed: u64) -> SensorRngs<ChaCha8Rng> {
        SensorRngs {
            velocity: ChaCha8Rng::seed_from_u64(seed),
            air_data: ChaCha8Rng::seed_from_u64(seed + 1),
            altimeter: ChaCha8Rng::seed_from_u64(seed + 2),
            nav_fix: ChaCha8Rng::seed_from_u64(seed + 3),
        }
    }

    fn truth(t: f64, h: f64) -> TruthSample {
        TruthSample::from_air_velocity(
            t,
            Vector3::new(100.0, 200.0, -h),
            Vector3::new(10.0, 5.0, 4.0),
            Vector3::new(10.0, 0.0, 4.0),
            1.0,
        )
    }

    #[test]
    fn truth_air_data_inverts_the_air_velocity() {
        // (airspeed, flight-path angle, heading) -> air_velocity (sin_cos) -> TruthSample
        // (atan2): a round trip through two independent codings, including straight up and
        // down (no horizontal component) and headings in every quadrant.
        let p = Vector3::new(0.0, 0.0, -5_000.0);
        let cases = [
            (9.0, -0.69, 0.3),
            (12.0, 0.2, 2.9),
            (7.5, -1.2, -2.0),
            (30.0, 0.0, -0.7),
            (5.0, -std::f64::consts::FRAC_PI_2, 0.0),
            (5.0, std::f64::consts::FRAC_PI_2, 0.0),
        ];
        for (v, gamma, chi) in cases {
            let va = air_velocity(v, gamma, chi);
            let t = TruthSample::from_air_velocity(0.0, p, va, va, 1.0);
            assert!((t.airspeed_m_s - v).abs() < 1e-12 * v, "{v} {gamma} {chi}");
            assert!(
                (t.flight_path_angle_rad - gamma).abs() < 1e-12,
                "{v} {gamma} {chi}"
            );
            if gamma.abs() < 1.5 {
                assert!((t.heading_rad - chi).abs() < 1e-12, "{v} {gamma} {chi}");
            }
        }
        let still = TruthSample::from_air_velocity(0.0, p, Vector3::zeros(), Vector3::zeros(), 1.0);
        assert_eq!(
            (still.airspeed_m_s, still.flight_path_angle_rad),
            (0.0, 0.0)
        );
    }

    #[test]
    fn altimeter_noise_follows_the_relative_sigma_and_range() {
        let mut s = Sensors::new(SensorConfig::default()).unwrap();
        let mut r = rngs(1);
        let (mut sum_hi, mut sum_lo) = (0.0, 0.0);
        let n = 4000;
        for i in 0..n {
            let m = s.measure(&truth(i as f64 * 0.1, 20_000.0), &mut r);
            sum_hi += ((m.altimeter_m.unwrap() - 20_000.0) / 20_000.0).powi(2);
            let m = s.measure(&truth(i as f64 * 0.1, 2_000.0), &mut r);
            sum_lo += ((m.altimeter_m.unwrap() - 2_000.0) / 2_000.0).powi(2);
        }
        // Sample rms of 4000 normal draws: within 5% of sigma (5 standard errors ~ 5.6%).
        let (rms_hi, rms_lo) = ((sum_hi / n as f64).sqrt(), (sum_lo / n as f64).sqrt());
        assert!((rms_hi / 0.05 - 1.0).abs() < 0.06, "{rms_hi}");
        assert!((rms_lo / 0.02 - 1.0).abs() < 0.06, "{rms_lo}");
        assert!(
            s.measure(&truth(1e4, 36_000.0), &mut r)
                .altimeter_m
                .is_none()
        );
        assert!(s.measure(&truth(1e4, 100.0), &mut r).altimeter_m.is_none());
    }

    #[test]
    fn nav_fixes_arrive_at_their_rate_and_not_in_the_outage_band() {
        let cfg = SensorConfig {
            nav_fix: NavFixConfig {
                outage_altitude_band_m: Some((1000.0, 2000.0)),
                ..NavFixConfig::default()
            },
            ..SensorConfig::default()
        };
        let mut s = Sensors::new(cfg).unwrap();
        let mut r = rngs(2);
        let mut fixes = 0;
        for i in 0..100 {
            if s.measure(&truth(i as f64 * 0.1, 5000.0), &mut r)
                .nav_fix_ned_m
                .is_some()
            {
                fixes += 1;
            }
        }
        assert_eq!(fixes, 10, "10 s at 1 Hz");
        for i in 100..200 {
            assert!(
                s.measure(&truth(i as f64 * 0.1, 1500.0), &mut r)
                    .nav_fix_ned_m
                    .is_none()
            );
        }
    }

    #[test]
    fn each_sensor_uses_only_its_own_stream() {
        // Changing the altimeter configuration (here: removing it by range) and its stream's
        // seed must leave the velocity, air-data and nav-fix draws bit-identical.
        let mut a = Sensors::new(SensorConfig::default()).unwrap();
        let mut b = Sensors::new(SensorConfig {
            altimeter: AltimeterConfig {
                max_range_m: 0.0,
                min_range_m: 0.0,
                ..AltimeterConfig::default()
            },
            ..SensorConfig::default()
        })
        .unwrap();
        let mut ra = rngs(7);
        let mut rb = rngs(7);
        rb.altimeter = ChaCha8Rng::seed_from_u64(999);
        for i in 0..50 {
            let t = truth(i as f64 * 0.1, 3000.0);
            let (ma, mb) = (a.measure(&t, &mut ra), b.measure(&t, &mut rb));
            assert_eq!(ma.velocity_ned_m_s, mb.velocity_ned_m_s);
            assert_eq!(ma.airspeed_m_s, mb.airspeed_m_s);
            assert_eq!(ma.heading_rad, mb.heading_rad);
            assert_eq!(ma.nav_fix_ned_m, mb.nav_fix_ned_m);
            assert!(mb.altimeter_m.is_none());
        }
    }

    #[test]
    fn invalid_configuration_names_the_field() {
        let cfg = SensorConfig {
            nav_fix: NavFixConfig {
                rate_hz: 0.0,
                ..NavFixConfig::default()
            },
            ..SensorConfig::default()
        };
        match Sensors::new(cfg) {
            Err(GncError::InvalidConfig { field, .. }) => {
                assert_eq!(field, "sensors.nav_fix.rate_hz")
            }
            other => panic!("{other:?}"),
        }
    }
}
