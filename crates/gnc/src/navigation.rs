//! Navigation filter: three decoupled scalar Kalman filters on north, east (target NED, m) and
//! spherical altitude (m), each propagated with the measured velocity and corrected by TRN fixes;
//! the altitude channel is also corrected by the radar altimeter when it has lock. Between fixes
//! (and during TRN outages) the filter coasts on the velocity measurements, its variance growing
//! with the integrated velocity noise.
//!
//! Decoupling the axes is exact for this measurement model: the fixes carry independent noise per
//! axis and the velocity drives each channel separately.

use nalgebra::Vector3;
use titan_env::constants::MEAN_RADIUS_M;

use crate::error::{GncError, non_negative, positive};
use crate::sensors::{AltimeterConfig, Measurements, SensorConfig};

/// Navigation-filter settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavConfig {
    /// Assumed 1-sigma error of the initial horizontal position handed over by the entry
    /// navigation, m per axis (default 100).
    pub initial_position_sigma_m: f64,
    /// Assumed 1-sigma error of the initial altitude, m (default 100).
    pub initial_altitude_sigma_m: f64,
    /// Extra random-walk process noise of each position channel, m^2/s (default 0.01): covers
    /// unmodelled velocity errors beyond the white noise of the velocity sensor.
    pub process_noise_m2_s: f64,
}

impl Default for NavConfig {
    fn default() -> Self {
        Self {
            initial_position_sigma_m: 100.0,
            initial_altitude_sigma_m: 100.0,
            process_noise_m2_s: 0.01,
        }
    }
}

impl NavConfig {
    /// Checks every field; the error names the first bad one by its path under `navigation.`.
    pub fn validate(&self) -> Result<(), GncError> {
        positive(
            "navigation.initial_position_sigma_m",
            self.initial_position_sigma_m,
        )?;
        positive(
            "navigation.initial_altitude_sigma_m",
            self.initial_altitude_sigma_m,
        )?;
        non_negative("navigation.process_noise_m2_s", self.process_noise_m2_s)
    }
}

/// Estimated north (m), east (m) and altitude (m) with their variances.
#[derive(Debug, Clone)]
pub struct NavFilter {
    config: NavConfig,
    velocity_sigma_m_s: f64,
    fix_sigma_m: f64,
    altimeter: AltimeterConfig,
    x: [f64; 3],
    p: [f64; 3],
    last_time_s: Option<f64>,
}

#[inline]
fn kalman_update(x: &mut f64, p: &mut f64, z: f64, r: f64) {
    let k = *p / (*p + r);
    *x += k * (z - *x);
    *p *= 1.0 - k;
}

impl NavFilter {
    /// Filter for the sensors the GNC assumes (`sensors`: the velocity noise, the TRN fix
    /// noise and the altimeter model). Not initialised until the first [`NavFilter::update`].
    pub fn new(config: NavConfig, sensors: &SensorConfig) -> Result<Self, GncError> {
        config.validate()?;
        non_negative("sensors.velocity_sigma_m_s", sensors.velocity_sigma_m_s)?;
        positive("sensors.nav_fix.sigma_m", sensors.nav_fix.sigma_m)?;
        Ok(Self {
            config,
            velocity_sigma_m_s: sensors.velocity_sigma_m_s,
            fix_sigma_m: sensors.nav_fix.sigma_m,
            altimeter: sensors.altimeter,
            x: [0.0; 3],
            p: [0.0; 3],
            last_time_s: None,
        })
    }

    /// Whether the filter has been initialised.
    pub fn is_initialized(&self) -> bool {
        self.last_time_s.is_some()
    }

    /// One filter cycle with the measurements `m`. The first call initialises the state at the
    /// hand-over estimate with the assumed hand-over variances (without a hand-over: at the
    /// fix, or at the target at the altimeter's altitude, with 100 km variances), then corrects
    /// it like any later cycle. A fix taken before `m.time_s` (TRN latency) is carried forward
    /// to now with the measured velocity before it corrects the estimate.
    pub fn update(&mut self, m: &Measurements) {
        let dt = match self.last_time_s {
            None => {
                let c = &self.config;
                let (sp, sa) = match m.handover {
                    Some(h) => {
                        self.x = [h.north_m, h.east_m, h.altitude_m];
                        (c.initial_position_sigma_m, c.initial_altitude_sigma_m)
                    }
                    None => {
                        let fix = m.nav_fix_ned_m.unwrap_or_else(Vector3::zeros);
                        let alt = m
                            .altimeter_m
                            .unwrap_or_else(|| titan_env::frame::altitude_m(&fix));
                        self.x = [fix.x, fix.y, alt];
                        (1e5, 1e5)
                    }
                };
                self.p = [sp * sp, sp * sp, sa * sa];
                0.0
            }
            Some(t0) => (m.time_s - t0).max(0.0),
        };
        self.last_time_s = Some(m.time_s);

        let v = m.velocity_ned_m_s;
        let climb = titan_env::frame::climb_rate_m_s(&self.position_ned(), &v);
        if dt > 0.0 {
            self.x[0] += v.x * dt;
            self.x[1] += v.y * dt;
            self.x[2] += climb * dt;
            let q = (self.velocity_sigma_m_s * dt).powi(2) + self.config.process_noise_m2_s * dt;
            for p in &mut self.p {
                *p += q;
            }
        }

        if let Some(fix) = m.nav_fix_ned_m {
            let r = self.fix_sigma_m * self.fix_sigma_m;
            let age = if m.nav_fix_time_s.is_finite() {
                (m.time_s - m.nav_fix_time_s).max(0.0)
            } else {
                0.0
            };
            let alt = titan_env::frame::altitude_m(&fix);
            kalman_update(&mut self.x[0], &mut self.p[0], fix.x + v.x * age, r);
            kalman_update(&mut self.x[1], &mut self.p[1], fix.y + v.y * age, r);
            kalman_update(&mut self.x[2], &mut self.p[2], alt + climb * age, r);
        }
        if let Some(h) = m.altimeter_m {
            let sigma = self.altimeter.sigma_m(h);
            kalman_update(&mut self.x[2], &mut self.p[2], h, sigma * sigma);
        }
    }

