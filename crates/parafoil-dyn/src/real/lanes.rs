//! Lane types: arrays of `f64` with element-wise arithmetic that LLVM packs into SIMD
//! registers, implementing [`Real`].

use std::ops::{Add, Div, Mul, Neg, Sub};

use titan_env::fastmath;

use super::Real;

/// registers), and the branches of [`Real`] taken packed when every lane agrees.
/// A lane type of `$n` f64 lanes: element-wise arithmetic (LLVM packs it into SIMD
/// registers), and the branches of [`Real`] taken packed when every lane agrees.
macro_rules! lane_type {
    ($name:ident, $n:literal, $align:literal, $doc:literal) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[repr(C, align($align))]
        pub struct $name(pub [f64; $n]);

        impl $name {
            #[inline(always)]
            fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                let mut r = self.0;
                for (r, (a, b)) in r.iter_mut().zip(self.0.iter().zip(o.0.iter())) {
                    *r = f(*a, *b);
                }
                Self(r)
            }
            #[inline(always)]
            fn each(self, f: impl Fn(f64) -> f64) -> Self {
                Self(self.0.map(f))
            }
        }

        impl Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                self.zip(o, |a, b| a + b)
            }
        }
        impl Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                self.zip(o, |a, b| a - b)
            }
        }
        impl Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                self.zip(o, |a, b| a * b)
            }
        }
        impl Div for $name {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                self.zip(o, |a, b| a / b)
            }
        }
        impl Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                self.each(|a| -a)
            }
        }

        impl Real for $name {
            const LANES: usize = $n;
            #[inline(always)]
            fn splat(x: f64) -> Self {
                Self([x; $n])
            }
            #[inline(always)]
            fn lane(self, i: usize) -> f64 {
                self.0[i]
            }
            #[inline(always)]
            fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
                let mut r = [0.0; $n];
                for (i, r) in r.iter_mut().enumerate() {
                    *r = f(i);
                }
                Self(r)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                self.each(f64::sqrt)
            }
            #[inline(always)]
            fn any_gt(self, t: f64) -> bool {
                self.0.iter().any(|&x| x > t)
            }
            #[inline(always)]
            fn all_gt(self, t: f64) -> bool {
                self.0.iter().all(|&x| x > t)
            }
            #[inline(always)]
            fn all_lt(self, t: f64) -> bool {
                self.0.iter().all(|&x| x < t)
            }
            #[inline(always)]
            fn select_gt(x: Self, t: f64, if_gt: Self, other: Self) -> Self {
                Self::from_lanes(|i| if x.0[i] > t { if_gt.0[i] } else { other.0[i] })
            }
            #[inline(always)]
            fn atan(self) -> Self {
                let a = self.each(f64::abs);
                if a.0.iter().all(|&x| x <= 0.66) {
                    atan_core(a).zip(self, f64::copysign)
                } else {
                    self.each(fastmath::atan)
                }
            }
            #[inline(always)]
            fn alpha(w: Self, u: Self) -> Self {
                if u.0.iter().all(|&x| x > 0.0) {
                    (w / u).atan()
                } else {
                    w.zip(u, f64::alpha)
                }
            }
        }
    };
}

lane_type!(F64x2, 2, 16, "Two f64 lanes (one SSE2 register).");
lane_type!(
    F64x4,
    4,
    32,
    "Four f64 lanes (one AVX register where the code is compiled for AVX; two SSE2 ones \
     otherwise)."
);

/// Cephes' rational approximation on |x| <= 0.66, the middle branch of [`fastmath::atan`]
/// with the same operations (so the same bits): packed when every lane is in that range.
#[inline(always)]
fn atan_core<T: Real>(t: T) -> T {
    const P: [f64; 5] = fastmath::ATAN_P;
    const Q: [f64; 5] = fastmath::ATAN_Q;
    let c = T::splat;
    let z = t * t;
    let p = (((c(P[0]) * z + c(P[1])) * z + c(P[2])) * z + c(P[3])) * z + c(P[4]);
    let q = ((((z + c(Q[0])) * z + c(Q[1])) * z + c(Q[2])) * z + c(Q[3])) * z + c(Q[4]);
    c(0.0) + (t * (z * p / q) + t + c(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_atan_is_the_scalar_one_bit_for_bit() {
        for k in 0..=2_000 {
            let x = -0.7 + 1.4 * k as f64 / 2_000.0;
            let y = 0.66 * (k as f64 / 2_000.0).powi(3);
            let packed = F64x2([x, -y]).atan();
            assert_eq!(packed.0[0].to_bits(), fastmath::atan(x).to_bits(), "{x}");
            assert_eq!(packed.0[1].to_bits(), fastmath::atan(-y).to_bits(), "{y}");
        }
    }
}
