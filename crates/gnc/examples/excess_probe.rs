//! Exploration: the energy excess and its turn simulation at one state.
use gnc::{DensityModel, GuidanceConfig, PlanningModel, PlanningWind, QuasiSteadyState};
use parafoil_dyn::point_mass::PointMassParams;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let (n, e, h, course, wn, we) = (a[0], a[1], a[2], a[3].to_radians(), a[4], a[5]);
    let cfg = GuidanceConfig::default();
    let params = PointMassParams {
        cl: 0.5,
        cd: 0.5 / 1.2,
        ..PointMassParams::default()
    };
    let density = DensityModel::default();
    let model = PlanningModel {
        params: &params,
        density: &density,
        wind: PlanningWind::new(cfg.wind_prior, [wn, we], h, cfg.wind_correlation_length_m),
        config: &cfg,
    };
    println!("E = {:.1}", model.energy_excess_m(n, e, h, course));
    let b = (-e).atan2(-n);
    println!(
        "G = {:.1}, d = {:.1}",
        model.glide_distance_m(h, b),
        n.hypot(e)
    );
    let mut s = QuasiSteadyState {
        north_m: n,
        east_m: e,
        altitude_m: h,
        heading_rad: course,
    };
    for k in 0..40 {
        let b = (-s.east_m).atan2(-s.north_m);
        let (nx, tb) = s.step(&model, b, 2.0);
        s = nx;
        if k % 4 == 0 {
            println!(
                "t {:3} n {:7.1} e {:7.1} h {:6.1} hdg {:6.1} tan_bank {:.3} d {:.1}",
                2 * (k + 1),
                s.north_m,
                s.east_m,
                s.altitude_m,
                s.heading_rad.to_degrees(),
                tb,
                s.north_m.hypot(s.east_m)
            );
        }
    }
}
