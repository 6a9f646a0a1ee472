//! Plain parameter structs of the parafoil-payload vehicle, with the paper's values as defaults.
//!
//! Sources: paper Table 1 (design ratios), Table 2 (extra drag), Table 3 (aerodynamic
//! coefficients, the NPS "Snowflake" set, docs/physics.md note 9) and Table 4 (dimensions).
//! These types carry no serde: the scenario crate maps its own file types onto them, and
//! [`crate::Vehicle::new`] validates them.

use crate::error::DynError;

/// Geometry and mass of the inflated canopy (paper Table 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanopyParams {
    /// Span b, m, measured along the arc (Table 4: 3.07 m).
    pub span_m: f64,
    /// Mean aerodynamic chord c, m (Table 4: 1.02 m).
    pub chord_m: f64,
    /// Absolute profile thickness t, m (Table 4: 0.075 m; docs/physics.md note 5: t* = t/c).
    pub thickness_m: f64,
    /// Arc height a, m, used only by the Lissaman & Brown apparent-mass formulas
    /// (Table 4: 0.164 m; docs/physics.md note 6 explains why it is not R (1 - cos eps)).
    pub arc_height_m: f64,
    /// Suspension-line length R from the canopy to the confluence point, m (Table 4: 1.84 m).
    pub line_length_m: f64,
    /// Rigging angle mu, rad: rotation of the canopy chord about the body y axis relative to
    /// the body x axis, positive nose up (Table 4: -12 deg, i.e. leading edge pitched down).
    pub rigging_rad: f64,
    /// Anhedral half-angle eps of the canopy arc, rad (Table 4: 47.74 deg = b / (2 R)).
    /// Places the canopy centroid on the arc; the aerodynamic model itself is that of Table 3.
    pub anhedral_rad: f64,
    /// Canopy fabric and rib mass, kg (Table 4: 1.4 kg, i.e. sigma = 0.45 kg/m^2 times S).
    pub mass_kg: f64,
}

impl Default for CanopyParams {
    fn default() -> Self {
        Self {
            span_m: 3.07,
            chord_m: 1.02,
            thickness_m: 0.075,
            arc_height_m: 0.164,
            line_length_m: 1.84,
            rigging_rad: (-12.0_f64).to_radians(),
            anhedral_rad: 47.74_f64.to_radians(),
            mass_kg: 1.4,
        }
    }
}

/// Geometry, mass and drag of the payload box hanging under the canopy (paper Table 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadParams {
    /// Box length along body x, m (Table 4: x_s = 0.5 m).
    pub length_m: f64,
    /// Box width along body y, m (Table 4: y_s = 0.5 m).
    pub width_m: f64,
    /// Box height along body z, m (Table 4: z_s = 0.5 m).
    pub height_m: f64,
    /// Payload mass, kg (Table 4: 200 kg).
    pub mass_kg: f64,
    /// Drag coefficient on the box's projected area normal to the flow (Table 3: 0.4).
    pub drag_coefficient: f64,
    /// Harness length from the confluence point of the lines to the top face of the box, m
    /// (Table 4: l_ha = 1 m).
    pub harness_length_m: f64,
}

impl Default for PayloadParams {
    fn default() -> Self {
        Self {
            length_m: 0.5,
            width_m: 0.5,
            height_m: 0.5,
            mass_kg: 200.0,
            drag_coefficient: 0.4,
            harness_length_m: 1.0,
        }
    }
}

