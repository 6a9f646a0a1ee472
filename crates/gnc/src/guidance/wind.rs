//! The planning wind: an a-priori profile from the GNC's configuration, corrected near the
//! current altitude by the wind estimate.

use std::f64::consts::FRAC_PI_2;

use titan_env::LogisticZonal;
use titan_env::fastmath as fm;

/// A-priori shape of the wind profile used for planning below (and above) the current altitude:
/// part of the GNC's configuration (the nominal design), never the run's wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindPrior {
    /// The current estimate at every altitude.
    Constant,
    /// titan-env's logistic mean profile `W(h) = w300 / (1 + exp((z0 - h) / L))`
    /// ([`LogisticZonal`]) turned to blow toward `toward_azimuth_rad`, corrected near the current
    /// altitude by the difference between estimate and profile (see [`PlanningWind`]). Default:
    /// [`LogisticZonal::default`] (the docs/physics.md fit to the Huygens winds, 46.5 m/s, 45.2 km,
    /// 10.7 km), eastward.
    Logistic {
        /// The profile's speed along its direction.
        profile: LogisticZonal,
        /// Direction the wind blows toward, rad from north toward east (pi/2 = eastward).
        toward_azimuth_rad: f64,
    },
}

impl Default for WindPrior {
    fn default() -> Self {
        Self::Logistic {
            profile: LogisticZonal::default(),
            toward_azimuth_rad: FRAC_PI_2,
        }
    }
}

impl WindPrior {
    /// Prior wind speed along its direction, m/s, and its altitude derivative, 1/s, at altitude
    /// `altitude_m` (m): one exponential.
    ///
    /// The logistic is evaluated here in its direct form rather than by
    /// [`LogisticZonal::eastward_and_gradient`], whose overflow-safe form (the sigmoid from
    /// `exp(-|x|)`) rounds differently: the planner's decisions, and so every guided run,
    /// depend on these bits. Its exponential overflows only ~7500 km below the surface.
    #[inline]
    fn speed(&self, altitude_m: f64) -> (f64, f64) {
        match *self {
            Self::Constant => (0.0, 0.0),
            Self::Logistic {
                profile:
                    LogisticZonal {
                        w300_m_s,
                        z0_m,
                        scale_length_m,
                    },
                ..
            } => {
                let x = fm::exp((z0_m - altitude_m) / scale_length_m);
                let w = w300_m_s / (1.0 + x);
                (w, w * x / (scale_length_m * (1.0 + x)))
            }
        }
    }

    /// Unit vector (north, east) the prior wind blows toward.
    fn direction(&self) -> [f64; 2] {
        match *self {
            Self::Constant => [0.0, 0.0],
            Self::Logistic {
                toward_azimuth_rad, ..
            } => {
                let (s, c) = titan_env::fastmath::sin_cos(toward_azimuth_rad);
                [c, s]
            }
        }
    }
}

/// The horizontal wind assumed by the planner at every altitude: the prior profile plus the
/// difference between the current estimate and the prior at the current altitude, that
/// difference fading with altitude separation over the correlation length (docs/physics.md section 6:
/// perturbations are altitude-correlated over a few km). With [`WindPrior::Constant`] it is
/// the estimate everywhere. Vertical wind is not planned for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanningWind {
    prior: WindPrior,
    direction: [f64; 2],
    offset: [f64; 2],
    reference_altitude_m: f64,
    inverse_correlation_length: f64,
}

impl PlanningWind {
    /// Planning wind from the prior `prior`, the estimate (north, east) `estimate_ne_m_s` (m/s)
    /// at altitude `altitude_m` (m) and the correlation length `correlation_length_m` (m).
    pub fn new(
        prior: WindPrior,
        estimate_ne_m_s: [f64; 2],
        altitude_m: f64,
        correlation_length_m: f64,
    ) -> Self {
        let direction = prior.direction();
        let (w, _) = prior.speed(altitude_m);
        Self {
            prior,
            direction,
            offset: [
                estimate_ne_m_s[0] - w * direction[0],
                estimate_ne_m_s[1] - w * direction[1],
            ],
            reference_altitude_m: altitude_m,
            inverse_correlation_length: 1.0 / correlation_length_m,
        }
    }

    /// The same prior and correlation length with a new estimate `estimate_ne_m_s` (m/s) at
    /// altitude `altitude_m` (m): [`PlanningWind::new`] without re-deriving the prior's direction.
    #[inline]
    pub fn rebased(&self, estimate_ne_m_s: [f64; 2], altitude_m: f64) -> Self {
        let (w, _) = self.prior.speed(altitude_m);
        let d = self.direction;
        Self {
            offset: [estimate_ne_m_s[0] - w * d[0], estimate_ne_m_s[1] - w * d[1]],
            reference_altitude_m: altitude_m,
            ..*self
        }
    }

    /// Planned wind (north, east), m/s, and its altitude derivative (north, east), 1/s, at
    /// altitude `altitude_m` (m).
    #[inline]
    pub fn wind_and_gradient_ne(&self, altitude_m: f64) -> ([f64; 2], [f64; 2]) {
        if matches!(self.prior, WindPrior::Constant) {
            return (self.offset, [0.0; 2]);
        }
        let (w, dw) = self.prior.speed(altitude_m);
        let dz = altitude_m - self.reference_altitude_m;
        let f = fm::exp(-dz.abs() * self.inverse_correlation_length);
        let df = -dz.signum() * f * self.inverse_correlation_length;
        let d = self.direction;
        (
            [w * d[0] + f * self.offset[0], w * d[1] + f * self.offset[1]],
            [
                dw * d[0] + df * self.offset[0],
                dw * d[1] + df * self.offset[1],
            ],
        )
    }

    /// Planned wind (north, east), m/s, at altitude `altitude_m` (m).
    #[inline]
    pub fn wind_ne(&self, altitude_m: f64) -> [f64; 2] {
        self.wind_and_gradient_ne(altitude_m).0
    }

    /// Altitude derivative of the planned wind (north, east), 1/s, at `altitude_m` (m).
    #[inline]
    pub fn wind_gradient_ne(&self, altitude_m: f64) -> [f64; 2] {
        self.wind_and_gradient_ne(altitude_m).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logistic_prior_is_titan_envs_profile() {
        // The same function as titan-env's `LogisticZonal`, rounded its own way: far from the
        // reference altitude (the offset faded to nothing) the planned wind is the profile.
        let prior = WindPrior::default();
        let profile = LogisticZonal::default();
        let wind = PlanningWind::new(prior, [0.0, 0.0], 200_000.0, 1.0);
        for i in 0..=60 {
            let h = 1000.0 * f64::from(i);
            let (w, dw) = wind.wind_and_gradient_ne(h);
            let (e, de) = profile.eastward_and_gradient(h);
            assert!((w[1] / e - 1.0).abs() < 1e-14, "{h} m: {} vs {e}", w[1]);
            assert!((dw[1] / de - 1.0).abs() < 1e-13, "{h} m: {} vs {de}", dw[1]);
            assert!(w[0].abs() < 1e-15 * e && dw[0].abs() < 1e-15 * de);
        }
    }
}
