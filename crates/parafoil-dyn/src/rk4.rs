//! Classical fourth-order Runge-Kutta step for any state that can be advanced along a
//! derivative, without allocation.
//!
//! A state only has to say how to move along a derivative (`advance`, linear in the step);
//! the final weighted sum x + dt/6 (k1 + 2 k2 + 2 k3 + k4) defaults to four such moves and may be
//! fused by the state type. Raw quaternion components are advanced linearly and renormalised
//! once at the end of the step.

/// A state that RK4 can integrate.
pub trait Integrable: Copy {
    /// Time derivative of the state (same units per second).
    type Derivative: Copy;

    /// `self + h * d`, linear in `h` (h in seconds).
    fn advance(&self, d: &Self::Derivative, h: f64) -> Self;

    /// The RK4 update `self + h/6 (k1 + 2 k2 + 2 k3 + k4)`. The default chains four
    /// [`Integrable::advance`] calls; implementors may fuse them.
    #[inline]
    fn rk4_combine(
        &self,
        k1: &Self::Derivative,
        k2: &Self::Derivative,
        k3: &Self::Derivative,
        k4: &Self::Derivative,
        h: f64,
    ) -> Self {
        self.advance(k1, h / 6.0)
            .advance(k2, h / 3.0)
            .advance(k3, h / 3.0)
            .advance(k4, h / 6.0)
    }

    /// Projection back onto the state manifold after a full step (e.g. quaternion
    /// normalisation). Identity by default.
    #[inline]
    fn renormalize(self) -> Self {
        self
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
/// the caller (who may evaluate it differently, e.g. with data it has at hand); `f` is then
/// evaluated at t + dt/2 (twice) and t + dt. Same result as [`rk4_step`] for the same `k1`.
#[inline]
pub fn rk4_step_from<S, F>(state: &S, t_s: f64, dt_s: f64, k1: &S::Derivative, mut f: F) -> S
where
    S: Integrable,
    F: FnMut(f64, &S) -> S::Derivative,
{
    let half = 0.5 * dt_s;
    let k1 = *k1;
    let k2 = f(t_s + half, &state.advance(&k1, half));
    let k3 = f(t_s + half, &state.advance(&k2, half));
    let k4 = f(t_s + dt_s, &state.advance(&k3, dt_s));
    state.rk4_combine(&k1, &k2, &k3, &k4, dt_s).renormalize()
}

impl Integrable for f64 {
    type Derivative = f64;
    #[inline]
    fn advance(&self, d: &f64, h: f64) -> f64 {
        self + h * d
    }
}

impl<const N: usize> Integrable for nalgebra::SVector<f64, N> {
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
