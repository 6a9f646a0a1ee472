//! Heading controller (paper eq. 14 and the text after it): asymmetric brake `delta_a`
//! proportional to the heading error, with rate damping, an optional integral term, gain
//! scheduling on airspeed and an airspeed-scheduled authority limit. Positive `delta_a` turns
//! the vehicle right (heading increasing), so a target to the right (positive error) gives a
//! positive command.
//!
//! Why the scheduling: a parafoil turns by yawing; the steady heading rate per unit `delta_a` is
//! set by the yaw control moment (~ q S b C_n_da) against the yaw damping (~ q S b^2 C_n_r / V),
//! so it grows *linearly with airspeed* (the 6-DOF trims give `r ~ V delta_a / 47 m` from 40 km
//! to the ground). At 40 km (V ~ 19 m/s) the same deflection turns the vehicle almost three times
//! faster than near the ground, and banks it much further: the 6-DOF's glide ratio falls from 1.2
//! to 1.0 at `delta_a = 0.1` and to 0.5 at 0.3 there, against 1.19 and 1.16 at the surface. So
//! the gains and the limit scale with `V_ref / V`: the heading loop keeps the same bandwidth and
//! the largest commanded turn rate stays near the same few degrees per second at every altitude.
//!
//! Why the damping: the heading rate lags `delta_a` by a first-order response of ~5 s near the
//! ground and ~15 s at 40 km (the spiral mode), so proportional control alone overshoots and
//! oscillates aloft. The rate comes from an alpha-beta tracker on the measured heading (white
//! noise of ~1 deg per sample would make a raw difference useless), and the damping acts on the
//! difference between the desired-heading rate (a loiter's steady turn, filtered and bounded)
//! and that estimate, so steady turns are not fought and command steps give no derivative kick.

use crate::angles::wrap_pi;
use crate::error::{GncError, in_range, non_negative, positive};

/// Heading-controller gains and limits. Gains are fractions of full deflection at the reference
/// airspeed; at airspeed V they are multiplied by `reference_airspeed_m_s / V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// Proportional gain K_p, fraction of full deflection per rad of heading error (default 1.0).
    pub kp: f64,
    /// Rate-damping gain, fraction per (rad/s) of heading-rate error (default 4).
    pub kd: f64,
    /// Integral gain, fraction per (rad s) (default 0).
    pub ki: f64,
    /// Bound on the integral term's contribution, fraction of full deflection (default 0.2).
    pub integral_limit: f64,
    /// Time constant of the first-order filter on the desired-heading rate, s (default 2).
    pub derivative_filter_s: f64,
    /// Hard saturation of |delta_a|, fraction of full deflection (default 1).
    pub max_delta_a: f64,
    /// Reference airspeed of the gain schedule, m/s (default 8; 0 turns scheduling off).
    pub reference_airspeed_m_s: f64,
    /// Authority limit |delta_a| at the reference airspeed, scaled by `V_ref / V` (default 0.3:
    /// about 3 deg/s of steady turn at any altitude for the paper's vehicle).
    pub scheduled_max_delta_a: f64,
    /// Gain alpha of the alpha-beta heading tracker per sample at the design rate of 10 Hz,
    /// 0..1 (default 0.12; [`crate::Gnc`] keeps the tracker's poles at other rates).
    pub heading_filter_alpha: f64,
    /// Gain beta of the alpha-beta heading tracker per sample at 10 Hz, 0..1 (default 0.006).
    pub heading_filter_beta: f64,
    /// Bound on the desired-heading rate fed forward to the damping term, rad/s (default 0.08).
    pub max_desired_rate_rad_s: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            kp: 1.0,
            kd: 4.0,
            ki: 0.0,
            integral_limit: 0.2,
            derivative_filter_s: 2.0,
            max_delta_a: 1.0,
            reference_airspeed_m_s: 8.0,
            scheduled_max_delta_a: 0.3,
            heading_filter_alpha: 0.12,
            heading_filter_beta: 0.006,
            max_desired_rate_rad_s: 0.08,
        }
    }
}

