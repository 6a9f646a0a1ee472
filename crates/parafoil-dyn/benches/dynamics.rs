//! Cost of the 6-DOF model: one derivative evaluation and one RK4 step.
//!
//! The sampler is a realistic stand-in for titan-env's `Environment`, written inline so the bench
//! does not depend on code still in progress: the corrected exponential density of PHYSICS.md
//! note 1 (5.43 exp(-h / 19.5 km)), inverse-square gravity toward Titan's centre, and the
//! corrected logistic zonal wind of note 2 (W300 = 46.5 m/s, z0 = 45.2 km, L = 10.7 km) with its
//! rate dW/dz * dz/dt seen by the moving vehicle.

use divan::black_box;
use nalgebra::Vector3;
use parafoil_dyn::{Controls, DEFAULT_STEP_S, SixDof, VehicleParams, trim};
use titan_env::constants::{GM_M3_S2, MEAN_RADIUS_M};
use titan_env::frame::centre_ned_m;
use titan_env::{EnvSample, EnvSampler};

struct BenchEnv;

impl EnvSampler for BenchEnv {
    #[inline]
    fn sample(&self, _t: f64, p: &Vector3<f64>, v: &Vector3<f64>) -> EnvSample {
        // One square root serves altitude, local vertical and inverse-square gravity; divisions
        // by constants are written as products with their (compile-time) reciprocals.
        let to_centre = centre_ned_m() - p;
        let r = to_centre.norm();
        let h = r - MEAN_RADIUS_M;
        let inv_r = 1.0 / r;
        let gravity = to_centre * (GM_M3_S2 * inv_r * inv_r * inv_r);
        let climb = to_centre.dot(v) * -inv_r;
        let e = ((45_200.0 - h) * (1.0 / 10_700.0)).exp();
        let inv_1e = 1.0 / (1.0 + e);
        let wind = 46.5 * inv_1e;
        // dW/dh = W300 e / (L (1 + e)^2).
        let dwdh = 46.5 / 10_700.0 * e * inv_1e * inv_1e;
        EnvSample {
            density_kg_m3: 5.43 * (h * (-1.0 / 19_500.0)).exp(),
            gravity_ned_m_s2: gravity,
            wind_ned_m_s: Vector3::new(0.0, wind, 0.0),
            wind_rate_ned_m_s2: Vector3::new(0.0, dwdh * climb, 0.0),
        }
    }
}

fn setup() -> (SixDof, parafoil_dyn::SixDofState) {
    let model = SixDof::new(&VehicleParams::default()).unwrap();
    let t = trim(&model, 3.5, 1.34, &Controls::new(0.3, 0.1)).unwrap();
    let mut s = t.state;
    s.position_ned_m = Vector3::new(100.0, -50.0, -10_000.0);
    (model, s)
}

#[divan::bench(sample_count = 200, sample_size = 500)]
fn derivative(bencher: divan::Bencher) {
    let (model, s) = setup();
    let env = BenchEnv;
    let sample = env.sample(0.0, &s.position_ned_m, &s.velocity_ned_m_s());
    let mass = model.mass_matrix(sample.density_kg_m3).unwrap();
    bencher.bench_local(|| {
        model.derivative_with(
            black_box(&s),
            black_box(&s.deflection),
            black_box(&sample),
            black_box(&mass),
        )
    });
}

#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step(bencher: divan::Bencher) {
    let (model, s) = setup();
    let env = BenchEnv;
    let cmd = Controls::new(0.3, 0.1);
    bencher.bench_local(|| {
        model.step(
            black_box(&s),
            black_box(&cmd),
            0.0,
            DEFAULT_STEP_S,
            black_box(&env),
        )
    });
}

/// One sample of the inline environment (two exponentials, a square root, two divisions).
#[divan::bench(sample_count = 200, sample_size = 500)]
fn env_sample(bencher: divan::Bencher) {
    let (_, s) = setup();
    let env = BenchEnv;
    let v = s.velocity_ned_m_s();
    bencher.bench_local(|| env.sample(0.0, black_box(&s.position_ned_m), black_box(&v)));
}

/// Mass matrix at one density and its Cholesky factor: once per step.
#[divan::bench(sample_count = 200, sample_size = 500)]
fn mass_matrix_factor(bencher: divan::Bencher) {
    let (model, _) = setup();
    bencher.bench_local(|| model.mass_matrix(black_box(3.5)).unwrap());
}

/// The same step with a constant environment: the difference to `rk4_step` is the cost of the
/// four realistic environment samples.
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step_uniform_env(bencher: divan::Bencher) {
    let (model, s) = setup();
    let env = titan_env::UniformEnv::new(3.5, 1.34, Vector3::new(0.0, 3.0, 0.0));
    let cmd = Controls::new(0.3, 0.1);
    bencher.bench_local(|| {
        model.step(
            black_box(&s),
            black_box(&cmd),
            0.0,
            DEFAULT_STEP_S,
            black_box(&env),
        )
    });
}

fn main() {
    divan::main();
}
