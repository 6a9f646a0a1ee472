//! The `vehicle:` section of a scenario file: the parafoil-payload system, by default the
//! paper's Tables 1-4 ([`super::file`] holds the other sections).

use serde::{Deserialize, Serialize};

use super::units::{Finite, Fraction, NonNegative, Positive, fin, frac, nonneg, pos};

/// `vehicle:` section: the paper's Tables 1-4 by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleFile {
    /// Which dynamics fly the vehicle: `rigid_6dof` (default), `point_mass`, `multibody_9dof`
    /// or `multibody_8dof`.
    pub model: VehicleModel,
    /// The canopy-payload joint of the multibody models (docs/physics.md section 27); absent,
    /// the defaults of [`JointFile::default`]. Refused with the other models, which have no
    /// joint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<JointFile>,
    /// Canopy geometry and mass.
    pub canopy: CanopyFile,
    /// Payload box.
    pub payload: PayloadFile,
    /// Aerodynamic coefficients (paper eq. 6, Tables 2-3).
    pub aero: AeroFile,
    /// Control-line actuators.
    pub actuator: ActuatorFile,
    /// Include the steady Munk moment of the apparent mass (docs/physics.md section 2; default off).
    pub munk_moment: bool,
    /// Include the air enclosed in the inflated canopy in the mass and inertia (default on).
    pub enclosed_air: bool,
}

impl Default for VehicleFile {
    fn default() -> Self {
        Self {
            model: VehicleModel::Rigid6Dof,
            joint: None,
            canopy: CanopyFile::default(),
            payload: PayloadFile::default(),
            aero: AeroFile::default(),
            actuator: ActuatorFile::default(),
            munk_moment: false,
            enclosed_air: true,
        }
    }
}

/// `vehicle.model:` which dynamics fly the vehicle (docs/physics.md section 25).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum VehicleModel {
    /// The rigid 6-DOF parafoil-payload body with apparent mass (paper eq. 7).
    #[serde(rename = "rigid_6dof")]
    Rigid6Dof,
    /// The 3-DOF point mass (paper eq. 13) with the 6-DOF's controls, derived from the same
    /// vehicle ([`parafoil_dyn::glider`]): a screening model, many times cheaper.
    #[serde(rename = "point_mass")]
    PointMass,
    /// Canopy and payload as two rigid bodies joined at the confluence point, both attitudes
    /// free ([`parafoil_dyn::Multibody`], docs/physics.md section 27).
    #[serde(rename = "multibody_9dof")]
    Multibody9Dof,
    /// The two bodies with relative yaw only (pitch and roll shared).
    #[serde(rename = "multibody_8dof")]
    Multibody8Dof,
}

/// `vehicle.canopy:` (paper Table 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CanopyFile {
    /// Span b, m (3.07).
    pub span_m: Positive,
    /// Chord c, m (1.02).
    pub chord_m: Positive,
    /// Absolute thickness t, m (0.075; docs/physics.md correction 5).
    pub thickness_m: Positive,
    /// Arc height a used by the apparent-mass formulas, m (0.164; docs/physics.md correction 6).
    pub arc_height_m: Positive,
    /// Line length R from canopy to confluence point, m (1.84).
    pub line_length_m: Positive,
    /// Rigging angle mu, degrees (-12).
    pub rigging_deg: Finite,
    /// Anhedral angle epsilon used by the aerodynamics, degrees (47.74).
    pub anhedral_deg: Finite,
    /// Canopy fabric mass, kg (1.4).
    pub mass_kg: Positive,
}

impl Default for CanopyFile {
    fn default() -> Self {
        Self {
            span_m: pos(3.07),
            chord_m: pos(1.02),
            thickness_m: pos(0.075),
            arc_height_m: pos(0.164),
            line_length_m: pos(1.84),
            rigging_deg: fin(-12.0),
            anhedral_deg: fin(47.74),
            mass_kg: pos(1.4),
        }
    }
}

/// `vehicle.payload:` (paper Table 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadFile {
    /// Box length along body x, m (0.5).
    pub length_m: Positive,
    /// Box width along body y, m (0.5).
    pub width_m: Positive,
    /// Box height along body z, m (0.5).
    pub height_m: Positive,
    /// Payload mass, kg (200).
    pub mass_kg: Positive,
    /// Payload drag coefficient on its frontal area, dimensionless (0.4, Table 3).
    pub drag_coefficient: NonNegative,
    /// Harness length from the lines' confluence point to the top of the box, m (1.0, Table 4).
    pub harness_length_m: NonNegative,
}

impl Default for PayloadFile {
    fn default() -> Self {
        Self {
            length_m: pos(0.5),
            width_m: pos(0.5),
            height_m: pos(0.5),
            mass_kg: pos(200.0),
            drag_coefficient: nonneg(0.4),
            harness_length_m: nonneg(1.0),
        }
    }
}

