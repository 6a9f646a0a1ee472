//! Exploration: dump the end of a calm plan from 40 km.
use gnc::{
    DensityModel, GuidanceConfig, Phase, Plan, PlanStart, Planner, PlanningModel, PlanningWind,
    WindPrior,
};
use parafoil_dyn::point_mass::PointMassParams;
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let cfg = GuidanceConfig {
        wind_prior: WindPrior::Constant,
        ..GuidanceConfig::default()
    };
    let params = PointMassParams::default();
    let density = DensityModel::default();
    let (n, e, h) = (a[0], a[1], a[2]);
    let model = PlanningModel {
        params: &params,
        density: &density,
        wind: PlanningWind::new(cfg.wind_prior, [0.0, 0.0], h, cfg.wind_correlation_length_m),
        config: &cfg,
    };
    let s = PlanStart {
        time_s: 0.0,
        north_m: n,
        east_m: e,
        altitude_m: h,
        heading_rad: 0.0,
        phase: Phase::Homing,
        loiter: None,
        weave: None,
    };
    let mut out = Plan::default();
    Planner::new().plan(&model, &s, &mut out);
    println!(
        "miss {:.1} pattern {:?} loiter {:?}",
        out.miss_m, out.pattern, out.loiter
    );
    let k = out
        .waypoints
        .iter()
        .position(|w| w.phase >= Phase::TerminalApproach)
        .unwrap_or(0);
    for w in &out.waypoints[k.saturating_sub(3)..] {
        println!(
            "{:7.0} n {:8.1} e {:8.1} h {:7.1} {:?} bank {:.3} d {:.0}",
            w.time_s,
            w.north_m,
            w.east_m,
            w.altitude_m,
            w.phase,
            w.bank_rad,
            w.north_m.hypot(w.east_m)
        );
    }
}
