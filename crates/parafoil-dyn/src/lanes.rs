//! The 6-DOF right-hand side written once for one vehicle (`f64`) or several in SIMD lanes.
//!
//! On a core shared with another tenant's hyperthread the derivative is throughput-bound, and
//! packed operations run at the scalar rate (docs/PERFORMANCE.md, the host):
//! two vehicles in the lanes of [`F64x2`] cost about what one costs alone, and four in
//! [`F64x4`] (in code compiled for AVX2, one 256-bit register per value) less than two
//! alone. [`derivative`] is
//! the equations of [`crate::sixdof`] and [`crate::aero`] over a [`Real`] lane type; the
//! scalar model ([`crate::SixDof`]) is its `f64` instance, so a vehicle flown in a lane gets
//! the same bits as flown alone (each lane does the same IEEE operations; where the scalar code
//! branches, a lane type either takes the branch for all lanes or evaluates each lane with the
//! scalar code). `tests` check that bit for bit, including the fallback cases.
//!
//! Units and frames are those of [`crate::sixdof`]: SI, body frame forward-right-down, NED.

use std::ops::{Add, Div, Mul, Neg, Sub};

use titan_env::fastmath;

use crate::aero::MIN_AIRSPEED_M_S;
use crate::spd6::{LAT, LON, MassFactor, Spd3};
use crate::symmetric::XzTensor;
use crate::vehicle::Vehicle;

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
    #[inline(always)]
    pub(crate) fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
    #[inline(always)]
    pub(crate) fn scale(self, k: T) -> Self {
        Self::new(self.x * k, self.y * k, self.z * k)
    }
    /// nalgebra's cross product, term for term.
    #[inline(always)]
    fn cross(self, b: Self) -> Self {
        Self::new(
            self.y * b.z - self.z * b.y,
            self.z * b.x - self.x * b.z,
            self.x * b.y - self.y * b.x,
        )
    }
    #[inline(always)]
    fn zero() -> Self {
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

/// `[f(0), .., f(N - 1)]`, one value per lane (or per vehicle of a batch), built in place.
/// `std::array::from_fn` and `array::map` were not inlined in the batch step: their calls and
/// the memmoves of their results took a fifth of it. `init` fills the array first and is
/// overwritten.
#[inline(always)]
pub fn per_lane<U: Copy, const N: usize>(init: U, mut f: impl FnMut(usize) -> U) -> [U; N] {
    let mut out = [init; N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

/// Body-to-NED rotation of a quaternion `[x, y, z, w]` (vector part first, nalgebra's storage
/// order) that may be slightly off unit norm:
/// the exact rotation of the normalised quaternion, without a square root.
#[inline(always)]
pub fn rotation_body_to_ned<T: Real>(q: &[T; 4]) -> M3<T> {
    let [x, y, z, w] = *q;
    let s = T::splat(2.0) / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (x * x * s, y * y * s, z * z * s);
    let (xy, xz, yz) = (x * y * s, x * z * s, y * z * s);
    let (wx, wy, wz) = (w * x * s, w * y * s, w * z * s);
    let one = T::splat(1.0);
    M3([
        one - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        one - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        one - xx - yy,
    ])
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
    fn mul_lanes(&self, v: &V3<T>) -> V3<T> {
        V3::new(
            self.xx * v.x + self.xz * v.z,
            self.yy * v.y,
            self.xz * v.x + self.zz * v.z,
        )
    }
}

/// `(0, 0, z) x v`.
#[inline(always)]
fn z_cross<T: Real>(z: T, v: &V3<T>) -> V3<T> {
    V3::new(-z * v.y, z * v.x, T::splat(0.0))
}

/// `v x (0, 0, z)`.
#[inline(always)]
fn cross_z<T: Real>(v: &V3<T>, z: T) -> V3<T> {
    V3::new(v.y * z, -v.x * z, T::splat(0.0))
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

/// What the derivative reads of a vehicle, per lane (a Monte Carlo run disperses the mass and
/// the aerodynamic coefficients, so two lanes are two vehicles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleLanes<T> {
    pub(crate) z_canopy: T,
    pub(crate) z_payload: T,
    cos_mu: T,
    sin_mu: T,
    area: T,
    span: T,
    chord: T,
    cd_base: T,
    k: [T; 17],
    payload_cd: T,
    payload_area_factors: V3<T>,
    payload_volume: T,
    enclosed_air_volume: T,
    solid_mass: T,
    /// Steady Munk moment on: 1 or 0 per lane (compared with 0.5).
    munk: T,
}

impl VehicleLanes<f64> {
    /// The constants of `vehicle` (built once per model: [`crate::SixDof`] caches them).
    pub fn of(vehicle: &Vehicle) -> Self {
        let p = vehicle.params();
        let k = &p.aero;
        let (cos_mu, sin_mu) = vehicle.rigging_cos_sin();
        Self {
            z_canopy: vehicle.z_canopy_m(),
            z_payload: vehicle.z_payload_m(),
            cos_mu,
            sin_mu,
            area: vehicle.area_m2(),
            span: p.canopy.span_m,
            chord: p.canopy.chord_m,
            cd_base: vehicle.cd_base(),
            k: [
                k.cl0,
                k.cl_alpha,
                k.cl_delta_s,
                k.cd_alpha2,
                k.cd_delta_s,
                k.cy_beta,
                k.cl_beta,
                k.cl_p,
                k.cl_r,
                k.cl_delta_a,
                k.cm0,
                k.cm_alpha,
                k.cm_q,
                k.cn_beta,
                k.cn_p,
                k.cn_r,
                k.cn_delta_a,
            ],
            payload_cd: p.payload.drag_coefficient,
            payload_area_factors: (*vehicle.payload_area_factors_m2()).into(),
            payload_volume: vehicle.payload_volume_m3(),
            enclosed_air_volume: vehicle.enclosed_air_volume_m3(),
            solid_mass: vehicle.solid_mass_kg(),
            munk: if p.munk_moment { 1.0 } else { 0.0 },
        }
    }
}

impl<T: Real> VehicleLanes<T> {
    /// Lane `i` from the constants `one(i)` of one vehicle.
    pub fn pack<'a>(one: impl Fn(usize) -> &'a VehicleLanes<f64>) -> Self {
        let f = |g: fn(&VehicleLanes<f64>) -> f64| T::from_lanes(|i| g(one(i)));
        Self {
            z_canopy: f(|v| v.z_canopy),
            z_payload: f(|v| v.z_payload),
            cos_mu: f(|v| v.cos_mu),
            sin_mu: f(|v| v.sin_mu),
            area: f(|v| v.area),
            span: f(|v| v.span),
            chord: f(|v| v.chord),
            cd_base: f(|v| v.cd_base),
            k: std::array::from_fn(|j| T::from_lanes(|i| one(i).k[j])),
            payload_cd: f(|v| v.payload_cd),
            payload_area_factors: V3::new(
                f(|v| v.payload_area_factors.x),
                f(|v| v.payload_area_factors.y),
                f(|v| v.payload_area_factors.z),
            ),
            payload_volume: f(|v| v.payload_volume),
            enclosed_air_volume: f(|v| v.enclosed_air_volume),
            solid_mass: f(|v| v.solid_mass),
            munk: f(|v| v.munk),
        }
    }
}

/// Inertial data at the step-start density, per lane: what the derivative reads of a
/// [`crate::MassMatrix`] (which holds it for one vehicle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassLanes<T = f64> {
    /// Enclosed-air mass, kg.
    pub(crate) enclosed_air_mass: T,
    /// Solid plus enclosed-air mass, kg.
    pub(crate) rigid_mass: T,
    /// Apparent-mass tensor M_a, body frame, kg.
    pub(crate) apparent_mass: XzTensor<T>,
    /// Rigid plus apparent inertia about B, body frame, kg m^2.
    pub(crate) inertia_sum: XzTensor<T>,
    /// Factor of the total mass matrix.
    pub(crate) factor: MassFactor<T>,
}

impl<T: Real> MassLanes<T> {
    /// Lane `i` from `one(i)` ([`crate::MassMatrix::lanes`]).
    #[inline(always)]
    pub fn pack<'a>(one: impl Fn(usize) -> &'a MassLanes) -> Self {
        Self {
            enclosed_air_mass: T::from_lanes(|i| one(i).enclosed_air_mass),
            rigid_mass: T::from_lanes(|i| one(i).rigid_mass),
            apparent_mass: XzTensor::pack(|i| one(i).apparent_mass),
            inertia_sum: XzTensor::pack(|i| one(i).inertia_sum),
            factor: MassFactor {
                lon: Spd3::pack(|i| one(i).factor.lon),
                lat: Spd3::pack(|i| one(i).factor.lat),
            },
        }
    }
}

