//! Cost of the 6-DOF model: one derivative evaluation and one RK4 step.
//!
//! Environments, cheapest first: `UniformEnv` (constant density, gravity and wind: the cost of
//! the dynamics alone); `BenchEnv`, an inline stand-in with the corrected exponential density
//! of docs/physics.md note 1, inverse-square gravity and the logistic zonal wind of note 2; and
//! titan-env's own `Environment` (the same models), bare and with the default scenario's wind
//! perturbations (large-scale profile and turbulence). The titan-env steps are timed the way
//! the simulator's runner steps: the environment sampled in full at the step's start and
//! expanded there (`EnvView::around`) for the later stages; `rk4_step_titan_env_perturbed` is
//! the step a Monte Carlo run pays, and `rk4_step_titan_env_perturbed_full_sampling` samples
//! the full models at every stage instead, for comparison.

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

/// Two vehicles' derivatives: the setup state and a turning, faster copy (different states,
/// environments and mass data, as two Monte Carlo runs would be).
fn two_vehicles() -> (
    SixDof,
    [parafoil_dyn::SixDofState; 2],
    [EnvSample; 2],
    [parafoil_dyn::MassMatrix; 2],
) {
    let (model, a) = setup();
    let mut b = a;
    b.position_ned_m.z = -12_000.0;
    b.velocity_body_m_s *= 1.1;
    b.rates_body_rad_s.z += 0.05;
    let env = BenchEnv;
    let envs = [a, b].map(|s| env.sample(0.0, &s.position_ned_m, &s.velocity_ned_m_s()));
    let masses = envs.map(|e| model.mass_matrix(e.density_kg_m3).unwrap());
    (model, [a, b], envs, masses)
}

/// Two derivatives one after the other (compare `derivative_two_vehicles_in_lanes`).
#[divan::bench(sample_count = 200, sample_size = 500)]
fn derivative_two_vehicles(bencher: divan::Bencher) {
    let (model, s, e, m) = two_vehicles();
    bencher.bench_local(|| {
        let (s, e, m) = black_box((&s, &e, &m));
        [0, 1].map(|i| model.derivative_with(&s[i], &s[i].deflection, &e[i], &m[i]))
    });
}

/// The same two derivatives in the lanes of one `F64x2` ([`parafoil_dyn::real`]), with the
/// packing of each stage's state and environment: the per-stage cost when Monte Carlo runs
/// are stepped in pairs (the vehicle constants pack once per pair, the mass data once per
/// step).
#[divan::bench(sample_count = 200, sample_size = 500)]
fn derivative_two_vehicles_in_lanes(bencher: divan::Bencher) {
    use parafoil_dyn::equations::{self, StageEnv, StageState, rotation_body_to_ned};
    use parafoil_dyn::mass_matrix::MassAtDensity;
    use parafoil_dyn::real::F64x2;
    use parafoil_dyn::vehicle_constants::VehicleConstants;
    let (model, s, e, m) = two_vehicles();
    let veh = VehicleConstants::<F64x2>::pack(|_| model.constants());
    let mass = MassAtDensity::<F64x2>::pack(|i| m[i].parts());
    bencher.bench_local(|| {
        let (s, e) = black_box((&s, &e));
        let stage = StageState::<F64x2>::pack(|i| StageState::of(&s[i], &s[i].deflection));
        let r = rotation_body_to_ned(&stage.quat);
        let env = StageEnv::<F64x2>::pack(|i| StageEnv::from(&e[i]));
        equations::derivative(black_box(&veh), &stage, &r, &env, black_box(&mass))
    });
}

/// Times one RK4 step of `dt_s` from the setup state, with a turning, braked command.
fn bench_step<E: EnvSampler>(
    bencher: divan::Bencher,
    model: &SixDof,
    dt_s: f64,
    t_s: f64,
    env: &E,
) {
    let (_, s) = setup();
    let cmd = Controls::new(0.3, 0.1);
    bencher.bench_local(|| model.step(black_box(&s), black_box(&cmd), t_s, dt_s, black_box(env)));
}

