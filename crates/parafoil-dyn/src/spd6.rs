//! Cholesky factorisation and solve for the 6x6 symmetric positive definite mass matrix.
//!
//! The generic nalgebra decomposition costs about as much as a whole derivative evaluation; these
//! fixed-size versions (loops over constants, unrolled by the compiler, reciprocal pivots kept
//! so the solve has no division; the 3x3 blocks use the square-root-free L D L^T form) are
//! several times faster. The mass matrix is factored once per
//! integration step and solved four times.
//!
//! A vehicle symmetric about its x-z plane (every vehicle [`crate::Vehicle::new`] builds: all
//! centres on the body z axis, rigging about y, payload box aligned) has a mass matrix that
//! couples only the longitudinal [u, w, q] and only the lateral [v, p, r] velocities.
//! [`MassFactor`] then factors two independent 3x3 blocks, which halves the serial chain of
//! square roots and divisions; any other matrix takes the full 6x6 path.

use nalgebra::{Matrix6, Vector6};

/// Lower-triangular Cholesky factor L (M = L L^T) of a 6x6 SPD matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spd6 {
    /// Rows of L; entries above the diagonal are zero.
    l: [[f64; 6]; 6],
    inv_diag: [f64; 6],
}

impl Spd6 {
    /// Factors `m` (only its lower triangle is read). `None` if it is not positive definite
    /// (or not finite).
    #[inline]
    #[allow(clippy::needless_range_loop)] // triangular index loops read like the textbook
    pub fn factor(m: &Matrix6<f64>) -> Option<Self> {
        let mut l = [[0.0; 6]; 6];
        let mut inv_diag = [0.0; 6];
        for j in 0..6 {
            let mut d = m[(j, j)];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let djj = d.sqrt();
            l[j][j] = djj;
            let inv = 1.0 / djj;
            inv_diag[j] = inv;
            for i in (j + 1)..6 {
                let mut s = m[(i, j)];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        Some(Self { l, inv_diag })
    }

    /// Solves M x = b.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let l = &self.l;
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s * self.inv_diag[i];
        }
        let mut x = [0.0; 6];
        for i in (0..6).rev() {
            let mut s = y[i];
            for k in (i + 1)..6 {
                s -= l[k][i] * x[k];
            }
            x[i] = s * self.inv_diag[i];
        }
        Vector6::from_column_slice(&x)
    }

    /// The factor L as a matrix.
    pub fn lower(&self) -> Matrix6<f64> {
        Matrix6::from_fn(|i, j| self.l[i][j])
    }
}

/// Square-root-free Cholesky factor L D L^T (unit lower L) of a 3x3 SPD matrix; the
/// reciprocal pivots are stored so the solve has no division.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spd3 {
    l21: f64,
    l31: f64,
    l32: f64,
    inv_d: [f64; 3],
}

impl Spd3 {
    /// Factors the symmetric matrix with lower triangle `a11; a21 a22; a31 a32 a33`.
    /// `None` unless every pivot is positive and finite (i.e. the matrix is SPD).
    #[inline]
    pub fn factor(a11: f64, a21: f64, a22: f64, a31: f64, a32: f64, a33: f64) -> Option<Self> {
        let i1 = 1.0 / a11;
        let l21 = a21 * i1;
        let l31 = a31 * i1;
        let d2 = a22 - l21 * a21;
        let i2 = 1.0 / d2;
        let e32 = a32 - l31 * a21;
        let l32 = e32 * i2;
        let d3 = a33 - l31 * a31 - l32 * e32;
        // One test for all pivots: a NaN anywhere reaches a pivot and fails `> 0`, an infinite
        // pivot makes the product infinite.
        let spd = a11 > 0.0 && d2 > 0.0 && d3 > 0.0 && (a11 * d2 * d3).is_finite();
        spd.then(|| Self {
            l21,
            l31,
            l32,
            inv_d: [i1, i2, 1.0 / d3],
        })
    }

    /// Solves A x = b.
    #[inline]
    pub fn solve(&self, b: [f64; 3]) -> [f64; 3] {
        let [i1, i2, i3] = self.inv_d;
        let y2 = b[1] - self.l21 * b[0];
        let y3 = b[2] - self.l31 * b[0] - self.l32 * y2;
        let x3 = y3 * i3;
        let x2 = y2 * i2 - self.l32 * x3;
        let x1 = b[0] * i1 - self.l21 * x2 - self.l31 * x3;
        [x1, x2, x3]
    }
}

/// Longitudinal indices [u, w, q] and lateral indices [v, p, r] of [u, v, w, p, q, r].
const LON: [usize; 3] = [0, 2, 4];
const LAT: [usize; 3] = [1, 3, 5];

/// True if `m` couples no longitudinal with any lateral velocity (exact zeros).
pub fn is_split(m: &Matrix6<f64>) -> bool {
    LON.iter()
        .all(|&i| LAT.iter().all(|&j| m[(i, j)] == 0.0 && m[(j, i)] == 0.0))
}

