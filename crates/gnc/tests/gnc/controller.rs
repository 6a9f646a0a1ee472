//! The heading controller on its own, against plants: a first-order turn response on the point
//! mass, and the 6-DOF vehicle at 40 km. Closed-loop guided descents are flown by the runner
//! (`crates/sim/tests/gnc_*.rs`).

use gnc::{ControllerConfig, HeadingController};
use nalgebra::Vector3;
use parafoil_dyn::point_mass::{PointMassParams, PointMassState, rk4_step, spherical_gravity_m_s2};
use parafoil_dyn::{Controls, SixDof, SixDofState, VehicleParams, trim};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{EnvSample, Environment, UniformEnv};

/// Steady heading rate per unit delta_a is `V delta_a / TURN_LENGTH_M` (rad/s): the 6-DOF
/// trims of the paper's vehicle (parafoil-dyn, Snowflake coefficients) turn at 0.86 deg/s at
/// delta_a = 0.1 and 7.06 m/s near the ground, 2.44 deg/s at 20.4 m/s at 40 km:
/// 7.06 / 0.0150 = 47 m and 20.4 / 0.0426 = 48 m.
pub const TURN_LENGTH_M: f64 = 47.0;
/// Time constant of the heading-rate response, s (6-DOF step response near the ground: 63% of
/// the steady rate ~6 s after the step, ~1 s of it actuator and roll lag).
pub const TURN_TAU_S: f64 = 5.0;

/// The test plant's turn response: a first-order heading rate toward `V delta_a / 47 m`, flown
/// by the point mass at the bank `tan(phi) = V r / g'` that gives that rate.
#[derive(Debug, Clone, Copy, Default)]
pub struct TurnPlant {
    /// Heading rate, rad/s.
    pub rate_rad_s: f64,
}

impl TurnPlant {
    /// Advances the rate over `dt_s` (exact first-order response) for command `delta_a` at
    /// airspeed `airspeed_m_s` and returns the bank to fly, rad.
    pub fn bank(&mut self, delta_a: f64, airspeed_m_s: f64, g_eff_m_s2: f64, dt_s: f64) -> f64 {
        let target = airspeed_m_s * delta_a / TURN_LENGTH_M;
        self.rate_rad_s += (target - self.rate_rad_s) * (1.0 - (-dt_s / TURN_TAU_S).exp());
        (airspeed_m_s * self.rate_rad_s / g_eff_m_s2).atan()
    }
}

#[test]
fn controller_turns_toward_a_waypoint_on_either_side() {
    // Point-mass plant heading north at 1 km; the waypoint lies 60 deg to the right (or left).
    // The controller's delta_a drives the turn plant (6-DOF-like heading-rate response);
    // the heading must turn the right way at once and settle within 5 deg of the bearing inside
    // 60 s (a 60 deg turn at the ~2.9 deg/s the scheduled authority allows takes ~25 s).
    let params = PointMassParams::default();
    let env = |_t: f64, _p: &Vector3<f64>, _v: &Vector3<f64>| EnvSample {
        density_kg_m3: 5.1,
        gravity_ned_m_s2: Vector3::new(0.0, 0.0, 1.353),
        wind_ned_m_s: Vector3::zeros(),
        wind_rate_ned_m_s2: Vector3::zeros(),
    };
    for side in [1.0_f64, -1.0] {
        let sg = params.steady_glide(5.1, 1.353).unwrap();
        let mut s = PointMassState::from_north_east_altitude(
            0.0,
            0.0,
            1000.0,
            sg.airspeed_m_s,
            sg.flight_path_angle_rad,
            0.0,
        );
        let wp = (
            5000.0 * 60f64.to_radians().cos(),
            side * 5000.0 * 60f64.to_radians().sin(),
        );
        let mut c = HeadingController::new(ControllerConfig::default()).unwrap();
        let mut plant = TurnPlant::default();
        let g_eff = params.effective_gravity_m_s2(5.1, 1.353);
        for k in 0..600 {
            let p = s.position_ned();
            let bearing = (wp.1 - p.y).atan2(wp.0 - p.x);
            let dt = if k == 0 { 0.0 } else { 0.1 };
            let da = c.command_at(bearing, s.heading_rad, s.airspeed_m_s, dt);
            if k == 0 {
                assert_eq!(da.signum(), side, "first command turns toward the waypoint");
            }
            let bank = plant.bank(da, s.airspeed_m_s, g_eff, 0.1);
            s = rk4_step(&params, &s, bank, k as f64 * 0.1, 0.1, env);
        }
        let p = s.position_ned();
        let bearing = (wp.1 - p.y).atan2(wp.0 - p.x);
        assert!(
            (s.heading_rad - bearing).abs() < 5f64.to_radians(),
            "side {side}: {} vs {}",
            s.heading_rad,
            bearing
        );
        assert_eq!(s.heading_rad.signum(), side);
    }
}

#[test]
fn heading_changes_at_40_km_cost_little_altitude() {
    // A 90 deg heading step at 40 km (V ~ 19 m/s), heading measured with 1 deg noise. A turn
    // there costs glide (the 6-DOF's glide ratio is 1.0 at delta_a = 0.1, 0.47 at 0.3), so the
    // airspeed-scheduled authority and the rate damping must turn it without overshoot or a
    // steep bank; the example `heading_step` explores other gains.
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let h = 40_000.0;
    let rho = Environment::nominal().density_kg_m3(h);
    let g = spherical_gravity_m_s2(MEAN_RADIUS_M + h);
    let env = UniformEnv::new(rho, g, Vector3::zeros());
    let t0 = trim(&model, rho, g, &Controls::NEUTRAL).unwrap();
    let mut s = SixDofState::from_euler(
        Vector3::new(0.0, 0.0, -h),
        t0.state.velocity_body_m_s,
        t0.roll_rad,
        t0.pitch_rad,
        0.0,
    );
    let mut c = HeadingController::new(ControllerConfig::default()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (dt, target) = (0.05, 90f64.to_radians());
    let (mut cmd, mut overshoot, mut max_roll) = (0.0, 0.0_f64, 0.0_f64);
    let z0 = s.position_ned_m.z;
    let duration = 120.0;
    for k in 0..(duration / dt) as usize {
        let v = s.velocity_ned_m_s();
        let psi = v.y.atan2(v.x);
        if k % 2 == 0 {
            let n: f64 = StandardNormal.sample(&mut rng);
            let meas = psi + 1f64.to_radians() * n;
            cmd = c.command_at(target, meas, v.norm(), if k == 0 { 0.0 } else { 0.1 });
        }
        s = model.step(&s, &Controls::new(cmd, 0.0), k as f64 * dt, dt, &env);
        max_roll = max_roll.max(s.euler_angles().0.abs());
        overshoot = overshoot.max(psi - target);
    }
    let v = s.velocity_ned_m_s();
    let psi = v.y.atan2(v.x);
    let extra_loss = (s.position_ned_m.z - z0) - duration * t0.sink_rate_m_s;
    eprintln!(
        "90 deg at 40 km: final error {:.1} deg, overshoot {:.1} deg, roll {:.1} deg, extra \
         height loss {extra_loss:.0} m",
        (psi - target).to_degrees(),
        overshoot.to_degrees(),
        max_roll.to_degrees()
    );
    assert!(
        (psi - target).abs() < 3f64.to_radians(),
        "settled within 120 s"
    );
    assert!(overshoot < 15f64.to_radians(), "overshoot {overshoot}");
    assert!(max_roll < 35f64.to_radians(), "roll {max_roll}");
    assert!(extra_loss < 130.0, "extra height loss {extra_loss} m");
}