/// `vehicle.aero:`: the coefficients of paper eq. 6 (Table 3, the NPS "Snowflake" set, and the
/// additional drag of Table 2). Derivatives are per radian; control derivatives are per unit
/// deflection fraction (docs/physics.md correction 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct AeroFile {
    pub c_drag_0: Finite,
    pub c_drag_alpha2: Finite,
    pub c_drag_delta_s: Finite,
    /// Inlet drag added to `c_drag_0` (default 0). Table 2 gives 0.07 (0.5 h/c with h = 0.14 c)
    /// as a build-up term for a panel-method or lifting-line polar; Table 3's flight-identified
    /// C_D0 already contains it (docs/physics.md correction 10).
    pub c_drag_inlet: Finite,
    /// Suspension-line drag added to `c_drag_0` (default 0; Table 2's build-up value 0.019).
    pub c_drag_lines: Finite,
    /// Surface-roughness drag added to `c_drag_0` (default 0; Table 2's build-up value 0.004).
    pub c_drag_roughness: Finite,
    pub c_side_beta: Finite,
    pub c_lift_0: Finite,
    pub c_lift_alpha: Finite,
    pub c_lift_delta_s: Finite,
    pub c_pitch_0: Finite,
    pub c_pitch_alpha: Finite,
    pub c_pitch_q: Finite,
    pub c_roll_beta: Finite,
    pub c_roll_p: Finite,
    pub c_roll_r: Finite,
    pub c_roll_delta_a: Finite,
    pub c_yaw_beta: Finite,
    pub c_yaw_p: Finite,
    pub c_yaw_r: Finite,
    pub c_yaw_delta_a: Finite,
}

impl Default for AeroFile {
    fn default() -> Self {
        Self {
            c_drag_0: fin(0.25),
            c_drag_alpha2: fin(0.12),
            c_drag_delta_s: fin(0.1),
            c_drag_inlet: fin(0.0),
            c_drag_lines: fin(0.0),
            c_drag_roughness: fin(0.0),
            c_side_beta: fin(-0.23),
            c_lift_0: fin(0.091),
            c_lift_alpha: fin(0.90),
            c_lift_delta_s: fin(0.15),
            c_pitch_0: fin(0.35),
            c_pitch_alpha: fin(-0.72),
            c_pitch_q: fin(-1.49),
            c_roll_beta: fin(-0.036),
            c_roll_p: fin(-0.84),
            c_roll_r: fin(-0.082),
            c_roll_delta_a: fin(-0.0035),
            c_yaw_beta: fin(-0.0015),
            c_yaw_p: fin(-0.082),
            c_yaw_r: fin(-0.27),
            c_yaw_delta_a: fin(0.0115),
        }
    }
}

/// `vehicle.actuator:`: trailing-edge deflection actuators (both `delta_a` and `delta_s`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorFile {
    /// Saturation, as a fraction of full trailing-edge deflection (1 = 0.16 m pull).
    pub max_deflection: Fraction,
    /// Rate limit, deflection fraction per second.
    pub rate_limit_per_s: Positive,
    /// First-order lag time constant, s (0: the deflection follows the rate-limited command).
    pub time_constant_s: NonNegative,
}

impl Default for ActuatorFile {
    fn default() -> Self {
        Self {
            max_deflection: frac(1.0),
            rate_limit_per_s: pos(1.0),
            time_constant_s: nonneg(0.25),
        }
    }
}

/// `vehicle.joint:` the torsional spring and damper of the multibody models' joint at the
/// confluence point (docs/physics.md section 27), about the payload's axes (FRD). Defaults are
/// [`parafoil_dyn::JointParams::new`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointFile {
    /// Stiffness about the payload's z axis (the lines' yaw axis), N m/rad (17).
    pub yaw_stiffness_n_m_rad: NonNegative,
    /// Damping about the payload's z axis, N m s/rad (1).
    pub yaw_damping_n_m_s_rad: NonNegative,
    /// Bending stiffness about the payload's x and y axes, N m/rad (0: a ball joint);
    /// `multibody_9dof` only (the 8-DOF model shares pitch and roll).
    pub bend_stiffness_n_m_rad: NonNegative,
    /// Bending damping about the payload's x and y axes, N m s/rad (0); `multibody_9dof` only.
    pub bend_damping_n_m_s_rad: NonNegative,
}

impl Default for JointFile {
    fn default() -> Self {
        let j = parafoil_dyn::JointParams::new(parafoil_dyn::JointKind::NineDof);
        Self {
            yaw_stiffness_n_m_rad: nonneg(j.yaw_stiffness_n_m_rad),
            yaw_damping_n_m_s_rad: nonneg(j.yaw_damping_n_m_s_rad),
            bend_stiffness_n_m_rad: nonneg(j.bend_stiffness_n_m_rad),
            bend_damping_n_m_s_rad: nonneg(j.bend_damping_n_m_s_rad),
        }
    }
}
