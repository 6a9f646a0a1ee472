//! The validated vehicle: geometry, mass properties and apparent-mass tensors derived once.
//!
//! # Geometry (body frame FRD, origin at the solid mass centre B)
//!
//! The body frame is fixed to the rigid canopy-payload system. Its z axis runs along the
//! suspension "mast": the canopy centroid K lies straight above the payload centre P, on the
//! body's -z axis, and the body x axis points forward, perpendicular to that mast.
//!
//! * The suspension lines (length R) meet at the confluence point Q. The canopy is an arc of
//!   half-angle eps (the anhedral) and arc length b, so its radius is b / (2 eps) (= R for the
//!   paper's eps = b / (2R)); its apex is R above Q and its centroid K sits the centroid sag
//!   `r_arc (1 - sin eps / eps)` lower: 1.63 m above Q for Table 4.
//! * The harness (length l_ha) runs from Q down to the top face of the payload box, so P is
//!   l_ha + h_s / 2 below Q.
//! * The canopy frame is the body frame rotated by the rigging angle mu about y (positive nose
//!   up; Table 4's -12 deg pitches the leading edge down). The canopy aerodynamic centre, the
//!   apparent-mass centre (Lissaman & Brown's single reference point, docs/physics.md section 2) and
//!   the canopy's own mass centre are all taken at K; the paper gives no chordwise offset
//!   (its x_pa) and none is modelled.
//! * B is the mass centre of the solid parts (canopy shell and payload). The enclosed air is
//!   not part of B: it is a density-dependent mass at K handled exactly by the equations of
//!   motion (see [`crate::sixdof`]), so B does not wander with altitude.
//!
//! For Table 4 the canopy centroid is 2.864 m above B and the payload centre 0.020 m below it.

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::apparent_mass::ApparentMassShape;
use crate::error::DynError;
use crate::mass::{CanopyShape, SolidMass, box_inertia, point_inertia};
use crate::params::VehicleParams;
use crate::spd6::is_split;
use crate::symmetric::XzTensor;

/// Air volume enclosed by the canopy per c^2 b (paper section 6: profile area 0.09 c^2).
pub const ENCLOSED_AIR_PROFILE_FACTOR: f64 = 0.09;

/// Skew-symmetric cross-product matrix: `skew(a) * b == a.cross(&b)`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation about the y axis by `angle_rad` (rad): maps canopy-frame vectors to the body frame.
#[inline]
pub fn rotation_y(angle_rad: f64) -> Matrix3<f64> {
    let (s, c) = angle_rad.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Generalised 6x6 mass matrix of a body part with translational mass tensor `m` (kg) whose
/// reference point lies at `r` (m, body frame, from B) and whose own inertia about that point is
/// `j` (kg m^2): the kinetic energy 1/2 (v + w x r)^T m (v + w x r) + 1/2 w^T j w in [v; w].
pub fn block_mass_matrix(m: &Matrix3<f64>, r: &Vector3<f64>, j: &Matrix3<f64>) -> Matrix6<f64> {
    let s = skew(r);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(m);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * s));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(s * m));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(j - s * m * s));
    out
}

/// A validated parafoil-payload vehicle with everything constant precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    params: VehicleParams,
    area_m2: f64,
    aspect_ratio: f64,
    canopy_to_body: Matrix3<f64>,
    rigging_cos_sin: (f64, f64),
    r_canopy_m: Vector3<f64>,
    r_payload_m: Vector3<f64>,
    r_confluence_m: Vector3<f64>,
    solid: SolidMass,
    canopy_unit_inertia_m2: Matrix3<f64>,
    payload_inertia_kg_m2: Matrix3<f64>,
    enclosed_air_volume_m3: f64,
    rigid_air_unit_inertia_m5: Matrix3<f64>,
    payload_volume_m3: f64,
    payload_area_factors_m2: Vector3<f64>,
    apparent: ApparentMassShape,
    apparent_mass_unit_m3: Matrix3<f64>,
    apparent_inertia_unit_m5: Matrix3<f64>,
    rigid_solid6: Matrix6<f64>,
    rigid_air_unit6: Matrix6<f64>,
    fluid_unit6: Matrix6<f64>,
    density_unit6: Matrix6<f64>,
    z_canopy_m: f64,
    z_payload_m: f64,
    cd_base: f64,
    apparent_mass_xz_m3: XzTensor,
    apparent_inertia_xz_m5: XzTensor,
    solid_inertia_xz: XzTensor,
    air_inertia_xz_m5: XzTensor,
}

