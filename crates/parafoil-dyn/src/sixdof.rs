//! The 6-DOF parafoil-payload model: its state ([`SixDofState`]), the model ([`SixDof`]: a
//! [`Vehicle`] with its equations of motion, [`crate::equations`]) and the one-vehicle forms of
//! the RK4 step ([`crate::stepper`]).
//!
//! # Integration
//!
//! Fixed-step RK4 ([`crate::rk4`]) on position (NED), body velocity, raw quaternion components
//! and body rates; the quaternion is renormalised after each step. The mass matrix is built and
//! factored once per step at the step-start density (it changes by ~1e-5 relative per step),
//! used by all four stages for the inertial terms; the aerodynamic and buoyancy loads use each
//! stage's own environment sample. Actuator deflections advance once per step
//! ([`crate::actuator`]) and are interpolated linearly across the stages.
//!
//! One vehicle is the one-lane case of the batch stepper, so a vehicle flown alone and the same
//! vehicle flown in a lane of a Monte Carlo batch perform the same operations. The instruction
//! set is the caller's choice: the library compiles for the target's baseline, and a campaign
//! driver may call these functions from code compiled for a wider one (they inline into it).
//!
//! [`SixDof::kinetic_energy_j`] and [`SixDof::momentum_ned`] use the full 6x6 matrices rather
//! than the structured forms of the derivative, so the conservation tests compare two
//! independent codings.

use nalgebra::{Quaternion, Vector3, Vector6};
use titan_env::{EnvSample, EnvSampler};

use crate::actuator::Controls;
use crate::aero::{AeroOutput, aerodynamics_with};
use crate::equations::{StageEnv, StageState, derivative, rotation_body_to_ned};
use crate::error::DynError;
use crate::mass_matrix::{MassMatrix, MassModel};
use crate::params::VehicleParams;
use crate::real::{Real, per_lane};
pub use crate::state::SixDofState;
use crate::stepper::{HalfStep, VehicleBatch};
use crate::vehicle::Vehicle;
use crate::vehicle_constants::VehicleConstants;

/// Default integration step, s.
///
/// * Accuracy: a 5 km turning descent in the exponential atmosphere lands 5 mm from the same
///   descent at half the step (`tests/dynamics/step_size.rs`, requirement 1 m).
/// * Stability: the fastest root of the linearised model is ~ -11 /s at the surface (a
///   yaw/sideslip subsidence, [`crate::linearize()`]), so |λ dt| = 0.55, well inside RK4's
///   real-axis limit of 2.79, and the 2 s pitch pendulum is resolved with 40 steps per period
///   for the attitude motion the sensors see.
/// * It divides the 10 Hz GNC period.
pub const DEFAULT_STEP_S: f64 = 0.05;

/// Time derivative of the integrated part of [`SixDofState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofDerivative {
    /// Ground velocity of B in NED, m/s.
    pub position_rate_ned_m_s: Vector3<f64>,
    /// Rate of change of the body-frame velocity components, m/s^2.
    pub velocity_rate_body_m_s2: Vector3<f64>,
    /// Rate of change of the attitude quaternion's components, 1/s: 1/2 q (0, w).
    pub attitude_rate: Quaternion<f64>,
    /// Angular acceleration, body frame, rad/s^2.
    pub rates_rate_body_rad_s2: Vector3<f64>,
}

impl SixDofDerivative {
    /// [dv/dt; dw/dt] stacked, m/s^2 and rad/s^2.
    #[inline]
    pub fn generalized_acceleration(&self) -> Vector6<f64> {
        Vector6::new(
            self.velocity_rate_body_m_s2.x,
            self.velocity_rate_body_m_s2.y,
            self.velocity_rate_body_m_s2.z,
            self.rates_rate_body_rad_s2.x,
            self.rates_rate_body_rad_s2.y,
            self.rates_rate_body_rad_s2.z,
        )
    }
}

#[inline]
fn split(v: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}

