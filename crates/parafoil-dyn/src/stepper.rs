//! The 6-DOF RK4 step ([`crate::rk4`] over [`Kinematics`]) for a batch of vehicles, one per
//! lane of a [`Real`] type; one vehicle is the batch of one `f64` lane, which is what
//! [`SixDof::step`](crate::SixDof::step) and its siblings run. Two forms: a whole step under one command, and a
//! step across a control tick at its midpoint ([`VehicleBatch::begin_across_tick`],
//! [`HalfStep::finish`]).
//!
//! The stage states, derivatives and the RK4 combination stay in lanes from the step's start
//! to its end; only the environment is sampled per lane (each vehicle has its own time,
//! position and perturbation state), and the mass matrix is factored per lane once per step
//! at the step-start density. Every lane performs the one-vehicle step's operations in the
//! same order, so lane `i` of a batch is bit-identical to vehicle `i` stepped alone (tests
//! below): a Monte Carlo may fly its runs in batches without any run depending on the others.
//!
//! Actuator deflections advance once per step (or once per half step across a tick) with the
//! exact first-order lag response ([`crate::actuator`]), and the stages take the deflection at
//! their time: linear across a whole step; across a tick the middle stages take the
//! midpoint's deflection and the last stage the one at the step's end after the second
//! command's half period.

use titan_env::{EnvSample, EnvSampler};

use crate::actuator::Controls;
use crate::equations::{StageEnv, StageRates, StageState, derivative, rotation_body_to_ned};
use crate::mass_matrix::{MassAtDensity, MassModel, valid_density};
use crate::params::ActuatorParams;
use crate::real::{M3, Real, V3, per_lane};
use crate::rk4::{Integrable, RightHandSide, Rk4Midpoint, Stage};
use crate::state::SixDofState;
use crate::vehicle_constants::VehicleConstants;

/// The integrated state of a stage, per lane ([`crate::SixDofState`] without the deflection):
/// NED position (m), body velocity (m/s), attitude quaternion `[x, y, z, w]` (possibly off
/// unit norm within a step), body rates (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics<T> {
    pos: V3<T>,
    vel: V3<T>,
    quat: [T; 4],
    rates: V3<T>,
}

impl<T: Real> Kinematics<T> {
    /// Lane `i` from `states[i]`.
    #[inline(always)]
    fn pack(states: &[&SixDofState]) -> Self {
        let q = |i: usize| states[i].attitude.quaternion().coords;
        Self {
            pos: V3::pack(|i| states[i].position_ned_m.into()),
            vel: V3::pack(|i| states[i].velocity_body_m_s.into()),
            quat: [
                T::from_lanes(|i| q(i)[0]),
                T::from_lanes(|i| q(i)[1]),
                T::from_lanes(|i| q(i)[2]),
                T::from_lanes(|i| q(i)[3]),
            ],
            rates: V3::pack(|i| states[i].rates_body_rad_s.into()),
        }
    }

    /// Lane `i` as a state with `deflection`.
    #[inline(always)]
    fn lane(&self, i: usize, deflection: Controls) -> SixDofState {
        let q = nalgebra::Quaternion::new(
            self.quat[3].lane(i),
            self.quat[0].lane(i),
            self.quat[1].lane(i),
            self.quat[2].lane(i),
        );
        SixDofState {
            position_ned_m: self.pos.lane(i),
            velocity_body_m_s: self.vel.lane(i),
            attitude: nalgebra::UnitQuaternion::new_unchecked(q),
            rates_body_rad_s: self.rates.lane(i),
            deflection,
        }
    }
}

impl<T: Real> Integrable for Kinematics<T> {
    type Real = T;
    type Derivative = StageRates<T>;

    #[inline(always)]
    fn advance(&self, d: &StageRates<T>, h: T) -> Self {
        Self {
            pos: self.pos.add(d.position_rate.scale(h)),
            vel: self.vel.add(d.velocity_rate.scale(h)),
            quat: [
                self.quat[0] + d.quat_rate[0] * h,
                self.quat[1] + d.quat_rate[1] * h,
                self.quat[2] + d.quat_rate[2] * h,
                self.quat[3] + d.quat_rate[3] * h,
            ],
            rates: self.rates.add(d.rates_rate.scale(h)),
        }
    }