/// A vehicle's mass properties as affine functions of the air density, per lane: what
/// [`MassModel::at_density`] builds a step's [`MassLanes`] from. Packed once per batch of
/// vehicles, so a step packs only the densities and factors every lane's mass matrix at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassModel<T = f64> {
    /// Solid mass, kg.
    solid_mass: T,
    /// Enclosed-air volume, m^3.
    enclosed_air_volume: T,
    /// Apparent-mass tensor per unit density, body frame, m^3.
    apparent_mass_m3: XzTensor<T>,
    /// Solid inertia about B, body frame, kg m^2.
    solid_inertia: XzTensor<T>,
    /// Enclosed-air inertia about B per unit density, body frame, m^5.
    air_inertia_m5: XzTensor<T>,
    /// Apparent inertia per unit density, body frame, m^5.
    apparent_inertia_m5: XzTensor<T>,
    /// Lower triangles (a11, a21, a22, a31, a32, a33) of the longitudinal [u, w, q] and lateral
    /// [v, p, r] blocks of the 6x6 mass matrix: the density-free part and the part per unit
    /// density (kg, kg m, kg m^2; and per kg/m^3).
    lon: [[T; 6]; 2],
    lat: [[T; 6]; 2],
}

impl MassModel<f64> {
    /// The mass model of `vehicle` (built once per model: [`crate::SixDof`] caches it).
    pub fn of(vehicle: &Vehicle) -> Self {
        let (a, b) = vehicle.mass_matrix_affine();
        let tri = |m: &nalgebra::Matrix6<f64>, [r0, r1, r2]: [usize; 3]| {
            [
                m[(r0, r0)],
                m[(r1, r0)],
                m[(r1, r1)],
                m[(r2, r0)],
                m[(r2, r1)],
                m[(r2, r2)],
            ]
        };
        Self {
            solid_mass: vehicle.solid_mass_kg(),
            enclosed_air_volume: vehicle.enclosed_air_volume_m3(),
            apparent_mass_m3: *vehicle.apparent_mass_xz_m3(),
            solid_inertia: *vehicle.solid_inertia_xz(),
            air_inertia_m5: *vehicle.enclosed_air_inertia_xz_m5(),
            apparent_inertia_m5: *vehicle.apparent_inertia_xz_m5(),
            lon: [tri(a, LON), tri(b, LON)],
            lat: [tri(a, LAT), tri(b, LAT)],
        }
    }
}

