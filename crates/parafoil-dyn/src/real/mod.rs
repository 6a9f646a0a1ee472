//! The numeric layer: one value (`f64`) or several independent ones in SIMD lanes.
//!
//! The 6-DOF equations ([`crate::equations`]), the mass matrix ([`crate::mass_matrix`]) and the
//! RK4 stepper ([`crate::stepper`]) are written once over a [`Real`] type. `f64` is one vehicle;
//! [`F64x2`] and [`F64x4`] hold two or four vehicles, one per lane, so a Monte Carlo flies
//! several runs with the same instructions. Each lane performs the IEEE operations of the
//! `f64` code in the same order, and where that code branches a lane type either takes the
//! branch for every lane or evaluates each lane with the scalar code: a vehicle flown in a lane
//! gets the bits it gets alone. This module and its children are the only place that knows
//! about lanes; the physics above it only sees [`Real`], [`V3`] and [`M3`].
//!
//! Which instructions the lanes compile to (SSE2, or AVX2 where the caller's code is compiled
//! for it) is the caller's choice: the campaign driver in `titan_sim` selects it once.

use std::ops::{Add, Div, Mul, Neg, Sub};

use titan_env::fastmath;

mod lanes;
mod vec3;

pub use lanes::{F64x2, F64x4};
pub use vec3::{M3, V3};

/// Arithmetic of one value (`f64`) or of several independent ones in lanes.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Number of lanes.
    const LANES: usize;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Lane `i` (< [`Real::LANES`]).
    fn lane(self, i: usize) -> f64;
    /// Lane `i` from `f(i)`.
    fn from_lanes(f: impl FnMut(usize) -> f64) -> Self;
    /// Square root, per lane.
    fn sqrt(self) -> Self;
    /// `x > t` in any lane.
    fn any_gt(self, t: f64) -> bool;
    /// `x > t` in every lane.
    fn all_gt(self, t: f64) -> bool;
    /// `x < t` in every lane.
    fn all_lt(self, t: f64) -> bool;
    /// Per lane, `self` where `x > t`, else `other`.
    fn select_gt(x: Self, t: f64, if_gt: Self, other: Self) -> Self;
    /// [`fastmath::atan`], per lane.
    fn atan(self) -> Self;
    /// Canopy angle of attack from the canopy-frame `w` and `u` (m/s): `atan(w / u)` for
    /// forward flow, else `atan2(w, u)`, per lane.
    fn alpha(w: Self, u: Self) -> Self;
}

impl Real for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn any_gt(self, t: f64) -> bool {
        self > t
    }
    #[inline(always)]
    fn all_gt(self, t: f64) -> bool {
        self > t
    }
    #[inline(always)]
    fn all_lt(self, t: f64) -> bool {
        self < t
    }
    #[inline(always)]
    fn select_gt(x: Self, t: f64, if_gt: Self, other: Self) -> Self {
        if x > t { if_gt } else { other }
    }
    #[inline(always)]
    fn atan(self) -> Self {
        fastmath::atan(self)
    }
    #[inline(always)]
    fn alpha(w: Self, u: Self) -> Self {
        // For forward flow atan2(w, u) = atan(w / u); the inline atan avoids a libm call.
        if u > 0.0 {
            fastmath::atan(w / u)
        } else {
            w.atan2(u)
        }
    }
}

/// `[f(0), .., f(N - 1)]`, one value per lane (or per vehicle of a batch), built in place.
/// Written as a loop because `std::array::from_fn` and `array::map` were not inlined in the
/// batch step, whose cost their calls and copies then dominated. `init` fills the array first
/// and is overwritten.
#[inline(always)]
pub fn per_lane<U: Copy, const N: usize>(init: U, mut f: impl FnMut(usize) -> U) -> [U; N] {
    let mut out = [init; N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}
