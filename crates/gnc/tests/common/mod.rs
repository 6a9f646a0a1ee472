//! Closed-loop harness shared by the GNC integration tests: the parafoil-dyn point mass as the
//! plant, a first-order turn-rate response to delta_a fitted to the 6-DOF (see [`TurnPlant`]), Huygens densities as the true atmosphere (the
//! GNC's onboard model is the corrected exponential, ~10% off), spherical gravity and a wind
//! function written in each test.
#![allow(dead_code)]

use gnc::{Gnc, GncConfig, GncEvent, Phase, SensorRngs, TruthSample};
use nalgebra::Vector3;
use parafoil_dyn::point_mass::{PointMassParams, PointMassState, rk4_step, spherical_gravity_m_s2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use titan_env::EnvSample;
use titan_env::constants::MEAN_RADIUS_M;

/// HASI densities of PHYSICS.md section 4, (altitude m, kg/m^3).
const HUYGENS_RHO: [(f64, f64); 8] = [
    (0.0, 5.345),
    (5e3, 4.385),
    (10e3, 3.525),
    (20e3, 2.181),
    (30e3, 1.266),
    (40e3, 0.6927),
    (60e3, 0.1853),
    (80e3, 0.0477),
];

/// True density, kg/m^3: log-linear interpolation of the Huygens table.
pub fn huygens_density(alt_m: f64) -> f64 {
    let i = HUYGENS_RHO
        .windows(2)
        .position(|w| alt_m <= w[1].0)
        .unwrap_or(HUYGENS_RHO.len() - 2);
    let ((h0, r0), (h1, r1)) = (HUYGENS_RHO[i], HUYGENS_RHO[i + 1]);
    let f = (alt_m - h0) / (h1 - h0);
    (r0.ln() + f * (r1.ln() - r0.ln())).exp()
}

/// The paper's zonal wind with PHYSICS.md's corrected sign and Huygens fit: eastward
/// 46.5 / (1 + exp((45200 - h) / 10700)) m/s.
pub fn logistic_wind(alt_m: f64) -> Vector3<f64> {
    Vector3::new(
        0.0,
        46.5 / (1.0 + ((45_200.0 - alt_m) / 10_700.0).exp()),
        0.0,
    )
}

/// Steady heading rate per unit delta_a is `V delta_a / TURN_LENGTH_M` (rad/s): the 6-DOF
/// trims of the paper's vehicle (parafoil-dyn, Snowflake coefficients) turn at 0.86 deg/s at
/// delta_a = 0.1 and 7.06 m/s near the ground, 2.44 deg/s at 20.4 m/s at 40 km:
/// 7.06 / 0.0150 = 47 m and 20.4 / 0.0426 = 48 m.
pub const TURN_LENGTH_M: f64 = 47.0;
/// Time constant of the heading-rate response, s (6-DOF step response near the ground: 63% of
/// the steady rate ~6 s after the step, ~1 s of it actuator and roll lag).
pub const TURN_TAU_S: f64 = 5.0;

/// The test plant's turn response: a first-order heading rate toward `V delta_a / 47 m`, flown
/// by the point mass at the bank `tan(phi) = V r / g'` that gives that rate.
#[derive(Debug, Clone, Copy, Default)]
pub struct TurnPlant {
    /// Heading rate, rad/s.
    pub rate_rad_s: f64,
}

impl TurnPlant {
    /// Advances the rate over `dt_s` (exact first-order response) for command `delta_a` at
    /// airspeed `airspeed_m_s` and returns the bank to fly, rad.
    pub fn bank(&mut self, delta_a: f64, airspeed_m_s: f64, g_eff_m_s2: f64, dt_s: f64) -> f64 {
        let target = airspeed_m_s * delta_a / TURN_LENGTH_M;
        self.rate_rad_s += (target - self.rate_rad_s) * (1.0 - (-dt_s / TURN_TAU_S).exp());
        (airspeed_m_s * self.rate_rad_s / g_eff_m_s2).atan()
    }
}

/// Outcome of one closed-loop run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Landing point north, east, m.
    pub landing: (f64, f64),
    /// Miss distance, m.
    pub miss_m: f64,
    /// Flight time, s.
    pub time_s: f64,
    /// All events with their times.
    pub events: Vec<GncEvent>,
    /// Phase at touchdown.
    pub final_phase: Phase,
    /// Whether the GNC reported the target unreachable at touchdown.
    pub unreachable: bool,
    /// Sum of delta_a over the run (a cheap fingerprint for determinism checks).
    pub delta_a_sum: f64,
    /// Largest |bank| the plant flew, rad.
    pub max_bank_rad: f64,
    /// Plans made.
    pub plans: u32,
    /// Horizontal wind estimate errors sampled every 10 s after 20 s, m/s.
    pub wind_errors: Vec<f64>,
    /// Relative density errors sampled every 10 s, dimensionless.
    pub density_errors: Vec<f64>,
}