impl<T: Real> MassModel<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack<'a>(one: impl Fn(usize) -> &'a MassModel) -> Self {
        let tri = |f: &dyn Fn(&MassModel) -> [f64; 6]| -> [T; 6] {
            std::array::from_fn(|j| T::from_lanes(|i| f(one(i))[j]))
        };
        Self {
            solid_mass: T::from_lanes(|i| one(i).solid_mass),
            enclosed_air_volume: T::from_lanes(|i| one(i).enclosed_air_volume),
            apparent_mass_m3: XzTensor::pack(|i| one(i).apparent_mass_m3),
            solid_inertia: XzTensor::pack(|i| one(i).solid_inertia),
            air_inertia_m5: XzTensor::pack(|i| one(i).air_inertia_m5),
            apparent_inertia_m5: XzTensor::pack(|i| one(i).apparent_inertia_m5),
            lon: [tri(&|m| m.lon[0]), tri(&|m| m.lon[1])],
            lat: [tri(&|m| m.lat[0]), tri(&|m| m.lat[1])],
        }
    }

    /// The inertial data at density `rho` (kg/m^3, per lane), and whether every lane's mass
    /// matrix is positive definite there ([`crate::SixDof::mass_matrix`] is lane 0 of this for
    /// one vehicle, so a batch factors each lane exactly as its vehicle alone).
    #[inline(always)]
    pub fn at_density(&self, rho: T) -> (MassLanes<T>, bool) {
        let entries = |[a, b]: &[[T; 6]; 2]| -> [T; 6] {
            [
                a[0] + rho * b[0],
                a[1] + rho * b[1],
                a[2] + rho * b[2],
                a[3] + rho * b[3],
                a[4] + rho * b[4],
                a[5] + rho * b[5],
            ]
        };
        let factor3 = |e: [T; 6]| Spd3::factor_lanes(e[0], e[1], e[2], e[3], e[4], e[5]);
        let (lon, lon_spd) = factor3(entries(&self.lon));
        let (lat, lat_spd) = factor3(entries(&self.lat));
        let enclosed_air_mass = self.enclosed_air_volume * rho;
        let (rigid_inertia, apparent_inertia) = self.inertias_at(rho);
        let mass = MassLanes {
            enclosed_air_mass,
            rigid_mass: self.solid_mass + enclosed_air_mass,
            apparent_mass: self.apparent_mass_m3.scaled_lanes(rho),
            inertia_sum: rigid_inertia.plus_lanes(&apparent_inertia),
            factor: MassFactor { lon, lat },
        };
        (mass, lon_spd && lat_spd)
    }

    /// The rigid (solid plus enclosed air) and apparent inertias at density `rho` (kg/m^3, per
    /// lane), body frame, kg m^2.
    #[inline(always)]
    pub(crate) fn inertias_at(&self, rho: T) -> (XzTensor<T>, XzTensor<T>) {
        let rigid = self
            .solid_inertia
            .plus_lanes(&self.air_inertia_m5.scaled_lanes(rho));
        (rigid, self.apparent_inertia_m5.scaled_lanes(rho))
    }
}

