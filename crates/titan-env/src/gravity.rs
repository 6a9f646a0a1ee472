//! Titan gravity: inverse-square point mass (docs/physics.md section 3) or a constant for tests.

use nalgebra::Vector3;

use crate::constants::{GM_M3_S2, MEAN_RADIUS_M};
use crate::error::{EnvError, check_positive};
use crate::frame;

/// Magnitude of gravitational acceleration as a function of altitude.
pub trait Gravity {
    /// Gravitational acceleration magnitude, m/s^2, toward Titan's centre, at altitude
    /// `alt_m` (m above the reference sphere).
    fn gravity_m_s2(&self, alt_m: f64) -> f64;

    /// Gravitational acceleration magnitude, m/s^2, and its altitude derivative, 1/s^2, at
    /// altitude `alt_m` (m): what a first-order expansion of the environment about a point
    /// needs ([`crate::LocalEnv`]).
    fn gravity_and_gradient(&self, alt_m: f64) -> (f64, f64);

    /// Gravitational acceleration vector, m/s^2, in the target NED frame, at the point
    /// `position_ned_m` (m, NED): magnitude at the point's spherical altitude, direction the
    /// local down toward Titan's centre.
    #[inline]
    fn gravity_ned_m_s2(&self, position_ned_m: &Vector3<f64>) -> Vector3<f64> {
        frame::local_down_ned(position_ned_m) * self.gravity_m_s2(frame::altitude_m(position_ned_m))
    }
}

/// Point-mass gravity `g = GM / (R + alt)^2`.
///
/// Default: JPL SSD GM and mean radius from [`crate::constants`], giving 1.3543 m/s^2 at the
/// surface, 1.3132 at 40 km and 1.2093 at 150 km (docs/physics.md section 3). Titan's J2 (~3e-5)
/// changes g by well under 0.1% and is ignored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseSquare {
    /// Gravitational parameter GM, m^3/s^2.
    pub gm_m3_s2: f64,
    /// Radius of the reference sphere that altitudes are measured from, m.
    pub radius_m: f64,
}

impl InverseSquare {
    /// Inverse-square gravity with parameter `gm_m3_s2` (m^3/s^2) and reference radius
    /// `radius_m` (m); both finite and positive.
    pub fn new(gm_m3_s2: f64, radius_m: f64) -> Result<Self, EnvError> {
        check_positive("gm_m3_s2", gm_m3_s2)?;
        check_positive("radius_m", radius_m)?;
        Ok(Self { gm_m3_s2, radius_m })
    }
}

impl Default for InverseSquare {
    /// Titan from [`crate::constants`]: GM = 8978.137 km^3/s^2, R = 2574.76 km.
    fn default() -> Self {
        Self {
            gm_m3_s2: GM_M3_S2,
            radius_m: MEAN_RADIUS_M,
        }
    }
}

impl Gravity for InverseSquare {
    #[inline]
    fn gravity_m_s2(&self, alt_m: f64) -> f64 {
        let r = self.radius_m + alt_m;
        self.gm_m3_s2 / (r * r)
    }
    #[inline]
    fn gravity_and_gradient(&self, alt_m: f64) -> (f64, f64) {
        let g = self.gravity_m_s2(alt_m);
        (g, -2.0 * g / (self.radius_m + alt_m))
    }
}

/// The gravity model chosen for a run, dispatched statically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GravityModel {
    /// Point-mass inverse-square gravity.
    InverseSquare(InverseSquare),
    /// The same magnitude at every altitude, m/s^2 (for tests and trim).
    Constant {
        /// Gravitational acceleration magnitude, m/s^2.
        g_m_s2: f64,
    },
}

impl GravityModel {
    /// Constant gravity of magnitude `g_m_s2` (m/s^2, finite and positive).
    pub fn constant(g_m_s2: f64) -> Result<Self, EnvError> {
        check_positive("g_m_s2", g_m_s2)?;
        Ok(Self::Constant { g_m_s2 })
    }

