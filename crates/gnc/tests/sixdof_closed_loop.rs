//! The GNC flying parafoil-dyn's 6-DOF vehicle (the paper's parafoil with the Snowflake
//! coefficients) instead of the point mass: the runner's job in miniature. The planning point
//! mass takes C_L and C_D from the 6-DOF trim at 5 km (glide ratio ~1.20, not the 1.35 default),
//! the true atmosphere is the Huygens table, the wind the logistic profile.

mod common;

use common::{huygens_density, logistic_wind};
use gnc::{Gnc, GncConfig, Phase, TruthSample};
use nalgebra::Vector3;
use parafoil_dyn::point_mass::spherical_gravity_m_s2;
use parafoil_dyn::{Controls, DEFAULT_STEP_S, SixDof, SixDofState, VehicleParams, trim};
use titan_env::constants::MEAN_RADIUS_M;
use titan_env::{EnvSample, EnvSampler};

struct TitanEnv;

impl EnvSampler for TitanEnv {
    fn sample(&self, _t: f64, p: &Vector3<f64>, v: &Vector3<f64>) -> EnvSample {
        let to_c = Vector3::new(-p.x, -p.y, MEAN_RADIUS_M - p.z);
        let r = to_c.norm();
        let down = to_c / r;
        let h = r - MEAN_RADIUS_M;
        EnvSample {
            density_kg_m3: huygens_density(h),
            gravity_ned_m_s2: down * spherical_gravity_m_s2(r),
            wind_ned_m_s: logistic_wind(h),
            wind_rate_ned_m_s2: (logistic_wind(h + 0.5) - logistic_wind(h - 0.5)) * (-down.dot(v)),
        }
    }
}

/// Planning config whose point mass matches the 6-DOF straight trim at 5 km: the glide ratio,
/// and C_R = 2 m g / (rho S V^2) from the trim airspeed.
fn config_from_trim(model: &SixDof) -> GncConfig {
    let (rho, g) = (
        huygens_density(5000.0),
        spherical_gravity_m_s2(MEAN_RADIUS_M + 5000.0),
    );
    let t = trim(model, rho, g, &Controls::NEUTRAL).unwrap();
    let mut cfg = GncConfig::default();
    let p = &mut cfg.vehicle;
    let cr = 2.0 * p.mass_kg * p.effective_gravity_m_s2(rho, g)
        / (rho * p.area_m2 * t.airspeed_m_s.powi(2));
    let glide = (1.0 / t.glide_ratio).atan();
    p.cl = cr * glide.cos();
    p.cd = cr * glide.sin();
    cfg
}

/// Flies the 6-DOF from (`n`, `e`, `h`) heading `yaw` under GNC; returns (miss m, final phase).
fn fly_6dof(
    model: &SixDof,
    cfg: &GncConfig,
    seed: u64,
    n: f64,
    e: f64,
    h: f64,
    yaw: f64,
) -> (f64, Phase) {
    let mut gnc = Gnc::new(cfg.clone()).unwrap();
    let mut rngs = common::rngs(seed);
    let (rho, g) = (
        huygens_density(h),
        spherical_gravity_m_s2(MEAN_RADIUS_M + h),
    );
    let tr = trim(model, rho, g, &Controls::NEUTRAL).unwrap();
    let mut s = SixDofState::from_euler(
        Vector3::new(n, e, -h),
        tr.state.velocity_body_m_s,
        tr.roll_rad,
        tr.pitch_rad,
        yaw,
    );
    let dt = DEFAULT_STEP_S;
    let every = (gnc.period_s() / dt).round().max(1.0) as usize;
    let (mut t, mut cmd, mut phase) = (0.0, Controls::NEUTRAL, Phase::Homing);
    for k in 0..(20_000.0 / dt) as usize {
        let alt = titan_env::frame::altitude_m(&s.position_ned_m);
        if k % every == 0 {
            let v = s.velocity_ned_m_s();
            let w = logistic_wind(alt);
            let truth =
                TruthSample::from_air_velocity(t, s.position_ned_m, v, v - w, huygens_density(alt));
            let o = gnc.tick(&truth, &mut rngs);
            cmd = Controls {
                delta_a: o.delta_a,
                delta_s: o.delta_s,
            };
            phase = o.phase;
        }
        let next = model.step(&s, &cmd, t, dt, &TitanEnv);
        assert!(next.is_finite(), "6-DOF state went non-finite at t = {t}");
        let an = titan_env::frame::altitude_m(&next.position_ned_m);
        if an <= 0.0 {
            let f = alt / (alt - an);
            let l = s.position_ned_m + (next.position_ned_m - s.position_ned_m) * f;
            return (l.x.hypot(l.y), phase);
        }
        s = next;
        t += dt;
    }
    panic!("no touchdown in 20000 s");
}

#[test]
fn sixdof_vehicle_lands_within_50_m_from_40_km() {
    // Achieved when written: 20 seeds, all within 6 m (median ~3 m); three seeds and headings
    // here to keep the test short. Requirement: median <= 50 m.
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let cfg = config_from_trim(&model);
    let mut misses: Vec<f64> = (0..3u64)
        .map(|k| {
            let (miss, phase) = fly_6dof(
                &model,
                &cfg,
                100 + k,
                -30_000.0,
                -30_000.0,
                40_000.0,
                k as f64 * 2.0,
            );
            assert_eq!(phase, Phase::Flare);
            miss
        })
        .collect();
    misses.sort_by(f64::total_cmp);
    eprintln!("6-DOF misses from 40 km: {misses:?}");
    assert!(misses[1] < 50.0 && misses[2] < 50.0, "{misses:?}");
}

#[test]
fn sixdof_vehicle_lands_within_50_m_from_5_km() {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let cfg = config_from_trim(&model);
    let (miss, _) = fly_6dof(&model, &cfg, 1, -2000.0, -3000.0, 5000.0, 0.0);
    eprintln!("6-DOF miss from 5 km: {miss:.1} m");
    assert!(miss < 50.0, "{miss}");
}