/// The environment at one stage, per lane ([`titan_env::EnvSample`]), NED.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvLanes<T> {
    /// Density, kg/m^3.
    pub density: T,
    /// Gravity, m/s^2.
    pub gravity: V3<T>,
    /// Wind, m/s.
    pub wind: V3<T>,
    /// Wind rate along the path, m/s^2.
    pub wind_rate: V3<T>,
}

impl From<&titan_env::EnvSample> for EnvLanes<f64> {
    #[inline(always)]
    fn from(e: &titan_env::EnvSample) -> Self {
        Self {
            density: e.density_kg_m3,
            gravity: e.gravity_ned_m_s2.into(),
            wind: e.wind_ned_m_s.into(),
            wind_rate: e.wind_rate_ned_m_s2.into(),
        }
    }
}

impl<T: Real> EnvLanes<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> EnvLanes<f64>) -> Self {
        Self {
            density: T::from_lanes(|i| one(i).density),
            gravity: V3::pack(|i| one(i).gravity),
            wind: V3::pack(|i| one(i).wind),
            wind_rate: V3::pack(|i| one(i).wind_rate),
        }
    }
}

/// The integrated state at one stage, per lane: NED velocity is not needed, the quaternion is
/// `[x, y, z, w]` (vector part first; possibly off unit norm), the deflections are `[delta_a, delta_s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageLanes<T> {
    /// Body velocity, m/s.
    pub velocity: V3<T>,
    /// Body rates, rad/s.
    pub rates: V3<T>,
    /// Attitude quaternion components.
    pub quat: [T; 4],
    /// Actual deflections (fractions).
    pub deflection: [T; 2],
}

impl<T: Real> StageLanes<T> {
    /// Lane `i` from `one(i)`.
    #[inline(always)]
    pub fn pack(one: impl Fn(usize) -> StageLanes<f64>) -> Self {
        Self {
            velocity: V3::pack(|i| one(i).velocity),
            rates: V3::pack(|i| one(i).rates),
            quat: std::array::from_fn(|j| T::from_lanes(|i| one(i).quat[j])),
            deflection: std::array::from_fn(|j| T::from_lanes(|i| one(i).deflection[j])),
        }
    }
}

impl StageLanes<f64> {
    /// The stage of `state` with actual deflections `deflection`.
    #[inline(always)]
    pub fn of(state: &crate::SixDofState, deflection: &crate::Controls) -> Self {
        let q = state.attitude.quaternion();
        Self {
            velocity: state.velocity_body_m_s.into(),
            rates: state.rates_body_rad_s.into(),
            quat: [q.i, q.j, q.k, q.w],
            deflection: [deflection.delta_a, deflection.delta_s],
        }
    }
}

/// Canopy and payload loads and air data, per lane ([`crate::AeroOutput`]'s parts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroLanes<T> {
    /// Canopy force, body frame, N.
    pub canopy_force: V3<T>,
    /// Canopy moment about its centroid, body frame, N m.
    pub canopy_moment: V3<T>,
    /// Payload drag, body frame, N.
    pub payload_force: V3<T>,
    /// Canopy airspeed, m/s.
    pub airspeed: T,
    /// Angle of attack, rad.
    pub alpha: T,
    /// Sideslip, rad.
    pub beta: T,
    /// Dynamic pressure, Pa.
    pub qbar: T,
}

