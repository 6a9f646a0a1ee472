//! The perturbed 6-DOF descents of the tests (`tests/common/perturbed.rs`: the runner's loop in
//! miniature) over seeds, with the GNC's CPU time. Environment variables: `CFG=key=value,...`
//! overrides guidance settings (see the match below), `TRACE=prefix` writes a CSV per seed,
//! `REPLANS=1` lists the replans, `REPLAY=n` replays the recorded truth n times through a fresh
//! GNC and reports the best CPU time (the GNC alone, open loop).
//! `cargo run --release -p gnc --example perturbed_descents -- [N] [first_seed] [large-scale 0/1] [turbulence 0/1]`
#[path = "../tests/common/perturbed.rs"]
mod perturbed;

use titan_env::PerturbationConfig;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n: u64 = a.first().and_then(|s| s.parse().ok()).unwrap_or(10);
    let first: u64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let ls = a.get(2).is_none_or(|s| s != "0");
    let tb = a.get(3).is_none_or(|s| s != "0");
    let mut pc = PerturbationConfig::default();
    if !ls {
        pc.large_scale = None;
    }
    if !tb {
        pc.turbulence = None;
    }
    let mut cfg = gnc::GncConfig::default();
    if let Ok(spec) = std::env::var("CFG") {
        for kv in spec.split(',').filter(|s| !s.is_empty()) {
            let (k, v) = kv.split_once('=').expect("key=value");
            let v: f64 = v.parse().expect("number");
            let g = &mut cfg.guidance;
            let c = &mut cfg.control;
            match k {
                "margin_m" => g.terminal_margin_m = v,
                "margin_frac" => g.terminal_margin_fraction = v,
                "weave_deg" => g.weave_max_angle_rad = v.to_radians(),
                "corridor" => g.weave_corridor_m = v,
                "burn_frac" => g.weave_burn_fraction = v,
                "burn_horizon" => g.weave_burn_horizon_m = v,
                "final" => g.final_straight_m = v,
                "end_radii" => g.weave_end_turn_radii = v,
                "bank_deg" => g.max_bank_rad = v.to_radians(),
                "loiter_dist" => g.loiter_centre_distance_m = v,
                "loiter_factor" => g.loiter_radius_factor = v,
                "entry" => g.terminal_entry_distance_m = v,
                "flare_h" => g.flare_altitude_m = v,
                "tau" => g.heading_time_constant_s = v,
                "plan_step" => g.plan_step_s = v,
                "replan" => g.replan_interval_s = v,
                "wind_err" => g.replan_wind_error_m_s = v,
                "corr" => g.wind_correlation_length_m = v,
                "kp" => c.kp = v,
                "kd" => c.kd = v,
                "da_max" => c.scheduled_max_delta_a = v,
                "calib" => cfg.calibration.enabled = v != 0.0,
                _ => panic!("unknown key {k}"),
            }
        }
    }
    let mut misses = Vec::new();
    let mut gnc_total = 0.0;
    for seed in first..first + n {
        let t = std::time::Instant::now();
        let mut csv = std::env::var("TRACE").ok().map(|p| {
            let mut f = std::io::BufWriter::new(std::fs::File::create(format!("{p}.{seed}.csv")).unwrap());
            use std::io::Write;
            writeln!(f, "t,n,e,h,phase,da,ds,hdg_cmd,hdg,course_cmd,roll,w_n,w_e,west_n,west_e,excess,dist,glide_ratio").unwrap();
            f
        });
        let replay = std::env::var("REPLAY").is_ok();
        let mut truths: Vec<gnc::TruthSample> = Vec::new();
        let d = perturbed::fly_traced(
            &cfg,
            &pc,
            seed,
            &perturbed::Deployment::default(),
            |s, truth, tel, out| {
                if replay {
                    truths.push(*truth);
                }
                if let Some(f) = csv.as_mut() {
                    use std::io::Write;
                    let (roll, _, _) = s.euler_angles();
                    writeln!(f, "{:.1},{:.1},{:.1},{:.1},{:?},{:.3},{:.2},{:.1},{:.1},{:.1},{:.1},{:.2},{:.2},{:.2},{:.2},{:.1},{:.1},{:.3}",
                    tel.time_s, tel.position_true_ned_m.x, tel.position_true_ned_m.y, tel.altitude_true_m, out.phase,
                    out.delta_a, out.delta_s, tel.heading_cmd_rad.to_degrees(), tel.heading_meas_rad.to_degrees(),
                    tel.course_cmd_rad.to_degrees(), roll.to_degrees(), tel.wind_true_ned_m_s.x, tel.wind_true_ned_m_s.y,
                    tel.wind_est_ned_m_s.x, tel.wind_est_ned_m_s.y, tel.energy_excess_m, tel.distance_true_m, tel.planning_glide_ratio).unwrap();
                }
            },
        );
        let g = d.gnc_time.as_secs_f64();
        gnc_total += g;
        println!(
            "seed {seed:3}: miss {:8.1} m ({:7.1} N {:7.1} E) t {:5.0} vz {:4.2} plans {:3} roll max {:4.0} high {:4.0} sat {:.3} {:?} {} gnc {:.1} ms total {:.0} ms phases {:?}",
            d.miss_m,
            d.landing.0,
            d.landing.1,
            d.time_s,
            d.touchdown_vertical_m_s,
            d.plans,
            d.max_abs_roll_rad.to_degrees(),
            d.max_abs_roll_high_rad.to_degrees(),
            d.saturated_fraction,
            d.final_phase,
            if d.unreachable { "UNREACHABLE" } else { "" },
            g * 1e3,
            t.elapsed().as_secs_f64() * 1e3,
            d.phases
                .iter()
                .map(|(t, p)| (t.round() as i64, *p))
                .collect::<Vec<_>>()
        );
        if replay {
            // Open-loop replay of the recorded truth: GNC CPU alone, best of 5.
            let c = perturbed::trimmed_config(&cfg, &perturbed::Deployment::default());
            let mut best = f64::INFINITY;
            let mut plans = 0;
            let reps: usize = std::env::var("REPLAY")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(5);
            for _ in 0..reps {
                let mut g = gnc::Gnc::new(c.clone()).unwrap();
                let mut rngs = gnc::SensorRngs {
                    velocity: <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1),
                    air_data: <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(2),
                    altimeter: <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3),
                    nav_fix: <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(4),
                };
                let t0 = std::time::Instant::now();
                for tr in &truths {
                    std::hint::black_box(g.tick(tr, &mut rngs));
                }
                best = best.min(t0.elapsed().as_secs_f64());
                plans = g.telemetry().plan_count;
            }
            println!(
                "   replay: {} ticks, {} plans, best {:.2} ms ({:.0} ns/tick)",
                truths.len(),
                plans,
                best * 1e3,
                best / truths.len() as f64 * 1e9
            );
        }
        if std::env::var("REPLANS").is_ok() {
            println!(
                "   replans: {:?}",
                d.replans
                    .iter()
                    .map(|(t, r)| (t.round() as i64, *r))
                    .collect::<Vec<_>>()
            );
        }
        misses.push(d.miss_m);
    }
    misses.sort_by(f64::total_cmp);
    println!(
        "median {:.1} m, max {:.1} m, mean gnc {:.1} ms",
        misses[misses.len() / 2],
        misses[misses.len() - 1],
        gnc_total / n as f64 * 1e3
    );
}
