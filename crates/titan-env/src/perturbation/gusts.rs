//! Layer 3: deterministic discrete 1-cosine gusts.

use nalgebra::Vector3;

use crate::error::{EnvError, check_finite, check_positive};

/// A discrete 1-cosine gust: `A (1 - cos(2 pi (t - t0) / D)) / 2` for `t0 <= t <= t0 + D`,
/// zero otherwise; peak `A` at mid-duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteGust {
    /// Simulation time at which the gust starts, s.
    pub start_time_s: f64,
    /// Duration of the gust, s (> 0).
    pub duration_s: f64,
    /// Peak wind added at mid-duration, m/s, NED.
    pub amplitude_ned_m_s: [f64; 3],
}

impl DiscreteGust {
    /// Checks the fields; errors name them as `gusts[index].<field>`.
    pub fn validate(&self, index: usize) -> Result<(), EnvError> {
        check_finite(format!("gusts[{index}].start_time_s"), self.start_time_s)?;
        check_positive(format!("gusts[{index}].duration_s"), self.duration_s)?;
        for (axis, a) in ["north", "east", "down"].iter().zip(self.amplitude_ned_m_s) {
            check_finite(format!("gusts[{index}].amplitude_ned_m_s.{axis}"), a)?;
        }
        Ok(())
    }

    /// The gust's shape factor in [0, 1] at time `t_s` (s) and its time derivative, 1/s.
    #[inline]
    pub(super) fn shape(&self, t_s: f64) -> (f64, f64) {
        let tau = (t_s - self.start_time_s) / self.duration_s;
        if (0.0..=1.0).contains(&tau) {
            let w = std::f64::consts::TAU / self.duration_s;
            let phase = std::f64::consts::TAU * tau;
            (0.5 * (1.0 - phase.cos()), 0.5 * w * phase.sin())
        } else {
            (0.0, 0.0)
        }
    }

    /// Gust wind, m/s, NED, at time `t_s` (s).
    #[inline]
    pub fn wind_ned_m_s(&self, t_s: f64) -> Vector3<f64> {
        Vector3::from(self.amplitude_ned_m_s) * self.shape(t_s).0
    }

    /// Time derivative of the gust wind, m/s^2, NED, at time `t_s` (s).
    #[inline]
    pub fn rate_ned_m_s2(&self, t_s: f64) -> Vector3<f64> {
        Vector3::from(self.amplitude_ned_m_s) * self.shape(t_s).1
    }
}