/// The loads of [`crate::aerodynamics`] from the canopy-centroid and payload-centre
/// air velocities `v_k`, `v_p` (m/s, body frame), rates `w` (rad/s), deflections and density.
#[inline(always)]
pub fn aero<T: Real>(
    veh: &VehicleLanes<T>,
    v_k: &V3<T>,
    v_p: &V3<T>,
    w: &V3<T>,
    deflection: &[T; 2],
    rho: T,
) -> AeroLanes<T> {
    let c = T::splat;
    let k = &veh.k;
    let [delta_a, delta_s] = *deflection;
    let (cmu, smu) = (veh.cos_mu, veh.sin_mu);
    // Canopy frame = body frame rotated by mu about y: x_c = T^T x_b.
    let vc = V3::new(cmu * v_k.x - smu * v_k.z, v_k.y, smu * v_k.x + cmu * v_k.z);
    let wc = V3::new(cmu * w.x - smu * w.z, w.y, smu * w.x + cmu * w.z);
    let v2 = vc.x * vc.x + vc.y * vc.y + vc.z * vc.z;
    let airspeed = v2.sqrt();
    let zero = V3::zero();
    let (canopy_force, canopy_moment, alpha, beta, qbar) = if airspeed.any_gt(MIN_AIRSPEED_M_S) {
        let inv_v = c(1.0) / airspeed;
        let alpha = T::alpha(vc.z, vc.x);
        // beta = atan(v_c / sqrt(u_c^2 + w_c^2)) (= asin(v_c / V), without the libm call).
        let beta = (vc.y / (vc.x * vc.x + vc.z * vc.z).sqrt()).atan();
        let qbar = c(0.5) * rho * v2;
        let qs = qbar * veh.area;
        let (b, ch) = (veh.span, veh.chord);
        let cl = k[0] + k[1] * alpha + k[2] * delta_s;
        let cd = veh.cd_base + k[3] * alpha * alpha + k[4] * delta_s;
        let cy = k[5] * beta;
        let fx = (-cd * vc.x + cl * vc.z) * inv_v * qs;
        let fy = cy * qs;
        let fz = (-cd * vc.z - cl * vc.x) * inv_v * qs;
        let hb = c(0.5) * b * inv_v;
        let hc = c(0.5) * ch * inv_v;
        let c_roll = k[6] * beta + hb * (k[7] * wc.x + k[8] * wc.z) + k[9] * delta_a;
        let c_pitch = k[10] + k[11] * alpha + hc * k[12] * wc.y;
        let c_yaw = k[13] * beta + hb * (k[14] * wc.x + k[15] * wc.z) + k[16] * delta_a;
        let (mx, my, mz) = (b * c_roll * qs, ch * c_pitch * qs, b * c_yaw * qs);
        let force = V3::new(cmu * fx + smu * fz, fy, -smu * fx + cmu * fz);
        let moment = V3::new(cmu * mx + smu * mz, my, -smu * mx + cmu * mz);
        if T::LANES == 1 {
            (force, moment, alpha, beta, qbar)
        } else {
            // A lane at rest has no canopy loads (the coefficients are undefined there).
            let keep = |x: T| T::select_gt(airspeed, MIN_AIRSPEED_M_S, x, c(0.0));
            let keep3 = |v: V3<T>| V3::new(keep(v.x), keep(v.y), keep(v.z));
            (
                keep3(force),
                keep3(moment),
                keep(alpha),
                keep(beta),
                keep(qbar),
            )
        }
    } else {
        (zero, zero, c(0.0), c(0.0), c(0.0))
    };
    // Payload: -1/2 rho C_D (projected area x V) v_P, with area x V = |v_P| . face areas.
    let abs = |x: T| T::from_lanes(|i| x.lane(i).abs());
    let af = &veh.payload_area_factors;
    let area_times_speed = abs(v_p.x) * af.x + abs(v_p.y) * af.y + abs(v_p.z) * af.z;
    let payload_force = v_p.scale(c(-0.5) * rho * veh.payload_cd * area_times_speed);
    AeroLanes {
        canopy_force,
        canopy_moment,
        payload_force,
        airspeed,
        alpha,
        beta,
        qbar,
    }
}

