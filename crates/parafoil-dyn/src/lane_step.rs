//! RK4 steps across a control tick ([`SixDof::begin_across_tick`], [`AcrossTick::finish`]) of
//! several vehicles at once, one per SIMD lane of a [`Real`] lane type: the stage states, the
//! derivatives and the RK4 combination stay in lanes from the step's start to its end. Only
//! the environment is sampled per lane (each vehicle has its own time, position and
//! perturbation state), and the mass matrix is factored per lane once per step.
//!
//! Every operation is the one-vehicle step's, in the same order, so lane `i` of a batch is
//! bit-identical to vehicle `i` stepped alone (tests below): a Monte Carlo may fly its runs in
//! batches without any run depending on the others.
//!
//! Cost (`cargo bench -p parafoil-dyn --bench dynamics -- across_tick`, this 2-core VM in its
//! slow state): two vehicles' steps in the lanes of [`lanes::F64x2`] take 1.9-2.0 us against
//! 2.4-2.7 us one after the other, 1.25x; the per-lane environment sampling and mass-matrix
//! factoring stay scalar. The Monte Carlo flies its runs through this (`titan_sim`'s batch
//! module: four lanes of [`lanes::F64x4`] compiled for AVX2 where the CPU has it).
//!
//! [`AcrossTick::finish`]: crate::AcrossTick::finish

use titan_env::{EnvSample, EnvSampler};

use crate::lanes::{
    self, DerivativeLanes, EnvLanes, M3, MassLanes, MassModel, Real, StageLanes, V3, VehicleLanes,
    per_lane,
};
use crate::sixdof::valid_density;
use crate::{Controls, SixDof, SixDofState};

/// The integrated state of a stage, per lane ([`crate::SixDofState`] without the deflection):
/// NED position (m), body velocity (m/s), attitude quaternion `[x, y, z, w]` (possibly off
/// unit norm within a step), body rates (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
struct KinLanes<T> {
    pos: V3<T>,
    vel: V3<T>,
    quat: [T; 4],
    rates: V3<T>,
}

impl<T: Real> KinLanes<T> {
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