/// Canopy aerodynamic coefficients of paper eq. 6 (Table 3) and extra drags (Table 2).
///
/// Angles in the coefficient polynomials are in radians; `delta_a` and `delta_s` are fractions
/// of full trailing-edge deflection (docs/physics.md note 9: 1.0 = 0.16 m pull). All moment
/// coefficients refer to the canopy frame (body frame rotated by the rigging angle).
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(missing_docs)] // each field is the coefficient of the same name in Table 3
pub struct AeroCoefficients {
    /// Zero-lift drag coefficient C_D0 (Table 3: 0.25).
    pub cd0: f64,
    /// Drag coefficient per alpha^2, 1/rad^2 (Table 3 "C_Dalpha" = 0.12, used as C_Dalpha2).
    pub cd_alpha2: f64,
    /// Drag increment at full symmetric deflection (Table 3: 0.1).
    pub cd_delta_s: f64,
    /// Side-force slope per sideslip, 1/rad (Table 3: -0.23).
    pub cy_beta: f64,
    /// Lift coefficient at zero alpha (Table 3: 0.091).
    pub cl0: f64,
    /// Lift slope, 1/rad (Table 3: 0.90).
    pub cl_alpha: f64,
    /// Lift increment at full symmetric deflection (Table 3: 0.15).
    pub cl_delta_s: f64,
    /// Pitching moment at zero alpha (Table 3: 0.35).
    pub cm0: f64,
    /// Pitching-moment slope, 1/rad (Table 3: -0.72).
    pub cm_alpha: f64,
    /// Pitch damping per q c / (2 V) (Table 3: -1.49).
    pub cm_q: f64,
    /// Rolling moment per sideslip, 1/rad (Table 3: -0.036).
    pub cl_beta: f64,
    /// Roll damping per p b / (2 V) (Table 3: -0.84).
    pub cl_p: f64,
    /// Rolling moment per r b / (2 V) (Table 3: -0.082).
    pub cl_r: f64,
    /// Rolling moment at full asymmetric deflection (Table 3: -0.0035).
    pub cl_delta_a: f64,
    /// Yawing moment per sideslip, 1/rad (Table 3: -0.0015).
    pub cn_beta: f64,
    /// Yawing moment per p b / (2 V) (Table 3: -0.082).
    pub cn_p: f64,
    /// Yaw damping per r b / (2 V) (Table 3: -0.27).
    pub cn_r: f64,
    /// Yawing moment at full asymmetric deflection (Table 3: +0.0115; positive = nose right).
    pub cn_delta_a: f64,
    /// Inlet drag, Table 2: 0.5 h/c with the inlet height h = 0.14 c of Table 1, i.e. 0.07.
    pub cd_inlet: f64,
    /// Suspension-line drag referred to the canopy area (Table 2: 0.019).
    pub cd_lines: f64,
    /// Surface-roughness drag (Table 2: 0.004).
    pub cd_roughness: f64,
}

impl Default for AeroCoefficients {
    fn default() -> Self {
        Self {
            cd0: 0.25,
            cd_alpha2: 0.12,
            cd_delta_s: 0.1,
            cy_beta: -0.23,
            cl0: 0.091,
            cl_alpha: 0.90,
            cl_delta_s: 0.15,
            cm0: 0.35,
            cm_alpha: -0.72,
            cm_q: -1.49,
            cl_beta: -0.036,
            cl_p: -0.84,
            cl_r: -0.082,
            cl_delta_a: -0.0035,
            cn_beta: -0.0015,
            cn_p: -0.082,
            cn_r: -0.27,
            cn_delta_a: 0.0115,
            cd_inlet: 0.5 * 0.14,
            cd_lines: 0.019,
            cd_roughness: 0.004,
        }
    }
}

impl AeroCoefficients {
    /// Sum of the drag terms that do not depend on alpha or controls: C_D0 plus Table 2.
    #[inline]
    pub fn cd_base(&self) -> f64 {
        self.cd0 + self.cd_inlet + self.cd_lines + self.cd_roughness
    }
}

