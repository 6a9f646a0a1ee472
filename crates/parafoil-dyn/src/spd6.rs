//! Cholesky factorisation and solve for the 6x6 symmetric positive definite mass matrix.
//!
//! Every vehicle [`crate::Vehicle::new`] builds is mirror-symmetric about its body x-z plane
//! ([`crate::symmetric`]), so its mass matrix couples only the longitudinal [u, w, q] and only
//! the lateral [v, p, r] velocities ([`is_split`] checks it exactly; `Vehicle::new` refuses
//! anything else). [`MassFactor`] therefore factors two independent 3x3 blocks in the
//! square-root-free L D L^T form, keeping the reciprocal pivots so each solve is division-free.
//! It is built once per integration step and solved at each of the four RK4 stages; being a
//! small `Copy` value (no 6x6 fallback variant) it never costs a memcpy in the loop.

use nalgebra::{Matrix6, Vector6};

use crate::real::Real;

/// Square-root-free Cholesky factor L D L^T (unit lower L) of a 3x3 SPD matrix; the
/// reciprocal pivots are stored so the solve has no division. `T` is `f64`, or a
/// [`crate::real::Real`] type holding the factors of several vehicles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spd3<T = f64> {
    pub(crate) l21: T,
    pub(crate) l31: T,
    pub(crate) l32: T,
    pub(crate) inv_d: [T; 3],
}

impl Spd3 {
    /// Factors the symmetric matrix with lower triangle `a11; a21 a22; a31 a32 a33`.
    /// `None` unless every pivot is positive and finite (i.e. the matrix is SPD).
    #[inline]
    pub fn factor(a11: f64, a21: f64, a22: f64, a31: f64, a32: f64, a33: f64) -> Option<Self> {
        let (factor, spd) = Self::factor_lanes(a11, a21, a22, a31, a32, a33);
        spd.then_some(factor)
    }
}

impl<T: Real> Spd3<T> {
    /// [`Spd3::factor`] in every lane: the factors, and whether every lane's matrix is SPD
    /// (the factor of a lane that is not holds non-finite or meaningless entries).
    #[inline(always)]
    pub(crate) fn factor_lanes(a11: T, a21: T, a22: T, a31: T, a32: T, a33: T) -> (Self, bool) {
        let one = T::splat(1.0);
        let i1 = one / a11;
        let l21 = a21 * i1;
        let l31 = a31 * i1;
        let d2 = a22 - l21 * a21;
        let i2 = one / d2;
        let e32 = a32 - l31 * a21;
        let l32 = e32 * i2;
        let d3 = a33 - l31 * a31 - l32 * e32;
        // One test for all pivots: a NaN anywhere reaches a pivot and fails `> 0`, an infinite
        // pivot makes the product infinite (positive pivots make it non-negative or NaN, so
        // `< inf` is its finiteness).
        let spd = a11.all_gt(0.0)
            && d2.all_gt(0.0)
            && d3.all_gt(0.0)
            && (a11 * d2 * d3).all_lt(f64::INFINITY);
        let factor = Self {
            l21,
            l31,
            l32,
            inv_d: [i1, i2, one / d3],
        };
        (factor, spd)
    }

    /// Solves A x = b (per lane).
    #[inline(always)]
    pub fn solve(&self, b: [T; 3]) -> [T; 3] {
        let [i1, i2, i3] = self.inv_d;
        let y2 = b[1] - self.l21 * b[0];
        let y3 = b[2] - self.l31 * b[0] - self.l32 * y2;
        let x3 = y3 * i3;
        let x2 = y2 * i2 - self.l32 * x3;
        let x1 = b[0] * i1 - self.l21 * x2 - self.l31 * x3;
        [x1, x2, x3]
    }
}

impl<T: Real> Spd3<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> Spd3) -> Self {
        Self {
            l21: T::from_lanes(|i| one(i).l21),
            l31: T::from_lanes(|i| one(i).l31),
            l32: T::from_lanes(|i| one(i).l32),
            inv_d: std::array::from_fn(|j| T::from_lanes(|i| one(i).inv_d[j])),
        }
    }
}

