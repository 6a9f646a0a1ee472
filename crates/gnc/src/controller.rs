//! Heading controller (paper eq. 14 and the text after it): asymmetric brake `delta_a`
//! proportional to the heading error, with optional derivative and integral terms, saturated.
//! Positive `delta_a` turns the vehicle right (heading increasing), so a target to the right
//! (positive error) gives a positive command.

use crate::angles::wrap_pi;
use crate::error::{GncError, in_range, non_negative};

/// Heading-controller gains and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// Proportional gain K_p, fraction of full deflection per rad of heading error (default 1.5).
    pub kp: f64,
    /// Derivative gain, fraction per (rad/s) of error rate (default 0: proportional only).
    pub kd: f64,
    /// Integral gain, fraction per (rad s) (default 0).
    pub ki: f64,
    /// Bound on the integral term's contribution, fraction of full deflection (default 0.2).
    pub integral_limit: f64,
    /// Time constant of the first-order filter on the error rate, s (default 1).
    pub derivative_filter_s: f64,
    /// Saturation of |delta_a|, fraction of full deflection (default 1).
    pub max_delta_a: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            kp: 1.5,
            kd: 0.0,
            ki: 0.0,
            integral_limit: 0.2,
            derivative_filter_s: 1.0,
            max_delta_a: 1.0,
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
        )
    }
}

/// PID heading controller with anti-windup (the integral is clamped and frozen in saturation).
#[derive(Debug, Clone)]
pub struct HeadingController {
    config: ControllerConfig,
    integral: f64,
    previous_error: Option<f64>,
    error_rate: f64,
}

impl HeadingController {
    /// Controller with a validated configuration.
    pub fn new(config: ControllerConfig) -> Result<Self, GncError> {
        config.validate()?;
        Ok(Self {
            config,
            integral: 0.0,
            previous_error: None,
            error_rate: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// `delta_a` (fraction of full deflection, positive turns right) steering the measured
    /// heading `heading_rad` toward `desired_heading_rad` (rad), `dt_s` (s) after the previous
    /// call (0 on the first).
    pub fn command(&mut self, desired_heading_rad: f64, heading_rad: f64, dt_s: f64) -> f64 {
        let c = &self.config;
        let err = wrap_pi(desired_heading_rad - heading_rad);
        if let Some(prev) = self.previous_error
            && dt_s > 0.0
        {
            let raw = wrap_pi(err - prev) / dt_s;
            let a = if c.derivative_filter_s > 0.0 {
                dt_s / (c.derivative_filter_s + dt_s)
            } else {
                1.0
            };
            self.error_rate += a * (raw - self.error_rate);
        }
        self.previous_error = Some(err);
        let unsat = c.kp * err + c.kd * self.error_rate + self.integral;
        if c.ki > 0.0 && dt_s > 0.0 && unsat.abs() < c.max_delta_a {
            self.integral =
                (self.integral + c.ki * err * dt_s).clamp(-c.integral_limit, c.integral_limit);
        }
        (c.kp * err + c.kd * self.error_rate + self.integral).clamp(-c.max_delta_a, c.max_delta_a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_toward_either_side_and_saturates() {
        let mut c = HeadingController::new(ControllerConfig::default()).unwrap();
        assert!(
            (c.command(0.2, 0.0, 0.0) - 0.3).abs() < 1e-12,
            "right: +Kp err"
        );
        let mut c = HeadingController::new(ControllerConfig::default()).unwrap();
        assert!((c.command(-0.2, 0.0, 0.0) + 0.3).abs() < 1e-12, "left");
        let mut c = HeadingController::new(ControllerConfig::default()).unwrap();
        // Across the +-pi cut: from 179 deg to -179 deg is a 2 deg right turn.
        let u = c.command((-179f64).to_radians(), 179f64.to_radians(), 0.0);
        assert!((u - 1.5 * 2f64.to_radians()).abs() < 1e-12, "{u}");
        assert_eq!(c.command(3.0, 0.0, 0.1), 1.0);
    }

    #[test]
    fn integral_removes_a_steady_bias() {
        let cfg = ControllerConfig {
            ki: 0.05,
            ..ControllerConfig::default()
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