/// Trailing-edge actuator limits and dynamics (not in the paper; defaults are assumptions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// Largest trailing-edge deflection of either side, as a fraction of the full deflection
    /// delta_max = 0.16 m (docs/physics.md note 9); in (0, 1], default 1.0.
    pub max_deflection: f64,
    /// Largest deflection rate, fractions of full deflection per second (default 1.0/s: a
    /// 0.16 m/s line-reel speed). `f64::INFINITY` disables the rate limit.
    pub rate_limit_per_s: f64,
    /// Time constant of the first-order lag toward the saturated command, s (default 0.25 s;
    /// 0 means the deflection jumps to the command, subject only to the rate limit).
    pub time_constant_s: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        Self {
            max_deflection: 1.0,
            rate_limit_per_s: 1.0,
            time_constant_s: 0.25,
        }
    }
}

/// All parameters of the parafoil-payload vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParams {
    /// Canopy geometry and mass.
    pub canopy: CanopyParams,
    /// Payload geometry, mass and drag.
    pub payload: PayloadParams,
    /// Canopy aerodynamic coefficients.
    pub aero: AeroCoefficients,
    /// Trailing-edge actuators.
    pub actuator: ActuatorParams,
    /// Keep the steady Munk moment v_r x (M_a v_r) in the equations of motion (docs/physics.md
    /// section 2). Default `false`: Table 3's C_m comes from flight identification and already
    /// contains it (Barrows 2002). Only with `true` is the model energy-conserving in free
    /// motion (the full Kirchhoff form).
    pub munk_moment: bool,
    /// Include the air enclosed in the inflated canopy (0.09 c^2 b rho, paper section 6) as a
    /// neutrally buoyant mass moving with the canopy. Default `true`.
    pub enclosed_air: bool,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            canopy: CanopyParams::default(),
            payload: PayloadParams::default(),
            aero: AeroCoefficients::default(),
            actuator: ActuatorParams::default(),
            munk_moment: false,
            enclosed_air: true,
        }
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), DynError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DynError::InvalidParameter {
            field,
            value,
            reason: "must be positive and finite",
        })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), DynError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(DynError::InvalidParameter {
            field,
            value,
            reason: "must be non-negative and finite",
        })
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), DynError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(DynError::InvalidParameter {
            field,
            value,
            reason: "must be finite",
        })
    }
}

fn check(field: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<(), DynError> {
    if ok {
        Ok(())
    } else {
        Err(DynError::InvalidParameter {
            field,
            value,
            reason,
        })
    }
}

impl VehicleParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), DynError> {
        let c = &self.canopy;
        positive("canopy.span_m", c.span_m)?;
        positive("canopy.chord_m", c.chord_m)?;
        positive("canopy.thickness_m", c.thickness_m)?;
        // Lissaman & Brown's B uses (1 - t*^2): a profile thicker than its chord is no wing.
        check(
            "canopy.thickness_m",
            c.thickness_m,
            c.thickness_m < c.chord_m,
            "must be smaller than canopy.chord_m",
        )?;
        non_negative("canopy.arc_height_m", c.arc_height_m)?;
        check(
            "canopy.arc_height_m",
            c.arc_height_m,
            c.arc_height_m < c.span_m,
            "must be smaller than canopy.span_m",
        )?;
        positive("canopy.line_length_m", c.line_length_m)?;
        finite("canopy.rigging_rad", c.rigging_rad)?;
        check(
            "canopy.rigging_rad",
            c.rigging_rad,
            c.rigging_rad.abs() < std::f64::consts::FRAC_PI_2,
            "must be within (-pi/2, pi/2)",
        )?;
        non_negative("canopy.anhedral_rad", c.anhedral_rad)?;
        check(
            "canopy.anhedral_rad",
            c.anhedral_rad,
            c.anhedral_rad < std::f64::consts::PI,
            "must be below pi",
        )?;
        positive("canopy.mass_kg", c.mass_kg)?;

        let p = &self.payload;
        positive("payload.length_m", p.length_m)?;
        positive("payload.width_m", p.width_m)?;
        positive("payload.height_m", p.height_m)?;
        positive("payload.mass_kg", p.mass_kg)?;
        non_negative("payload.drag_coefficient", p.drag_coefficient)?;
        non_negative("payload.harness_length_m", p.harness_length_m)?;