    /// Checks the parameters of whichever variant this is (they are public fields).
    pub fn validate(&self) -> Result<(), EnvError> {
        match *self {
            Self::InverseSquare(m) => InverseSquare::new(m.gm_m3_s2, m.radius_m).map(|_| ()),
            Self::Constant { g_m_s2 } => check_positive("g_m_s2", g_m_s2),
        }
    }
}

impl Default for GravityModel {
    /// Inverse-square gravity with Titan's constants.
    fn default() -> Self {
        Self::InverseSquare(InverseSquare::default())
    }
}

impl Gravity for GravityModel {
    #[inline]
    fn gravity_m_s2(&self, alt_m: f64) -> f64 {
        match self {
            Self::InverseSquare(m) => m.gravity_m_s2(alt_m),
            Self::Constant { g_m_s2 } => *g_m_s2,
        }
    }
    #[inline]
    fn gravity_and_gradient(&self, alt_m: f64) -> (f64, f64) {
        match self {
            Self::InverseSquare(m) => m.gravity_and_gradient(alt_m),
            Self::Constant { g_m_s2 } => (*g_m_s2, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_is_minus_two_g_over_r() {
        // d/dh GM / (R + h)^2 = -2 g / (R + h): -2 x 1.3543 / 2 574 760 m = -1.052e-6 /s^2 at
        // the surface; the central difference over +-10 m agrees to ~1e-14.
        let g = GravityModel::default();
        let (g0, dg) = g.gravity_and_gradient(0.0);
        assert_eq!(g0, g.gravity_m_s2(0.0));
        assert!((dg + 1.052e-6).abs() < 1e-9, "{dg}");
        let fd = (g.gravity_m_s2(30_010.0) - g.gravity_m_s2(29_990.0)) / 20.0;
        assert!((g.gravity_and_gradient(30_000.0).1 - fd).abs() < 1e-13);
        assert_eq!(
            GravityModel::constant(1.3)
                .unwrap()
                .gravity_and_gradient(5.0),
            (1.3, 0.0)
        );
    }

    #[test]
    fn titan_gravity_matches_physics_md() {
        // docs/physics.md section 3: 1.3543 (surface), 1.3132 (40 km), 1.2093 (150 km) m/s^2.
        let g = GravityModel::default();
        for (alt, expected) in [(0.0, 1.3543), (40_000.0, 1.3132), (150_000.0, 1.2093)] {
            let got = g.gravity_m_s2(alt);
            assert!((got - expected).abs() < 5e-4, "g({alt}) = {got}");
        }
    }

    #[test]
    fn ned_vector_points_to_centre() {
        let g = GravityModel::default();
        // On the vertical through the target the vector is straight down.
        let v = g.gravity_ned_m_s2(&Vector3::new(0.0, 0.0, -40_000.0));
        assert!(v.x.abs() < 1e-12 && v.y.abs() < 1e-12);
        assert!((v.z - g.gravity_m_s2(40_000.0)).abs() < 1e-12);
        // 100 km north of the target the vector tilts south by atan(100 / 2574.76) = 2.224 deg.
        let v = g.gravity_ned_m_s2(&Vector3::new(100_000.0, 0.0, 0.0));
        let tilt = (-v.x / v.z).atan().to_degrees();
        assert!((tilt - 2.2242).abs() < 1e-3, "tilt {tilt}");
        let alt = (MEAN_RADIUS_M.hypot(100_000.0)) - MEAN_RADIUS_M;
        assert!((v.norm() - g.gravity_m_s2(alt)).abs() < 1e-12);
    }

    #[test]
    fn constant_and_validation() {
        let g = GravityModel::constant(1.35).unwrap();
        assert_eq!(g.gravity_m_s2(123_456.0), 1.35);
        assert!(GravityModel::constant(-1.0).is_err());
        let e = InverseSquare::new(GM_M3_S2, f64::NAN).unwrap_err();
        assert!(e.to_string().contains("radius_m"), "{e}");
        let bad = GravityModel::InverseSquare(InverseSquare {
            gm_m3_s2: 0.0,
            radius_m: 1.0,
        });
        assert!(bad.validate().unwrap_err().to_string().contains("gm_m3_s2"));
        assert!(GravityModel::default().validate().is_ok());
    }
}