    /// Estimated north position, m (target NED).
    #[inline]
    pub fn north_m(&self) -> f64 {
        self.x[0]
    }

    /// Estimated east position, m (target NED).
    #[inline]
    pub fn east_m(&self) -> f64 {
        self.x[1]
    }

    /// Estimated spherical altitude, m.
    #[inline]
    pub fn altitude_m(&self) -> f64 {
        self.x[2]
    }

    /// 1-sigma of the (north, east, altitude) estimates, m.
    pub fn sigma_m(&self) -> [f64; 3] {
        [self.p[0].sqrt(), self.p[1].sqrt(), self.p[2].sqrt()]
    }

    /// Estimated position in the target NED frame, m: the point at the estimated north and east
    /// components whose spherical altitude is the estimated altitude.
    pub fn position_ned(&self) -> Vector3<f64> {
        let r = MEAN_RADIUS_M + self.x[2];
        let horiz2 = self.x[0] * self.x[0] + self.x[1] * self.x[1];
        let down = MEAN_RADIUS_M - (r * r - horiz2).max(0.0).sqrt();
        Vector3::new(self.x[0], self.x[1], down)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::NavHandover;

    fn meas(t: f64, v: Vector3<f64>, fix: Option<Vector3<f64>>) -> Measurements {
        Measurements {
            time_s: t,
            velocity_ned_m_s: v,
            airspeed_m_s: 10.0,
            flight_path_angle_rad: -0.6,
            heading_rad: 0.0,
            altimeter_m: None,
            nav_fix_ned_m: fix,
            nav_fix_time_s: t,
            handover: (t == 0.0).then_some(NavHandover {
                north_m: 1000.0 + 80.0,
                east_m: 2000.0 - 60.0,
                altitude_m: 5000.0,
            }),
        }
    }

    #[test]
    fn position_ned_round_trips_the_spherical_altitude() {
        let mut f = NavFilter::new(NavConfig::default(), &SensorConfig::default()).unwrap();
        f.x = [-30_000.0, 25_000.0, 12_000.0];
        let p = f.position_ned();
        assert!((titan_env::frame::altitude_m(&p) - 12_000.0).abs() < 1e-6);
    }

    #[test]
    fn coasts_on_exact_velocity_and_converges_on_fixes() {
        let exact = SensorConfig {
            velocity_sigma_m_s: 0.0,
            ..SensorConfig::default()
        };
        let mut f = NavFilter::new(NavConfig::default(), &exact).unwrap();
        let v = Vector3::new(3.0, -4.0, 2.0);
        let p0 = Vector3::new(1000.0, 2000.0, -5000.0);
        f.update(&meas(0.0, v, None));
        let e0 = Vector3::new(f.north_m() - p0.x, f.east_m() - p0.y, 0.0);
        // 100 s of exact velocity and no fix: the initial error is carried unchanged.
        for i in 1..=1000 {
            f.update(&meas(i as f64 * 0.1, v, None));
        }
        let truth = p0 + v * 100.0;
        assert!((f.north_m() - truth.x - e0.x).abs() < 1e-6);
        assert!((f.east_m() - truth.y - e0.y).abs() < 1e-6);
        // Now exact fixes every second: the error shrinks to a small fraction of the start.
        for i in 1001..=1600 {
            let t = i as f64 * 0.1;
            let p = p0 + v * t;
            let fix = (i % 10 == 0).then_some(p);
            f.update(&meas(t, v, fix));
        }
        let p = p0 + v * 160.0;
        assert!(
            (f.north_m() - p.x).abs() < 0.05 * e0.x.abs().max(1.0),
            "{}",
            f.north_m() - p.x
        );
    }
}
