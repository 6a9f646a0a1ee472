//! The motion planner on its own: bank limit, end point, reachability.

use gnc::angles::wrap_pi;
use gnc::{
    DensityModel, EnergyPattern, GuidanceConfig, Phase, Plan, PlanStart, Planner, PlanningModel,
    PlanningWind, WindPrior,
};
use parafoil_dyn::point_mass::{PointMassParams, spherical_gravity_m_s2};
use titan_env::constants::MEAN_RADIUS_M;

fn start(n: f64, e: f64, h: f64, heading: f64) -> PlanStart {
    PlanStart {
        time_s: 0.0,
        north_m: n,
        east_m: e,
        altitude_m: h,
        heading_rad: heading,
        phase: Phase::Homing,
        loiter: None,
        weave: None,
    }
}

fn plan_with(cfg: &GuidanceConfig, wind_est: [f64; 2], s: &PlanStart) -> Plan {
    plan_over(cfg, wind_est, s, 0.0)
}

/// [`plan_with`] onto a target whose ground lies at the spherical altitude `ground_m` (m).
fn plan_over(cfg: &GuidanceConfig, wind_est: [f64; 2], s: &PlanStart, ground_m: f64) -> Plan {
    let params = PointMassParams::default();
    let density = DensityModel::default();
    let model = PlanningModel {
        params: &params,
        density: &density,
        wind: PlanningWind::new(
            cfg.wind_prior,
            wind_est,
            s.altitude_m,
            cfg.wind_correlation_length_m,
        ),
        config: cfg,
        ground_altitude_m: ground_m,
    };
    let mut out = Plan::default();
    Planner::new().plan(&model, s, &mut out);
    out
}

/// Largest ratio of the waypoints' ground-course rate to the planner's turn limit: the lower of
/// the bank-limited g' tan(phi_max) / V (steady-glide V at the waypoint's altitude) and the
/// turn-rate limit. In calm air the ground course is the air heading, so this checks the limits
/// from the path geometry alone.
fn worst_turn_ratio(plan: &Plan, cfg: &GuidanceConfig) -> f64 {
    let p = PointMassParams::default();
    let d = DensityModel::default();
    let w = &plan.waypoints;
    let mut worst: f64 = 0.0;
    for i in 1..w.len().saturating_sub(2) {
        let (a, b, c) = (&w[i - 1], &w[i], &w[i + 1]);
        let c1 = (b.east_m - a.east_m).atan2(b.north_m - a.north_m);
        let c2 = (c.east_m - b.east_m).atan2(c.north_m - b.north_m);
        let dt = 0.5 * (c.time_s - a.time_s);
        let rate = wrap_pi(c2 - c1).abs() / dt;
        let h = b.altitude_m;
        let rho = d.density_kg_m3(h);
        let g = spherical_gravity_m_s2(MEAN_RADIUS_M + h);
        let v = p.steady_glide(rho, g).unwrap().airspeed_m_s;
        let max_rate = (p.effective_gravity_m_s2(rho, g) * cfg.max_bank_rad.tan() / v)
            .min(cfg.max_turn_rate_rad_s);
        worst = worst.max(rate / max_rate);
    }
    worst
}

#[test]
fn calm_plans_respect_the_bank_limit_and_end_at_the_target() {
    let cfg = GuidanceConfig {
        wind_prior: WindPrior::Constant,
        ..GuidanceConfig::default()
    };
    for s in [
        start(-3000.0, -4000.0, 5000.0, 2.0),
        start(-30_000.0, -30_000.0, 40_000.0, 0.0),
        start(1500.0, 500.0, 1500.0, 3.0),
    ] {
        let plan = plan_with(&cfg, [0.0, 0.0], &s);
        let ratio = worst_turn_ratio(&plan, &cfg);
        eprintln!(
            "calm from {:?}: miss {:.1} m, {:?}, {} waypoints, max bank {:.3}, turn ratio {:.3}",
            (s.north_m, s.east_m, s.altitude_m),
            plan.miss_m,
            plan.pattern,
            plan.waypoints.len(),
            plan.max_abs_bank_rad,
            ratio
        );
        assert!(plan.complete && plan.reachable);
        assert!(plan.max_abs_bank_rad <= cfg.max_bank_rad + 1e-12);
        // Chords between waypoints average the rate; 5% covers the midpoint rule's rounding.
        assert!(
            ratio <= 1.05,
            "path turns faster than the bank limit allows: {ratio}"
        );
        // The planner's own model flies the plan: it should end within 20 m of the target.
        assert!(
            plan.miss_m < 20.0,
            "plan ends {} m from the target",
            plan.miss_m
        );
        let last = plan.waypoints.last().unwrap();
        assert_eq!(last.altitude_m, 0.0);
        assert!((last.north_m.hypot(last.east_m) - plan.miss_m).abs() < 1e-9);
    }
}