        let a = &self.aero;
        for (field, value) in [
            ("aero.cd0", a.cd0),
            ("aero.cd_alpha2", a.cd_alpha2),
            ("aero.cd_delta_s", a.cd_delta_s),
            ("aero.cy_beta", a.cy_beta),
            ("aero.cl0", a.cl0),
            ("aero.cl_alpha", a.cl_alpha),
            ("aero.cl_delta_s", a.cl_delta_s),
            ("aero.cm0", a.cm0),
            ("aero.cm_alpha", a.cm_alpha),
            ("aero.cm_q", a.cm_q),
            ("aero.cl_beta", a.cl_beta),
            ("aero.cl_p", a.cl_p),
            ("aero.cl_r", a.cl_r),
            ("aero.cl_delta_a", a.cl_delta_a),
            ("aero.cn_beta", a.cn_beta),
            ("aero.cn_p", a.cn_p),
            ("aero.cn_r", a.cn_r),
            ("aero.cn_delta_a", a.cn_delta_a),
        ] {
            finite(field, value)?;
        }
        non_negative("aero.cd_inlet", a.cd_inlet)?;
        non_negative("aero.cd_lines", a.cd_lines)?;
        non_negative("aero.cd_roughness", a.cd_roughness)?;

        let act = &self.actuator;
        positive("actuator.max_deflection", act.max_deflection)?;
        check(
            "actuator.max_deflection",
            act.max_deflection,
            act.max_deflection <= 1.0,
            "is a fraction of full deflection: at most 1",
        )?;
        check(
            "actuator.rate_limit_per_s",
            act.rate_limit_per_s,
            act.rate_limit_per_s > 0.0, // NaN fails, +inf passes (no limit)
            "must be positive (infinity for none)",
        )?;
        non_negative("actuator.time_constant_s", act.time_constant_s)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_table_4() {
        let p = VehicleParams::default();
        p.validate().unwrap();
        // Switch defaults documented on the fields (docs/physics.md section 2).
        assert!(p.enclosed_air && !p.munk_moment);
        // Table 4: m_p = 1.4 kg is sigma S = 0.45 kg/m^2 * 3.07 m * 1.02 m = 1.409 kg.
        assert!((p.canopy.mass_kg - 0.45 * 3.07 * 1.02).abs() < 0.01);
        // Table 4: eps = 47.74 deg = b / (2 R) = 47.80 deg within the table's rounding (0.1 deg).
        let eps = p.canopy.span_m / (2.0 * p.canopy.line_length_m);
        assert!((eps - p.canopy.anhedral_rad).abs() < 0.1_f64.to_radians());
    }

    #[test]
    fn error_names_the_field() {
        let mut p = VehicleParams::default();
        p.payload.mass_kg = -1.0;
        match p.validate() {
            Err(DynError::InvalidParameter { field, .. }) => assert_eq!(field, "payload.mass_kg"),
            other => panic!("unexpected {other:?}"),
        }
        let mut p = VehicleParams::default();
        p.canopy.thickness_m = 2.0;
        match p.validate() {
            Err(DynError::InvalidParameter { field, .. }) => {
                assert_eq!(field, "canopy.thickness_m")
            }
            other => panic!("unexpected {other:?}"),
        }
        let mut p = VehicleParams::default();
        p.aero.cm_q = f64::NAN;
        assert!(matches!(
            p.validate(),
            Err(DynError::InvalidParameter {
                field: "aero.cm_q",
                ..
            })
        ));
        let mut p = VehicleParams::default();
        p.actuator.rate_limit_per_s = f64::NAN;
        assert!(p.validate().is_err());
        p.actuator.rate_limit_per_s = f64::INFINITY;
        assert!(p.validate().is_ok());
    }
}