impl Vehicle {
    /// Validates `params` and derives geometry, mass properties and apparent-mass tensors.
    ///
    /// # Errors
    /// [`DynError::InvalidParameter`] naming the first out-of-range field.
    pub fn new(params: &VehicleParams) -> Result<Self, DynError> {
        params.validate()?;
        let c = &params.canopy;
        let p = &params.payload;
        let area_m2 = c.span_m * c.chord_m;
        let aspect_ratio = c.span_m / c.chord_m;
        let canopy_to_body = rotation_y(c.rigging_rad);

        // Positions relative to the confluence point Q, then shifted to B.
        let shape = CanopyShape::new(c.span_m, c.chord_m, c.anhedral_rad);
        let canopy_from_q = Vector3::new(0.0, 0.0, -(c.line_length_m - shape.centroid_sag_m));
        let payload_from_q = Vector3::new(0.0, 0.0, p.harness_length_m + 0.5 * p.height_m);
        let solid_mass = c.mass_kg + p.mass_kg;
        let b_from_q = (canopy_from_q * c.mass_kg + payload_from_q * p.mass_kg) / solid_mass;
        let r_canopy_m = canopy_from_q - b_from_q;
        let r_payload_m = payload_from_q - b_from_q;
        let r_confluence_m = -b_from_q;

        let canopy_unit_inertia_body =
            canopy_to_body * shape.unit_inertia() * canopy_to_body.transpose();
        let payload_inertia_kg_m2 = box_inertia(p.mass_kg, p.length_m, p.width_m, p.height_m);
        let inertia_kg_m2 = canopy_unit_inertia_body * c.mass_kg
            + point_inertia(c.mass_kg, &r_canopy_m)
            + payload_inertia_kg_m2
            + point_inertia(p.mass_kg, &r_payload_m);
        let solid = SolidMass {
            mass_kg: solid_mass,
            inertia_kg_m2,
        };

        let enclosed_air_volume_m3 = if params.enclosed_air {
            ENCLOSED_AIR_PROFILE_FACTOR * c.chord_m * c.chord_m * c.span_m
        } else {
            0.0
        };
        let apparent = ApparentMassShape::lissaman_brown(c);
        let apparent_mass_unit_m3 = apparent.mass_tensor_body(&canopy_to_body);
        let apparent_inertia_unit_m5 = apparent.inertia_tensor_body(&canopy_to_body);

        let mut rigid_solid6 = Matrix6::zeros();
        rigid_solid6
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * solid_mass));
        rigid_solid6
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&inertia_kg_m2);
        // The enclosed air is spread like the canopy shell.
        let air_own_unit_m5 = canopy_unit_inertia_body * enclosed_air_volume_m3;
        let rigid_air_unit6 = block_mass_matrix(
            &(Matrix3::identity() * enclosed_air_volume_m3),
            &r_canopy_m,
            &air_own_unit_m5,
        );
        let rigid_air_unit_inertia_m5 =
            air_own_unit_m5 + point_inertia(enclosed_air_volume_m3, &r_canopy_m);
        let fluid_unit6 = block_mass_matrix(
            &apparent_mass_unit_m3,
            &r_canopy_m,
            &apparent_inertia_unit_m5,
        );

        let density_unit6 = rigid_air_unit6 + fluid_unit6;
        // Mirror symmetry holds by construction (module docs); these checks cannot fail for
        // finite parameters but keep the hot path's assumption honest.
        let xz = |m: &Matrix3<f64>| {
            XzTensor::from_matrix(m).ok_or(DynError::InvalidParameter {
                field: "canopy.rigging_rad",
                value: c.rigging_rad,
                reason: "geometry is not mirror-symmetric about the body x-z plane",
            })
        };
        let apparent_mass_xz_m3 = xz(&apparent_mass_unit_m3)?;
        let apparent_inertia_xz_m5 = xz(&apparent_inertia_unit_m5)?;
        let solid_inertia_xz = xz(&inertia_kg_m2)?;
        let air_inertia_xz_m5 = xz(&rigid_air_unit_inertia_m5)?;
        if !(is_split(&rigid_solid6) && is_split(&density_unit6)) {
            return Err(DynError::InvalidParameter {
                field: "canopy.rigging_rad",
                value: c.rigging_rad,
                reason: "mass matrix couples longitudinal and lateral motion",
            });
        }
        Ok(Self {
            params: *params,
            area_m2,
            aspect_ratio,
            canopy_to_body,
            rigging_cos_sin: (c.rigging_rad.cos(), c.rigging_rad.sin()),
            r_canopy_m,
            r_payload_m,
            r_confluence_m,
            solid,
            canopy_unit_inertia_m2: canopy_unit_inertia_body,
            payload_inertia_kg_m2,
            enclosed_air_volume_m3,
            rigid_air_unit_inertia_m5,
            payload_volume_m3: p.length_m * p.width_m * p.height_m,
            payload_area_factors_m2: Vector3::new(
                p.width_m * p.height_m,
                p.length_m * p.height_m,
                p.length_m * p.width_m,
            ),
            apparent,
            apparent_mass_unit_m3,
            apparent_inertia_unit_m5,
            rigid_solid6,
            rigid_air_unit6,
            fluid_unit6,
            density_unit6,
            z_canopy_m: r_canopy_m.z,
            z_payload_m: r_payload_m.z,
            cd_base: params.aero.cd_base(),
            apparent_mass_xz_m3,
            apparent_inertia_xz_m5,
            solid_inertia_xz,
            air_inertia_xz_m5,
        })
    }

    /// The parameters this vehicle was built from.
    #[inline]
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// Canopy reference area S = b c, m^2.
    #[inline]
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// Aspect ratio AR = b / c.
    #[inline]
    pub fn aspect_ratio(&self) -> f64 {
        self.aspect_ratio
    }

    /// Rotation matrix from the canopy frame (rigged by mu about y) to the body frame.
    #[inline]
    pub fn canopy_to_body(&self) -> &Matrix3<f64> {
        &self.canopy_to_body
    }

    /// (cos mu, sin mu) of the rigging angle mu.
    #[inline]
    pub fn rigging_cos_sin(&self) -> (f64, f64) {
        self.rigging_cos_sin
    }

    /// Position of the canopy centroid K (aerodynamic and apparent-mass centre) relative to B,
    /// body frame, m.
    #[inline]
    pub fn r_canopy_m(&self) -> &Vector3<f64> {
        &self.r_canopy_m
    }

    /// Body z coordinate of the canopy centroid K relative to B, m (its x and y are zero).
    #[inline]
    pub fn z_canopy_m(&self) -> f64 {
        self.z_canopy_m
    }

    /// Body z coordinate of the payload centre relative to B, m (its x and y are zero).
    #[inline]
    pub fn z_payload_m(&self) -> f64 {
        self.z_payload_m
    }

    /// Canopy drag coefficient independent of alpha and controls (C_D0 plus Table 2 extras).
    #[inline]
    pub fn cd_base(&self) -> f64 {
        self.cd_base
    }

    /// Apparent mass per unit density in the mirror-symmetric form, m^3.
    #[inline]
    pub fn apparent_mass_xz_m3(&self) -> &XzTensor {
        &self.apparent_mass_xz_m3
    }

    /// Apparent inertia about K per unit density in the mirror-symmetric form, m^5.
    #[inline]
    pub fn apparent_inertia_xz_m5(&self) -> &XzTensor {
        &self.apparent_inertia_xz_m5
    }

    /// Solid inertia about B in the mirror-symmetric form, kg m^2.
    #[inline]
    pub fn solid_inertia_xz(&self) -> &XzTensor {
        &self.solid_inertia_xz
    }

    /// Enclosed-air inertia about B per unit density in the mirror-symmetric form, m^5.
    #[inline]
    pub fn enclosed_air_inertia_xz_m5(&self) -> &XzTensor {
        &self.air_inertia_xz_m5
    }

    /// Position of the payload centre relative to B, body frame, m.
    #[inline]
    pub fn r_payload_m(&self) -> &Vector3<f64> {
        &self.r_payload_m
    }

    /// Position of the confluence point of the lines relative to B, body frame, m.
    #[inline]
    pub fn r_confluence_m(&self) -> &Vector3<f64> {
        &self.r_confluence_m
    }

    /// Inertia of the canopy shell per unit mass about its centroid K, body frame, m^2 (the
    /// enclosed air is spread the same way: times `rho V_e` it is the air's own inertia).
    #[inline]
    pub fn canopy_unit_inertia_m2(&self) -> &Matrix3<f64> {
        &self.canopy_unit_inertia_m2
    }

    /// Inertia of the payload box about its centre P, body (payload) frame, kg m^2.
    #[inline]
    pub fn payload_inertia_kg_m2(&self) -> &Matrix3<f64> {
        &self.payload_inertia_kg_m2
    }

    /// Mass of the solid parts (canopy shell plus payload), kg; excludes the enclosed air.
    #[inline]
    pub fn solid_mass_kg(&self) -> f64 {
        self.solid.mass_kg
    }

    /// Inertia tensor of the solid parts about B, body frame, kg m^2.
    #[inline]
    pub fn solid_inertia_kg_m2(&self) -> &Matrix3<f64> {
        &self.solid.inertia_kg_m2
    }

    /// Volume of air enclosed by the canopy, m^3 (0 when `enclosed_air` is off).
    #[inline]
    pub fn enclosed_air_volume_m3(&self) -> f64 {
        self.enclosed_air_volume_m3
    }

    /// Mass of the enclosed air at density `density_kg_m3` (kg/m^3), kg.
    #[inline]
    pub fn enclosed_air_mass_kg(&self, density_kg_m3: f64) -> f64 {
        self.enclosed_air_volume_m3 * density_kg_m3
    }

    /// Inertia of the enclosed air about B per unit density, body frame, m^5 (kg m^2 per
    /// kg/m^3).
    #[inline]
    pub fn enclosed_air_inertia_per_density_m5(&self) -> &Matrix3<f64> {
        &self.rigid_air_unit_inertia_m5
    }

    /// Volume of the payload box, m^3 (its buoyancy acts at the payload centre).
    #[inline]
    pub fn payload_volume_m3(&self) -> f64 {
        self.payload_volume_m3
    }

    /// Face areas of the payload box normal to body x, y, z, m^2; the projected area along a
    /// unit direction d is `|d| . factors`.
    #[inline]
    pub fn payload_area_factors_m2(&self) -> &Vector3<f64> {
        &self.payload_area_factors_m2
    }

    /// Lissaman & Brown shape factors (per unit density) in the canopy frame.
    #[inline]
    pub fn apparent_mass_shape(&self) -> &ApparentMassShape {
        &self.apparent
    }

    /// Apparent-mass tensor M_a at density `density_kg_m3` (kg/m^3), body frame, kg.
    #[inline]
    pub fn apparent_mass_kg(&self, density_kg_m3: f64) -> Matrix3<f64> {
        self.apparent_mass_unit_m3 * density_kg_m3
    }

    /// Apparent-inertia tensor J_a about K at density `density_kg_m3` (kg/m^3), body frame,
    /// kg m^2.
    #[inline]
    pub fn apparent_inertia_kg_m2(&self, density_kg_m3: f64) -> Matrix3<f64> {
        self.apparent_inertia_unit_m5 * density_kg_m3
    }

    /// Mass ratio m / (rho S^(3/2)) with the solid mass (docs/physics.md note 3: ~6.7 at Titan's
    /// surface for the paper's vehicle).
    #[inline]
    pub fn mass_ratio(&self, density_kg_m3: f64) -> f64 {
        self.solid.mass_kg / (density_kg_m3 * self.area_m2.powf(1.5))
    }

    /// 6x6 generalised mass matrix of the rigid parts (solid plus enclosed air) at density
    /// `density_kg_m3` (kg/m^3), acting on ground-relative [v_B; w] (body frame; kg, kg m, kg m^2).
    #[inline]
    pub fn rigid_mass_matrix(&self, density_kg_m3: f64) -> Matrix6<f64> {
        self.rigid_solid6 + self.rigid_air_unit6 * density_kg_m3
    }

    /// 6x6 apparent-mass matrix of the surrounding fluid at density `density_kg_m3` (kg/m^3),
    /// acting on air-relative [v_r; w]: [[M_a, -M_a S(r)], [S(r) M_a, J_a - S(r) M_a S(r)]].
    #[inline]
    pub fn fluid_mass_matrix(&self, density_kg_m3: f64) -> Matrix6<f64> {
        self.fluid_unit6 * density_kg_m3
    }

    /// Total 6x6 mass matrix (rigid plus fluid) that multiplies [dv_B/dt; dw/dt], kg, kg m,
    /// kg m^2. Symmetric positive definite for any density >= 0.
    #[inline]
    pub fn mass_matrix(&self, density_kg_m3: f64) -> Matrix6<f64> {
        self.rigid_solid6 + self.density_unit6 * density_kg_m3
    }

    /// The mass matrix as `a + rho * b`: (solid part, per-density part).
    #[inline]
    pub(crate) fn mass_matrix_affine(&self) -> (&Matrix6<f64>, &Matrix6<f64>) {
        (&self.rigid_solid6, &self.density_unit6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_of_table_4() {
        // Hand calculation (module docs): r_arc = 3.07 / (2 * 0.833220) = 1.84225 m, centroid
        // sag r_arc (1 - sin e / e) = 0.20589 m, so K is 1.63411 m above Q; P is
        // 1.0 + 0.25 = 1.25 m below Q; B = (1.4 * -1.63411 + 200 * 1.25) / 201.4 = 1.22995 m
        // below Q; so r_K = -2.86406 m, r_P = +0.02005 m. Tolerance 0.1 mm.
        let v = Vehicle::new(&VehicleParams::default()).unwrap();
        assert!(
            (v.r_canopy_m().z + 2.86406).abs() < 1e-4,
            "{}",
            v.r_canopy_m()
        );
        assert!((v.r_payload_m().z - 0.02005).abs() < 1e-4);
        assert!(v.r_canopy_m().x == 0.0 && v.r_canopy_m().y == 0.0);
        // Symmetric about the x-z plane, so the mass matrix splits exactly.
        assert!(crate::spd6::is_split(&v.mass_matrix(5.43)));
        // B is the mass centre of the solid parts: first moment vanishes.
        let first = v.r_canopy_m() * 1.4 + v.r_payload_m() * 200.0;
        assert!(first.norm() < 1e-12);
    }

    #[test]
    fn solid_inertia_hand_check() {
        // Roll inertia about B: payload box m (y^2 + z^2) / 12 = 8.333, plus
        // 200 * 0.02005^2 = 0.080, plus canopy 1.4 * 2.86406^2 = 11.484, plus its own arc
        // spread 1.4 * (syy + szz) = 1.4 * (0.683 + 0.033) = 1.00: total 20.9 kg m^2
        // (tolerance 1 kg m^2 covers the rigging rotation of the canopy's own inertia).
        let v = Vehicle::new(&VehicleParams::default()).unwrap();
        let i = v.solid_inertia_kg_m2();
        assert!((i[(0, 0)] - 20.9).abs() < 1.0, "Ixx {}", i[(0, 0)]);
        assert!((i - i.transpose()).abs().max() < 1e-12);
        assert!(i.symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn mass_ratio_near_physics_md_value() {
        // docs/physics.md note 3: 6.7 with m = 201.4 kg, S = b c, at the surface (5.43 kg/m^3).
        let v = Vehicle::new(&VehicleParams::default()).unwrap();
        assert!(
            (v.mass_ratio(5.43) - 6.7).abs() < 0.1,
            "{}",
            v.mass_ratio(5.43)
        );
    }

    #[test]
    fn invalid_params_are_rejected_with_field() {
        let mut p = VehicleParams::default();
        p.canopy.line_length_m = 0.0;
        let e = Vehicle::new(&p).unwrap_err();
        assert!(e.to_string().contains("canopy.line_length_m"), "{e}");
    }
}