#[test]
fn windy_40_km_plan_loiters_downwind_and_ends_at_the_target() {
    let cfg = GuidanceConfig::default();
    // Estimate = the logistic profile at 40 km (17.7 m/s east).
    let w40 = 46.5 / (1.0 + ((45_200.0 - 40_000.0) / 10_700.0_f64).exp());
    let plan = plan_with(
        &cfg,
        [0.0, w40],
        &start(-30_000.0, -30_000.0, 40_000.0, 0.0),
    );
    let l = plan.loiter.expect("tens of km of excess glide: a loiter");
    eprintln!(
        "windy: miss {:.1} m, {:?}, loiter {:?}, excess {:.0} m, max bank {:.3}",
        plan.miss_m, plan.pattern, l, plan.initial_excess_m, plan.max_abs_bank_rad
    );
    assert_eq!(plan.pattern, EnergyPattern::Loiter);
    // Ground wind blows east: the loiter sits east (downwind) of the target.
    assert!(l.centre_east_m > 900.0 && l.centre_north_m.abs() < 1.0);
    assert!(plan.initial_excess_m > 10_000.0);
    assert!(plan.max_abs_bank_rad <= cfg.max_bank_rad + 1e-12);
    assert!(
        plan.miss_m < 20.0,
        "plan ends {} m from the target",
        plan.miss_m
    );
    // Phases appear in order along the plan.
    let phases: Vec<Phase> = plan.waypoints.iter().map(|w| w.phase).collect();
    assert!(phases.windows(2).all(|p| p[0] <= p[1]));
    assert!(phases.contains(&Phase::EnergyManagement) && phases.contains(&Phase::TerminalApproach));
}

#[test]
fn target_150_km_away_is_unreachable_and_the_plan_flies_toward_it() {
    // Still air: no wind prior either, so the hand calculation below holds.
    let cfg = GuidanceConfig {
        wind_prior: WindPrior::Constant,
        ..GuidanceConfig::default()
    };
    let plan = plan_with(&cfg, [0.0, 0.0], &start(-150_000.0, 0.0, 40_000.0, 1.0));
    eprintln!(
        "far: miss {:.0} m, complete {}, {} waypoints",
        plan.miss_m,
        plan.complete,
        plan.waypoints.len()
    );
    assert!(!plan.reachable);
    assert!(
        plan.complete,
        "the simulated glide still ends on the ground"
    );
    // Hand calculation: still-air glide from 40 km at L/D 1.35 covers ~54 km, so the closest
    // reachable point is ~96 km short; allow 90-100 km.
    assert!(
        plan.miss_m > 90_000.0 && plan.miss_m < 100_000.0,
        "{}",
        plan.miss_m
    );
    assert!(plan.landing_north_m > -100_000.0, "flew toward the target");
    // Bounded: one waypoint per 5 s of a ~6000 s descent, two simulations at most.
    assert!(plan.waypoints.len() < 2000);
}

