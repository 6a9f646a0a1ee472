//! Apparent mass and the 6x6 mass matrix over Titan's density range.

use parafoil_dyn::{SixDof, Vehicle, VehicleParams};

fn vehicle() -> Vehicle {
    Vehicle::new(&VehicleParams::default()).unwrap()
}

/// Log-spaced densities from 0.005 kg/m^3 (~140 km) to 6 kg/m^3 (above the surface value).
fn densities() -> impl Iterator<Item = f64> {
    (0..=60).map(|i| 0.005 * (6.0_f64 / 0.005).powf(i as f64 / 60.0))
}

#[test]
fn apparent_mass_scales_linearly_with_density() {
    // docs/physics.md section 2: every Lissaman & Brown term is linear in rho.
    let v = vehicle();
    let m1 = v.apparent_mass_kg(1.0);
    let j1 = v.apparent_inertia_kg_m2(1.0);
    for rho in densities() {
        let dm = (v.apparent_mass_kg(rho) - m1 * rho).amax();
        let dj = (v.apparent_inertia_kg_m2(rho) - j1 * rho).amax();
        assert!(dm <= 1e-14 * rho * m1.amax() && dj <= 1e-14 * rho * j1.amax());
        let fluid = v.fluid_mass_matrix(rho);
        assert!((fluid - v.fluid_mass_matrix(1.0) * rho).amax() <= 1e-14 * fluid.amax());
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_over_titan_densities() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let v = model.vehicle();
    for rho in densities() {
        let m = v.mass_matrix(rho);
        let asym = (m - m.transpose()).amax();
        assert!(asym <= 1e-12 * m.amax(), "asymmetry {asym:e} at rho {rho}");
        let eig = m.symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "eigenvalues {eig} at rho {rho}");
        // The factorisation used by the integrator succeeds and solves the system.
        let mass = model.mass_matrix(rho).unwrap();
        let b = nalgebra::Vector6::new(1.0, -2.0, 3.0, 0.5, -0.25, 0.125);
        let x = mass.factor().solve(&b);
        assert!(
            (m * x - b).norm() < 1e-10 * b.norm(),
            "solve residual at rho {rho}"
        );
    }
    // rho = 0 leaves only the solid body (block-diagonal: mass centre at the origin).
    let m0 = v.mass_matrix(0.0);
    assert!((m0[(0, 0)] - 201.4).abs() < 1e-12);
    assert!(m0.fixed_view::<3, 3>(0, 3).amax() == 0.0);
    assert!(model.mass_matrix(-0.1).is_err() && model.mass_matrix(f64::NAN).is_err());
}

#[test]
fn surface_values_match_physics_md() {
    let v = vehicle();
    // docs/physics.md note 3: m / (rho S^1.5) ~ 6.7 at the surface with m = 201.4 kg, S = b c.
    // Hand: 201.4 / (5.43 * 3.1314^1.5) = 6.69. Tolerance 2%.
    let mr = v.mass_ratio(5.43);
    assert!((mr - 6.7).abs() < 0.02 * 6.7, "mass ratio {mr}");
    // Enclosed air, paper section 6: 0.09 c^2 b rho = 0.09 * 1.02^2 * 3.07 * 5.43 = 1.561 kg.
    let air = v.enclosed_air_mass_kg(5.43);
    assert!((air - 1.561).abs() < 1e-3, "enclosed air {air}");
    // The heave apparent mass C = 10.24 kg (eq. 5 by hand) is 5% of the solid mass at the
    // surface: the largest fluid term in translation.
    let c = v.apparent_mass_shape().c_m3 * 5.43;
    assert!((c - 10.24).abs() < 0.05, "C = {c}");
}