#[inline]
fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// The 6-DOF parafoil-payload model: a [`Vehicle`] plus its equations of motion.
#[derive(Debug, Clone, PartialEq)]
pub struct SixDof {
    vehicle: Vehicle,
    /// The vehicle's constants, mass model and actuator as the stepper reads them (a batch of
    /// one), with the actuator lag factor cached for steps of [`DEFAULT_STEP_S`] unless set
    /// with [`SixDof::with_step_s`]: the common step needs no exp.
    single: VehicleBatch<f64, 1>,
}

impl SixDof {
    /// Model of an already validated vehicle.
    pub fn from_vehicle(vehicle: Vehicle) -> Self {
        Self::with_cached_step(vehicle, DEFAULT_STEP_S)
    }

    fn with_cached_step(vehicle: Vehicle, step_s: f64) -> Self {
        let cached_step_decay = vehicle.params().actuator.decay(step_s);
        Self {
            single: VehicleBatch::single(
                VehicleConstants::of(&vehicle),
                MassModel::of(&vehicle),
                vehicle.params().actuator,
                step_s,
                cached_step_decay,
            ),
            vehicle,
        }
    }

    /// The same model, with per-step constants cached for steps of `step_s` (s): a pure
    /// speed-up for a loop that calls [`SixDof::step`] with that step (any step still works).
    pub fn with_step_s(self, step_s: f64) -> Self {
        Self::with_cached_step(self.vehicle, step_s)
    }

    /// Validates `params` and builds the model.
    ///
    /// # Errors
    /// [`DynError::InvalidParameter`] naming the offending field.
    pub fn new(params: &VehicleParams) -> Result<Self, DynError> {
        Ok(Self::from_vehicle(Vehicle::new(params)?))
    }

    /// The vehicle.
    #[inline]
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The model as the stepper flies it: the batch of one `f64` lane.
    #[inline]
    pub fn as_batch(&self) -> &VehicleBatch<f64, 1> {
        &self.single
    }

    /// The vehicle's mass properties as [`SixDof::mass_matrix`] builds on them
    /// ([`MassModel::pack`] combines several models' into lanes).
    #[inline]
    pub fn mass_model(&self) -> &MassModel<f64> {
        self.single.mass_model()
    }

    /// The vehicle's constants as the equations of motion read them
    /// ([`VehicleConstants::pack`] combines several models' into lanes).
    #[inline]
    pub fn constants(&self) -> &VehicleConstants<f64> {
        self.single.constants()
    }

    /// Mass matrices at `density_kg_m3` (kg/m^3) and the factor of their sum.
    ///
    /// # Errors
    /// [`DynError::InvalidArgument`] if the density is negative or not finite (the matrix is
    /// positive definite for every density >= 0).
    #[inline]
    pub fn mass_matrix(&self, density_kg_m3: f64) -> Result<MassMatrix, DynError> {
        self.mass_model().matrix_at(density_kg_m3)
    }

    /// Aerodynamic loads and air data for `state` in the environment `env` (for logging).
    #[inline]
    pub fn aero(&self, state: &SixDofState, env: &EnvSample) -> AeroOutput {
        let v_r =
            state.velocity_body_m_s - state.attitude.inverse_transform_vector(&env.wind_ned_m_s);
        aerodynamics_with(
            self.constants(),
            &v_r,
            &state.rates_body_rad_s,
            &state.deflection,
            env.density_kg_m3,
        )
    }

    /// Time derivative of `state` (with its own `deflection`) in the environment sample `env`,
    /// factoring the mass matrix at `env.density_kg_m3`. For trim, linearisation and tests;
    /// [`SixDof::step`] factors once per step instead. Non-finite if the density is invalid.
    pub fn derivative(&self, state: &SixDofState, env: &EnvSample) -> SixDofDerivative {
        match self.mass_matrix(env.density_kg_m3) {
            Ok(mass) => self.derivative_with(state, &state.deflection, env, &mass),
            Err(_) => {
                let n = Vector3::repeat(f64::NAN);
                SixDofDerivative {
                    position_rate_ned_m_s: n,
                    velocity_rate_body_m_s2: n,
                    attitude_rate: Quaternion::new(f64::NAN, f64::NAN, f64::NAN, f64::NAN),
                    rates_rate_body_rad_s2: n,
                }
            }
        }
    }

