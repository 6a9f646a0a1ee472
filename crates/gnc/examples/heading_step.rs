//! Exploration: 6-DOF heading-step response under the heading controller, 1 deg heading noise.
use gnc::{ControllerConfig, HeadingController};
use nalgebra::Vector3;
use parafoil_dyn::point_mass::spherical_gravity_m_s2;
use parafoil_dyn::{Controls, SixDof, SixDofState, VehicleParams, trim};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use titan_env::UniformEnv;
use titan_env::constants::MEAN_RADIUS_M;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let mut cfg = ControllerConfig::default();
    if let Some(&v) = a.first() {
        cfg.kp = v;
    }
    if let Some(&v) = a.get(1) {
        cfg.kd = v;
    }
    if let Some(&v) = a.get(2) {
        cfg.scheduled_max_delta_a = v;
    }
    if let Some(&v) = a.get(3) {
        cfg.heading_filter_alpha = v;
    }
    if let Some(&v) = a.get(4) {
        cfg.heading_filter_beta = v;
    }
    let step: f64 = a.get(5).copied().unwrap_or(90.0);
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for h in [40_000.0, 30_000.0, 20_000.0, 10_000.0, 2_000.0] {
        let rho = 5.43 * (-h / 19500.0f64).exp();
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
        let mut c = HeadingController::new(cfg).unwrap();
        let dt = 0.05;
        let target = step.to_radians();
        let mut cmd = 0.0;
        let (mut t90, mut overshoot, mut max_roll, mut da_sq, mut n_da, mut settle) =
            (f64::NAN, 0.0f64, 0.0f64, 0.0, 0, f64::NAN);
        let z_start = s.position_ned_m.z;
        let mut last_da = 0.0;
        let mut travel = 0.0;
        for k in 0..(120.0 / dt) as usize {
            let t = k as f64 * dt;
            let v = s.velocity_ned_m_s();
            let psi = v.y.atan2(v.x);
            if k % 2 == 0 {
                let n: f64 = StandardNormal.sample(&mut rng);
                let meas = psi + 1f64.to_radians() * n;
                let va = v.norm()
                    + 0.2 * {
                        let n: f64 = StandardNormal.sample(&mut rng);
                        n
                    };
                cmd = c.command_at(target, meas, va, if k == 0 { 0.0 } else { 0.1 });
                if t > 60.0 {
                    da_sq += cmd * cmd;
                    n_da += 1;
                }
                travel += (cmd - last_da).abs();
                last_da = cmd;
            }
            s = model.step(&s, &Controls::new(cmd, 0.0), t, dt, &env);
            let (roll, _, _) = s.euler_angles();
            max_roll = max_roll.max(roll.abs());
            if t90.is_nan() && psi >= 0.9 * target {
                t90 = t;
            }
            overshoot = overshoot.max(psi - target);
            if (psi - target).abs() > 3f64.to_radians() {
                settle = f64::NAN;
            } else if settle.is_nan() {
                settle = t;
            }
        }
        let lost = s.position_ned_m.z - z_start;
        let straight = 120.0 * t0.sink_rate_m_s;
        println!(
            "h {h:6.0} V {:5.2}: t90 {t90:5.1} s overshoot {:5.1} deg settle(3deg) {settle:5.1} s max roll {:5.1} deg da rms(after 60 s) {:.3} travel {travel:.2} extra height lost {:.1} m",
            t0.airspeed_m_s,
            overshoot.to_degrees(),
            max_roll.to_degrees(),
            (da_sq / n_da as f64).sqrt(),
            lost - straight
        );
    }
}