impl ControllerConfig {
    /// Checks every field; the error names the first bad one by its path under `control.`.
    pub fn validate(&self) -> Result<(), GncError> {
        non_negative("control.kp", self.kp)?;
        non_negative("control.kd", self.kd)?;
        non_negative("control.ki", self.ki)?;
        non_negative("control.integral_limit", self.integral_limit)?;
        non_negative("control.derivative_filter_s", self.derivative_filter_s)?;
        in_range(
            "control.max_delta_a",
            self.max_delta_a,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        non_negative(
            "control.reference_airspeed_m_s",
            self.reference_airspeed_m_s,
        )?;
        in_range(
            "control.scheduled_max_delta_a",
            self.scheduled_max_delta_a,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        in_range(
            "control.heading_filter_alpha",
            self.heading_filter_alpha,
            1e-3,
            1.0,
            "must be in [0.001, 1]",
        )?;
        in_range(
            "control.heading_filter_beta",
            self.heading_filter_beta,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        positive(
            "control.max_desired_rate_rad_s",
            self.max_desired_rate_rad_s,
        )
    }
}

/// PD heading controller with airspeed scheduling, a heading tracker and anti-windup (the
/// integral is clamped and frozen in saturation).
#[derive(Debug, Clone)]
pub struct HeadingController {
    config: ControllerConfig,
    integral: f64,
    heading: Option<f64>,
    rate: f64,
    previous_desired: Option<f64>,
    desired_rate: f64,
    /// Turns allowed one way only: +1 right, -1 left, 0 both ([`HeadingController::turn_one_way`]).
    one_way: f64,
}

/// A heading error on the side a one-way controller cannot turn to is kept, not turned the
/// long way round, up to this, rad (a full circle for a few degrees would cost more than it
/// corrects; guidance re-aims as the vehicle drifts).
const ONE_WAY_TOLERANCE_RAD: f64 = 0.15;

impl HeadingController {
    /// Controller with a validated configuration.
    pub fn new(config: ControllerConfig) -> Result<Self, GncError> {
        config.validate()?;
        Ok(Self {
            config,
            integral: 0.0,
            heading: None,
            rate: 0.0,
            previous_desired: None,
            desired_rate: 0.0,
            one_way: 0.0,
        })
    }

    /// From now on turn only right (`right: true`) or only left: a heading error the other way
    /// beyond a tolerance is taken the long way round (a vehicle with one brake line lost).
    pub fn turn_one_way(&mut self, right: bool) {
        self.one_way = if right { 1.0 } else { -1.0 };
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Filtered heading, rad (None before the first command).
    pub fn heading_estimate_rad(&self) -> Option<f64> {
        self.heading
    }

    /// Estimated heading rate, rad/s (positive turning right).
    pub fn rate_estimate_rad_s(&self) -> f64 {
        self.rate
    }

    /// `delta_a` at the reference airspeed (no scheduling): see [`HeadingController::command_at`].
    pub fn command(&mut self, desired_heading_rad: f64, heading_rad: f64, dt_s: f64) -> f64 {
        let v = self.config.reference_airspeed_m_s;
        self.command_at(desired_heading_rad, heading_rad, v, dt_s)
    }

    /// `delta_a` (fraction of full deflection, positive turns right) steering the measured
    /// heading `heading_rad` toward `desired_heading_rad` (rad) at the measured airspeed
    /// `airspeed_m_s` (m/s), `dt_s` (s) after the previous call (0 on the first).
    pub fn command_at(
        &mut self,
        desired_heading_rad: f64,
        heading_rad: f64,
        airspeed_m_s: f64,
        dt_s: f64,
    ) -> f64 {
        let c = &self.config;
        // Alpha-beta tracker: predict with the rate, correct with the residual.
        let psi = match self.heading {
            Some(h) if dt_s > 0.0 => {
                let pred = h + self.rate * dt_s;
                let res = wrap_pi(heading_rad - pred);
                self.rate += c.heading_filter_beta / dt_s * res;
                wrap_pi(pred + c.heading_filter_alpha * res)
            }
            Some(h) => h,
            None => heading_rad,
        };
        self.heading = Some(psi);
        if let Some(prev) = self.previous_desired
            && dt_s > 0.0
        {
            let raw = (wrap_pi(desired_heading_rad - prev) / dt_s)
                .clamp(-c.max_desired_rate_rad_s, c.max_desired_rate_rad_s);
            let a = if c.derivative_filter_s > 0.0 {
                dt_s / (c.derivative_filter_s + dt_s)
            } else {
                1.0
            };
            self.desired_rate += a * (raw - self.desired_rate);
        }
        self.previous_desired = Some(desired_heading_rad);

        let scale = if c.reference_airspeed_m_s > 0.0 && airspeed_m_s > 0.0 {
            (c.reference_airspeed_m_s / airspeed_m_s).clamp(0.1, 10.0)
        } else {
            1.0
        };
        let limit = if c.reference_airspeed_m_s > 0.0 {
            (c.scheduled_max_delta_a * scale).min(c.max_delta_a)
        } else {
            c.max_delta_a
        };
        let mut err = wrap_pi(desired_heading_rad - psi);
        if self.one_way > 0.0 && err < -ONE_WAY_TOLERANCE_RAD {
            err += std::f64::consts::TAU;
        } else if self.one_way < 0.0 && err > ONE_WAY_TOLERANCE_RAD {
            err -= std::f64::consts::TAU;
        }
        let pd = scale * (c.kp * err + c.kd * (self.desired_rate - self.rate));
        if c.ki > 0.0 && dt_s > 0.0 && (pd + self.integral).abs() < limit {
            self.integral = (self.integral + scale * c.ki * err * dt_s)
                .clamp(-c.integral_limit, c.integral_limit);
        }
        (pd + self.integral).clamp(-limit, limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain() -> ControllerConfig {
        ControllerConfig {
            kp: 1.5,
            kd: 0.0,
            scheduled_max_delta_a: 1.0,
            ..ControllerConfig::default()
        }
    }

    #[test]
    fn turns_toward_either_side_and_saturates() {
        let mut c = HeadingController::new(plain()).unwrap();
        assert!(
            (c.command(0.2, 0.0, 0.0) - 0.3).abs() < 1e-12,
            "right: +Kp err"
        );
        let mut c = HeadingController::new(plain()).unwrap();
        assert!((c.command(-0.2, 0.0, 0.0) + 0.3).abs() < 1e-12, "left");
        let mut c = HeadingController::new(plain()).unwrap();
        // Across the +-pi cut: from 179 deg to -179 deg is a 2 deg right turn.
        let u = c.command((-179f64).to_radians(), 179f64.to_radians(), 0.0);
        assert!((u - 1.5 * 2f64.to_radians()).abs() < 1e-12, "{u}");
        let mut c = HeadingController::new(plain()).unwrap();
        assert_eq!(c.command(3.0, 0.0, 0.0), 1.0);
    }

    #[test]
    fn gains_and_authority_scale_with_airspeed() {
        // Default: 0.3 at 8 m/s; at 16 m/s both the gain and the limit halve.
        let cfg = ControllerConfig::default();
        let mut c = HeadingController::new(cfg).unwrap();
        let u8 = c.command_at(0.1, 0.0, 8.0, 0.0);
        assert!((u8 - cfg.kp * 0.1).abs() < 1e-12, "{u8}");
        let mut c = HeadingController::new(cfg).unwrap();
        let u16 = c.command_at(0.1, 0.0, 16.0, 0.0);
        assert!((u16 - 0.5 * cfg.kp * 0.1).abs() < 1e-12, "{u16}");
        let mut c = HeadingController::new(cfg).unwrap();
        assert!((c.command_at(3.0, 0.0, 8.0, 0.0) - 0.3).abs() < 1e-12);
        let mut c = HeadingController::new(cfg).unwrap();
        assert!((c.command_at(-3.0, 0.0, 16.0, 0.0) + 0.15).abs() < 1e-12);
    }

    #[test]
    fn tracker_follows_a_steady_turn_and_damping_opposes_an_unwanted_one() {
        // Heading turning at 0.05 rad/s, measured exactly: the tracker's rate converges to it.
        let run = |kd: f64| {
            let cfg = ControllerConfig {
                kd,
                ..ControllerConfig::default()
            };
            let mut c = HeadingController::new(cfg).unwrap();
            let mut u = 0.0;
            for k in 0..600 {
                let psi = 0.05 * k as f64 * 0.1;
                // The desired heading turns with the vehicle (a loiter): nothing to correct.
                u = c.command_at(psi, psi, 8.0, if k == 0 { 0.0 } else { 0.1 });
            }
            assert!(
                (c.rate_estimate_rad_s() - 0.05).abs() < 1e-3,
                "{}",
                c.rate_estimate_rad_s()
            );
            assert!(u.abs() < 0.02, "steady turn not fought: {u}");
            // Now the desired heading stops while the vehicle keeps turning right for 1 s.
            let psi0 = 0.05 * 599.0 * 0.1;
            for k in 600..610 {
                u = c.command_at(psi0, 0.05 * k as f64 * 0.1, 8.0, 0.1);
            }
            u
        };
        let (with, without) = (run(4.0), run(0.0));
        // Proportional alone: Kp times the ~0.05 rad error, minus the tracker's small lag.
        assert!(without < -0.03 && without > -0.06, "{without}");
        // Damping adds kd (0 - desired-rate filter lag) times the 0.05 rad/s: clearly more.
        assert!(with < without - 0.05, "{with} vs {without}");
    }

    #[test]
    fn integral_removes_a_steady_bias() {
        let cfg = ControllerConfig {
            ki: 0.05,
            ..plain()
        };
        let mut c = HeadingController::new(cfg).unwrap();
        let mut u = 0.0;
        for _ in 0..1000 {
            u = c.command(0.01, 0.0, 0.1);
        }
        // 100 s of 0.01 rad error at ki = 0.05 integrates 0.05, on top of Kp * 0.01 = 0.015.
        assert!((u - (0.015 + 0.05)).abs() < 1e-3, "{u}");
    }
}