/// The rates of one stage, per lane ([`crate::SixDofDerivative`]'s parts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DerivativeLanes<T> {
    /// Ground velocity, NED, m/s.
    pub position_rate: V3<T>,
    /// Body velocity rate, m/s^2.
    pub velocity_rate: V3<T>,
    /// Quaternion component rates `[x, y, z, w]`, 1/s.
    pub quat_rate: [T; 4],
    /// Angular acceleration, rad/s^2.
    pub rates_rate: V3<T>,
}

/// The 6-DOF right-hand side of [`crate::sixdof`] at stage state `s` with body-to-NED rotation
/// `r_nb` (from [`rotation_body_to_ned`] of `s.quat`), environment `env` and the step's mass
/// data `mass`, per lane.
#[inline(always)]
pub fn derivative<T: Real>(
    veh: &VehicleLanes<T>,
    s: &StageLanes<T>,
    r_nb: &M3<T>,
    env: &EnvLanes<T>,
    mass: &MassLanes<T>,
) -> DerivativeLanes<T> {
    let v = s.velocity;
    let w = s.rates;
    let wind_b = r_nb.tr_mul(&env.wind);
    let wind_rate_b = r_nb.tr_mul(&env.wind_rate);
    let g_b = r_nb.tr_mul(&env.gravity);
    let v_r = v.sub(wind_b);
    let rho = env.density;
    // K and P lie on the body z axis (crate::symmetric): cross products have two terms.
    let zk = veh.z_canopy;
    let zp = veh.z_payload;
    let m_a = &mass.apparent_mass;

    // Momenta. Rigid: P = m_t v + m_e w x r_K, H = I_rb w + m_e r_K x v.
    // Fluid: p_a = M_a (v_r + w x r_K) = M_a v_K, h_a = J_a w + r_K x p_a.
    let w_x_rk = cross_z(&w, zk);
    let v_k = v_r.add(w_x_rk);
    let v_p = v_r.add(cross_z(&w, zp));
    let m_e = mass.enclosed_air_mass;
    let p_rb = v.scale(mass.rigid_mass).add(w_x_rk.scale(m_e));
    let p_a = m_a.mul_lanes(&v_k);
    let p_tot = p_rb.add(p_a);
    let h_tot = mass
        .inertia_sum
        .mul_lanes(&w)
        .add(z_cross(zk, &v.scale(m_e).add(p_a)));

    let aero = aero(veh, &v_k, &v_p, &w, &s.deflection, rho);
    let f_payload_fluid = wind_rate_b.sub(g_b).scale(rho * veh.payload_volume);
    let f_air_fk = wind_rate_b.scale(rho * veh.enclosed_air_volume);
    // Wind part of d(v_r)/dt, moved to the right-hand side: M_f [a_W; 0] =
    // [M_a a_W; r_K x M_a a_W].
    let a_w = w.cross(wind_b).sub(wind_rate_b);
    let fw_lin = m_a.mul_lanes(&a_w);
    let f_at_k = aero.canopy_force.add(f_air_fk).sub(fw_lin);
    let f_at_p = aero.payload_force.add(f_payload_fluid);
    let force = f_at_k.add(f_at_p).add(g_b.scale(veh.solid_mass));
    let moment = aero
        .canopy_moment
        .add(z_cross(zk, &f_at_k))
        .add(z_cross(zp, &f_at_p));

    // v_r x p_a, or without the steady Munk part v_r x M_a v_r: v_r x M_a (w x r_K).
    let without = || v_r.cross(m_a.mul_lanes(&w_x_rk));
    let munk_like = if !veh.munk.any_gt(0.5) {
        without()
    } else if T::LANES == 1 {
        v_r.cross(p_a)
    } else {
        let (with, without) = (v_r.cross(p_a), without());
        let pick = |a: T, b: T| T::select_gt(veh.munk, 0.5, a, b);
        V3::new(
            pick(with.x, without.x),
            pick(with.y, without.y),
            pick(with.z, without.z),
        )
    };
    let gyro_ang = w.cross(h_tot).add(v.cross(p_rb)).add(munk_like);
    let lin = force.sub(w.cross(p_tot));
    let ang = moment.sub(gyro_ang);
    let xl = mass.factor.lon.solve([lin.x, lin.z, ang.y]);
    let xa = mass.factor.lat.solve([lin.y, ang.x, ang.z]);

    DerivativeLanes {
        position_rate: r_nb.mul(&v),
        velocity_rate: V3::new(xl[0], xa[0], xl[1]),
        quat_rate: quaternion_rate(&s.quat, &w),
        rates_rate: V3::new(xa[1], xl[2], xa[2]),
    }
}