/// Times one RK4 step as the runner takes it: `view` sampled at the step's start (the sample
/// the runner also hands its sensors) and expanded there for stages 2-4.
fn bench_step_local(
    bencher: divan::Bencher,
    model: &SixDof,
    dt_s: f64,
    t_s: f64,
    view: &titan_env::EnvView<'_>,
) {
    let (_, s) = setup();
    let cmd = Controls::new(0.3, 0.1);
    bencher.bench_local(|| {
        let s = black_box(&s);
        let around = black_box(view).around(t_s, &s.position_ned_m);
        let first = around.sample(t_s, &s.position_ned_m, &s.velocity_ned_m_s());
        model.step_from(s, black_box(&cmd), t_s, dt_s, &around, &first)
    });
}

/// The default scenario's perturbations (large-scale wind profile and Dryden turbulence),
/// advanced past the step at 12.34 s as the runner does.
fn default_perturbation() -> titan_env::WindPerturbation {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut pert =
        titan_env::WindPerturbation::new(&titan_env::PerturbationConfig::default(), &mut rng)
            .unwrap();
    pert.advance(0.0, 6.0, 10_000.0, &mut rng);
    pert.advance(12.5, 6.0, 10_000.0, &mut rng);
    pert
}

#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step(bencher: divan::Bencher) {
    bench_step(bencher, &setup().0, DEFAULT_STEP_S, 0.0, &BenchEnv);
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
    let env = titan_env::UniformEnv::new(3.5, 1.34, Vector3::new(0.0, 3.0, 0.0));
    bench_step(bencher, &setup().0, DEFAULT_STEP_S, 0.0, &env);
}

/// One step in titan-env's nominal environment (exponential atmosphere, inverse-square gravity,
/// logistic wind), at one 10 Hz GNC period, 0.1 s.
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step_titan_env(bencher: divan::Bencher) {
    let env = titan_env::Environment::nominal();
    let model = setup().0.with_step_s(SCENARIO_STEP_S);
    bench_step_local(bencher, &model, SCENARIO_STEP_S, 12.34, &env.sampler(None));
}

/// The same with the default scenario's perturbations, at 0.1 s: a Monte Carlo run's step
/// (its default 0.2 s step across a GNC tick evaluates the same four derivatives).
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step_titan_env_perturbed(bencher: divan::Bencher) {
    let env = titan_env::Environment::nominal();
    let pert = default_perturbation();
    let model = setup().0.with_step_s(SCENARIO_STEP_S);
    bench_step_local(
        bencher,
        &model,
        SCENARIO_STEP_S,
        12.34,
        &env.sampler(Some(&pert)),
    );
}

/// Two vehicles' RK4 steps across a GNC tick at the default 0.2 s step, as a Monte Carlo run
/// takes them (`begin_across_tick`, the midpoint, `finish` with a new command, each vehicle in
/// titan-env's perturbed environment expanded about its step's start), one after the other:
/// compare `rk4_across_tick_two_vehicles_in_lanes`.
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_across_tick_two_vehicles(bencher: divan::Bencher) {
    let env = titan_env::Environment::nominal();
    let pert = default_perturbation();
    let view = env.sampler(Some(&pert));
    let (model, s, _, _) = two_vehicles();
    let model = model.with_step_s(SCENARIO_STEP_S);
    let (c1, c2) = (Controls::new(0.3, 0.1), Controls::new(0.25, 0.1));
    let step = |s: &parafoil_dyn::SixDofState| {
        let around = black_box(&view).around(12.34, &s.position_ned_m);
        let first = around.sample(12.34, &s.position_ned_m, &s.velocity_ned_m_s());
        let half = model
            .begin_across_tick(s, &c1, 12.34, 2.0 * SCENARIO_STEP_S, &around, &first)
            .unwrap();
        black_box(half.midpoint());
        half.finish(&model, &around, &c2)
    };
    bencher.bench_local(|| {
        let s = black_box(&s);
        [step(&s[0]), step(&s[1])]
    });
}

