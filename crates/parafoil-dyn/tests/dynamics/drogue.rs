//! Checks of the drag-area point mass against hand calculations and the Huygens descent.

use nalgebra::Vector3;
use parafoil_dyn::drogue::{
    DrogueParams, DrogueState, HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2,
    HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2, rk4_step,
};
use titan_env::EnvSample;
use titan_env::constants::{GM_M3_S2, MEAN_RADIUS_M};

fn gravity(alt_m: f64) -> f64 {
    GM_M3_S2 / (MEAN_RADIUS_M + alt_m).powi(2)
}

/// Huygens/HASI densities of docs/physics.md section 4, (altitude m, kg/m^3), interpolated
/// log-linearly (the atmosphere is close to exponential between table rows).
const HUYGENS_RHO: [(f64, f64); 11] = [
    (0.0, 5.345),
    (5e3, 4.385),
    (10e3, 3.525),
    (20e3, 2.181),
    (30e3, 1.266),
    (40e3, 0.6927),
    (60e3, 0.1853),
    (80e3, 0.0477),
    (100e3, 0.0227),
    (120e3, 0.01186),
    (140e3, 0.00682),
];

fn huygens_density(alt_m: f64) -> f64 {
    let i = HUYGENS_RHO
        .windows(2)
        .position(|w| alt_m <= w[1].0)
        .unwrap_or(HUYGENS_RHO.len() - 2);
    let ((h0, r0), (h1, r1)) = (HUYGENS_RHO[i], HUYGENS_RHO[i + 1]);
    let f = (alt_m - h0) / (h1 - h0);
    (r0.ln() + f * (r1.ln() - r0.ln())).exp()
}

fn huygens_env(_t: f64, p: &Vector3<f64>, _v: &Vector3<f64>) -> EnvSample {
    let alt = titan_env::frame::altitude_m(p);
    EnvSample {
        density_kg_m3: huygens_density(alt),
        gravity_ned_m_s2: titan_env::frame::local_down_ned(p) * gravity(alt),
        wind_ned_m_s: Vector3::zeros(),
        wind_rate_ned_m_s2: Vector3::zeros(),
    }
}

#[test]
fn terminal_velocity_is_reached_in_uniform_air() {
    let p = DrogueParams::new(200.0, 4.0, 0.0).unwrap();
    let (rho, g) = (2.0, 1.3);
    let wind = Vector3::new(0.0, 3.0, 0.0);
    let env = move |_t: f64, _p: &Vector3<f64>, _v: &Vector3<f64>| EnvSample {
        density_kg_m3: rho,
        gravity_ned_m_s2: Vector3::new(0.0, 0.0, g),
        wind_ned_m_s: wind,
        wind_rate_ned_m_s2: Vector3::zeros(),
    };
    let mut s = DrogueState {
        position_ned_m: Vector3::new(0.0, 0.0, -10_000.0),
        velocity_ned_m_s: Vector3::zeros(),
    };
    for i in 0..4000 {
        s = rk4_step(&p, &s, i as f64 * 0.05, 0.05, env);
    }
    // Hand calculation: sqrt(2 * 200 * 1.3 / (2.0 * 4.0)) = sqrt(65) = 8.062258 m/s, with the
    // horizontal velocity carried along with the wind.
    let expected = 65f64.sqrt();
    assert!(
        (s.velocity_ned_m_s.z - expected).abs() < 1e-6,
        "{}",
        s.velocity_ned_m_s
    );
    assert!((s.velocity_ned_m_s.y - 3.0).abs() < 1e-6);
    assert!(s.velocity_ned_m_s.x.abs() < 1e-9);
    assert!((p.terminal_speed_m_s(rho, g) - expected).abs() < 1e-12);
}

/// Descent rate when the probe passes `alt_target_m`, after a fall from `start_alt_m` started at
/// the local terminal speed.
fn descent_rate_at(params: &DrogueParams, start_alt_m: f64, alt_target_m: f64) -> f64 {
    let v0 = params.terminal_speed_m_s(huygens_density(start_alt_m), gravity(start_alt_m));
    let mut s = DrogueState {
        position_ned_m: Vector3::new(0.0, 0.0, -start_alt_m),
        velocity_ned_m_s: Vector3::new(0.0, 0.0, v0),
    };
    let dt = 0.1;
    let mut t = 0.0;
    for _ in 0..1_000_000 {
        let next = rk4_step(params, &s, t, dt, huygens_env);
        t += dt;
        let a_next = titan_env::frame::altitude_m(&next.position_ned_m);
        if a_next <= alt_target_m {
            return next.velocity_ned_m_s.z;
        }
        s = next;
    }
    panic!("never reached {alt_target_m} m");
}

#[test]
fn huygens_stabilizer_descent_rates_are_reproduced() {
    // m/(CdA) = 41.6 kg/m^2 (stabilizer) in the HASI densities. Hand calculation of the terminal
    // speed sqrt(2 g m/(CdA) / rho): 10 km (rho 3.525, g 1.34377) -> 5.632 m/s; 1 km (rho 5.1375
    // log-interpolated, g 1.35324) -> 4.681 m/s; 40 km (rho 0.6927) -> 12.56 m/s. Huygens measured
    // 5.6, 4.7 and 12.6 m/s (docs/physics.md section 5). Tolerance 3%: the measured rates carry two
    // significant digits, m/(CdA) was only "nearly constant", and the table is interpolated; the
    // quasi-steady lag of the falling probe in thickening air is well under 0.1% at these speeds.
    let p =
        DrogueParams::from_mass_per_drag_area(200.0, HUYGENS_STABILIZER_MASS_PER_DRAG_AREA_KG_M2)
            .unwrap();
    for (alt, measured) in [(40e3, 12.6), (10e3, 5.6), (1e3, 4.7)] {
        let v = descent_rate_at(&p, alt + 3000.0, alt);
        assert!(
            (v / measured - 1.0).abs() < 0.03,
            "{v} m/s at {alt} m vs Huygens {measured}"
        );
    }
}

#[test]
fn huygens_main_canopy_descent_rate_at_140_km() {
    // Main canopy, m/(CdA) = 7.1 kg/m^2, at 140 km (rho 0.00682, g 1.2183): hand calculation
    // 50.36 m/s against the measured 50.6 m/s (docs/physics.md section 5); 3% as above (the fall
    // starts at the local terminal speed 500 m higher, so the lag of ~20 s adds under 1%).
    let p = DrogueParams::from_mass_per_drag_area(200.0, HUYGENS_MAIN_MASS_PER_DRAG_AREA_KG_M2)
        .unwrap();
    let v = descent_rate_at(&p, 140e3 + 500.0, 140e3);
    assert!((v / 50.6 - 1.0).abs() < 0.03, "{v}");
}
