//! Cost of the environment calls the integrator makes (several per RK4 step).

use divan::{Bencher, black_box};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use titan_env::{
    Atmosphere, AtmosphereModel, EnvSampler, Environment, PerturbationConfig, TabulatedAtmosphere,
    TabulatedWind, WindModel, WindPerturbation, WindProfile,
};

fn main() {
    divan::main();
}

fn huygens_env() -> Environment {
    Environment {
        atmosphere: AtmosphereModel::Table(TabulatedAtmosphere::huygens()),
        wind: WindModel {
            profile: WindProfile::Table(TabulatedWind::huygens_zonal()),
            meridional_m_s: 0.0,
        },
        ..Environment::default()
    }
}

#[divan::bench]
fn table_density(b: Bencher) {
    let t = TabulatedAtmosphere::huygens();
    let mut z = 0.0;
    b.bench_local(|| {
        z = (z + 1_237.0) % 150_000.0;
        t.density_kg_m3(black_box(z))
    });
}

#[divan::bench]
fn sample_default_no_perturbation(b: Bencher) {
    let env = Environment::default();
    let view = env.sampler(None);
    let p = Vector3::new(-3_000.0, 8_000.0, -12_345.0);
    let v = Vector3::new(2.0, 8.0, 5.0);
    b.bench_local(|| view.sample(black_box(10.0), black_box(&p), black_box(&v)));
}

#[divan::bench]
fn sample_huygens_with_perturbation(b: Bencher) {
    let env = huygens_env();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut pert = WindPerturbation::new(&PerturbationConfig::default(), &mut rng).unwrap();
    pert.advance(0.0, 10.0, 12_000.0, &mut rng);
    pert.advance(5.0, 10.0, 12_000.0, &mut rng);
    let view = env.sampler(Some(&pert));
    let p = Vector3::new(-3_000.0, 8_000.0, -12_345.0);
    let v = Vector3::new(2.0, 8.0, 5.0);
    b.bench_local(|| view.sample(black_box(4.321), black_box(&p), black_box(&v)));
}

#[divan::bench]
fn turbulence_advance_one_sample(b: Bencher) {
    let cfg = PerturbationConfig {
        large_scale: None,
        ..PerturbationConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut pert = WindPerturbation::new(&cfg, &mut rng).unwrap();
    let mut t = 0.0;
    b.bench_local(|| {
        t += 0.1;
        pert.advance(black_box(t), 10.0, 5_000.0, &mut rng);
    });
}
