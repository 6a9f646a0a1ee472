//! The runner's loop in miniature, for GNC tests that must see what `titan_sim::fly` sees: the
//! 6-DOF vehicle of parafoil-dyn (0.05 s RK4 steps, GNC at 10 Hz), titan-env's nominal
//! environment (corrected exponential atmosphere, logistic zonal wind, inverse-square gravity)
//! plus a seeded [`WindPerturbation`] (large-scale altitude-correlated offsets and Dryden
//! turbulence), spherical altitude, and the planning point mass taken from the 6-DOF trim at
//! deployment exactly as the runner's `gnc_config` builds it. Random streams are seeded here
//! (not with the runner's stream keys), so these are independent draws of the same processes.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use gnc::{
    Gnc, GncConfig, GncEventKind, GncOutput, Phase, ReplanReason, SensorRngs, Telemetry,
    TruthSample,
};
use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::point_mass::PointMassParams;
use parafoil_dyn::{Controls, SixDof, SixDofState, Trim, VehicleParams, trim};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{EnvSampler, Environment, PerturbationConfig, WindPerturbation, frame};

/// Where and how a descent starts (the default scenario's deployment by default).
#[derive(Debug, Clone, Copy)]
pub struct Deployment {
    /// North of the target, m.
    pub north_m: f64,
    /// East of the target, m.
    pub east_m: f64,
    /// Spherical altitude, m.
    pub altitude_m: f64,
    /// Airspeed at deployment, m/s.
    pub airspeed_m_s: f64,
    /// Initial heading, rad.
    pub heading_rad: f64,
}

impl Default for Deployment {
    fn default() -> Self {
        Self {
            north_m: -30_000.0,
            east_m: -30_000.0,
            altitude_m: 40_000.0,
            airspeed_m_s: 22.0,
            heading_rad: 45f64.to_radians(),
        }
    }
}

/// Outcome of one perturbed 6-DOF descent.
#[derive(Debug, Clone)]
pub struct Descent {
    /// Horizontal miss distance at touchdown, m.
    pub miss_m: f64,
    /// Landing point (north, east), m.
    pub landing: (f64, f64),
    /// Flight time, s.
    pub time_s: f64,
    /// Touchdown vertical speed, m/s (positive down).
    pub touchdown_vertical_m_s: f64,
    /// Phase at touchdown.
    pub final_phase: Phase,
    /// Whether the GNC reported the target unreachable at touchdown.
    pub unreachable: bool,
    /// Plans made.
    pub plans: u32,
    /// Phase changes (time, to).
    pub phases: Vec<(f64, Phase)>,
    /// Replans (time, reason).
    pub replans: Vec<(f64, ReplanReason)>,
    /// Largest |roll| of the 6-DOF, rad.
    pub max_abs_roll_rad: f64,
    /// Largest |roll| while above 20 km, rad.
    pub max_abs_roll_high_rad: f64,
    /// Fraction of GNC ticks with |delta_a| >= 0.99.
    pub saturated_fraction: f64,
    /// CPU time spent in `Gnc::tick`.
    pub gnc_time: Duration,
    /// Ticks.
    pub ticks: u64,
    /// Sum of the delta_a commands (a fingerprint for determinism checks).
    pub delta_a_sum: f64,
}

/// The planning point mass of the runner's `gnc_config`: C_L and C_D from the 6-DOF trim
/// `t` at deployment, with the configuration's buoyancy volume.
pub fn config_from_trim(mut cfg: GncConfig, model: &SixDof, t: &Trim) -> GncConfig {
    cfg.vehicle = PointMassParams::from_trim(model, t, cfg.vehicle.buoyancy_volume_m3);
    cfg
}

fn seeded(seed: u64, k: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ k)
}

/// The GNC configuration the descents of [`fly`] use: `cfg` with the planning point mass of the
/// 6-DOF trim at the deployment of `dep` in the nominal environment.
pub fn trimmed_config(cfg: &GncConfig, dep: &Deployment) -> GncConfig {
    let env = Environment::nominal();
    let model = SixDof::new(&VehicleParams::default()).expect("default vehicle");
    let rho0 = env.density_kg_m3(dep.altitude_m);
    let g0 = env.gravity_m_s2(dep.altitude_m);
    let trim0 = trim(&model, rho0, g0, &Controls::NEUTRAL).expect("trim");
    config_from_trim(cfg.clone(), &model, &trim0)
}

/// Flies one descent from `dep` with the wind perturbation `perturbations` and random streams
/// of `seed`; `cfg` is the GNC configuration before the trim's C_L, C_D are put in.
pub fn fly(
    cfg: &GncConfig,
    perturbations: &PerturbationConfig,
    seed: u64,
    dep: &Deployment,
) -> Descent {
    fly_traced(cfg, perturbations, seed, dep, |_, _, _, _| {})
}