    /// Time derivative of `state` with actual deflections `deflection`, environment sample
    /// `env` and a precomputed mass matrix `mass` (which may be at a slightly different density
    /// than `env`: inertial terms use `mass`, loads use `env`).
    pub fn derivative_with(
        &self,
        state: &SixDofState,
        deflection: &Controls,
        env: &EnvSample,
        mass: &MassMatrix,
    ) -> SixDofDerivative {
        let stage = StageState::of(state, deflection);
        let d = derivative(
            self.constants(),
            &stage,
            &rotation_body_to_ned(&stage.quat),
            &StageEnv::from(env),
            mass.parts(),
        );
        let [qx, qy, qz, qw] = d.quat_rate;
        SixDofDerivative {
            position_rate_ned_m_s: d.position_rate.into(),
            velocity_rate_body_m_s2: d.velocity_rate.into(),
            attitude_rate: Quaternion::new(qw, qx, qy, qz),
            rates_rate_body_rad_s2: d.rates_rate.into(),
        }
    }

    /// One RK4 step of `dt_s` (s, > 0; [`DEFAULT_STEP_S`] recommended) from `state` at time
    /// `t_s` (s) with the deflection command `command` held over the step, sampling `env` at
    /// each stage's time, position and NED velocity. Allocation-free. Returns a non-finite state
    /// if the step-start density is negative or not finite (the runner reports that as a failed
    /// run).
    #[inline]
    pub fn step<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
    ) -> SixDofState {
        let q = state.attitude.quaternion();
        let r0 = rotation_body_to_ned(&[q.i, q.j, q.k, q.w]);
        let v_ned = r0.mul(&state.velocity_body_m_s.into());
        let first = env.sample(t_s, &state.position_ned_m, &v_ned.into());
        self.step_from(state, command, t_s, dt_s, env, &first)
    }

    /// [`SixDof::step`] with the first stage's environment sample supplied by the caller:
    /// `first` must be `env.sample(t_s, &state.position_ned_m, &state.velocity_ned_m_s())`
    /// (a loop that already sampled there, e.g. for its sensors, saves one sample per step).
    #[inline]
    pub fn step_from<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
        first: &EnvSample,
    ) -> SixDofState {
        match self
            .single
            .step([state], &[*command], [t_s], dt_s, [env], [first])
        {
            Some([next]) => next,
            None => SixDofState::nan(),
        }
    }

    /// One RK4 step of `dt_s` (s) from `state` at `t_s` (s) across a control tick at its
    /// midpoint, in one call: [`SixDof::begin_across_tick`] with `first_half` (`first` must be
    /// its sample at the step's start), `mid_tick` given the midpoint state
    /// ([`AcrossTick::midpoint`]) returning the command for the second half, then
    /// [`AcrossTick::finish`] with `second_half`. A loop whose second-half environment depends
    /// on the midpoint (a random process drawn there) calls the two halves itself.
    #[allow(clippy::too_many_arguments)]
    pub fn step_across_tick<E1, E2, F>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        first_half: &E1,
        second_half: &E2,
        first: &EnvSample,
        mid_tick: F,
    ) -> SixDofState
    where
        E1: EnvSampler + ?Sized,
        E2: EnvSampler + ?Sized,
        F: FnOnce(&SixDofState) -> Controls,
    {
        match self.begin_across_tick(state, command, t_s, dt_s, first_half, first) {
            Some(half) => {
                let second = mid_tick(&half.midpoint());
                half.finish(self, second_half, &second)
            }
            None => SixDofState::nan(),
        }
    }

    /// First half of an RK4 step of `dt_s` (s) from `state` at `t_s` (s) that spans two
    /// control periods: `command` holds until the midpoint, where the caller ticks its GNC on
    /// [`AcrossTick::midpoint`] and completes the step with [`AcrossTick::finish`]. `first`
    /// must be `first_half.sample(t_s, ..)` at the step's start, as in [`SixDof::step_from`].
    /// None if the step-start density is negative or not finite (the step's result is then
    /// non-finite).
    ///
    /// This lets the step be twice a fixed-rate GNC period while the GNC still ticks at its
    /// own rate. The two commands meet where RK4 already evaluates: its middle stages, at
    /// t + dt/2, take the deflection there (the exact actuator response to `command`, the same
    /// whatever comes next, since the deflection is continuous); the last stage takes the
    /// deflection at t + dt after the second command's half-period. Stages 1-2 sample
    /// `first_half` and stages 3-4 the second half's environment: for a piecewise-linear
    /// forcing whose pieces meet at the midpoint (turbulence sampled at the GNC period), RK4's
    /// weights then integrate each piece's slope over its own half exactly.
    #[inline]
    pub fn begin_across_tick<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        first_half: &E,
        first: &EnvSample,
    ) -> Option<AcrossTick> {
        let half = self
            .single
            .begin_one(state, command, t_s, dt_s, first_half, first)?;
        Some(AcrossTick { half })
    }

    /// Total kinetic energy (rigid parts plus fluid) of `state` at density `density_kg_m3`
    /// (kg/m^3) in a uniform wind `wind_ned_m_s` (m/s, NED), J:
    /// 1/2 ν^T M_rb ν + 1/2 ν_r^T M_f ν_r.
    pub fn kinetic_energy_j(
        &self,
        state: &SixDofState,
        density_kg_m3: f64,
        wind_ned_m_s: &Vector3<f64>,
    ) -> f64 {
        let nu = stack(&state.velocity_body_m_s, &state.rates_body_rad_s);
        let v_r = state.velocity_body_m_s - state.attitude.inverse_transform_vector(wind_ned_m_s);
        let nu_r = stack(&v_r, &state.rates_body_rad_s);
        0.5 * nu.dot(&(self.vehicle.rigid_mass_matrix(density_kg_m3) * nu))
            + 0.5 * nu_r.dot(&(self.vehicle.fluid_mass_matrix(density_kg_m3) * nu_r))
    }

    /// Linear momentum (kg m/s) and angular momentum about the NED origin (kg m^2/s) of the
    /// body plus its apparent (fluid) impulse, both in NED, at density `density_kg_m3`
    /// (kg/m^3) in a uniform wind `wind_ned_m_s` (m/s, NED). Conserved in free motion.
    pub fn momentum_ned(
        &self,
        state: &SixDofState,
        density_kg_m3: f64,
        wind_ned_m_s: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let nu = stack(&state.velocity_body_m_s, &state.rates_body_rad_s);
        let v_r = state.velocity_body_m_s - state.attitude.inverse_transform_vector(wind_ned_m_s);
        let nu_r = stack(&v_r, &state.rates_body_rad_s);
        let total = self.vehicle.rigid_mass_matrix(density_kg_m3) * nu
            + self.vehicle.fluid_mass_matrix(density_kg_m3) * nu_r;
        let (p, h) = split(&total);
        let p_ned = state.attitude * p;
        let h_ned = state.attitude * h + state.position_ned_m.cross(&p_ned);
        (p_ned, h_ned)
    }
}