/// The same two steps in the lanes of one `F64x2` ([`parafoil_dyn::stepper`]): stage
/// states, derivatives and the RK4 combination in lanes, the environment sampled per lane.
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_across_tick_two_vehicles_in_lanes(bencher: divan::Bencher) {
    use parafoil_dyn::VehicleBatch;
    use parafoil_dyn::real::F64x2;
    let env = titan_env::Environment::nominal();
    let pert = default_perturbation();
    let view = env.sampler(Some(&pert));
    let (model, s, _, _) = two_vehicles();
    let model = model.with_step_s(SCENARIO_STEP_S);
    let batch = VehicleBatch::<F64x2, 2>::new([&model, &model]);
    let (c1, c2) = ([Controls::new(0.3, 0.1); 2], [Controls::new(0.25, 0.1); 2]);
    bencher.bench_local(|| {
        let s = black_box(&s);
        let view = black_box(&view);
        let around = [
            view.around(12.34, &s[0].position_ned_m),
            view.around(12.34, &s[1].position_ned_m),
        ];
        let first: [EnvSample; 2] = std::array::from_fn(|i| {
            around[i].sample(12.34, &s[i].position_ned_m, &s[i].velocity_ned_m_s())
        });
        let half = batch
            .begin_across_tick(
                [&s[0], &s[1]],
                &c1,
                [12.34; 2],
                2.0 * SCENARIO_STEP_S,
                [&around[0], &around[1]],
                [&first[0], &first[1]],
            )
            .unwrap();
        black_box(half.midpoints());
        half.finish(&batch, [&around[0], &around[1]], &c2)
    });
}

/// Four vehicles' RK4 steps across a GNC tick in the four lanes of one `F64x4`, compiled for
/// AVX2 as the Monte Carlo's batches are (`titan_sim::run::batch`): what four runs pay per step
/// together. Divide by four for the cost per vehicle-step; compare four times
/// `rk4_across_tick_two_vehicles` / 2. Skipped (returns at once) without AVX2.
#[cfg(target_arch = "x86_64")]
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_across_tick_four_vehicles_in_lanes_avx2(bencher: divan::Bencher) {
    use parafoil_dyn::VehicleBatch;
    use parafoil_dyn::real::F64x4;
    if !std::is_x86_feature_detected!("avx2") {
        return;
    }
    let env = titan_env::Environment::nominal();
    let pert = default_perturbation();
    let view = env.sampler(Some(&pert));
    let (model, [a, b], _, _) = two_vehicles();
    let model = model.with_step_s(SCENARIO_STEP_S);
    let (mut c, mut d) = (a, b);
    c.position_ned_m.x += 250.0;
    c.rates_body_rad_s.x -= 0.03;
    d.position_ned_m.y -= 400.0;
    d.velocity_body_m_s *= 0.95;
    let s = [a, b, c, d];
    let batch = VehicleBatch::<F64x4, 4>::new([&model; 4]);
    let (c1, c2) = ([Controls::new(0.3, 0.1); 4], [Controls::new(0.25, 0.1); 4]);

    /// The steps, compiled for AVX2 (no FMA: the scalar code's rounding).
    #[target_feature(enable = "avx2")]
    fn steps(
        batch: &VehicleBatch<F64x4, 4>,
        view: &titan_env::EnvView<'_>,
        s: &[parafoil_dyn::SixDofState; 4],
        c1: &[Controls; 4],
        c2: &[Controls; 4],
    ) -> [parafoil_dyn::SixDofState; 4] {
        // Lane 0 seeds the arrays, as in the batches (array::map is not inlined there).
        let mut around = [view.around(12.34, &s[0].position_ned_m); 4];
        for i in 1..4 {
            around[i] = view.around(12.34, &s[i].position_ned_m);
        }
        let sample =
            |i: usize| around[i].sample(12.34, &s[i].position_ned_m, &s[i].velocity_ned_m_s());
        let mut first = [sample(0); 4];
        for (i, f) in first.iter_mut().enumerate().skip(1) {
            *f = sample(i);
        }
        let half = batch
            .begin_across_tick(
                [&s[0], &s[1], &s[2], &s[3]],
                c1,
                [12.34; 4],
                2.0 * SCENARIO_STEP_S,
                [&around[0], &around[1], &around[2], &around[3]],
                [&first[0], &first[1], &first[2], &first[3]],
            )
            .unwrap();
        black_box(half.midpoints());
        half.finish(batch, [&around[0], &around[1], &around[2], &around[3]], c2)
    }

    bencher.bench_local(|| {
        // SAFETY: the CPU has AVX2, checked above.
        unsafe { steps(&batch, black_box(&view), black_box(&s), &c1, &c2) }
    });
}

