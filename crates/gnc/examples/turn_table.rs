//! Exploration: steady turns of the 6-DOF vehicle versus delta_a.
use parafoil_dyn::point_mass::spherical_gravity_m_s2;
use parafoil_dyn::{Controls, SixDof, VehicleParams, trim};
use titan_env::constants::MEAN_RADIUS_M;

fn main() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    for h in [40_000.0, 20_000.0, 5_000.0, 0.0] {
        let rho = 5.43 * (-h / 19500.0f64).exp();
        let g = spherical_gravity_m_s2(MEAN_RADIUS_M + h);
        for da in [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0] {
            match trim(&model, rho, g, &Controls::new(da, 0.0)) {
                Ok(t) => println!(
                    "h {h:6.0} da {da:4.2}: V {:6.2} roll {:6.1} deg rate {:6.2} deg/s R {:8.1} sink {:6.2} vh {:6.2} L/D {:5.2}",
                    t.airspeed_m_s,
                    t.roll_rad.to_degrees(),
                    t.turn_rate_rad_s.to_degrees(),
                    t.turn_radius_m,
                    t.sink_rate_m_s,
                    t.horizontal_speed_m_s,
                    t.glide_ratio
                ),
                Err(e) => println!("h {h} da {da}: {e}"),
            }
        }
        for ds in [0.5, 1.0] {
            let t = trim(&model, rho, g, &Controls::new(0.0, ds)).unwrap();
            println!(
                "h {h:6.0} ds {ds}: V {:6.2} sink {:6.2} vh {:6.2} L/D {:5.2}",
                t.airspeed_m_s, t.sink_rate_m_s, t.horizontal_speed_m_s, t.glide_ratio
            );
        }
    }
}