impl<T: Real, const N: usize> VehicleBatch<T, N> {
    /// The batch of `models`, lane `i` flying `models[i]`. Panics if `N` is not the lane
    /// count of `T` (a programming error, not an input).
    pub fn new(models: [&SixDof; N]) -> Self {
        Self::pack(per_lane(&models[0].single, |i| &models[i].single))
    }
}

/// The first half of an RK4 step across a control tick ([`SixDof::begin_across_tick`]):
/// the first two stages, evaluated before the command for the second half is known.
#[derive(Debug, Clone, Copy)]
pub struct AcrossTick {
    half: HalfStep<f64, 1>,
}

impl AcrossTick {
    /// Time of the midpoint, s.
    #[inline]
    pub fn midpoint_time_s(&self) -> f64 {
        self.half.midpoint_time_s(0)
    }

    /// The state at the midpoint from the two stages known there: y0 + dt/4 (k1 + k2)
    /// (quaternion normalised, deflection at the midpoint), the trapezoid over the first half
    /// with k2 standing for the midpoint's rate. Its local error is of order dt^3; like the
    /// step's own order-dt^5 error it vanishes under step halving (`tests/dynamics/step_across_tick.rs`).
    #[inline]
    pub fn midpoint(&self) -> SixDofState {
        let [mid] = self.half.midpoints();
        mid
    }

