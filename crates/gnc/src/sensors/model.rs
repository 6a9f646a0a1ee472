//! The sensor suite of one run: measuring the truth at each GNC tick.

use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{MAX_PENDING_FIXES, Measurements, NavHandover, SensorConfig, SensorRngs, TruthSample};
use crate::error::GncError;

#[inline]
fn normal<R: Rng>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// The sensor suite: configuration plus the TRN fix clock and the fixes still being processed.
#[derive(Debug, Clone)]
pub struct Sensors {
    config: SensorConfig,
    next_fix_time_s: Option<f64>,
    start_time_s: f64,
    /// Fixes taken but not yet delivered: (image time s, fix m NED), oldest first.
    pending: [(f64, Vector3<f64>); MAX_PENDING_FIXES],
    pending_len: usize,
}

impl Sensors {
    /// Sensors with a validated configuration.
    pub fn new(config: SensorConfig) -> Result<Self, GncError> {
        config.validate()?;
        Ok(Self {
            config,
            next_fix_time_s: None,
            start_time_s: 0.0,
            pending: [(0.0, Vector3::zeros()); MAX_PENDING_FIXES],
            pending_len: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Samples every sensor for the true state `truth`, drawing noise from `rngs`. The first
    /// call takes a TRN image (unless in outage) and carries the hand-over estimate; later
    /// images follow at the configured rate, each fix delivered after the latency.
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
        let altimeter_m = (h <= a.max_range_m && h >= a.min_range_m)
            .then(|| h * (1.0 + a.relative_bias + a.relative_sigma(h) * n_alt));

        let t = truth.time_s;
        let first = self.next_fix_time_s.is_none();
        if first {
            self.start_time_s = t;
        }
        let period = 1.0 / c.nav_fix.rate_hz;
        let due = self.next_fix_time_s.is_none_or(|next| t >= next - 1e-9);
        if due {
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
            let since = t - self.start_time_s;
            let hidden = h > f.max_altitude_m
                || f.outage_altitude_band_m
                    .is_some_and(|(lo, hi)| h >= lo && h <= hi)
                || f.outage_windows_s
                    .iter()
                    .any(|&(lo, hi)| since >= lo && since <= hi);
            if !(hidden || u < f.outage_probability) {
                let fix = truth.position_ned_m + Vector3::from(f.bias_ned_m) + noise;
                self.push_fix(t, fix);
            }
        }
        let handover = first.then(|| {
            let hc = &self.config.handover;
            let n = normal(&mut rngs.nav_fix);
            let e = normal(&mut rngs.nav_fix);
            let z = normal(&mut rngs.nav_fix);
            NavHandover {
                north_m: truth.position_ned_m.x + hc.position_sigma_m * n,
                east_m: truth.position_ned_m.y + hc.position_sigma_m * e,
                altitude_m: h + hc.altitude_sigma_m * z,
            }
        });
        let (nav_fix_time_s, nav_fix_ned_m) = match self.pop_fix(t) {
            Some((tf, fix)) => (tf, Some(fix)),
            None => (f64::NAN, None),
        };

        Measurements {
            time_s: t,
            velocity_ned_m_s: velocity,
            airspeed_m_s: airspeed,
            flight_path_angle_rad: gamma,
            heading_rad: heading,
            altimeter_m,
            nav_fix_ned_m,
            nav_fix_time_s,
            handover,
        }
    }

    /// Queues a fix of an image taken at `t`; with the queue full the oldest is dropped.
    fn push_fix(&mut self, t: f64, fix: Vector3<f64>) {
        if self.pending_len == MAX_PENDING_FIXES {
            self.pending.rotate_left(1);
            self.pending_len -= 1;
        }
        self.pending[self.pending_len] = (t, fix);
        self.pending_len += 1;
    }

    /// The newest fix whose processing has finished by `t` (older finished ones are
    /// superseded and dropped).
    fn pop_fix(&mut self, t: f64) -> Option<(f64, Vector3<f64>)> {
        let latency = self.config.nav_fix.latency_s;
        let ready = self.pending[..self.pending_len]
            .iter()
            .take_while(|(tf, _)| t >= tf + latency - 1e-9)
            .count();
        if ready == 0 {
            return None;
        }
        let fix = self.pending[ready - 1];
        self.pending.rotate_left(ready);
        self.pending_len -= ready;
        Some(fix)
    }
}