    /// The quaternion scaled to unit norm, with nalgebra's association of the squared norm
    /// ((x^2 + z^2) + (y^2 + w^2)), so one vehicle gets nalgebra's bits.
    #[inline(always)]
    fn renormalize(self) -> Self {
        let [x, y, z, w] = self.quat;
        let n = ((x * x + z * z) + (y * y + w * w)).sqrt();
        let inv = T::splat(1.0) / n;
        Self {
            quat: self.quat.map(|c| c * inv),
            ..self
        }
    }
}

/// The vehicles of one batch, packed once: lane `i` flies the vehicle of lane `i` of
/// [`VehicleBatch::pack`] (or of `models[i]`, [`VehicleBatch::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleBatch<T, const N: usize> {
    constants: VehicleConstants<T>,
    mass: MassModel<T>,
    /// Each lane's actuator.
    actuators: [ActuatorParams; N],
    /// The step each lane's actuator lag factor is cached for, s, and the factor.
    cached_decay: [(f64, f64); N],
}

impl VehicleBatch<f64, 1> {
    /// The batch of one vehicle: its constants, mass model and actuator, with the actuator's
    /// lag factor `decay` over steps of `step_s` (s).
    pub(crate) fn single(
        constants: VehicleConstants<f64>,
        mass: MassModel<f64>,
        actuator: ActuatorParams,
        step_s: f64,
        decay: f64,
    ) -> Self {
        Self {
            constants,
            mass,
            actuators: [actuator],
            cached_decay: [(step_s, decay)],
        }
    }

    /// [`VehicleBatch::begin_across_tick`] for the one vehicle, compiled once per
    /// environment type rather than inlined into each caller: single runs are not the
    /// campaign's hot path, and each inlined copy of the right-hand side costs compile time.
    #[inline(never)]
    pub fn begin_one<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        first_half: &E,
        first: &EnvSample,
    ) -> Option<HalfStep<f64, 1>> {
        self.begin_across_tick([state], &[*command], [t_s], dt_s, [first_half], [first])
    }

    /// The vehicle's constants.
    pub(crate) fn constants(&self) -> &VehicleConstants<f64> {
        &self.constants
    }

    /// The vehicle's mass model.
    pub(crate) fn mass_model(&self) -> &MassModel<f64> {
        &self.mass
    }
}

impl<T: Real, const N: usize> VehicleBatch<T, N> {
    /// The batch of `singles`, lane `i` flying the vehicle of `singles[i]`. Panics if `N` is
    /// not the lane count of `T` (a programming error, not an input).
    pub fn pack(singles: [&VehicleBatch<f64, 1>; N]) -> Self {
        assert_eq!(N, T::LANES, "one vehicle per lane");
        Self {
            constants: VehicleConstants::pack(|i| &singles[i].constants),
            mass: MassModel::pack(|i| &singles[i].mass),
            actuators: per_lane(singles[0].actuators[0], |i| singles[i].actuators[0]),
            cached_decay: per_lane(singles[0].cached_decay[0], |i| singles[i].cached_decay[0]),
        }
    }

    /// Lane `i`'s actuator lag factor over `dt_s` (s), from the cache for the cached step.
    #[inline(always)]
    fn decay(&self, i: usize, dt_s: f64) -> f64 {
        let (step_s, decay) = self.cached_decay[i];
        if dt_s == step_s {
            decay
        } else {
            self.actuators[i].decay(dt_s)
        }
    }

    /// The step-start inertial data of every lane at the densities of `first`, or None if any
    /// lane's density is negative or not finite or its mass matrix not positive definite.
    #[inline(always)]
    fn mass_at_start(&self, first: &[&EnvSample; N]) -> Option<MassAtDensity<T>> {
        if !first.iter().all(|e| valid_density(e.density_kg_m3)) {
            return None;
        }
        let (mass, spd) = self
            .mass
            .at_density(T::from_lanes(|i| first[i].density_kg_m3));
        spd.then_some(mass)
    }

