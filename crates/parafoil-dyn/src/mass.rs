//! Mass properties built from the components: canopy shell, payload box, enclosed air.
//!
//! No inertia tensor is ever typed in: each component's own inertia comes from its shape and
//! mass, and the parallel-axis theorem moves it to the system mass centre.

use nalgebra::{Matrix3, Vector3};

/// Second moments per unit mass (m^2) of the canopy in the canopy frame about its centroid, and
/// the depth of the centroid below the arc's apex (m).
///
/// The canopy is an arc of half-angle `anhedral_rad` whose length equals the span, so its radius
/// is b / (2 eps); mass is spread uniformly along the arc and along the chord. The arc radius
/// equals the line length when eps = b / (2 R), the paper's Table 1 relation. Thickness is
/// neglected (t^2/12 is below 1e-3 m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanopyShape {
    /// Mean of x^2 about the centroid (chordwise), m^2.
    pub sxx_m2: f64,
    /// Mean of y^2 about the centroid (spanwise along the arc), m^2.
    pub syy_m2: f64,
    /// Mean of z^2 about the centroid (the arc's sag), m^2.
    pub szz_m2: f64,
    /// Distance of the centroid below the apex of the arc, m.
    pub centroid_sag_m: f64,
}

impl CanopyShape {
    /// Shape of a canopy with span `span_m` (m, along the arc), chord `chord_m` (m) and anhedral
    /// half-angle `anhedral_rad` (rad, in [0, pi)).
    pub fn new(span_m: f64, chord_m: f64, anhedral_rad: f64) -> Self {
        let b = span_m;
        let e = anhedral_rad;
        let sxx = chord_m * chord_m / 12.0;
        if e < 1e-3 {
            // Series of the exact forms below: flat plate plus the leading sag terms.
            return Self {
                sxx_m2: sxx,
                syy_m2: b * b / 12.0 * (1.0 - e * e / 5.0),
                szz_m2: b * b * e * e / 180.0,
                centroid_sag_m: b * e / 12.0,
            };
        }
        let rho_arc = b / (2.0 * e);
        let sinc = e.sin() / e;
        let sinc2 = (2.0 * e).sin() / (2.0 * e);
        Self {
            sxx_m2: sxx,
            // Mean of (rho sin th)^2 over th in [-e, e].
            syy_m2: rho_arc * rho_arc * 0.5 * (1.0 - sinc2),
            // Mean of (rho cos th)^2 minus the centroid's (rho sinc)^2.
            szz_m2: (rho_arc * rho_arc * (0.5 * (1.0 + sinc2) - sinc * sinc)).max(0.0),
            centroid_sag_m: rho_arc * (1.0 - sinc),
        }
    }

    /// Inertia tensor per unit mass about the centroid, canopy frame, m^2.
    pub fn unit_inertia(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(
            self.syy_m2 + self.szz_m2,
            self.sxx_m2 + self.szz_m2,
            self.sxx_m2 + self.syy_m2,
        ))
    }
}

/// Inertia tensor of a homogeneous box of mass `mass_kg` (kg) and edges `lx`, `ly`, `lz` (m)
/// along the body axes, about its centre, kg m^2.
pub fn box_inertia(mass_kg: f64, lx: f64, ly: f64, lz: f64) -> Matrix3<f64> {
    let k = mass_kg / 12.0;
    Matrix3::from_diagonal(&Vector3::new(
        k * (ly * ly + lz * lz),
        k * (lx * lx + lz * lz),
        k * (lx * lx + ly * ly),
    ))
}

/// Parallel-axis shift: the inertia of a point mass `mass_kg` (kg) at `r` (m) about the
/// origin, kg m^2: m (|r|^2 I - r r^T).
pub fn point_inertia(mass_kg: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    mass_kg * (Matrix3::identity() * r.norm_squared() - r * r.transpose())
}

/// Rigid (solid) mass properties of the vehicle about the solid mass centre B, body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidMass {
    /// Canopy plus payload mass, kg.
    pub mass_kg: f64,
    /// Inertia tensor about B, body frame, kg m^2.
    pub inertia_kg_m2: Matrix3<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_second_moments_tend_to_flat_plate() {
        // Hand limit: a flat plate of span b has mean y^2 = b^2/12 and no sag.
        let flat = CanopyShape::new(3.0, 1.0, 0.0);
        assert!((flat.syy_m2 - 0.75).abs() < 1e-12 && flat.szz_m2 == 0.0);
        // Just below the series threshold the series agrees with the exact closed forms
        // (evaluated here independently) to far better than 1e-9 m^2.
        let (b, e) = (3.0_f64, 0.999e-3_f64);
        let s = CanopyShape::new(b, 1.0, e);
        let r = b / (2.0 * e);
        let sinc = e.sin() / e;
        let sinc2 = (2.0 * e).sin() / (2.0 * e);
        assert!((s.syy_m2 - r * r * 0.5 * (1.0 - sinc2)).abs() < 1e-9);
        assert!((s.centroid_sag_m - r * (1.0 - sinc)).abs() < 1e-9);
        assert!((s.szz_m2 - r * r * (0.5 * (1.0 + sinc2) - sinc * sinc)).abs() < 2e-9);
    }

    #[test]
    fn semicircle_centroid() {
        // Textbook: the centroid of a semicircular arc (eps = pi/2) of radius r lies 2r/pi from
        // the centre, so its sag below the apex is r (1 - 2/pi). Span b = pi r.
        let r = 2.0;
        let s = CanopyShape::new(std::f64::consts::PI * r, 1.0, std::f64::consts::FRAC_PI_2);
        let expected = r * (1.0 - 2.0 / std::f64::consts::PI);
        assert!((s.centroid_sag_m - expected).abs() < 1e-12);
        // Mean y^2 on a semicircle is r^2/2.
        assert!((s.syy_m2 - r * r / 2.0).abs() < 1e-12);
    }

    #[test]
    fn cube_inertia() {
        // m a^2 / 6 for a cube of edge a.
        let i = box_inertia(200.0, 0.5, 0.5, 0.5);
        assert!((i[(0, 0)] - 200.0 * 0.25 / 6.0).abs() < 1e-12);
        assert!((i[(2, 2)] - i[(1, 1)]).abs() < 1e-12);
    }
}