#[test]
fn excess_after_a_u_turn_matches_the_dynamic_point_mass() {
    // A vehicle 1.5 km east of the target at 1.2 km, flying east (away), in calm air: the
    // excess glide distance must include the turn back. Independent check: parafoil-dyn's
    // dynamic point mass (RK4, 0.1 s, the phugoid included) flies the same turn law (heading
    // rate (bearing - heading) / tau within the turn-rate and bank limits) to the ground; the
    // distance it lands past the target along its final course is the excess it had.
    use gnc::angles::wrap_pi;
    use nalgebra::Vector3;
    use parafoil_dyn::point_mass::{PointMassState, rk4_step};
    use titan_env::EnvSample;

    let cfg = GuidanceConfig {
        wind_prior: WindPrior::Constant,
        ..GuidanceConfig::default()
    };
    let params = PointMassParams::default();
    let density = DensityModel::default();
    let (e0, h0) = (1500.0, 1200.0);
    let model = PlanningModel {
        params: &params,
        density: &density,
        wind: PlanningWind::new(
            cfg.wind_prior,
            [0.0, 0.0],
            h0,
            cfg.wind_correlation_length_m,
        ),
        config: &cfg,
        ground_altitude_m: 0.0,
    };
    let predicted = model.energy_excess_m(0.0, e0, h0, std::f64::consts::FRAC_PI_2);

    let env = |_t: f64, p: &Vector3<f64>, _v: &Vector3<f64>| {
        let h = titan_env::frame::altitude_m(p);
        EnvSample {
            density_kg_m3: density.density_kg_m3(h),
            gravity_ned_m_s2: titan_env::frame::local_down_ned(p)
                * spherical_gravity_m_s2(MEAN_RADIUS_M + h),
            wind_ned_m_s: Vector3::zeros(),
            wind_rate_ned_m_s2: Vector3::zeros(),
        }
    };
    let sg = model.steady(h0);
    let mut s = PointMassState::from_north_east_altitude(
        0.0,
        e0,
        h0,
        sg.airspeed_m_s,
        sg.flight_path_angle_rad,
        std::f64::consts::FRAC_PI_2,
    );
    let dt = 0.1;
    let mut t = 0.0;
    let landing = loop {
        let p = s.position_ned();
        let h = s.altitude_m();
        let b = (-p.y).atan2(-p.x);
        let rho = density.density_kg_m3(h);
        let g_eff = params.effective_gravity_m_s2(rho, spherical_gravity_m_s2(MEAN_RADIUS_M + h));
        let max_rate = model.max_turn_rate_rad_s(h);
        let rate =
            (wrap_pi(b - s.heading_rad) / cfg.heading_time_constant_s).clamp(-max_rate, max_rate);
        let bank = (s.airspeed_m_s * rate / g_eff).atan();
        let next = rk4_step(&params, &s, bank, t, dt, env);
        if next.altitude_m() <= 0.0 {
            let f = h / (h - next.altitude_m());
            break (p + (next.position_ned() - p) * f, s.heading_rad);
        }
        s = next;
        t += dt;
    };
    let (lp, heading) = landing;
    let past = lp.x * heading.cos() + lp.y * heading.sin();
    // Without the turn the vehicle would glide straight at the target.
    let straight = model.glide_distance_m(h0, -std::f64::consts::FRAC_PI_2) - e0;
    // The geometric allowance: R (dpsi - sin dpsi) at the bank-limited radius.
    let s0 = model.steady(h0);
    let g0 = params.effective_gravity_m_s2(
        density.density_kg_m3(h0),
        spherical_gravity_m_s2(MEAN_RADIUS_M + h0),
    );
    let r_bank = s0.horizontal_speed_m_s * s0.airspeed_m_s / (g0 * cfg.max_bank_rad.tan());
    eprintln!(
        "U-turn: predicted excess {predicted:.1} m, dynamic point mass {past:.1} m, straight \
         {straight:.1} m, bank-radius allowance {:.1} m",
        straight - r_bank * std::f64::consts::PI
    );
    // A half turn at 0.045 rad/s takes ~70 s (~330 m of height): the turn costs ~380 m of
    // glide distance here. The quasi-steady prediction is within 20 m of the dynamic model.
    assert!(
        straight - past > 250.0,
        "the turn costs {} m",
        straight - past
    );
    assert!((predicted - past).abs() < 20.0, "{predicted} vs {past}");
}