    /// The derivative at `stage` of state `k`, lane `i` at time `t_s[i]` plus the stage's
    /// offset (s) with deflection `deflection[i]`: in the environment `at_start` for stage 1
    /// (the samples at the step's start, which the caller has), else sampling `env[i]` there.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage<E: EnvSampler + ?Sized>(
        &self,
        stage: Stage,
        k: &Kinematics<T>,
        t_s: &[f64; N],
        deflection: &[Controls; N],
        env: &[&E; N],
        at_start: Option<&StageEnv<T>>,
        mass: &MassAtDensity<T>,
    ) -> StageRates<T> {
        let r_nb = rotation_body_to_ned(&k.quat);
        if let (1, Some(at_start)) = (stage.index, at_start) {
            return self.eval(k, &r_nb, deflection, at_start, mass);
        }
        let v_ned = r_nb.mul(&k.vel);
        let zero = V3::new(0.0, 0.0, 0.0);
        let none = StageEnv {
            density: 0.0,
            gravity: zero,
            wind: zero,
            wind_rate: zero,
        };
        let mut samples = [none; N];
        for (i, sample) in samples.iter_mut().enumerate() {
            let t = t_s[i] + stage.offset_s;
            *sample = StageEnv::from(&env[i].sample(t, &k.pos.lane(i), &v_ned.lane(i)));
        }
        self.eval(k, &r_nb, deflection, &StageEnv::pack(|i| samples[i]), mass)
    }

    /// The derivative at stage state `k` with rotation `r_nb` (of `k.quat`) in the
    /// environment `env`.
    #[inline(always)]
    fn eval(
        &self,
        k: &Kinematics<T>,
        r_nb: &M3<T>,
        deflection: &[Controls; N],
        env: &StageEnv<T>,
        mass: &MassAtDensity<T>,
    ) -> StageRates<T> {
        let stage = StageState {
            velocity: k.vel,
            rates: k.rates,
            quat: k.quat,
            deflection: [
                T::from_lanes(|i| deflection[i].delta_a),
                T::from_lanes(|i| deflection[i].delta_s),
            ],
        };
        derivative(&self.constants, &stage, r_nb, env, mass)
    }

    /// One RK4 step of `dt_s` (s) for every lane under one command each: lane `i` steps
    /// `states[i]` of lane `i`'s vehicle from `t_s[i]` (s) with `commands[i]` (fractions of full
    /// deflection), sampling `env[i]` at each stage's time, position and NED velocity;
    /// `first[i]` must be `env[i]`'s sample at the step's start. None if any lane's
    /// step-start density is negative or not finite.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn step<E: EnvSampler + ?Sized>(
        &self,
        states: [&SixDofState; N],
        commands: &[Controls; N],
        t_s: [f64; N],
        dt_s: f64,
        env: [&E; N],
        first: [&EnvSample; N],
    ) -> Option<[SixDofState; N]> {
        let mass = self.mass_at_start(&first)?;
        let d_start: [Controls; N] = per_lane(Controls::NEUTRAL, |i| states[i].deflection);
        let d_end: [Controls; N] = per_lane(Controls::NEUTRAL, |i| {
            let decay = self.decay(i, dt_s);
            self.actuators[i].advance_with_decay(&d_start[i], &commands[i], dt_s, decay)
        });
        let inv_dt = if dt_s != 0.0 { 1.0 / dt_s } else { 0.0 };
        // Each lane's deflection at `stage`: linear between the step's ends.
        let deflection_at = |stage: Stage| -> [Controls; N] {
            if stage.index == 1 {
                return d_start;
            }
            per_lane(Controls::NEUTRAL, |i| {
                let t = t_s[i] + stage.offset_s;
                d_start[i].lerp(&d_end[i], (t - t_s[i]) * inv_dt)
            })
        };
        let kin = Kinematics::pack(&states);
        let at_start = StageEnv::pack(|i| StageEnv::from(first[i]));
        // One closure for both halves: its body, the whole right-hand side, stays one function
        // that both call, compiled for the baseline (a whole step is not the campaign's hot
        // path, which steps across ticks in `Stages`).
        let mut stage = |stage: Stage, k: &Kinematics<T>| {
            let deflection = deflection_at(stage);
            self.stage(stage, k, &t_s, &deflection, &env, Some(&at_start), &mass)
        };
        let next = Rk4Midpoint::begin(&kin, dt_s, &mut stage).finish(&mut stage);
        Some(per_lane(SixDofState::nan(), |i| next.lane(i, d_end[i])))
    }

    /// The first half of an RK4 step across a control tick for every lane: lane `i` steps
    /// `states[i]` of lane `i`'s vehicle from `t_s[i]` (s) by `dt_s` (s, the same for all lanes)
    /// with `commands[i]` until the midpoint, sampling `first_half[i]` (`first[i]` must be its
    /// sample at the step's start). None if any lane's step-start density is negative or not
    /// finite (step those lanes alone: their results are then non-finite).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn begin_across_tick<E: EnvSampler + ?Sized>(
        &self,
        states: [&SixDofState; N],
        commands: &[Controls; N],
        t_s: [f64; N],
        dt_s: f64,
        first_half: [&E; N],
        first: [&EnvSample; N],
    ) -> Option<HalfStep<T, N>> {
        let mass = self.mass_at_start(&first)?;
        let half = 0.5 * dt_s;
        let decay: [f64; N] = per_lane(0.0, |i| self.decay(i, half));
        let d_mid: [Controls; N] = per_lane(Controls::NEUTRAL, |i| {
            let actuator = &self.actuators[i];
            actuator.advance_with_decay(&states[i].deflection, &commands[i], half, decay[i])
        });
        let d_start: [Controls; N] = per_lane(Controls::NEUTRAL, |i| states[i].deflection);
        let kin = Kinematics::pack(&states);
        let at_start = StageEnv::pack(|i| StageEnv::from(first[i]));
        let mut stages = Stages {
            batch: self,
            t_s: &t_s,
            deflection: Deflection {
                before: &d_start,
                from: &d_mid,
                from_stage: 2,
            },
            env: &first_half,
            at_start: Some(&at_start),
            mass: &mass,
        };
        let rk4 = Rk4Midpoint::begin(&kin, dt_s, &mut stages);
        Some(HalfStep {
            rk4,
            mass,
            d_mid,
            t_s,
            decay,
        })
    }
}