    /// `self + h d` (the one-vehicle `Kin::advance`).
    #[inline(always)]
    fn advance(&self, d: &DerivativeLanes<T>, h: T) -> Self {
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
    /// ((x^2 + z^2) + (y^2 + w^2)).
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

    /// Lane `i` as a state with `deflection`.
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

/// The vehicle constants of one batch, packed once: lane `i` flies `models[i]` of
/// [`LaneVehicles::new`], and every call takes those models again (so that a caller may
/// hold the batch while it changes other parts of what owns the models).
#[derive(Debug, Clone, Copy)]
pub struct LaneVehicles<T, const N: usize> {
    vehicle: VehicleLanes<T>,
    mass: MassModel<T>,
}

impl<T: Real, const N: usize> LaneVehicles<T, N> {
    /// The batch of `models`, lane `i` flying `models[i]`. Panics if `N` is not the lane
    /// count of `T` (a programming error, not an input).
    pub fn new(models: [&SixDof; N]) -> Self {
        assert_eq!(N, T::LANES, "one model per lane");
        Self {
            vehicle: VehicleLanes::pack(|i| models[i].vehicle_lanes()),
            mass: MassModel::pack(|i| models[i].mass_model()),
        }
    }

    /// The derivative at stage state `k`, lane `i` at time `t_s[i]` (s) with deflection
    /// `deflection[i]`, sampling `env[i]` there.
    #[inline(always)]
    fn stage<E: EnvSampler + ?Sized>(
        &self,
        k: &KinLanes<T>,
        t_s: [f64; N],
        deflection: &[Controls; N],
        env: [&E; N],
        mass: &MassLanes<T>,
    ) -> DerivativeLanes<T> {
        let r_nb = lanes::rotation_body_to_ned(&k.quat);
        let v_ned = r_nb.mul(&k.vel);
        let zero = V3::new(0.0, 0.0, 0.0);
        let none = EnvLanes {
            density: 0.0,
            gravity: zero,
            wind: zero,
            wind_rate: zero,
        };
        let mut samples = [none; N];
        for (i, sample) in samples.iter_mut().enumerate() {
            *sample = EnvLanes::from(&env[i].sample(t_s[i], &k.pos.lane(i), &v_ned.lane(i)));
        }
        self.eval(k, &r_nb, deflection, &EnvLanes::pack(|i| samples[i]), mass)
    }

    #[inline(always)]
    fn eval(
        &self,
        k: &KinLanes<T>,
        r_nb: &M3<T>,
        deflection: &[Controls; N],
        env: &EnvLanes<T>,
        mass: &MassLanes<T>,
    ) -> DerivativeLanes<T> {
        let stage = StageLanes {
            velocity: k.vel,
            rates: k.rates,
            quat: k.quat,
            deflection: [
                T::from_lanes(|i| deflection[i].delta_a),
                T::from_lanes(|i| deflection[i].delta_s),
            ],
        };
        lanes::derivative(&self.vehicle, &stage, r_nb, env, mass)
    }

    /// [`SixDof::begin_across_tick`] for every lane: lane `i` steps `states[i]` of
    /// `models[i]` (the batch's models) from
    /// `t_s[i]` (s) by `dt_s` (s, the same for all lanes) with `commands[i]` until the
    /// midpoint, sampling `first_half[i]` (`first[i]` must be its sample at the step's start).
    /// None if any lane's step-start density is negative or not finite (step those lanes
    /// alone: their results are then non-finite).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn begin_across_tick<E: EnvSampler + ?Sized>(
        &self,
        models: [&SixDof; N],
        states: [&SixDofState; N],
        commands: &[Controls; N],
        t_s: [f64; N],
        dt_s: f64,
        first_half: [&E; N],
        first: [&EnvSample; N],
    ) -> Option<AcrossTickLanes<T, N>> {
        // SixDof::mass_matrix's checks, for every lane at once.
        if !first.iter().all(|e| valid_density(e.density_kg_m3)) {
            return None;
        }
        let (mass, spd) = self
            .mass
            .at_density(T::from_lanes(|i| first[i].density_kg_m3));
        if !spd {
            return None;
        }
        let half = 0.5 * dt_s;
        let decay: [f64; N] = per_lane(0.0, |i| models[i].decay(half));
        let d_mid: [Controls; N] = per_lane(Controls::NEUTRAL, |i| {
            let actuator = &models[i].vehicle().params().actuator;
            actuator.advance_with_decay(&states[i].deflection, &commands[i], half, decay[i])
        });
        let d_start: [Controls; N] = per_lane(Controls::NEUTRAL, |i| states[i].deflection);
        let kin = KinLanes::pack(&states);
        let r0 = lanes::rotation_body_to_ned(&kin.quat);
        let env0 = EnvLanes::pack(|i| EnvLanes::from(first[i]));
        let k1 = self.eval(&kin, &r0, &d_start, &env0, &mass);
        let t_half: [f64; N] = per_lane(0.0, |i| t_s[i] + half);
        let k2 = self.stage(
            &kin.advance(&k1, T::splat(half)),
            t_half,
            &d_mid,
            first_half,
            &mass,
        );
        Some(AcrossTickLanes {
            kin,
            k1,
            k2,
            mass,
            d_mid,
            t_s,
            dt_s,
            decay,
        })
    }
}

/// The first halves of a batch of RK4 steps across a control tick
/// ([`LaneVehicles::begin_across_tick`]), lane `i` for vehicle `i`.
#[derive(Debug, Clone, Copy)]
pub struct AcrossTickLanes<T, const N: usize> {
    kin: KinLanes<T>,
    k1: DerivativeLanes<T>,
    k2: DerivativeLanes<T>,
    mass: MassLanes<T>,
    d_mid: [Controls; N],
    t_s: [f64; N],
    dt_s: f64,
    decay: [f64; N],
}

impl<T: Real, const N: usize> AcrossTickLanes<T, N> {
    /// Time of lane `i`'s midpoint, s.
    pub fn midpoint_time_s(&self, i: usize) -> f64 {
        self.t_s[i] + 0.5 * self.dt_s
    }