/// 1/2 q (0, w): the rate of the quaternion `q` = `[x, y, z, w]` for body rates `w` (rad/s),
/// without the products by the zero real part that a generic quaternion product would spend.
#[inline(always)]
pub fn quaternion_rate<T: Real>(q: &[T; 4], w: &V3<T>) -> [T; 4] {
    let half = T::splat(0.5);
    let [qx, qy, qz, qw] = q.map(|c| half * c);
    [
        qw * w.x + qy * w.z - qz * w.y,
        qw * w.y + qz * w.x - qx * w.z,
        qw * w.z + qx * w.y - qy * w.x,
        -qx * w.x - qy * w.y - qz * w.z,
    ]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::{Controls, SixDof, SixDofState, VehicleParams, trim};
    use nalgebra::{UnitQuaternion, Vector3};
    use titan_env::EnvSample;

    /// Two different vehicles: the default and one with dispersed masses, coefficients and
    /// the Munk moment on (so every vehicle constant differs between the lanes).
    pub(crate) fn models() -> [SixDof; 2] {
        let mut p = VehicleParams::default();
        p.payload.mass_kg *= 1.07;
        p.canopy.mass_kg *= 0.95;
        p.aero.cl_alpha *= 1.05;
        p.aero.cd0 *= 0.9;
        p.aero.cn_r *= 1.1;
        p.munk_moment = true;
        [
            SixDof::new(&VehicleParams::default()).unwrap(),
            SixDof::new(&p).unwrap(),
        ]
    }

    fn env(rho: f64, wind: Vector3<f64>) -> EnvSample {
        EnvSample {
            density_kg_m3: rho,
            gravity_ned_m_s2: Vector3::new(1e-4, -2e-4, 1.35),
            wind_ned_m_s: wind,
            wind_rate_ned_m_s2: Vector3::new(0.01, -0.03, 0.002),
        }
    }

    /// The derivative of both models in the lanes of [`F64x2`] against each alone, bit for bit.
    fn check_lanes(states: [SixDofState; 2], envs: [EnvSample; 2]) {
        let m = models();
        let masses = [
            m[0].mass_matrix(envs[0].density_kg_m3).unwrap(),
            m[1].mass_matrix(envs[1].density_kg_m3).unwrap(),
        ];
        let veh = VehicleLanes::<F64x2>::pack(|i| m[i].vehicle_lanes());
        let stage =
            StageLanes::<F64x2>::pack(|i| StageLanes::of(&states[i], &states[i].deflection));
        let r = rotation_body_to_ned(&stage.quat);
        let e = EnvLanes::<F64x2>::pack(|i| EnvLanes::from(&envs[i]));
        let mass = MassLanes::<F64x2>::pack(|i| masses[i].lanes());
        let d = derivative(&veh, &stage, &r, &e, &mass);
        for i in 0..2 {
            let alone =
                m[i].derivative_with(&states[i], &states[i].deflection, &envs[i], &masses[i]);
            let q = alone.attitude_rate;
            let want = [
                alone.position_rate_ned_m_s.as_slice(),
                alone.velocity_rate_body_m_s2.as_slice(),
                &[q.i, q.j, q.k, q.w],
                alone.rates_rate_body_rad_s2.as_slice(),
            ]
            .concat();
            let got = [
                d.position_rate.lane(i).as_slice(),
                d.velocity_rate.lane(i).as_slice(),
                &d.quat_rate.map(|x| x.lane(i)),
                d.rates_rate.lane(i).as_slice(),
            ]
            .concat();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&got),
                bits(&want),
                "lane {i}: {got:?} against {want:?}"
            );
            assert!(want.iter().all(|x| x.is_finite()));
        }
    }

    fn glide(model: &SixDof, alt_density: f64) -> SixDofState {
        trim(model, alt_density, 1.34, &Controls::new(0.2, 0.1))
            .unwrap()
            .state
    }

    #[test]
    fn two_vehicles_in_lanes_match_each_flown_alone() {
        let m = models();
        let mut a = glide(&m[0], 3.5);
        let mut b = glide(&m[1], 1.2);
        a.rates_body_rad_s = Vector3::new(0.05, -0.02, 0.11);
        b.rates_body_rad_s = Vector3::new(-0.2, 0.07, -0.04);
        b.deflection = Controls::new(-0.4, 0.3);
        check_lanes(
            [a, b],
            [
                env(3.5, Vector3::new(1.0, 20.0, 0.3)),
                env(1.2, Vector3::new(-3.0, 35.0, -0.5)),
            ],
        );
    }

    #[test]
    fn lanes_fall_back_to_the_scalar_branches_per_lane() {
        let m = models();
        let fast = glide(&m[0], 3.5);
        // High angle of attack (|w / u| > 0.66: atan's other branch), backward flow
        // (atan2), and a vehicle at rest in still air (no canopy loads), each beside a
        // normal glide.
        let mut steep = glide(&m[1], 3.5);
        steep.velocity_body_m_s = Vector3::new(4.0, 0.5, 6.5);
        let mut backward = steep;
        backward.velocity_body_m_s = Vector3::new(-3.0, 0.2, 2.0);
        let mut rest = steep;
        rest.velocity_body_m_s = Vector3::zeros();
        rest.rates_body_rad_s = Vector3::zeros();
        let calm = env(3.5, Vector3::zeros());
        for other in [steep, backward, rest] {
            check_lanes(
                [fast, other],
                [env(3.5, Vector3::new(1.0, 20.0, 0.3)), calm],
            );
            check_lanes(
                [other, fast],
                [calm, env(3.5, Vector3::new(1.0, 20.0, 0.3))],
            );
        }
        // An attitude far from level changes every rotation entry.
        let mut rolled = fast;
        rolled.attitude = UnitQuaternion::from_euler_angles(0.6, -0.3, 2.0);
        check_lanes([rolled, fast], [calm, calm]);
    }

    /// Lane `i` of a batch's inertial data.
    fn mass_lane(m: &MassLanes<F64x2>, i: usize) -> MassLanes {
        let xz = |t: &XzTensor<F64x2>| XzTensor {
            xx: t.xx.lane(i),
            yy: t.yy.lane(i),
            zz: t.zz.lane(i),
            xz: t.xz.lane(i),
        };
        let spd = |s: &Spd3<F64x2>| Spd3 {
            l21: s.l21.lane(i),
            l31: s.l31.lane(i),
            l32: s.l32.lane(i),
            inv_d: s.inv_d.map(|d| d.lane(i)),
        };
        MassLanes {
            enclosed_air_mass: m.enclosed_air_mass.lane(i),
            rigid_mass: m.rigid_mass.lane(i),
            apparent_mass: xz(&m.apparent_mass),
            inertia_sum: xz(&m.inertia_sum),
            factor: MassFactor {
                lon: spd(&m.factor.lon),
                lat: spd(&m.factor.lat),
            },
        }
    }

    /// Two vehicles' mass matrices built in lanes are each vehicle's alone, bit for bit, over
    /// the whole density range, and their factor is that of the full 6x6 matrix (built and
    /// factored independently, from the vehicle's affine 6x6 matrices); a lane whose matrix is
    /// not positive definite is reported.
    #[test]
    fn mass_matrices_in_lanes_are_each_vehicles_alone() {
        let m = models();
        let model = MassModel::<F64x2>::pack(|i| m[i].mass_model());
        for rho in [0.0, 0.005, 0.3, 1.7, 5.43, 6.0] {
            let rhos = [rho, 0.7 * rho + 0.01];
            let (lanes, spd) = model.at_density(F64x2::from_lanes(|i| rhos[i]));
            assert!(spd, "rho {rho}");
            for i in 0..2 {
                let alone = m[i].mass_matrix(rhos[i]).unwrap();
                assert_eq!(&mass_lane(&lanes, i), alone.lanes(), "lane {i}, rho {rho}");
                let (a, b) = m[i].vehicle().mass_matrix_affine();
                let full = MassFactor::factor_affine(a, b, rhos[i]).unwrap();
                assert_eq!(alone.factor(), &full, "lane {i}, rho {rho}");
            }
        }
        // A density so negative that the apparent mass outweighs the solid one, in one lane.
        let (_, spd) = model.at_density(F64x2::from_lanes(|i| [1.0, -1.0e4][i]));
        assert!(!spd);
        let (_, spd) = model.at_density(F64x2::from_lanes(|i| [1.0, f64::NAN][i]));
        assert!(!spd);
    }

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