/// Cholesky factor of the mass matrix: two 3x3 L D L^T blocks for a symmetric vehicle, else
/// the 6x6 L L^T.
#[derive(Debug, Clone, Copy, PartialEq)]
// A stack value built once per step; boxing the large variant would allocate in the loop.
#[allow(clippy::large_enum_variant)]
pub enum MassFactor {
    /// Decoupled longitudinal [u, w, q] and lateral [v, p, r] blocks.
    Split {
        /// Factor of the [u, w, q] block.
        lon: Spd3,
        /// Factor of the [v, p, r] block.
        lat: Spd3,
    },
    /// General 6x6 factor.
    Full(Spd6),
}

impl MassFactor {
    /// Factors `m`, using the split form when `split` is true (the caller guarantees that
    /// [`is_split`] holds for `m`). `None` if not positive definite.
    #[inline]
    pub fn factor(m: &Matrix6<f64>, split: bool) -> Option<Self> {
        if split {
            let block = |ix: [usize; 3]| {
                Spd3::factor(
                    m[(ix[0], ix[0])],
                    m[(ix[1], ix[0])],
                    m[(ix[1], ix[1])],
                    m[(ix[2], ix[0])],
                    m[(ix[2], ix[1])],
                    m[(ix[2], ix[2])],
                )
            };
            Some(Self::Split {
                lon: block(LON)?,
                lat: block(LAT)?,
            })
        } else {
            Spd6::factor(m).map(Self::Full)
        }
    }

    /// Factors `a + rho * b` without assembling the unused entries (split form when `split`;
    /// the caller guarantees [`is_split`] for both `a` and `b`).
    #[inline]
    pub fn factor_affine(
        a: &Matrix6<f64>,
        b: &Matrix6<f64>,
        rho: f64,
        split: bool,
    ) -> Option<Self> {
        if split {
            let (a, b) = (a.as_slice(), b.as_slice());
            // Column-major entry (i, j) of a + rho b.
            let e = |i: usize, j: usize| a[i + 6 * j] + rho * b[i + 6 * j];
            let lon = Spd3::factor(e(0, 0), e(2, 0), e(2, 2), e(4, 0), e(4, 2), e(4, 4));
            let lat = Spd3::factor(e(1, 1), e(3, 1), e(3, 3), e(5, 1), e(5, 3), e(5, 5));
            Some(Self::Split {
                lon: lon?,
                lat: lat?,
            })
        } else {
            Spd6::factor(&(a + b * rho)).map(Self::Full)
        }
    }

    /// Solves M x = b.
    #[inline]
    pub fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        match self {
            Self::Split { lon, lat } => {
                let xl = lon.solve([b[0], b[2], b[4]]);
                let xa = lat.solve([b[1], b[3], b[5]]);
                Vector6::new(xl[0], xa[0], xl[1], xa[1], xl[2], xa[2])
            }
            Self::Full(f) => f.solve(b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_factor_solves_block_matrix() {
        // Build a matrix with only lon-lon and lat-lat couplings; both paths must solve it.
        let full = spd();
        let mut m = full;
        for &i in &LON {
            for &j in &LAT {
                m[(i, j)] = 0.0;
                m[(j, i)] = 0.0;
            }
        }
        // Principal blocks of an SPD matrix are SPD, so m is too.
        assert!(is_split(&m) && !is_split(&full));
        let b = Vector6::new(0.3, -1.0, 2.0, 0.7, -0.2, 1.1);
        let xs = MassFactor::factor(&m, true).unwrap().solve(&b);
        let xf = MassFactor::factor(&m, false).unwrap().solve(&b);
        // Affine form: m = (m - 2 I) + 0.5 * (4 I).
        let id4 = Matrix6::identity() * 4.0;
        let xa = MassFactor::factor_affine(&(m - id4 * 0.5), &id4, 0.5, true)
            .unwrap()
            .solve(&b);
        assert!((m * xs - b).norm() < 1e-12);
        assert!((xs - xf).norm() < 1e-12);
        assert!((xa - xs).norm() < 1e-12);
        let mut bad = m;
        bad[(4, 4)] = -1.0;
        assert!(MassFactor::factor(&bad, true).is_none());
    }

    fn spd() -> Matrix6<f64> {
        // A^T A + I is SPD for any A.
        let a = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 1.7 + 0.1 * (i * j) as f64);
        a.transpose() * a + Matrix6::identity()
    }

    #[test]
    fn matches_nalgebra_and_reconstructs() {
        let m = spd();
        let f = Spd6::factor(&m).unwrap();
        let l = f.lower();
        assert!((l * l.transpose() - m).abs().max() < 1e-12);
        let reference = m.cholesky().unwrap().l();
        assert!((l - reference).abs().max() < 1e-12);
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, 0.0, -1.0);
        let x = f.solve(&b);
        assert!((m * x - b).norm() < 1e-12);
    }

    #[test]
    fn rejects_indefinite_and_nan() {
        let mut m = spd();
        m[(3, 3)] = -1.0;
        assert!(Spd6::factor(&m).is_none());
        let mut m = spd();
        m[(2, 0)] = f64::NAN;
        assert!(Spd6::factor(&m).is_none());
    }
}