/// Each lane's actuator deflection at the stages of one half step: `before` up to the stage
/// before `from_stage`, `from` from stage `from_stage` on.
#[derive(Clone, Copy)]
struct Deflection<'a, const N: usize> {
    before: &'a [Controls; N],
    from: &'a [Controls; N],
    from_stage: u8,
}

/// The batch's right-hand side over the stages of one half step across a tick:
/// [`VehicleBatch::stage`] with its arguments. Its `eval` is always inlined, so that the
/// function that steps the lanes (compiled for AVX2 with four of them) compiles the whole 6-DOF
/// right-hand side with its own instruction set.
struct Stages<'a, T, const N: usize, E: ?Sized> {
    batch: &'a VehicleBatch<T, N>,
    t_s: &'a [f64; N],
    deflection: Deflection<'a, N>,
    env: &'a [&'a E; N],
    at_start: Option<&'a StageEnv<T>>,
    mass: &'a MassAtDensity<T>,
}

impl<T: Real, const N: usize, E: EnvSampler + ?Sized> RightHandSide<Kinematics<T>>
    for Stages<'_, T, N, E>
{
    #[inline(always)]
    fn eval(&mut self, stage: Stage, k: &Kinematics<T>) -> StageRates<T> {
        let d = self.deflection;
        let deflection = if stage.index < d.from_stage {
            d.before
        } else {
            d.from
        };
        self.batch.stage(
            stage,
            k,
            self.t_s,
            deflection,
            self.env,
            self.at_start,
            self.mass,
        )
    }
}

