//! The classical fourth-order Runge-Kutta step, written once for every model of the crate:
//! the 6-DOF vehicle (one, or several in lanes: [`crate::stepper`]), the point mass and the
//! drogue. Allocation-free.
//!
//! A state only has to say how to move along a derivative ([`Integrable::advance`], linear in
//! the step); the update is y0 + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4, taken as four such moves
//! in that order, then [`Integrable::renormalize`] (quaternion normalisation for the 6-DOF
//! state). The step is split at its midpoint ([`Rk4Midpoint`]) so that a caller may act
//! between the second and third stages, where a control tick falls when the step spans two
//! control periods (docs/physics.md, the multirate scheme); a whole step is the two halves run
//! back to back. Stage functions receive the stage's offset from the step's start (0, h/2 or
//! h, in seconds), so a batch of vehicles with different clocks adds its own start times.

use crate::real::Real;

/// A state that RK4 can integrate: one vehicle's (`Real = f64`) or several in lanes.
pub trait Integrable: Copy {
    /// The arithmetic of the state: `f64`, or a lane type for several states at once.
    type Real: Real;
    /// Time derivative of the state (same units per second).
    type Derivative: Copy;

    /// `self + h * d`, linear in `h` (h in seconds, per lane).
    fn advance(&self, d: &Self::Derivative, h: Self::Real) -> Self;

    /// Projection back onto the state manifold after a full step (e.g. quaternion
    /// normalisation). Identity by default.
    #[inline(always)]
    fn renormalize(self) -> Self {
        self
    }
}

/// An RK4 step of `dt_s` (s) halfway through: its start and the two stages known at the
/// midpoint.
#[derive(Debug, Clone, Copy)]
pub struct Rk4Midpoint<S: Integrable> {
    start: S,
    k1: S::Derivative,
    k2: S::Derivative,
    dt_s: f64,
}

impl<S: Integrable> Rk4Midpoint<S> {
    /// The first half of a step of `dt_s` (s) from `start`, whose first stage `k1` the caller
    /// evaluated (it may have had the environment there at hand): evaluates the second stage,
    /// `f(dt_s / 2, start + dt_s/2 k1)`.
    #[inline(always)]
    pub fn begin(
        start: &S,
        dt_s: f64,
        k1: &S::Derivative,
        f: impl FnOnce(f64, &S) -> S::Derivative,
    ) -> Self {
        let half = 0.5 * dt_s;
        let k2 = f(half, &start.advance(k1, S::Real::splat(half)));
        Self {
            start: *start,
            k1: *k1,
            k2,
            dt_s,
        }
    }

    /// The step, s.
    #[inline]
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The state at the midpoint from the two stages known there: y0 + dt/4 (k1 + k2),
    /// renormalised (the trapezoid over the first half with k2 standing for the midpoint's
    /// rate; local error of order dt^3).
    #[inline(always)]
    pub fn midpoint(&self) -> S {
        let q = S::Real::splat(0.25 * self.dt_s);
        self.start
            .advance(&self.k1, q)
            .advance(&self.k2, q)
            .renormalize()
    }

    /// Completes the step: the third and fourth stages `f(dt/2, y0 + dt/2 k2)` and
    /// `f(dt, y0 + dt k3)`, then the RK4 combination, renormalised.
    #[inline(always)]
    pub fn finish(&self, mut f: impl FnMut(f64, &S) -> S::Derivative) -> S {
        let dt = self.dt_s;
        let half = 0.5 * dt;
        let splat = S::Real::splat;
        let k3 = f(half, &self.start.advance(&self.k2, splat(half)));
        let k4 = f(dt, &self.start.advance(&k3, splat(dt)));
        self.start
            .advance(&self.k1, splat(dt / 6.0))
            .advance(&self.k2, splat(dt / 3.0))
            .advance(&k3, splat(dt / 3.0))
            .advance(&k4, splat(dt / 6.0))
            .renormalize()
    }
}

/// One classical RK4 step of length `dt_s` (s) from `state` at time `t_s` (s).
/// `f(t, x)` is evaluated at t, t + dt/2 (twice) and t + dt.
#[inline]
pub fn rk4_step<S, F>(state: &S, t_s: f64, dt_s: f64, mut f: F) -> S
where
    S: Integrable,
    F: FnMut(f64, &S) -> S::Derivative,
{
    let k1 = f(t_s, state);
    rk4_step_from(state, t_s, dt_s, &k1, f)
}

/// [`rk4_step`] with the first stage's derivative `k1` = f(t_s, state) already evaluated by
/// the caller; `f` is then evaluated at t + dt/2 (twice) and t + dt.
#[inline]
pub fn rk4_step_from<S, F>(state: &S, t_s: f64, dt_s: f64, k1: &S::Derivative, mut f: F) -> S
where
    S: Integrable,
    F: FnMut(f64, &S) -> S::Derivative,
{
    let mut at_offset = |offset: f64, s: &S| f(t_s + offset, s);
    Rk4Midpoint::begin(state, dt_s, k1, &mut at_offset).finish(at_offset)
}

impl Integrable for f64 {
    type Real = f64;
    type Derivative = f64;
    #[inline]
    fn advance(&self, d: &f64, h: f64) -> f64 {
        self + h * d
    }
}

impl<const N: usize> Integrable for nalgebra::SVector<f64, N> {
    type Real = f64;
    type Derivative = nalgebra::SVector<f64, N>;
    #[inline]
    fn advance(&self, d: &Self, h: f64) -> Self {
        self + d * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_decay_fourth_order() {
        // x' = -x, x(0) = 1: the RK4 step's amplification is the Taylor polynomial of exp(-h)
        // to h^4, so the one-step error is h^5/120 to leading order.
        let h = 0.1;
        let x1 = rk4_step(&1.0, 0.0, h, |_, x| -x);
        let taylor = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        assert!((x1 - taylor).abs() < 1e-15);
        // Global error over [0, 1] shrinks 16x when the step halves (fourth order).
        let run = |n: usize| {
            let dt = 1.0 / n as f64;
            let mut x = 1.0;
            for i in 0..n {
                x = rk4_step(&x, i as f64 * dt, dt, |_, x| -x);
            }
            (x - (-1.0_f64).exp()).abs()
        };
        let ratio = run(10) / run(20);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }

    #[test]
    fn time_argument_is_stage_time() {
        // x' = t integrates exactly (t^2/2) by Simpson's rule inside RK4.
        let x = rk4_step(&0.0, 1.0, 0.5, |t, _| t);
        assert!((x - (1.5f64.powi(2) - 1.0) / 2.0).abs() < 1e-15);
    }
}
