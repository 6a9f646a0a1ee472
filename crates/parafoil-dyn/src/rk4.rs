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
//! back to back. Stage functions receive the [`Stage`]: its index and offset from the step's
//! start (0, h/2 or h, in seconds), so a batch of vehicles with different clocks adds its own
//! start times.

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

/// What an RK4 step evaluates at each stage: the derivative at `stage` of the stage state `y`.
///
/// Every closure `FnMut(Stage, &S) -> S::Derivative` is one. A large right-hand side (the
/// 6-DOF in lanes) implements it on a struct with an `#[inline(always)]` method instead, so
/// that it is compiled into each caller, and with each caller's target features, rather than
/// once as a shared closure compiled for the baseline instruction set.
pub trait RightHandSide<S: Integrable> {
    /// The derivative at `stage` of state `y` (the state's units per second).
    fn eval(&mut self, stage: Stage, y: &S) -> S::Derivative;
}

impl<S: Integrable, F: FnMut(Stage, &S) -> S::Derivative> RightHandSide<S> for F {
    #[inline(always)]
    fn eval(&mut self, stage: Stage, y: &S) -> S::Derivative {
        self(stage, y)
    }
}

/// One RK4 stage: which of the four (1-4) and its offset from the step's start, s (0, h/2,
/// h/2, h).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    /// 1, 2, 3 or 4.
    pub index: u8,
    /// Offset of the stage's time from the step's start, s.
    pub offset_s: f64,
}

/// An RK4 step of `dt_s` (s) halfway through: its start and the two stages known at the
/// midpoint.
///
/// Each half evaluates its two stages in a loop, so that a stage function (the whole 6-DOF
/// right-hand side, inlined) is compiled once per half rather than once per stage.
#[derive(Debug, Clone, Copy)]
pub struct Rk4Midpoint<S: Integrable> {
    start: S,
    k1: S::Derivative,
    k2: S::Derivative,
    dt_s: f64,
}

impl<S: Integrable> Rk4Midpoint<S> {
    /// The first half of a step of `dt_s` (s) from `start`: stages 1 and 2,
    /// `f(stage 1, start)` and `f(stage 2, start + dt_s/2 k1)`.
    #[inline(always)]
    pub fn begin(start: &S, dt_s: f64, f: &mut impl RightHandSide<S>) -> Self {
        let half = 0.5 * dt_s;
        let mut k1: Option<S::Derivative> = None;
        let mut y = *start;
        for (index, offset_s) in [(1_u8, 0.0), (2, half)] {
            let k = f.eval(Stage { index, offset_s }, &y);
            let Some(k1) = k1 else {
                y = start.advance(&k, S::Real::splat(half));
                k1 = Some(k);
                continue;
            };
            return Self {
                start: *start,
                k1,
                k2: k,
                dt_s,
            };
        }
        unreachable!("the loop returns at its second stage")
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

    /// Completes the step: stages 3 and 4, `f(stage 3, y0 + dt/2 k2)` and
    /// `f(stage 4, y0 + dt k3)`, then the RK4 combination, renormalised.
    #[inline(always)]
    pub fn finish(&self, f: &mut impl RightHandSide<S>) -> S {
        let dt = self.dt_s;
        let half = 0.5 * dt;
        let splat = S::Real::splat;
        // The combination y0 + dt/6 k1 + dt/3 k2 + dt/3 k3 + dt/6 k4 is accumulated in that
        // order as each stage is known, so no stage's derivative is stored.
        let mut sum = self
            .start
            .advance(&self.k1, splat(dt / 6.0))
            .advance(&self.k2, splat(dt / 3.0));
        let mut y = self.start.advance(&self.k2, splat(half));
        for (index, offset_s, weight) in [(3_u8, half, dt / 3.0), (4, dt, dt / 6.0)] {
            let k = f.eval(Stage { index, offset_s }, &y);
            sum = sum.advance(&k, splat(weight));
            if index == 3 {
                y = self.start.advance(&k, splat(dt));
            }
        }
        sum.renormalize()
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
    // Stage 1 at t_s itself, not t_s + 0 (which differs for t_s = -0).
    let mut at = |stage: Stage, s: &S| match stage.index {
        1 => f(t_s, s),
        _ => f(t_s + stage.offset_s, s),
    };
    Rk4Midpoint::begin(state, dt_s, &mut at).finish(&mut at)
}

/// [`rk4_step`] with the first stage's derivative `k1` = f(t_s, state) already evaluated by
/// the caller; `f` is then evaluated at t + dt/2 (twice) and t + dt.
#[inline]
pub fn rk4_step_from<S, F>(state: &S, t_s: f64, dt_s: f64, k1: &S::Derivative, mut f: F) -> S
where
    S: Integrable,
    F: FnMut(f64, &S) -> S::Derivative,
{
    let mut at = |stage: Stage, s: &S| match stage.index {
        1 => *k1,
        _ => f(t_s + stage.offset_s, s),
    };
    Rk4Midpoint::begin(state, dt_s, &mut at).finish(&mut at)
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