/// Longitudinal indices [u, w, q] and lateral indices [v, p, r] of [u, v, w, p, q, r].
pub(crate) const LON: [usize; 3] = [0, 2, 4];
pub(crate) const LAT: [usize; 3] = [1, 3, 5];

/// True if `m` couples no longitudinal with any lateral velocity (exact zeros).
pub fn is_split(m: &Matrix6<f64>) -> bool {
    LON.iter()
        .all(|&i| LAT.iter().all(|&j| m[(i, j)] == 0.0 && m[(j, i)] == 0.0))
}

/// Cholesky factor of a mass matrix that [`is_split`]: longitudinal and lateral 3x3 blocks
/// (`T` as for [`Spd3`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassFactor<T = f64> {
    /// Factor of the [u, w, q] block.
    pub(crate) lon: Spd3<T>,
    /// Factor of the [v, p, r] block.
    pub(crate) lat: Spd3<T>,
}

impl MassFactor {
    /// Factors `a + rho * b` (both [`is_split`], which the caller guarantees; the coupling
    /// entries are not read). `None` if a block is not positive definite.
    #[inline]
    pub fn factor_affine(a: &Matrix6<f64>, b: &Matrix6<f64>, rho: f64) -> Option<Self> {
        let (a, b) = (a.as_slice(), b.as_slice());
        // Column-major entry (i, j) of a + rho b.
        let e = |i: usize, j: usize| a[i + 6 * j] + rho * b[i + 6 * j];
        let lon = Spd3::factor(e(0, 0), e(2, 0), e(2, 2), e(4, 0), e(4, 2), e(4, 4));
        let lat = Spd3::factor(e(1, 1), e(3, 1), e(3, 3), e(5, 1), e(5, 3), e(5, 5));
        Some(Self {
            lon: lon?,
            lat: lat?,
        })
    }

    /// Factors `m` ([`is_split`] assumed).
    pub fn factor(m: &Matrix6<f64>) -> Option<Self> {
        Self::factor_affine(m, &Matrix6::zeros(), 0.0)
    }

    /// Solves M x = b.
    #[inline]
    pub fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let xl = self.lon.solve([b[0], b[2], b[4]]);
        let xa = self.lat.solve([b[1], b[3], b[5]]);
        Vector6::new(xl[0], xa[0], xl[1], xa[1], xl[2], xa[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An SPD matrix with only lon-lon and lat-lat couplings: the principal blocks of A^T A + I.
    fn split_spd() -> Matrix6<f64> {
        let a = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 1.7 + 0.1 * (i * j) as f64);
        let mut m = a.transpose() * a + Matrix6::identity();
        for &i in &LON {
            for &j in &LAT {
                m[(i, j)] = 0.0;
                m[(j, i)] = 0.0;
            }
        }
        m
    }

    #[test]
    fn solves_block_matrix_like_a_general_solver() {
        let m = split_spd();
        assert!(is_split(&m));
        let b = Vector6::new(0.3, -1.0, 2.0, 0.7, -0.2, 1.1);
        let x = MassFactor::factor(&m).unwrap().solve(&b);
        let reference = m.cholesky().unwrap().solve(&b);
        assert!((m * x - b).norm() < 1e-12);
        assert!((x - reference).norm() < 1e-12);
        // Affine form: m = (m - 2 I) + 0.5 * (4 I).
        let id4 = Matrix6::identity() * 4.0;
        let xa = MassFactor::factor_affine(&(m - id4 * 0.5), &id4, 0.5)
            .unwrap()
            .solve(&b);
        assert!((xa - x).norm() < 1e-12);
    }

    #[test]
    fn rejects_indefinite_and_nan() {
        let mut bad = split_spd();
        bad[(4, 4)] = -1.0;
        assert!(MassFactor::factor(&bad).is_none());
        let mut bad = split_spd();
        bad[(3, 1)] = f64::NAN;
        assert!(MassFactor::factor(&bad).is_none());
        let mut bad = split_spd();
        bad[(5, 5)] = f64::INFINITY;
        assert!(MassFactor::factor(&bad).is_none());
        let mut m = split_spd();
        m[(0, 1)] = 1.0;
        assert!(!is_split(&m));
    }
}