/// The perturbed step with the full models sampled at all four stages (no expansion).
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step_titan_env_perturbed_full_sampling(bencher: divan::Bencher) {
    let env = titan_env::Environment::nominal();
    let pert = default_perturbation();
    let model = setup().0.with_step_s(SCENARIO_STEP_S);
    bench_step(
        bencher,
        &model,
        SCENARIO_STEP_S,
        12.34,
        &env.sampler(Some(&pert)),
    );
}

/// Not titan-sim code: a probe of the host's state, to read the other benches by. Eight
/// independent chains of 125 scalar multiplies (`mulsd`, 1000 in all). A core of this VM's
/// generation (two FP ports, 4-cycle latency) completes two per cycle when its other
/// hyperthread is idle, ~130 ns at 3.9 GHz; a busy co-tenant there halves the rate
/// (docs/PERFORMANCE.md, the host).
#[cfg(target_arch = "x86_64")]
#[divan::bench(sample_count = 200, sample_size = 500)]
fn host_fp_canary(bencher: divan::Bencher) {
    bencher.bench_local(|| {
        let mut x = black_box([1.0_f64; 8]);
        let m = black_box(1.000_000_000_1_f64);
        for _ in 0..125 {
            // SAFETY: register-only multiplies, no memory access or flags.
            unsafe {
                std::arch::asm!(
                    "mulsd {0}, {m}", "mulsd {1}, {m}", "mulsd {2}, {m}", "mulsd {3}, {m}",
                    "mulsd {4}, {m}", "mulsd {5}, {m}", "mulsd {6}, {m}", "mulsd {7}, {m}",
                    inout(xmm_reg) x[0], inout(xmm_reg) x[1], inout(xmm_reg) x[2],
                    inout(xmm_reg) x[3], inout(xmm_reg) x[4], inout(xmm_reg) x[5],
                    inout(xmm_reg) x[6], inout(xmm_reg) x[7], m = in(xmm_reg) m,
                    options(pure, nomem, nostack),
                );
            }
        }
        x
    });
}

/// One period of the scenario files' default 10 Hz GNC, s: the plain step between two ticks.
const SCENARIO_STEP_S: f64 = 0.1;

fn main() {
    divan::main();
}

/// The multibody model of the setup vehicle with the default `kind` joint, in the rigid
/// configuration of the setup state.
fn multibody_setup(
    kind: parafoil_dyn::JointKind,
) -> (parafoil_dyn::Multibody, parafoil_dyn::MultibodyState) {
    let (rigid, s) = setup();
    let mb = parafoil_dyn::Multibody::new(
        rigid.vehicle().params(),
        parafoil_dyn::JointParams::new(kind),
    )
    .unwrap();
    let m = mb.from_rigid(&s);
    (mb, m)
}

/// One 9-DOF multibody RK4 step in the inline environment: compare `rk4_step` (the rigid
/// 6-DOF step of the same vehicle, state and command) in the same run.
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step_multibody_9dof(bencher: divan::Bencher) {
    let (mb, s) = multibody_setup(parafoil_dyn::JointKind::NineDof);
    let cmd = Controls::new(0.3, 0.1);
    bencher.bench_local(|| {
        mb.step(
            black_box(&s),
            black_box(&cmd),
            0.0,
            DEFAULT_STEP_S,
            black_box(&BenchEnv),
        )
    });
}

/// One 8-DOF multibody RK4 step (the 9-DOF system projected on relative yaw).
#[divan::bench(sample_count = 200, sample_size = 500)]
fn rk4_step_multibody_8dof(bencher: divan::Bencher) {
    let (mb, s) = multibody_setup(parafoil_dyn::JointKind::EightDof);
    let cmd = Controls::new(0.3, 0.1);
    bencher.bench_local(|| {
        mb.step(
            black_box(&s),
            black_box(&cmd),
            0.0,
            DEFAULT_STEP_S,
            black_box(&BenchEnv),
        )
    });
}
