//! Apparent (added) mass and inertia of the inflated canopy, Lissaman & Brown (1993).
//!
//! Paper eq. 5 with the corrections of docs/physics.md section 2: a* = a/b, t* = t/c, AR = b/c,
//! a = arc height (0.164 m, note 6), t = absolute thickness (note 5). Every term is linear in the
//! air density, so the formulas are evaluated once per vehicle with rho = 1 ("shape factors",
//! units m^3 for the masses and m^5 for the inertias) and scaled by the local density.

use nalgebra::{Matrix3, Vector3};

use crate::params::CanopyParams;

/// Apparent-mass shape factors of the canopy in its own frame (x along the chord, y along the
/// span, z normal to the canopy), per unit air density.
///
/// Multiply by the density (kg/m^3) to get kg for `a_m3`, `b_m3`, `c_m3` and kg m^2 for the
/// inertias. Reference point: the apparent-mass centre (the canopy centroid in this model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApparentMassShape {
    /// Surge (chordwise) apparent mass A / rho, m^3.
    pub a_m3: f64,
    /// Side (spanwise) apparent mass B / rho, m^3.
    pub b_m3: f64,
    /// Heave (normal) apparent mass C / rho, m^3.
    pub c_m3: f64,
    /// Roll apparent inertia I_A / rho, m^5.
    pub ia_m5: f64,
    /// Pitch apparent inertia I_B / rho, m^5.
    pub ib_m5: f64,
    /// Yaw apparent inertia I_C / rho, m^5.
    pub ic_m5: f64,
}

impl ApparentMassShape {
    /// Lissaman & Brown's formulas (paper eq. 5) for a canopy of span b, chord c, thickness t and
    /// arc height a, all in metres. Parameters are assumed validated (`t < c`, all positive).
    pub fn lissaman_brown(canopy: &CanopyParams) -> Self {
        let b = canopy.span_m;
        let c = canopy.chord_m;
        let t = canopy.thickness_m;
        let a_star = canopy.arc_height_m / b;
        let t_star = t / c;
        let ar = b / c;
        let ar_factor = ar / (1.0 + ar);
        let a2 = a_star * a_star;
        let t2 = t_star * t_star;
        Self {
            a_m3: 0.666 * (1.0 + 8.0 / 3.0 * a2) * t * t * b,
            b_m3: 0.267 * (1.0 + 2.0 * a2 / t2 * ar * (1.0 - t2)) * t * t * c,
            c_m3: 0.785 * (1.0 + 2.0 * a2 * (1.0 - t2)).sqrt() * ar_factor * c * c * b,
            ia_m5: 0.055 * ar_factor * c * c * b * b * b,
            ib_m5: 0.0308
                * ar_factor
                * (1.0 + std::f64::consts::PI / 6.0 * (1.0 + ar) * ar * a2 * t2)
                * c.powi(4)
                * b,
            ic_m5: 0.0555 * (1.0 + 8.0 * a2) * t * t * b * b * b,
        }
    }

    /// Apparent-mass tensor per unit density, m^3, in the body frame: T diag(A, B, C) T^T with
    /// T the canopy-to-body rotation (rigging).
    pub fn mass_tensor_body(&self, canopy_to_body: &Matrix3<f64>) -> Matrix3<f64> {
        rotate_diag(
            canopy_to_body,
            &Vector3::new(self.a_m3, self.b_m3, self.c_m3),
        )
    }

    /// Apparent-inertia tensor per unit density, m^5, in the body frame about the apparent-mass
    /// centre: T diag(I_A, I_B, I_C) T^T.
    pub fn inertia_tensor_body(&self, canopy_to_body: &Matrix3<f64>) -> Matrix3<f64> {
        rotate_diag(
            canopy_to_body,
            &Vector3::new(self.ia_m5, self.ib_m5, self.ic_m5),
        )
    }
}

/// T diag(d) T^T.
fn rotate_diag(t: &Matrix3<f64>, d: &Vector3<f64>) -> Matrix3<f64> {
    t * Matrix3::from_diagonal(d) * t.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_values_match_hand_calculation() {
        // Hand evaluation of eq. 5 with Table 4 (b = 3.07, c = 1.02, t = 0.075, a = 0.164) at
        // rho = 5.43 kg/m^3: A = 0.0627 kg, B = 0.0346 kg, C = 10.24 kg, I_A = 6.77 kg m^2,
        // I_B = 0.420 kg m^2, I_C = 0.0506 kg m^2. Tolerance 1% (hand rounding).
        let s = ApparentMassShape::lissaman_brown(&CanopyParams::default());
        let rho = 5.43;
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(rel(rho * s.a_m3, 0.0627) < 0.01, "A {}", rho * s.a_m3);
        assert!(rel(rho * s.b_m3, 0.0346) < 0.01, "B {}", rho * s.b_m3);
        assert!(rel(rho * s.c_m3, 10.24) < 0.01, "C {}", rho * s.c_m3);
        assert!(rel(rho * s.ia_m5, 6.77) < 0.01, "IA {}", rho * s.ia_m5);
        assert!(rel(rho * s.ib_m5, 0.420) < 0.01, "IB {}", rho * s.ib_m5);
        assert!(rel(rho * s.ic_m5, 0.0506) < 0.01, "IC {}", rho * s.ic_m5);
    }

    #[test]
    fn munk_moment_magnitude_matches_physics_md() {
        // docs/physics.md section 2: the steady Munk moment (C - A) V^2 sin(alpha) cos(alpha),
        // normalised by q S c, is dCm ~ 0.38 at alpha = 20 deg. Independent of rho and V.
        let p = CanopyParams::default();
        let s = ApparentMassShape::lissaman_brown(&p);
        let alpha = 20.0_f64.to_radians();
        let dcm = (s.c_m3 - s.a_m3) * alpha.sin() * alpha.cos()
            / (0.5 * p.span_m * p.chord_m * p.chord_m);
        assert!((dcm - 0.38).abs() < 0.02, "dCm = {dcm}");
    }

    #[test]
    fn rotation_preserves_trace_and_symmetry() {
        // Invariants of a similarity transform by a rotation.
        let s = ApparentMassShape::lissaman_brown(&CanopyParams::default());
        let mu: f64 = -0.3;
        let t = Matrix3::new(
            mu.cos(),
            0.0,
            mu.sin(),
            0.0,
            1.0,
            0.0,
            -mu.sin(),
            0.0,
            mu.cos(),
        );
        let m = s.mass_tensor_body(&t);
        assert!((m.trace() - (s.a_m3 + s.b_m3 + s.c_m3)).abs() < 1e-12);
        assert!((m - m.transpose()).abs().max() < 1e-15);
        // Rigging about y couples surge and heave only.
        assert!(m[(0, 2)].abs() > 0.0 && m[(0, 1)] == 0.0 && m[(1, 2)] == 0.0);
    }
}