/// The first halves of a batch of RK4 steps across a control tick
/// ([`VehicleBatch::begin_across_tick`]), lane `i` for vehicle `i`.
#[derive(Debug, Clone, Copy)]
pub struct HalfStep<T: Real, const N: usize> {
    rk4: Rk4Midpoint<Kinematics<T>>,
    mass: MassAtDensity<T>,
    d_mid: [Controls; N],
    t_s: [f64; N],
    decay: [f64; N],
}

impl<T: Real, const N: usize> HalfStep<T, N> {
    /// Time of lane `i`'s midpoint, s.
    #[inline]
    pub fn midpoint_time_s(&self, i: usize) -> f64 {
        self.t_s[i] + 0.5 * self.rk4.dt_s()
    }

    /// Every lane's midpoint state ([`Rk4Midpoint::midpoint`], with the deflection there).
    #[inline(always)]
    pub fn midpoints(&self) -> [SixDofState; N] {
        let mid = self.rk4.midpoint();
        per_lane(SixDofState::nan(), |i| mid.lane(i, self.d_mid[i]))
    }

    /// Completes every lane's step: lane `i` with `commands[i]` over the second half and the
    /// environment `second_half[i]` for the last two stages. `batch` must be the one that
    /// began the steps.
    #[inline(always)]
    pub fn finish<E: EnvSampler + ?Sized>(
        &self,
        batch: &VehicleBatch<T, N>,
        second_half: [&E; N],
        commands: &[Controls; N],
    ) -> [SixDofState; N] {
        let half = 0.5 * self.rk4.dt_s();
        let d_end: [Controls; N] = per_lane(Controls::NEUTRAL, |i| {
            let actuator = &batch.actuators[i];
            actuator.advance_with_decay(&self.d_mid[i], &commands[i], half, self.decay[i])
        });
        // The third stage keeps the midpoint's deflection, the fourth takes the step end's.
        let next = self.rk4.finish(&mut Stages {
            batch,
            t_s: &self.t_s,
            deflection: Deflection {
                before: &self.d_mid,
                from: &d_end,
                from_stage: 4,
            },
            env: &second_half,
            at_start: None,
            mass: &self.mass,
        });
        per_lane(SixDofState::nan(), |i| next.lane(i, d_end[i]))
    }
}

