//! Exploration: 6-DOF heading-rate response to a delta_a step.
use nalgebra::Vector3;
use parafoil_dyn::point_mass::spherical_gravity_m_s2;
use parafoil_dyn::{Controls, SixDof, SixDofState, VehicleParams, trim};
use titan_env::UniformEnv;
use titan_env::constants::MEAN_RADIUS_M;

fn main() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let da: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.1);
    for h in [40_000.0, 20_000.0, 5_000.0, 0.0] {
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
        let dt = 0.05;
        let mut line = format!("h {h:6.0}:");
        let mut prev_yaw = 0.0;
        let mut z0 = s.position_ned_m.z;
        for k in 0..(40.0 / dt) as usize {
            let t = k as f64 * dt;
            s = model.step(&s, &Controls::new(da, 0.0), t, dt, &env);
            let (roll, _, yaw) = s.euler_angles();
            if (k + 1) % 40 == 0 {
                let v = s.velocity_ned_m_s();
                let course = v.y.atan2(v.x);
                let rate = (course - prev_yaw) / 2.0;
                prev_yaw = course;
                let sink = (s.position_ned_m.z - z0) / 2.0;
                z0 = s.position_ned_m.z;
                line += &format!(
                    " [{:.0}s r{:.2} roll{:.0} sink{:.2}]",
                    t + dt,
                    rate.to_degrees(),
                    roll.to_degrees(),
                    sink
                );
                let _ = yaw;
            }
        }
        println!("{line}");
    }
}