/// [`fly`], calling `trace(state, truth, telemetry, output)` at every GNC tick.
pub fn fly_traced(
    cfg: &GncConfig,
    perturbations: &PerturbationConfig,
    seed: u64,
    dep: &Deployment,
    mut trace: impl FnMut(&SixDofState, &TruthSample, &Telemetry, &GncOutput),
) -> Descent {
    let env = Environment::nominal();
    let model = SixDof::new(&VehicleParams::default()).expect("default vehicle");
    // Spherical altitude: the centre lies at (0, 0, R) in the target NED frame.
    let r = MEAN_RADIUS_M + dep.altitude_m;
    let p0 = Vector3::new(
        dep.north_m,
        dep.east_m,
        MEAN_RADIUS_M - (r * r - dep.north_m.powi(2) - dep.east_m.powi(2)).sqrt(),
    );
    let rho0 = env.density_kg_m3(dep.altitude_m);
    let g0 = env.gravity_m_s2(dep.altitude_m);
    let trim0 = trim(&model, rho0, g0, &Controls::NEUTRAL).expect("trim");
    let mut gnc = Gnc::new(config_from_trim(cfg.clone(), &model, &trim0)).expect("valid config");

    let mut profile_rng = seeded(seed, 1);
    let mut turbulence_rng = seeded(seed, 2);
    let mut perturbation =
        WindPerturbation::new(perturbations, &mut profile_rng).expect("valid perturbations");
    let mut rngs = SensorRngs {
        velocity: seeded(seed, 3),
        air_data: seeded(seed, 4),
        altimeter: seeded(seed, 5),
        nav_fix: seeded(seed, 6),
    };

    let (roll, pitch, _) = trim0.state.attitude.euler_angles();
    let attitude = UnitQuaternion::from_euler_angles(roll, pitch, dep.heading_rad);
    perturbation.advance(0.0, dep.airspeed_m_s, dep.altitude_m, &mut turbulence_rng);
    let wind0 = env
        .sampler(Some(&perturbation))
        .sample(0.0, &p0, &Vector3::zeros());
    let air_body = trim0.state.velocity_body_m_s * (dep.airspeed_m_s / trim0.airspeed_m_s);
    let mut state = SixDofState {
        position_ned_m: p0,
        velocity_body_m_s: air_body + attitude.inverse() * wind0.wind_ned_m_s,
        attitude,
        rates_body_rad_s: Vector3::zeros(),
        deflection: Controls::NEUTRAL,
    };

    let period = gnc.period_s();
    let substeps = (period / parafoil_dyn::DEFAULT_STEP_S).ceil().max(1.0);
    let h = period / substeps;
    let substeps = substeps as usize;
    let mut t = 0.0_f64;
    let mut gnc_time = Duration::ZERO;
    let (mut ticks, mut saturated) = (0u64, 0u64);
    let mut phases = Vec::new();
    let mut replans = Vec::new();
    let (mut max_roll, mut max_roll_high) = (0.0_f64, 0.0_f64);
    let mut delta_a_sum = 0.0;
    loop {
        let v_ned = state.velocity_ned_m_s();
        let here = env
            .sampler(Some(&perturbation))
            .sample(t, &state.position_ned_m, &v_ned);
        let truth = TruthSample::from_air_velocity(
            t,
            state.position_ned_m,
            v_ned,
            v_ned - here.wind_ned_m_s,
            here.density_kg_m3,
        );
        let t0 = Instant::now();
        let out = gnc.tick(&truth, &mut rngs);
        gnc_time += t0.elapsed();
        ticks += 1;
        trace(&state, &truth, &gnc.telemetry(), &out);
        delta_a_sum += out.delta_a;
        if out.delta_a.abs() >= 0.99 {
            saturated += 1;
        }
        for e in gnc.events() {
            match e.kind {
                GncEventKind::PhaseChange { to, .. } => phases.push((e.time_s, to)),
                GncEventKind::Replan { reason, .. } => replans.push((e.time_s, reason)),
                _ => {}
            }
        }
        let (roll, _, _) = state.euler_angles();
        max_roll = max_roll.max(roll.abs());
        if truth.altitude_m > 20_000.0 {
            max_roll_high = max_roll_high.max(roll.abs());
        }
        let command = Controls {
            delta_a: out.delta_a,
            delta_s: out.delta_s,
        };
        for _ in 0..substeps {
            let alt_before = frame::altitude_m(&state.position_ned_m);
            let airspeed = (state.velocity_ned_m_s() - here.wind_ned_m_s).norm();
            perturbation.advance(t + h, airspeed, alt_before, &mut turbulence_rng);
            let next = model.step(&state, &command, t, h, &env.sampler(Some(&perturbation)));
            assert!(next.is_finite(), "6-DOF state went non-finite at t = {t}");
            let alt_after = frame::altitude_m(&next.position_ned_m);
            if alt_after <= 0.0 {
                let f = alt_before / (alt_before - alt_after);
                let p = state.position_ned_m.lerp(&next.position_ned_m, f);
                let v = state.velocity_ned_m_s().lerp(&next.velocity_ned_m_s(), f);
                return Descent {
                    miss_m: p.x.hypot(p.y),
                    landing: (p.x, p.y),
                    time_s: t + f * h,
                    touchdown_vertical_m_s: -frame::climb_rate_m_s(&p, &v),
                    final_phase: out.phase,
                    unreachable: out.unreachable,
                    plans: gnc.telemetry().plan_count,
                    phases,
                    replans,
                    max_abs_roll_rad: max_roll,
                    max_abs_roll_high_rad: max_roll_high,
                    saturated_fraction: saturated as f64 / ticks as f64,
                    gnc_time,
                    ticks,
                    delta_a_sum,
                };
            }
            state = next;
            t += h;
        }
        assert!(t < 20_000.0, "no touchdown in 20000 s");
    }
}
