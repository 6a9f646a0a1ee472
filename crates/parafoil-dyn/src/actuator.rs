//! Trailing-edge controls: sign convention, saturation, rate limit and first-order lag.
//!
//! # Convention
//!
//! Deflections are fractions of the full trailing-edge pull delta_max = 0.16 m (docs/physics.md
//! note 9). The two lines are pulled by two winches: `left` and `right`, each in
//! [0, max_deflection]. The control pair of paper eq. 6 is
//!
//! * `delta_a = right - left`: positive pulls the right trailing edge, which adds drag on the
//!   right and yaws the vehicle to the right (Table 3's C_n_delta_a > 0 gives a positive, i.e.
//!   nose-right, yawing moment in FRD): **positive `delta_a` turns right**, heading increasing,
//!   clockwise seen from above.
//! * `delta_s = min(left, right)`: the symmetric (brake) part, in [0, max_deflection].
//!
//! Hence `delta_s + |delta_a| <= max_deflection`. A command outside that set is saturated with
//! turn priority: `delta_a` is clipped to [-max, max] first, then `delta_s` to
//! [0, max - |delta_a|].
//!
//! # Dynamics and integration
//!
//! Each winch follows the saturated command through a first-order lag (time constant tau)
//! and a rate limit. The actual deflections are *not* RK4 states: [`ActuatorParams::advance`]
//! updates them once per integration step with the exact solution of the lag over the step,
//! then clips the change to the rate limit; the RK4 stages see the deflection interpolated
//! linearly between the step's start and end values. The exact update is stable for any step
//! and any tau >= 0 (a rate limiter inside RK4 would chatter), and a pure lag is followed to
//! second order in dt.

use crate::params::ActuatorParams;

/// A pair of trailing-edge deflections (commanded or actual), fractions of full deflection.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Asymmetric deflection, right minus left; positive turns right. In [-1, 1].
    pub delta_a: f64,
    /// Symmetric (brake) deflection, min(left, right). In [0, 1].
    pub delta_s: f64,
}

impl Controls {
    /// No deflection.
    pub const NEUTRAL: Self = Self {
        delta_a: 0.0,
        delta_s: 0.0,
    };

    /// Controls with asymmetric deflection `delta_a` and symmetric deflection `delta_s`
    /// (fractions of full deflection).
    #[inline]
    pub fn new(delta_a: f64, delta_s: f64) -> Self {
        Self { delta_a, delta_s }
    }

    /// Left and right trailing-edge pulls (fractions of full deflection).
    #[inline]
    pub fn left_right(&self) -> (f64, f64) {
        (
            self.delta_s + (-self.delta_a).max(0.0),
            self.delta_s + self.delta_a.max(0.0),
        )
    }

    /// Controls from left and right pulls (fractions of full deflection).
    #[inline]
    pub fn from_left_right(left: f64, right: f64) -> Self {
        Self {
            delta_a: right - left,
            delta_s: left.min(right),
        }
    }

    /// Linear interpolation: `self` at `f = 0`, `other` at `f = 1`.
    #[inline]
    pub fn lerp(&self, other: &Self, f: f64) -> Self {
        Self {
            delta_a: self.delta_a + f * (other.delta_a - self.delta_a),
            delta_s: self.delta_s + f * (other.delta_s - self.delta_s),
        }
    }
}

impl ActuatorParams {
    /// The nearest achievable deflection to `command`, with turn priority (module docs).
    /// Non-finite commands propagate (the run then fails visibly rather than silently).
    #[inline]
    pub fn saturate(&self, command: &Controls) -> Controls {
        let max = self.max_deflection;
        let delta_a = command.delta_a.clamp(-max, max);
        let delta_s = command.delta_s.clamp(0.0, max - delta_a.abs());
        Controls { delta_a, delta_s }
    }

    /// Actual deflection after `dt_s` (s) starting from `current` with `command` held:
    /// exact first-order lag of each winch toward the saturated command, then the rate limit.
    pub fn advance(&self, current: &Controls, command: &Controls, dt_s: f64) -> Controls {
        self.advance_with_decay(current, command, dt_s, self.decay(dt_s))
    }

    /// Fraction of the remaining lag error left after `dt_s` (s): exp(-dt / tau), 0 for
    /// tau = 0.
    #[inline]
    pub fn decay(&self, dt_s: f64) -> f64 {
        if self.time_constant_s > 0.0 {
            (-dt_s / self.time_constant_s).exp()
        } else {
            0.0
        }
    }

    /// [`ActuatorParams::advance`] with the lag factor `decay` = [`ActuatorParams::decay`]`(dt_s)`
    /// supplied by the caller (who may have cached it).
    #[inline]
    pub fn advance_with_decay(
        &self,
        current: &Controls,
        command: &Controls,
        dt_s: f64,
        decay: f64,
    ) -> Controls {
        let target = self.saturate(command);
        let (l0, r0) = current.left_right();
        let (lt, rt) = target.left_right();
        let max_step = self.rate_limit_per_s * dt_s;
        let step = |x0: f64, xt: f64| x0 + ((xt - x0) * (1.0 - decay)).clamp(-max_step, max_step);
        Controls::from_left_right(step(l0, lt), step(r0, rt))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_turn_priority() {
        let act = ActuatorParams::default();
        let s = act.saturate(&Controls::new(1.5, 0.7));
        assert_eq!(s, Controls::new(1.0, 0.0));
        let s = act.saturate(&Controls::new(-0.4, 0.9));
        assert!((s.delta_a + 0.4).abs() < 1e-15 && (s.delta_s - 0.6).abs() < 1e-15);
        let s = act.saturate(&Controls::new(0.2, -0.3));
        assert_eq!(s.delta_s, 0.0);
    }

    #[test]
    fn left_right_round_trip() {
        for c in [
            Controls::new(0.3, 0.2),
            Controls::new(-0.5, 0.1),
            Controls::new(0.0, 0.8),
        ] {
            let (l, r) = c.left_right();
            let back = Controls::from_left_right(l, r);
            assert!((back.delta_a - c.delta_a).abs() < 1e-15);
            assert!((back.delta_s - c.delta_s).abs() < 1e-15);
        }
    }

    #[test]
    fn lag_matches_exponential() {
        // Pure lag (no rate limit): after n steps the deflection is 1 - exp(-t/tau), exactly
        // and independent of the step size.
        let act = ActuatorParams {
            max_deflection: 1.0,
            rate_limit_per_s: f64::INFINITY,
            time_constant_s: 0.4,
        };
        let mut x = Controls::NEUTRAL;
        let cmd = Controls::new(0.0, 1.0);
        for _ in 0..20 {
            x = act.advance(&x, &cmd, 0.05);
        }
        let expected = 1.0 - (-1.0_f64 / 0.4).exp();
        assert!((x.delta_s - expected).abs() < 1e-12, "{}", x.delta_s);
    }

    #[test]
    fn rate_limit_bounds_slew() {
        // With tau = 0 the winch moves at exactly the rate limit until it reaches the command.
        let act = ActuatorParams {
            max_deflection: 1.0,
            rate_limit_per_s: 0.5,
            time_constant_s: 0.0,
        };
        let mut x = Controls::NEUTRAL;
        let cmd = Controls::new(0.8, 0.0);
        for _ in 0..10 {
            x = act.advance(&x, &cmd, 0.1);
        }
        assert!((x.delta_a - 0.5).abs() < 1e-12, "{}", x.delta_a);
        for _ in 0..10 {
            x = act.advance(&x, &cmd, 0.1);
        }
        assert!((x.delta_a - 0.8).abs() < 1e-12);
    }
}
