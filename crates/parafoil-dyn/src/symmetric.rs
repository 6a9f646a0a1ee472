//! Mirror symmetry of the vehicle about its body x-z plane, exploited on the hot path.
//!
//! Every vehicle [`crate::Vehicle::new`] builds is symmetric about the body x-z plane: the canopy
//! centroid, the payload centre and the confluence point lie on the body z axis, the rigging
//! rotates about y and the payload box is aligned with the body axes. Hence every inertia-like
//! tensor has only the xx, yy, zz and xz entries, and cross products with the reference points
//! have two non-zero terms. The derivative uses these forms (about a third fewer operations);
//! [`XzTensor::from_matrix`] refuses a tensor that breaks the symmetry.

use nalgebra::{Matrix3, Vector3};

use crate::real::{Real, V3};

/// A symmetric 3x3 tensor with only xx, yy, zz and xz (= zx) entries (of one vehicle, or of
/// several in the lanes of a [`crate::real::Real`] type).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XzTensor<T = f64> {
    /// xx entry.
    pub xx: T,
    /// yy entry.
    pub yy: T,
    /// zz entry.
    pub zz: T,
    /// xz (= zx) entry.
    pub xz: T,
}

impl XzTensor {
    /// The tensor of `m` if `m` has exactly zero xy, yx, yz and zy entries and is symmetric
    /// to round-off (xz and zx agree to 1e-12 of the largest entry; their mean is kept), else
    /// `None`.
    pub fn from_matrix(m: &Matrix3<f64>) -> Option<Self> {
        let zeros = m[(0, 1)] == 0.0 && m[(1, 0)] == 0.0 && m[(1, 2)] == 0.0 && m[(2, 1)] == 0.0;
        let symmetric = (m[(0, 2)] - m[(2, 0)]).abs() <= 1e-12 * m.amax();
        (zeros && symmetric).then(|| Self {
            xx: m[(0, 0)],
            yy: m[(1, 1)],
            zz: m[(2, 2)],
            xz: 0.5 * (m[(0, 2)] + m[(2, 0)]),
        })
    }

    /// The full matrix.
    pub fn to_matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.xx, 0.0, self.xz, 0.0, self.yy, 0.0, self.xz, 0.0, self.zz,
        )
    }

    /// `self * v`.
    #[inline]
    pub fn mul(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.xx * v.x + self.xz * v.z,
            self.yy * v.y,
            self.xz * v.x + self.zz * v.z,
        )
    }

    /// `self * k`.
    #[inline]
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            xx: self.xx * k,
            yy: self.yy * k,
            zz: self.zz * k,
            xz: self.xz * k,
        }
    }

    /// `self + other`.
    #[inline]
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            xx: self.xx + other.xx,
            yy: self.yy + other.yy,
            zz: self.zz + other.zz,
            xz: self.xz + other.xz,
        }
    }
}

/// `(0, 0, z) x v` for a point at height `z` (m) on the body z axis.
#[inline]
pub fn z_cross(z: f64, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-z * v.y, z * v.x, 0.0)
}

/// `v x (0, 0, z)`.
#[inline]
pub fn cross_z(v: &Vector3<f64>, z: f64) -> Vector3<f64> {
    Vector3::new(v.y * z, -v.x * z, 0.0)
}

impl<T: Real> XzTensor<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> XzTensor) -> Self {
        Self {
            xx: T::from_lanes(|i| one(i).xx),
            yy: T::from_lanes(|i| one(i).yy),
            zz: T::from_lanes(|i| one(i).zz),
            xz: T::from_lanes(|i| one(i).xz),
        }
    }

    /// `self * k`, per lane ([`XzTensor::scaled`]'s operations).
    #[inline(always)]
    pub(crate) fn scaled_lanes(&self, k: T) -> Self {
        Self {
            xx: self.xx * k,
            yy: self.yy * k,
            zz: self.zz * k,
            xz: self.xz * k,
        }
    }

    /// `self + other`, per lane ([`XzTensor::plus`]'s operations).
    #[inline(always)]
    pub(crate) fn plus_lanes(&self, other: &Self) -> Self {
        Self {
            xx: self.xx + other.xx,
            yy: self.yy + other.yy,
            zz: self.zz + other.zz,
            xz: self.xz + other.xz,
        }
    }

    /// `self * v`, per lane ([`XzTensor::mul`]'s operations).
    #[inline(always)]
    pub(crate) fn mul_lanes(&self, v: &V3<T>) -> V3<T> {
        V3::new(
            self.xx * v.x + self.xz * v.z,
            self.yy * v.y,
            self.xz * v.x + self.zz * v.z,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_match_general_operations() {
        let m = Matrix3::new(2.0, 0.0, 0.3, 0.0, 1.5, 0.0, 0.3, 0.0, 4.0);
        let t = XzTensor::from_matrix(&m).unwrap();
        let v = Vector3::new(0.7, -1.2, 2.5);
        assert!((t.mul(&v) - m * v).norm() < 1e-15);
        assert_eq!(t.to_matrix(), m);
        let r = Vector3::new(0.0, 0.0, -2.9);
        assert!((z_cross(r.z, &v) - r.cross(&v)).norm() < 1e-15);
        assert!((cross_z(&v, r.z) - v.cross(&r)).norm() < 1e-15);
        let mut bad = m;
        bad[(0, 1)] = 1e-300;
        assert!(XzTensor::from_matrix(&bad).is_none());
    }
}