#[test]
fn modest_excess_far_out_homes_first_and_weaves_only_near_the_target() {
    // 25 km south of the target at 20.7 km in calm air: still-air glide 1.35 x 20.7 = 27.9 km,
    // an excess of ~3 km, below the terminal margin at that distance (150 m + 0.2 x 25 km): no
    // loiter, and no S-turns this far out, where the excess is not known well enough to burn.
    // At the terminal entry (5 km) the ~3 km left are within what S-turns can burn.
    let cfg = GuidanceConfig {
        wind_prior: WindPrior::Constant,
        ..GuidanceConfig::default()
    };
    let plan = plan_with(&cfg, [0.0, 0.0], &start(-25_000.0, 0.0, 20_700.0, 0.0));
    let first_terminal = plan
        .waypoints
        .iter()
        .find(|w| w.phase >= Phase::TerminalApproach)
        .expect("a terminal approach");
    let d_first = first_terminal.north_m.hypot(first_terminal.east_m);
    eprintln!(
        "modest excess: {:?}, excess {:.0} m, terminal from {d_first:.0} m, miss {:.1} m",
        plan.pattern, plan.initial_excess_m, plan.miss_m
    );
    assert_eq!(plan.pattern, EnergyPattern::None);
    assert!(plan.initial_excess_m > 2000.0 && plan.initial_excess_m < 4000.0);
    assert!(plan.loiter.is_none());
    // Waypoints are 8 s apart (~70 m at these speeds): the first terminal one within 5.1 km.
    assert!(
        d_first <= cfg.terminal_entry_distance_m + 100.0,
        "{d_first}"
    );
    assert!(plan.complete && plan.reachable);
    assert!(
        plan.miss_m < 50.0,
        "plan ends {} m from the target",
        plan.miss_m
    );
}

#[test]
fn plans_glide_down_to_the_target_s_ground() {
    // A target on ground 1 km above the sphere: the glide distance is the height above that
    // ground times the glide ratio (calm air: the integrand is the constant L/D, whatever the
    // density), the same as from 1 km lower over flat ground; the plan flares above it and
    // ends on it.
    let cfg = GuidanceConfig {
        wind_prior: WindPrior::Constant,
        ..GuidanceConfig::default()
    };
    let params = PointMassParams::default();
    let density = DensityModel::default();
    let model = |ground_m: f64| PlanningModel {
        params: &params,
        density: &density,
        wind: PlanningWind::new(cfg.wind_prior, [0.0, 0.0], 0.0, 3000.0),
        config: &cfg,
        ground_altitude_m: ground_m,
    };
    let (flat, raised) = (model(0.0), model(1000.0));
    let g_flat = flat.glide_distance_m(4000.0, 0.3);
    let g_raised = raised.glide_distance_m(5000.0, 0.3);
    let ratio = params.cl / params.cd;
    assert!((g_flat / (4000.0 * ratio) - 1.0).abs() < 1e-12, "{g_flat}");
    assert!(
        (g_raised / g_flat - 1.0).abs() < 1e-12,
        "{g_raised} vs {g_flat}"
    );
    assert_eq!(raised.glide_distance_m(1000.0, 0.3), 0.0, "on the ground");
    assert_eq!(raised.glide_distance_m(900.0, 0.3), 0.0, "under it");

    let s = start(-3000.0, -4000.0, 6000.0, 2.0);
    let p = plan_over(&cfg, [0.0, 0.0], &s, 1000.0);
    let last = p.waypoints.last().unwrap();
    assert!(p.complete && p.reachable, "{p:?}");
    assert_eq!(last.altitude_m, 1000.0);
    assert_eq!(last.phase, Phase::Flare);
    assert!(p.miss_m < 100.0, "miss {} m", p.miss_m);
    // The waypoints above the flare height over that ground are not yet in the flare.
    let flare = cfg.flare_altitude_m;
    assert!(
        p.waypoints
            .iter()
            .filter(|w| w.altitude_m > 1000.0 + flare + 5.0)
            .all(|w| w.phase < Phase::Flare)
    );
    // The same start over flat ground plans 1 km more descent: it lands later.
    let low = plan_over(&cfg, [0.0, 0.0], &s, 0.0);
    assert!(low.waypoints.last().unwrap().time_s > last.time_s + 100.0);
}