pub fn rngs(seed: u64) -> SensorRngs<ChaCha8Rng> {
    SensorRngs {
        velocity: ChaCha8Rng::seed_from_u64(seed.wrapping_mul(4) + 1),
        air_data: ChaCha8Rng::seed_from_u64(seed.wrapping_mul(4) + 2),
        altimeter: ChaCha8Rng::seed_from_u64(seed.wrapping_mul(4) + 3),
        nav_fix: ChaCha8Rng::seed_from_u64(seed.wrapping_mul(4) + 4),
    }
}

/// Flies the point-mass plant under `config` from (`north`, `east`) at `alt` with initial
/// heading `heading` until touchdown (or `max_time_s`).
#[allow(clippy::too_many_arguments)]
pub fn fly(
    config: GncConfig,
    seed: u64,
    north: f64,
    east: f64,
    alt: f64,
    heading: f64,
    wind: impl Fn(f64) -> Vector3<f64> + Copy,
    max_time_s: f64,
) -> Outcome {
    let params = PointMassParams::default();
    let mut gnc = Gnc::new(config).expect("valid config");
    let mut r = rngs(seed);
    let dt = gnc.period_s();
    let env = move |_t: f64, p: &Vector3<f64>, v: &Vector3<f64>| {
        let to_c = Vector3::new(-p.x, -p.y, MEAN_RADIUS_M - p.z);
        let rr = to_c.norm();
        let down = to_c / rr;
        let h = rr - MEAN_RADIUS_M;
        let dw = (wind(h + 0.5) - wind(h - 0.5)) * (-down.dot(v));
        EnvSample {
            density_kg_m3: huygens_density(h),
            gravity_ned_m_s2: down * spherical_gravity_m_s2(rr),
            wind_ned_m_s: wind(h),
            wind_rate_ned_m_s2: dw,
        }
    };
    let rho0 = huygens_density(alt);
    let g0 = spherical_gravity_m_s2(MEAN_RADIUS_M + alt);
    let sg = params.steady_glide(rho0, g0).unwrap();
    let p0 = Vector3::new(north, east, 0.0);
    // Put the start at the requested spherical altitude.
    let mut s = PointMassState::from_north_east_altitude(
        p0.x,
        p0.y,
        alt,
        sg.airspeed_m_s,
        sg.flight_path_angle_rad,
        heading,
    );
    let mut plant = TurnPlant::default();
    let mut t = 0.0;
    let mut events = Vec::new();
    let mut delta_a_sum = 0.0;
    let mut max_bank: f64 = 0.0;
    let mut wind_errors = Vec::new();
    let mut density_errors = Vec::new();
    let mut k: u64 = 0;
    loop {
        let p = s.position_ned();
        let w = wind(s.altitude_m());
        let va = s.air_velocity_ned();
        let truth =
            TruthSample::from_air_velocity(t, p, va + w, va, huygens_density(s.altitude_m()));
        let out = gnc.tick(&truth, &mut r);
        events.extend_from_slice(gnc.events());
        delta_a_sum += out.delta_a;
        if k.is_multiple_of(100) && t > 20.0 {
            let tel = gnc.telemetry();
            let e = tel.wind_est_ned_m_s - tel.wind_true_ned_m_s;
            wind_errors.push(e.x.hypot(e.y));
            density_errors.push(tel.density_est_kg_m3 / tel.density_true_kg_m3 - 1.0);
            if std::env::var("GNC_TRACE").is_ok() && k.is_multiple_of(3000) {
                eprintln!(
                    "t {:.0} h {:.0} d {:.0} {:?} L/D {:.4} n {} E {:.0}",
                    t,
                    tel.altitude_true_m,
                    tel.distance_true_m,
                    tel.phase,
                    tel.planning_glide_ratio,
                    tel.calibration_samples,
                    tel.energy_excess_m
                );
            }
        }
        k += 1;
        let h = s.altitude_m();
        let g_eff = params.effective_gravity_m_s2(
            huygens_density(h),
            spherical_gravity_m_s2(MEAN_RADIUS_M + h),
        );
        // Held constant through the RK4 step.
        let bank = plant.bank(out.delta_a, s.airspeed_m_s, g_eff, dt);
        max_bank = max_bank.max(bank.abs());
        let next = rk4_step(&params, &s, bank, t, dt, env);
        let (h, hn) = (s.altitude_m(), next.altitude_m());
        if hn <= 0.0 || t > max_time_s {
            let f = if hn <= 0.0 { h / (h - hn) } else { 1.0 };
            let l = p + (next.position_ned() - p) * f;
            return Outcome {
                landing: (l.x, l.y),
                miss_m: l.x.hypot(l.y),
                time_s: t + f * dt,
                events,
                final_phase: out.phase,
                unreachable: out.unreachable,
                delta_a_sum,
                max_bank_rad: max_bank,
                plans: gnc.telemetry().plan_count,
                wind_errors,
                density_errors,
            };
        }
        s = next;
        t += dt;
    }
}

pub mod perturbed;
