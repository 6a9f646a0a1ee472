//! The GNC flying the 6-DOF vehicle through the default scenario's *perturbed* Titan, as the
//! runner does (see `common::perturbed`): altitude-correlated large-scale wind offsets (sigma
//! 2 m/s aloft, 0.75 m/s in the lowest 5 km, 3 km correlation), Dryden turbulence (0.3 m/s
//! aloft, 0.1 m/s in the boundary layer) and sensor noise, from 40 km altitude, 30 km west and
//! 30 km south of the target. These are the conditions the guidance was tuned for; the tests
//! fail if the tuning (authority limit, rate damping, energy margin, weave geometry, flare,
//! replanning) regresses.

mod common;

use common::perturbed::{Deployment, fly};
use gnc::{ControllerConfig, GncConfig, HeadingController, Phase};
use nalgebra::Vector3;
use parafoil_dyn::point_mass::spherical_gravity_m_s2;
use parafoil_dyn::{Controls, SixDof, SixDofState, VehicleParams, trim};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{Environment, PerturbationConfig, UniformEnv};

#[test]
fn perturbed_descents_from_40_km_land_near_the_target_with_a_working_flare() {
    // Acceptance of the guided landing (issue brief): median miss <= 50 m and every run <= 200 m
    // over seeds; touchdown slower than the unflared glide. Achieved when written, 200 seeds of
    // this harness (release build): median 10 m, 90th percentile 27-43 m, worst 168 m (a
    // low-level wind shift of ~1 m/s into a 3 m/s headwind during the approach); seeds 1-4 here
    // (dev build): 7-29 m. Four seeds keep the test short; the bounds are the brief's, the
    // per-run bound tightened to 150 m.
    let cfg = GncConfig::default();
    let dep = Deployment::default();
    let env = Environment::nominal();
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    // The unflared glide at the surface: the 6-DOF's straight trim at the ground's density.
    let unflared = trim(
        &model,
        env.density_kg_m3(0.0),
        env.gravity_m_s2(0.0),
        &Controls::NEUTRAL,
    )
    .unwrap()
    .sink_rate_m_s;
    let mut misses = Vec::new();
    for seed in 1..=4u64 {
        let d = fly(&cfg, &PerturbationConfig::default(), seed, &dep);
        eprintln!(
            "seed {seed}: miss {:.1} m, vz {:.2} m/s (unflared {unflared:.2}), {} plans, \
             roll max {:.0} deg ({:.0} above 20 km), gnc {:.1} ms",
            d.miss_m,
            d.touchdown_vertical_m_s,
            d.plans,
            d.max_abs_roll_rad.to_degrees(),
            d.max_abs_roll_high_rad.to_degrees(),
            d.gnc_time.as_secs_f64() * 1e3
        );
        assert!(
            !d.unreachable,
            "seed {seed}: the target is 15 km within reach"
        );
        assert_eq!(d.final_phase, Phase::Flare, "seed {seed}");
        assert!(d.miss_m < 150.0, "seed {seed}: miss {} m", d.miss_m);
        // The flare: full brakes from 25 m bring the sink from 4.5 to ~3.9 m/s (6-DOF trims);
        // 5% below the unflared sink is a reduction turbulence cannot fake.
        assert!(
            d.touchdown_vertical_m_s < 0.95 * unflared,
            "seed {seed}: touchdown {} m/s against {unflared} unflared",
            d.touchdown_vertical_m_s
        );
        // Turns aloft are costly (the 6-DOF's glide ratio at 40 km is 1.0 at delta_a = 0.1 and
        // 0.47 at 0.3): the scheduled authority keeps the bank moderate. The unscheduled
        // controller rolled the vehicle to 67 deg there.
        assert!(
            d.max_abs_roll_high_rad < 35f64.to_radians(),
            "seed {seed}: {} deg above 20 km",
            d.max_abs_roll_high_rad.to_degrees()
        );
        assert!(
            d.saturated_fraction == 0.0,
            "seed {seed}: delta_a saturated"
        );
        // Replanning only while homing, on a long interval: 5-6 plans, against 178 before.
        assert!(d.plans <= 12, "seed {seed}: {} plans", d.plans);
        misses.push(d.miss_m);
    }
    misses.sort_by(f64::total_cmp);
    let median = 0.5 * (misses[1] + misses[2]);
    assert!(median <= 50.0, "median {median} m of {misses:?}");
}

#[test]
fn heading_changes_at_40_km_cost_little_altitude() {
    // A 90 deg heading step at 40 km (V ~ 19 m/s), heading measured with 1 deg noise: the
    // scheduled, damped controller turns in ~40 s with ~70 m of extra height loss and ~25 deg
    // of roll; the former unscheduled P law (K_p 1.5, full authority) overshot by 42 deg, rolled
    // to 45 deg and lost 254 m (the exploration example `heading_step`).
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