impl HalfStep<f64, 1> {
    /// [`HalfStep::finish`] for the one vehicle, out of line like
    /// [`VehicleBatch::begin_one`].
    #[inline(never)]
    pub fn finish_one<E: EnvSampler + ?Sized>(
        &self,
        batch: &VehicleBatch<f64, 1>,
        second_half: &E,
        command: &Controls,
    ) -> SixDofState {
        let [next] = self.finish(batch, [second_half], &[*command]);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::F64x2;
    use crate::{SixDof, trim};
    use nalgebra::{UnitQuaternion, Vector3};

    /// The lane tests' two different vehicles, at the runner's 0.1 s actuator period.
    fn models() -> [SixDof; 2] {
        crate::equations::tests::models().map(|m| m.with_step_s(0.1))
    }

    /// An environment whose wind varies in time and space, so that stage positions and times
    /// matter to the bit.
    struct Shear(f64);

    impl EnvSampler for Shear {
        fn sample(&self, t: f64, p: &Vector3<f64>, v: &Vector3<f64>) -> EnvSample {
            let h = -p.z;
            EnvSample {
                density_kg_m3: 5.43 * (-h / 19_500.0).exp(),
                gravity_ned_m_s2: Vector3::new(1e-5 * p.x, -1e-5 * p.y, 1.35),
                wind_ned_m_s: Vector3::new(
                    self.0 * (0.3 * t).sin(),
                    1.0 + 1e-4 * h,
                    0.1 * (p.x * 1e-2).cos(),
                ),
                wind_rate_ned_m_s2: Vector3::new(0.3 * self.0 * (0.3 * t).cos(), -1e-3 * v.z, 0.0),
            }
        }
    }

    /// 300 steps of two vehicles in the lanes of [`F64x2`] against each stepped alone with
    /// [`SixDof::begin_across_tick`] and [`crate::AcrossTick::finish`], bit for bit, with
    /// different commands per lane and per half, different times and different environments.
    #[test]
    fn lanes_step_like_each_vehicle_alone() {
        let m = models();
        let batch: VehicleBatch<F64x2, 2> = VehicleBatch::new([&m[0], &m[1]]);
        let mut states = [0, 1].map(|i| {
            let mut s = trim(&m[i], 3.6, 1.35, &Controls::NEUTRAL).unwrap().state;
            s.position_ned_m = Vector3::new(100.0 * i as f64, -50.0, -8_000.0 - 500.0 * i as f64);
            s
        });
        states[1].attitude = UnitQuaternion::from_euler_angles(0.15, 0.05, 2.5);
        states[1].rates_body_rad_s = Vector3::new(0.1, -0.05, 0.1);
        let mut alone = states;
        let envs = [Shear(0.5), Shear(-1.0)];
        let (dt, mut t) = (0.2, [0.0, 1234.5]);
        for n in 0..300 {
            let c1 = [
                Controls::new(0.3 * (n as f64 * 0.05).sin(), 0.1),
                Controls::new(-0.6, 0.4 * (n % 7) as f64 / 7.0),
            ];
            let c2 = [
                Controls::new(c1[0].delta_a - 0.1, 0.0),
                Controls::new(0.5, 0.2),
            ];
            let first: [EnvSample; 2] = std::array::from_fn(|i| {
                envs[i].sample(
                    t[i],
                    &states[i].position_ned_m,
                    &states[i].velocity_ned_m_s(),
                )
            });
            let half = batch
                .begin_across_tick(
                    [&states[0], &states[1]],
                    &c1,
                    t,
                    dt,
                    [&envs[0], &envs[1]],
                    [&first[0], &first[1]],
                )
                .unwrap();
            let mids = half.midpoints();
            states = half.finish(&batch, [&envs[1], &envs[0]], &c2);
            for i in 0..2 {
                let f =
                    envs[i].sample(t[i], &alone[i].position_ned_m, &alone[i].velocity_ned_m_s());
                let h = m[i]
                    .begin_across_tick(&alone[i], &c1[i], t[i], dt, &envs[i], &f)
                    .unwrap();
                assert_eq!(h.midpoint(), mids[i], "midpoint, lane {i}, step {n}");
                assert_eq!(half.midpoint_time_s(i), h.midpoint_time_s());
                alone[i] = h.finish(&m[i], &envs[1 - i], &c2[i]);
                assert!(alone[i].is_finite(), "lane {i} diverged at step {n}");
                assert_eq!(alone[i], states[i], "lane {i}, step {n}");
                t[i] += dt;
            }
        }
        // The two vehicles did fly differently.
        assert!((states[0].position_ned_m - states[1].position_ned_m).norm() > 100.0);
    }

    /// A lane with an invalid step-start density refuses the batch (the caller steps it
    /// alone, which reports it as non-finite).
    #[test]
    fn bad_density_refuses_the_batch() {
        let m = models();
        let batch: VehicleBatch<F64x2, 2> = VehicleBatch::new([&m[0], &m[1]]);
        let s = trim(&m[0], 3.6, 1.35, &Controls::NEUTRAL).unwrap().state;
        let env = Shear(0.0);
        let good = env.sample(0.0, &s.position_ned_m, &s.velocity_ned_m_s());
        let bad = EnvSample {
            density_kg_m3: f64::NAN,
            ..good
        };
        let c = [Controls::NEUTRAL; 2];
        assert!(
            batch
                .begin_across_tick([&s, &s], &c, [0.0; 2], 0.2, [&env, &env], [&good, &bad])
                .is_none()
        );
        assert!(
            batch
                .begin_across_tick([&s, &s], &c, [0.0; 2], 0.2, [&env, &env], [&good, &good])
                .is_some()
        );
    }
}
