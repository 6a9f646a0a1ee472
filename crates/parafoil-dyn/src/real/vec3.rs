//! Small vectors and matrices over a [`Real`] type, with nalgebra's order of operations (so
//! the `f64` instance gives nalgebra's bits).

use super::Real;

/// A 3-vector of lanes (body or NED frame, per use).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3<T> {
    /// x (north or forward).
    pub x: T,
    /// y (east or right).
    pub y: T,
    /// z (down).
    pub z: T,
}

impl<T: Real> V3<T> {
    /// From components.
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> V3<f64>) -> Self {
        Self::new(
            T::from_lanes(|i| one(i).x),
            T::from_lanes(|i| one(i).y),
            T::from_lanes(|i| one(i).z),
        )
    }
    /// Lane `i` as a nalgebra vector.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.x.lane(i), self.y.lane(i), self.z.lane(i))
    }
    /// `self + o`.
    #[inline(always)]
    pub(crate) fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
    /// `self - o`.
    #[inline(always)]
    pub(crate) fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
    /// `self * k`.
    #[inline(always)]
    pub fn scale(self, k: T) -> Self {
        Self::new(self.x * k, self.y * k, self.z * k)
    }
    /// nalgebra's cross product, term for term.
    #[inline(always)]
    pub fn cross(self, b: Self) -> Self {
        Self::new(
            self.y * b.z - self.z * b.y,
            self.z * b.x - self.x * b.z,
            self.x * b.y - self.y * b.x,
        )
    }
    /// The zero vector.
    #[inline(always)]
    pub fn zero() -> Self {
        let z = T::splat(0.0);
        Self::new(z, z, z)
    }
}

impl From<nalgebra::Vector3<f64>> for V3<f64> {
    #[inline(always)]
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

impl From<V3<f64>> for nalgebra::Vector3<f64> {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

/// Row-major 3x3 matrix of lanes (the body-to-NED rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct M3<T>(pub [T; 9]);

impl<T: Real> M3<T> {
    /// `self * v`, in nalgebra's order of operations.
    #[inline(always)]
    pub fn mul(&self, v: &V3<T>) -> V3<T> {
        let m = &self.0;
        V3::new(
            m[0] * v.x + m[1] * v.y + m[2] * v.z,
            m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z,
        )
    }
    /// `self^T * v`, in nalgebra's order of operations.
    #[inline(always)]
    pub fn tr_mul(&self, v: &V3<T>) -> V3<T> {
        let m = &self.0;
        V3::new(
            m[0] * v.x + m[3] * v.y + m[6] * v.z,
            m[1] * v.x + m[4] * v.y + m[7] * v.z,
            m[2] * v.x + m[5] * v.y + m[8] * v.z,
        )
    }
}
