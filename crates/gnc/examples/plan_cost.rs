//! Exploration: CPU cost of one plan from 40 km and of the energy-excess evaluation.
use gnc::{
    DensityModel, GuidanceConfig, Phase, Plan, PlanStart, Planner, PlanningModel, PlanningWind,
};
use parafoil_dyn::point_mass::PointMassParams;
use std::time::Instant;

fn main() {
    let step: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let cfg = GuidanceConfig {
        plan_step_s: step,
        ..GuidanceConfig::default()
    };
    let params = PointMassParams {
        cl: 0.5,
        cd: 0.5 / 1.2,
        ..PointMassParams::default()
    };
    let density = DensityModel::default();
    for (n, e, h) in [
        (-30_000.0, -30_000.0, 40_000.0),
        (-10_000.0, -10_000.0, 20_000.0),
        (2000.0, 500.0, 8000.0),
        (-1500.0, 300.0, 1500.0),
    ] {
        let model = PlanningModel {
            params: &params,
            density: &density,
            wind: PlanningWind::new(
                cfg.wind_prior,
                [0.5, 17.0],
                h,
                cfg.wind_correlation_length_m,
            ),
            config: &cfg,
            ground_altitude_m: 0.0,
        };
        let s = PlanStart {
            time_s: 0.0,
            north_m: n,
            east_m: e,
            altitude_m: h,
            heading_rad: 0.7,
            phase: Phase::Homing,
            loiter: None,
            weave: None,
        };
        let mut out = Plan::default();
        let mut p = Planner::new();
        let k = 20;
        let t = Instant::now();
        for _ in 0..k {
            p.plan(&model, &s, &mut out);
        }
        let dt = t.elapsed().as_secs_f64() / k as f64;
        println!(
            "from {h:6.0} m: {:.3} ms per plan, {} waypoints, miss {:.1} m, {:?}, excess {:.0}",
            dt * 1e3,
            out.waypoints.len(),
            out.miss_m,
            out.pattern,
            out.initial_excess_m
        );
        let t = Instant::now();
        let mut acc = 0.0;
        for i in 0..10000 {
            acc += model.energy_excess_m(n, e, h - i as f64 * 0.1, 0.5);
        }
        println!(
            "   energy_excess: {:.0} ns ({acc:.0})",
            t.elapsed().as_secs_f64() / 10000.0 * 1e9
        );
    }
}