    /// Completes the step of `model` (the one that began it) with `command` (fractions of full
    /// deflection) held over the second half and the environment `second_half` for the last
    /// two stages.
    #[inline]
    pub fn finish<E: EnvSampler + ?Sized>(
        self,
        model: &SixDof,
        second_half: &E,
        command: &Controls,
    ) -> SixDofState {
        self.half.finish_one(&model.single, second_half, command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;
    use titan_env::UniformEnv;

    #[test]
    fn is_finite_catches_any_bad_component() {
        let good = SixDofState {
            position_ned_m: Vector3::new(1e300, -2.0, -4.0e4),
            velocity_body_m_s: Vector3::new(1e300, 1e300, 1e300),
            attitude: UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
            rates_body_rad_s: Vector3::new(-0.0, 0.0, 1.0),
            deflection: Controls::new(0.5, -0.0),
        };
        // Huge finite components (whose plain sum would overflow) are finite.
        assert!(good.is_finite());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..16 {
                let mut s = good;
                match i {
                    0..3 => s.position_ned_m[i] = bad,
                    3..6 => s.velocity_body_m_s[i - 3] = bad,
                    6..10 => {
                        let mut q = *s.attitude.quaternion();
                        q.coords[i - 6] = bad;
                        s.attitude = UnitQuaternion::new_unchecked(q);
                    }
                    10..13 => s.rates_body_rad_s[i - 10] = bad,
                    13 => s.deflection.delta_a = bad,
                    14 => s.deflection.delta_s = bad,
                    _ => s = SixDofState::nan(),
                }
                assert!(!s.is_finite(), "component {i} = {bad}");
            }
        }
    }

    #[test]
    fn hanging_at_rest_accelerates_at_g_with_added_mass() {
        // Released from rest, level, no wind: only gravity and buoyancy act at t = 0, so
        // M6 [dv; dw] = [m g - rho V_s g; r_P x (-rho V_s g)]. Solve it independently with a
        // general LU on the assembled matrix and compare.
        let model = SixDof::new(&VehicleParams::default()).unwrap();
        let rho = 5.43;
        let g = 1.354;
        let env = UniformEnv::new(rho, g, Vector3::zeros());
        let s = SixDofState::from_euler(Vector3::zeros(), Vector3::zeros(), 0.0, 0.0, 0.0);
        let d = model.derivative(&s, &env.0);
        let veh = model.vehicle();
        let fb = Vector3::new(
            0.0,
            0.0,
            g * (veh.solid_mass_kg() - rho * veh.payload_volume_m3()),
        );
        let mb =
            veh.r_payload_m()
                .cross(&Vector3::new(0.0, 0.0, -g * rho * veh.payload_volume_m3()));
        let expected = veh.mass_matrix(rho).lu().solve(&stack(&fb, &mb)).unwrap();
        assert!((d.generalized_acceleration() - expected).norm() < 1e-12);
        // Heave: dw/dt < g because the apparent mass C cos^2(mu) ~ 9.8 kg resists.
        assert!(d.velocity_rate_body_m_s2.z < g && d.velocity_rate_body_m_s2.z > 0.9 * g);
    }
}