    /// Every lane's midpoint state ([`crate::AcrossTick::midpoint`]).
    #[inline(always)]
    pub fn midpoints(&self) -> [SixDofState; N] {
        let q = T::splat(0.25 * self.dt_s);
        let mid = self
            .kin
            .advance(&self.k1, q)
            .advance(&self.k2, q)
            .renormalize();
        per_lane(SixDofState::nan(), |i| mid.lane(i, self.d_mid[i]))
    }

    /// Completes every lane's step ([`crate::AcrossTick::finish`]): lane `i` with
    /// `commands[i]` over the second half and the environment `second_half[i]` for the last
    /// two stages. `batch` and `models` must be those that began the steps.
    #[inline(always)]
    pub fn finish<E: EnvSampler + ?Sized>(
        &self,
        batch: &LaneVehicles<T, N>,
        models: [&SixDof; N],
        second_half: [&E; N],
        commands: &[Controls; N],
    ) -> [SixDofState; N] {
        let (kin, mass, dt_s) = (&self.kin, &self.mass, self.dt_s);
        let half = 0.5 * dt_s;
        let d_end: [Controls; N] = per_lane(Controls::NEUTRAL, |i| {
            let actuator = &models[i].vehicle().params().actuator;
            actuator.advance_with_decay(&self.d_mid[i], &commands[i], half, self.decay[i])
        });
        let y3 = kin.advance(&self.k2, T::splat(half));
        let t_half: [f64; N] = per_lane(0.0, |i| self.t_s[i] + half);
        let k3 = batch.stage(&y3, t_half, &self.d_mid, second_half, mass);
        let y4 = kin.advance(&k3, T::splat(dt_s));
        let t_end: [f64; N] = per_lane(0.0, |i| self.t_s[i] + dt_s);
        let k4 = batch.stage(&y4, t_end, &d_end, second_half, mass);
        let next = kin
            .advance(&self.k1, T::splat(dt_s / 6.0))
            .advance(&self.k2, T::splat(dt_s / 3.0))
            .advance(&k3, T::splat(dt_s / 3.0))
            .advance(&k4, T::splat(dt_s / 6.0))
            .renormalize();
        per_lane(SixDofState::nan(), |i| next.lane(i, d_end[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::F64x2;
    use crate::trim;
    use nalgebra::{UnitQuaternion, Vector3};

    /// The lane tests' two different vehicles, at the runner's 0.1 s actuator period.
    fn models() -> [SixDof; 2] {
        crate::lanes::tests::models().map(|m| m.with_step_s(0.1))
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
        let batch: LaneVehicles<F64x2, 2> = LaneVehicles::new([&m[0], &m[1]]);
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
                    [&m[0], &m[1]],
                    [&states[0], &states[1]],
                    &c1,
                    t,
                    dt,
                    [&envs[0], &envs[1]],
                    [&first[0], &first[1]],
                )
                .unwrap();
            let mids = half.midpoints();
            states = half.finish(&batch, [&m[0], &m[1]], [&envs[1], &envs[0]], &c2);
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
        let batch: LaneVehicles<F64x2, 2> = LaneVehicles::new([&m[0], &m[1]]);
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
                .begin_across_tick(
                    [&m[0], &m[1]],
                    [&s, &s],
                    &c,
                    [0.0; 2],
                    0.2,
                    [&env, &env],
                    [&good, &bad]
                )
                .is_none()
        );
        assert!(
            batch
                .begin_across_tick(
                    [&m[0], &m[1]],
                    [&s, &s],
                    &c,
                    [0.0; 2],
                    0.2,
                    [&env, &env],
                    [&good, &good]
                )
                .is_some()
        );
    }
}
