//! The mass matrix of the 6-DOF model: the vehicle's mass properties as affine functions of
//! the air density ([`MassModel`]), the inertial data at one density ([`MassAtDensity`]) with
//! the factor of the total 6x6 matrix ([`crate::spd6`]), and [`MassMatrix`], its one-vehicle
//! form with accessors. Units SI, body frame forward-right-down, about the solid mass centre B
//! (docs/physics.md section 2).

use nalgebra::Matrix3;

use crate::error::DynError;
use crate::real::Real;
use crate::spd6::{LAT, LON, MassFactor, Spd3};
use crate::symmetric::XzTensor;
use crate::vehicle::Vehicle;

/// Whether [`SixDof::mass_matrix`] accepts `density_kg_m3` (kg/m^3): finite and non-negative.
#[inline(always)]
pub(crate) fn valid_density(density_kg_m3: f64) -> bool {
    density_kg_m3.is_finite() && density_kg_m3 >= 0.0
}

/// Inertial data at the step-start density, per lane: what the derivative reads of a
/// [`crate::MassMatrix`] (which holds it for one vehicle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassAtDensity<T = f64> {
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

impl<T: Real> MassAtDensity<T> {
    /// Lane `i` from `one(i)` ([`crate::MassMatrix::parts`]).
    #[inline(always)]
    pub fn pack<'a>(one: impl Fn(usize) -> &'a MassAtDensity) -> Self {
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
/// [`MassModel::at_density`] builds a step's [`MassAtDensity`] from. Packed once per batch of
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
    /// Mass matrices at `density_kg_m3` (kg/m^3) and the factor of their sum.
    ///
    /// # Errors
    /// [`DynError::InvalidArgument`] if the density is negative or not finite (the matrix is
    /// positive definite for every density >= 0).
    #[inline]
    pub fn matrix_at(&self, density_kg_m3: f64) -> Result<MassMatrix, DynError> {
        let bad = |reason| DynError::InvalidArgument {
            name: "density_kg_m3",
            value: density_kg_m3,
            reason,
        };
        if !valid_density(density_kg_m3) {
            return Err(bad("must be non-negative and finite"));
        }
        let (parts, spd) = self.at_density(density_kg_m3);
        if !spd {
            return Err(bad("mass matrix is not positive definite"));
        }
        let (rigid_inertia, apparent_inertia) = self.inertias_at(density_kg_m3);
        Ok(MassMatrix {
            density_kg_m3,
            rigid_inertia,
            apparent_inertia,
            parts,
        })
    }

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
    pub fn at_density(&self, rho: T) -> (MassAtDensity<T>, bool) {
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
        let mass = MassAtDensity {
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

/// Inertial data at one density: the pieces the equations of motion use and the Cholesky
/// factor of the total 6x6 mass matrix ([`Vehicle::mass_matrix`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrix {
    density_kg_m3: f64,
    rigid_inertia: XzTensor,
    apparent_inertia: XzTensor,
    /// Everything the derivative reads, in the form it reads it.
    parts: MassAtDensity,
}

impl MassMatrix {
    /// Density at which the matrices were built, kg/m^3.
    #[inline]
    pub fn density_kg_m3(&self) -> f64 {
        self.density_kg_m3
    }

    /// Enclosed-air mass, kg.
    #[inline]
    pub fn enclosed_air_mass_kg(&self) -> f64 {
        self.parts.enclosed_air_mass
    }

    /// Solid plus enclosed-air mass, kg.
    #[inline]
    pub fn rigid_mass_kg(&self) -> f64 {
        self.parts.rigid_mass
    }

    /// Inertia of the solid parts and the enclosed air about B, body frame, kg m^2.
    pub fn rigid_inertia_kg_m2(&self) -> Matrix3<f64> {
        self.rigid_inertia.to_matrix()
    }

    /// Apparent-mass tensor M_a, body frame, kg.
    pub fn apparent_mass_kg(&self) -> Matrix3<f64> {
        self.parts.apparent_mass.to_matrix()
    }

    /// Apparent-inertia tensor J_a about the canopy centroid, body frame, kg m^2.
    pub fn apparent_inertia_kg_m2(&self) -> Matrix3<f64> {
        self.apparent_inertia.to_matrix()
    }

    /// Cholesky factor of the total 6x6 mass matrix.
    #[inline]
    pub fn factor(&self) -> &MassFactor {
        &self.parts.factor
    }

    /// What the derivative reads, as one lane ([`MassAtDensity::pack`] combines several).
    #[inline(always)]
    pub fn parts(&self) -> &MassAtDensity {
        &self.parts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::F64x2;

    fn models() -> [crate::SixDof; 2] {
        crate::equations::tests::models()
    }

    /// Lane `i` of a batch's inertial data.
    fn mass_lane(m: &MassAtDensity<F64x2>, i: usize) -> MassAtDensity {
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
        MassAtDensity {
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
                assert_eq!(&mass_lane(&lanes, i), alone.parts(), "lane {i}, rho {rho}");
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
}
