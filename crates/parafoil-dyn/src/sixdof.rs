//! Rigid-body 6-DOF equations of motion with apparent mass, in momentum (Kirchhoff) form.
//!
//! # Equations (body frame FRD, about the solid mass centre B)
//!
//! Generalised velocities ν = [v_B; w] (ground-relative) and ν_r = [v_r; w] with
//! v_r = v_B - W_b, W_b = R_bn W the wind in body axes. Two quadratic forms carry the kinetic
//! energy:
//!
//! * the rigid parts, `M_rb(ρ)` ([`Vehicle::rigid_mass_matrix`]): the solid canopy and
//!   payload (mass centre at B, so block-diagonal) plus the enclosed air, a mass ρ V_e at the
//!   canopy centroid K moving with the canopy (ground-relative velocity);
//! * the fluid, `M_f(ρ)` ([`Vehicle::fluid_mass_matrix`]): the Lissaman & Brown apparent mass
//!   and inertia at K, acting on the air-relative ν_r.
//!
//! Momenta P_rb = M_rb ν and P_f = M_f ν_r split as [linear; angular about B]:
//! P = P_rb,lin + p_a, H = H_rb + h_a. Kirchhoff's equations in the rotating body frame,
//! with the point B moving at v_B (rigid parts) or v_r relative to the fluid (fluid part):
//!
//! ```text
//! dP/dt + w x P                            = F
//! dH/dt + w x H + v_B x P_rb,lin + v_r x p_a = M_B
//! ```
//!
//! This is PHYSICS.md section 2 (there B is the mass centre of everything rigid, so
//! v_B x P_rb,lin vanishes; here the enclosed air sits off B and the term stays, which is what
//! lets B stay fixed in the structure as the air mass changes with altitude). Expanding
//! dν_r/dt = dν/dt + [a_W; 0] with a_W = w x W_b - R_bn dW/dt (the body-frame derivative of
//! -R_bn W) gives
//!
//! ```text
//! (M_rb + M_f) dν/dt = [F; M_B] - [w x P; w x H + v_B x P_rb,lin + v_r x p_a] - M_f [a_W; 0]
//! ```
//!
//! where M_rb + M_f = [[m I + M_a, -M_a S(r)], [S(r) M_a, I_B + J_a - S(r) M_a S(r)]] plus the
//! enclosed-air block: symmetric positive definite. The right-hand side is not copied from the
//! paper's eq. 7; the tests check it through invariants (momentum, angular momentum and energy
//! conservation in free motion, steady glide balance, Galilean invariance under constant wind).
//!
//! The steady Munk moment, the part v_r x (M_a v_r) of v_r x p_a, is kept only with
//! [`VehicleParams::munk_moment`](crate::VehicleParams::munk_moment) (default off: Table 3's C_m
//! was identified in flight and already contains it). Only with it on is the model exactly
//! energy-conserving in free motion.
//!
//! External loads: aerodynamics ([`crate::aero`]) from the stage density; the solid weight
//! m g at B; buoyancy plus Froude-Krylov force ρ V (dW/dt - g) on the payload volume at its
//! centre; the enclosed air is neutrally buoyant (its weight and the buoyancy of its volume
//! cancel) and feels the Froude-Krylov force ρ V_e dW/dt at K. The apparent-mass rate term
//! (dρ/dt) M_f ν_r is neglected: ρ̇/ρ ~ 1.5e-4 /s in descent, and EnvSample carries no dρ/dt.
//!
//! # Integration
//!
//! Fixed-step RK4 ([`crate::rk4`]) on position (NED), body velocity, raw quaternion components
//! and body rates; the quaternion is renormalised after each step. The mass matrix is built and
//! Cholesky-factored once per step at the step-start density (it changes by ~1e-5 relative per
//! step), used by all four stages for the inertial terms; the aerodynamic and buoyancy loads use
//! each stage's own environment sample. Actuator deflections advance once per step
//! ([`crate::actuator`]) and are interpolated linearly across the stages.
//!
//! The derivative evaluates the momenta with the structured forms of [`crate::symmetric`] (the
//! vehicle is mirror-symmetric about its x-z plane, so the factor is two 3x3 L D L^T blocks,
//! [`crate::spd6`]); [`SixDof::kinetic_energy_j`] and [`SixDof::momentum_ned`] use the full 6x6
//! matrices instead, so the conservation tests compare two independent codings.
//!
//! # Instruction sets
//!
//! On x86-64 the stepping functions ([`SixDof::step`], [`SixDof::step_from`],
//! [`SixDof::begin_across_tick`], [`AcrossTick::finish`]) run a copy of themselves compiled for
//! AVX2 where the CPU has it (checked at run time). It performs the same operations, without
//! FMA, so every result rounds as in the baseline SSE2 build, bit for bit. What changes is the
//! encoding: SSE2's two-operand instructions overwrite a source, so the baseline stages copy
//! registers before many operations (434 register-to-register `movapd` among their 3608
//! instructions); AVX's three-operand forms need no copies. Measured: 10-19% per step in the
//! host's fast state (docs/PERFORMANCE.md).

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3, Vector6};
use titan_env::{EnvSample, EnvSampler};

use crate::actuator::Controls;
use crate::aero::{AeroOutput, aerodynamics_with};
use crate::error::DynError;
use crate::lanes::{self, EnvLanes, M3, MassLanes, MassModel, StageLanes, VehicleLanes};
use crate::params::VehicleParams;
use crate::rk4::Integrable;
use crate::spd6::MassFactor;
use crate::symmetric::XzTensor;
use crate::vehicle::Vehicle;

/// Default integration step, s.
///
/// * Accuracy: a 5 km turning descent in the exponential atmosphere lands 5 mm from the same
///   descent at half the step (`tests/step_size.rs`, requirement 1 m).
/// * Stability: the fastest root of the linearised model is ~ -11 /s at the surface (a
///   yaw/sideslip subsidence, [`crate::linearize()`]), so |λ dt| = 0.55, well inside RK4's
///   real-axis limit of 2.79, and the 2 s pitch pendulum is resolved with 40 steps per period
///   for the attitude motion the sensors see.
/// * It divides the 10 Hz GNC period.
pub const DEFAULT_STEP_S: f64 = 0.05;

/// The 6-DOF state of the parafoil-payload system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofState {
    /// Position of the solid mass centre B, NED frame at the target, m.
    pub position_ned_m: Vector3<f64>,
    /// Ground-relative velocity of B, body frame (FRD), m/s.
    pub velocity_body_m_s: Vector3<f64>,
    /// Attitude: rotation from the body frame to NED (unit quaternion).
    pub attitude: UnitQuaternion<f64>,
    /// Angular velocity of the body relative to NED, body frame [p, q, r], rad/s.
    pub rates_body_rad_s: Vector3<f64>,
    /// Actual trailing-edge deflections (fractions of full deflection; [`crate::actuator`]).
    pub deflection: Controls,
}

impl SixDofState {
    /// State at `position_ned_m` (m, NED) with ground velocity `velocity_body_m_s` (m/s, body),
    /// attitude from Euler angles `roll_rad`, `pitch_rad`, `yaw_rad` (rad, ZYX), zero rates and
    /// neutral deflection.
    pub fn from_euler(
        position_ned_m: Vector3<f64>,
        velocity_body_m_s: Vector3<f64>,
        roll_rad: f64,
        pitch_rad: f64,
        yaw_rad: f64,
    ) -> Self {
        Self {
            position_ned_m,
            velocity_body_m_s,
            attitude: UnitQuaternion::from_euler_angles(roll_rad, pitch_rad, yaw_rad),
            rates_body_rad_s: Vector3::zeros(),
            deflection: Controls::NEUTRAL,
        }
    }

    /// Ground-relative velocity of B in NED, m/s.
    #[inline]
    pub fn velocity_ned_m_s(&self) -> Vector3<f64> {
        self.attitude * self.velocity_body_m_s
    }

    /// Euler angles (roll, pitch, yaw), rad, ZYX convention, body to NED.
    #[inline]
    pub fn euler_angles(&self) -> (f64, f64, f64) {
        self.attitude.euler_angles()
    }

    /// True if every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        // Each component times zero is 0 when finite and NaN otherwise, and a sum with a NaN
        // term is NaN: one test of the sum checks all 16 (a plain sum could overflow to
        // infinity from finite terms).
        let zeroed = |x: f64| x * 0.0;
        let sum = self.position_ned_m.iter().map(|&x| zeroed(x)).sum::<f64>()
            + self
                .velocity_body_m_s
                .iter()
                .map(|&x| zeroed(x))
                .sum::<f64>()
            + self.attitude.coords.iter().map(|&x| zeroed(x)).sum::<f64>()
            + self
                .rates_body_rad_s
                .iter()
                .map(|&x| zeroed(x))
                .sum::<f64>()
            + zeroed(self.deflection.delta_a)
            + zeroed(self.deflection.delta_s);
        sum == 0.0
    }

    /// Every component NaN: what a step returns when it cannot be taken (a step-start density
    /// that is negative or not finite).
    pub fn nan() -> Self {
        let n = Vector3::repeat(f64::NAN);
        Self {
            position_ned_m: n,
            velocity_body_m_s: n,
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(
                f64::NAN,
                f64::NAN,
                f64::NAN,
                f64::NAN,
            )),
            rates_body_rad_s: n,
            deflection: Controls::new(f64::NAN, f64::NAN),
        }
    }
}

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

/// Inertial data at one density: the pieces the equations of motion use and the Cholesky
/// factor of the total 6x6 mass matrix ([`Vehicle::mass_matrix`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrix {
    density_kg_m3: f64,
    rigid_inertia: XzTensor,
    apparent_inertia: XzTensor,
    /// Everything the derivative reads, in the form it reads it.
    parts: MassLanes,
}

impl MassMatrix {
    /// Density at which the matrices were built, kg/m^3.
    #[inline]
    pub fn density_kg_m3(&self) -> f64 {
        self.density_kg_m3
    }

    /// Enclosed-air mass, kg.
    #[inline]
    pub fn enclosed_air_mass_kg(&self) -> f64 {
        self.parts.enclosed_air_mass
    }

    /// Solid plus enclosed-air mass, kg.
    #[inline]
    pub fn rigid_mass_kg(&self) -> f64 {
        self.parts.rigid_mass
    }

    /// Inertia of the solid parts and the enclosed air about B, body frame, kg m^2.
    pub fn rigid_inertia_kg_m2(&self) -> Matrix3<f64> {
        self.rigid_inertia.to_matrix()
    }

    /// Apparent-mass tensor M_a, body frame, kg.
    pub fn apparent_mass_kg(&self) -> Matrix3<f64> {
        self.parts.apparent_mass.to_matrix()
    }

    /// Apparent-inertia tensor J_a about the canopy centroid, body frame, kg m^2.
    pub fn apparent_inertia_kg_m2(&self) -> Matrix3<f64> {
        self.apparent_inertia.to_matrix()
    }

    /// Cholesky factor of the total 6x6 mass matrix.
    #[inline]
    pub fn factor(&self) -> &MassFactor {
        &self.parts.factor
    }

    /// What the derivative reads, as one lane ([`MassLanes::pack`] combines several).
    #[inline(always)]
    pub fn lanes(&self) -> &MassLanes {
        &self.parts
    }
}

/// Raw integration state: the quaternion's components are advanced linearly by RK4.
#[derive(Debug, Clone, Copy)]
struct Kin {
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    quat: Quaternion<f64>,
    rates: Vector3<f64>,
}

impl Kin {
    #[inline(always)]
    fn of(state: &SixDofState) -> Self {
        Self {
            pos: state.position_ned_m,
            vel: state.velocity_body_m_s,
            quat: *state.attitude.quaternion(),
            rates: state.rates_body_rad_s,
        }
    }

    /// The state with these kinematics (quaternion taken as unit) and `deflection`.
    #[inline(always)]
    fn with(&self, deflection: Controls) -> SixDofState {
        SixDofState {
            position_ned_m: self.pos,
            velocity_body_m_s: self.vel,
            attitude: UnitQuaternion::new_unchecked(self.quat),
            rates_body_rad_s: self.rates,
            deflection,
        }
    }
}

impl Integrable for Kin {
    type Derivative = SixDofDerivative;

    #[inline]
    fn advance(&self, d: &SixDofDerivative, h: f64) -> Self {
        Self {
            pos: self.pos + d.position_rate_ned_m_s * h,
            vel: self.vel + d.velocity_rate_body_m_s2 * h,
            quat: self.quat + d.attitude_rate * h,
            rates: self.rates + d.rates_rate_body_rad_s2 * h,
        }
    }

    #[inline]
    fn renormalize(self) -> Self {
        let n = self.quat.norm();
        Self {
            quat: self.quat * (1.0 / n),
            ..self
        }
    }
}

/// Whether [`SixDof::mass_matrix`] accepts `density_kg_m3` (kg/m^3): finite and non-negative.
#[inline(always)]
pub(crate) fn valid_density(density_kg_m3: f64) -> bool {
    density_kg_m3.is_finite() && density_kg_m3 >= 0.0
}

/// Body-to-NED rotation of a quaternion that may be slightly off unit norm (RK4 stages): the
/// exact rotation of the normalised quaternion, without a square root
/// ([`lanes::rotation_body_to_ned`]).
#[inline(always)]
fn rotation_body_to_ned(q: &Quaternion<f64>) -> M3<f64> {
    lanes::rotation_body_to_ned(&[q.i, q.j, q.k, q.w])
}

/// `r * v` for nalgebra's vector.
#[inline(always)]
fn rotate(r: &M3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    r.mul(&(*v).into()).into()
}

/// 1/2 q (0, w) ([`lanes::quaternion_rate`]).
#[cfg(test)]
fn quaternion_rate(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    let [i, j, k, r] = lanes::quaternion_rate(&[q.i, q.j, q.k, q.w], &(*w).into());
    Quaternion::new(r, i, j, k)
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
    /// The step the actuator lag factor is cached for, s ([`DEFAULT_STEP_S`] unless set with
    /// [`SixDof::with_step_s`]).
    cached_step_s: f64,
    /// Actuator lag factor exp(-cached_step_s / tau): the common step needs no exp.
    cached_step_decay: f64,
    /// The vehicle's constants as the derivative reads them.
    lanes: VehicleLanes<f64>,
    /// The vehicle's mass properties as the mass matrix is built from them.
    mass_model: MassModel<f64>,
}

impl SixDof {
    /// Model of an already validated vehicle.
    pub fn from_vehicle(vehicle: Vehicle) -> Self {
        Self::with_cached_step(vehicle, DEFAULT_STEP_S)
    }

    fn with_cached_step(vehicle: Vehicle, step_s: f64) -> Self {
        let cached_step_decay = vehicle.params().actuator.decay(step_s);
        Self {
            lanes: VehicleLanes::of(&vehicle),
            mass_model: MassModel::of(&vehicle),
            vehicle,
            cached_step_s: step_s,
            cached_step_decay,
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

    /// The vehicle's mass properties as [`SixDof::mass_matrix`] builds on them
    /// ([`MassModel::pack`] combines several models' into lanes).
    #[inline]
    pub fn mass_model(&self) -> &MassModel<f64> {
        &self.mass_model
    }

    /// The vehicle's constants as [`lanes::derivative`] reads them ([`VehicleLanes::pack`]
    /// combines several models' into lanes).
    #[inline]
    pub fn vehicle_lanes(&self) -> &VehicleLanes<f64> {
        &self.lanes
    }

    /// Mass matrices at `density_kg_m3` (kg/m^3) and the Cholesky factor of their sum.
    ///
    /// # Errors
    /// [`DynError::InvalidArgument`] if the density is negative or not finite (the matrix is
    /// positive definite for every density >= 0).
    #[inline]
    pub fn mass_matrix(&self, density_kg_m3: f64) -> Result<MassMatrix, DynError> {
        let bad = |reason| DynError::InvalidArgument {
            name: "density_kg_m3",
            value: density_kg_m3,
            reason,
        };
        if !valid_density(density_kg_m3) {
            return Err(bad("must be non-negative and finite"));
        }
        let (parts, spd) = self.mass_model.at_density(density_kg_m3);
        if !spd {
            return Err(bad("mass matrix is not positive definite"));
        }
        let (rigid_inertia, apparent_inertia) = self.mass_model.inertias_at(density_kg_m3);
        Ok(MassMatrix {
            density_kg_m3,
            rigid_inertia,
            apparent_inertia,
            parts,
        })
    }

    /// Aerodynamic loads and air data for `state` in the environment `env` (for logging).
    #[inline]
    pub fn aero(&self, state: &SixDofState, env: &EnvSample) -> AeroOutput {
        let v_r =
            state.velocity_body_m_s - state.attitude.inverse_transform_vector(&env.wind_ned_m_s);
        aerodynamics_with(
            &self.lanes,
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
    #[inline]
    pub fn derivative_with(
        &self,
        state: &SixDofState,
        deflection: &Controls,
        env: &EnvSample,
        mass: &MassMatrix,
    ) -> SixDofDerivative {
        self.eval(
            &Kin::of(state),
            &rotation_body_to_ned(state.attitude.quaternion()),
            deflection,
            env,
            mass,
        )
    }

    /// One RK4 stage: the derivative at stage state `k` and time `t` (s), sampling `env` there.
    #[inline(always)]
    fn stage<E: EnvSampler + ?Sized>(
        &self,
        k: &Kin,
        t: f64,
        deflection: &Controls,
        env: &E,
        mass: &MassMatrix,
    ) -> SixDofDerivative {
        let r_nb = rotation_body_to_ned(&k.quat);
        let sample = env.sample(t, &k.pos, &rotate(&r_nb, &k.vel));
        self.eval(k, &r_nb, deflection, &sample, mass)
    }

    /// The derivative ([`lanes::derivative`], one lane) at stage state `k` with rotation
    /// `r_nb` (of `k.quat`).
    #[inline(always)]
    fn eval(
        &self,
        k: &Kin,
        r_nb: &M3<f64>,
        deflection: &Controls,
        env: &EnvSample,
        mass: &MassMatrix,
    ) -> SixDofDerivative {
        let q = &k.quat;
        let stage = StageLanes {
            velocity: k.vel.into(),
            rates: k.rates.into(),
            quat: [q.i, q.j, q.k, q.w],
            deflection: [deflection.delta_a, deflection.delta_s],
        };
        let d = lanes::derivative(
            &self.lanes,
            &stage,
            r_nb,
            &EnvLanes::from(env),
            mass.lanes(),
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
    pub fn step<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
    ) -> SixDofState {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.step_avx2(state, command, t_s, dt_s, env) };
        }
        self.step_portable(state, command, t_s, dt_s, env)
    }

    /// [`SixDof::step`] compiled for AVX2 (module docs, "Instruction sets").
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
    ) -> SixDofState {
        self.step_portable(state, command, t_s, dt_s, env)
    }

    #[inline(always)]
    fn step_portable<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
    ) -> SixDofState {
        let r0 = rotation_body_to_ned(state.attitude.quaternion());
        let first = env.sample(
            t_s,
            &state.position_ned_m,
            &rotate(&r0, &state.velocity_body_m_s),
        );
        self.step_inner(state, command, t_s, dt_s, env, first, r0)
    }

    /// [`SixDof::step`] with the first stage's environment sample supplied by the caller:
    /// `first` must be `env.sample(t_s, &state.position_ned_m, &state.velocity_ned_m_s())`
    /// (a loop that already sampled there, e.g. for its sensors, saves one sample per step).
    pub fn step_from<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
        first: &EnvSample,
    ) -> SixDofState {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.step_from_avx2(state, command, t_s, dt_s, env, first) };
        }
        self.step_from_portable(state, command, t_s, dt_s, env, first)
    }

    /// [`SixDof::step_from`] compiled for AVX2 (module docs, "Instruction sets").
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_from_avx2<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
        first: &EnvSample,
    ) -> SixDofState {
        self.step_from_portable(state, command, t_s, dt_s, env, first)
    }

    #[inline(always)]
    fn step_from_portable<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
        first: &EnvSample,
    ) -> SixDofState {
        let r0 = rotation_body_to_ned(state.attitude.quaternion());
        self.step_inner(state, command, t_s, dt_s, env, *first, r0)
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
    pub fn begin_across_tick<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        first_half: &E,
        first: &EnvSample,
    ) -> Option<AcrossTick> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe {
                self.begin_across_tick_avx2(state, command, t_s, dt_s, first_half, first)
            };
        }
        self.begin_across_tick_portable(state, command, t_s, dt_s, first_half, first)
    }

    /// [`SixDof::begin_across_tick`] compiled for AVX2 (module docs, "Instruction sets").
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn begin_across_tick_avx2<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        first_half: &E,
        first: &EnvSample,
    ) -> Option<AcrossTick> {
        self.begin_across_tick_portable(state, command, t_s, dt_s, first_half, first)
    }

    #[inline(always)]
    fn begin_across_tick_portable<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        first_half: &E,
        first: &EnvSample,
    ) -> Option<AcrossTick> {
        let mass = self.mass_matrix(first.density_kg_m3).ok()?;
        let half = 0.5 * dt_s;
        let decay = self.decay(half);
        let d_start = state.deflection;
        let d_mid = self
            .vehicle
            .params()
            .actuator
            .advance_with_decay(&d_start, command, half, decay);
        let kin = Kin::of(state);
        let r0 = rotation_body_to_ned(&kin.quat);
        let k1 = self.eval(&kin, &r0, &d_start, first, &mass);
        let k2 = self.stage(
            &kin.advance(&k1, half),
            t_s + half,
            &d_mid,
            first_half,
            &mass,
        );
        Some(AcrossTick {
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

    /// Actuator lag factor over `dt_s` (s), from the cache for the cached step.
    #[inline]
    pub(crate) fn decay(&self, dt_s: f64) -> f64 {
        if dt_s == self.cached_step_s {
            self.cached_step_decay
        } else {
            self.vehicle.params().actuator.decay(dt_s)
        }
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn step_inner<E: EnvSampler + ?Sized>(
        &self,
        state: &SixDofState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
        first: EnvSample,
        r0: M3<f64>,
    ) -> SixDofState {
        let Ok(mass) = self.mass_matrix(first.density_kg_m3) else {
            return SixDofState::nan();
        };
        let d_start = state.deflection;
        let actuator = &self.vehicle.params().actuator;
        let decay = self.decay(dt_s);
        let d_end = actuator.advance_with_decay(&d_start, command, dt_s, decay);
        let inv_dt = if dt_s != 0.0 { 1.0 / dt_s } else { 0.0 };
        let deflection_at = |t: f64| d_start.lerp(&d_end, (t - t_s) * inv_dt);
        // rk4::rk4_step_from's stages, written out so that they inline into the AVX2 copy
        // (module docs, "Instruction sets") instead of calling baseline code.
        let kin = Kin::of(state);
        let half = 0.5 * dt_s;
        let (t_mid, t_end) = (t_s + half, t_s + dt_s);
        let d_mid = deflection_at(t_mid);
        let k1 = self.eval(&kin, &r0, &d_start, &first, &mass);
        let k2 = self.stage(&kin.advance(&k1, half), t_mid, &d_mid, env, &mass);
        let k3 = self.stage(&kin.advance(&k2, half), t_mid, &d_mid, env, &mass);
        let k4 = self.stage(
            &kin.advance(&k3, dt_s),
            t_end,
            &deflection_at(t_end),
            env,
            &mass,
        );
        let next = kin.rk4_combine(&k1, &k2, &k3, &k4, dt_s).renormalize();
        next.with(d_end)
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

/// The first half of an RK4 step across a control tick ([`SixDof::begin_across_tick`]):
/// the first two stages, evaluated before the command for the second half is known.
#[derive(Debug, Clone, Copy)]
pub struct AcrossTick {
    kin: Kin,
    k1: SixDofDerivative,
    k2: SixDofDerivative,
    mass: MassMatrix,
    d_mid: Controls,
    t_s: f64,
    dt_s: f64,
    decay: f64,
}

impl AcrossTick {
    /// Time of the midpoint, s.
    #[inline]
    pub fn midpoint_time_s(&self) -> f64 {
        self.t_s + 0.5 * self.dt_s
    }

    /// The state at the midpoint from the two stages known there: y0 + dt/4 (k1 + k2)
    /// (quaternion normalised, deflection at the midpoint), the trapezoid over the first half
    /// with k2 standing for the midpoint's rate. Its local error is of order dt^3, like the
    /// step's own order-dt^5 error it vanishes under step halving (`tests/step_across_tick.rs`:
    /// 2e-5 m and 1.3e-2 m/s after a strongly disturbed start at dt = 0.2 s, against the
    /// 0.1 m/s of the velocity sensor's noise).
    pub fn midpoint(&self) -> SixDofState {
        let q = 0.25 * self.dt_s;
        let mid = self
            .kin
            .advance(&self.k1, q)
            .advance(&self.k2, q)
            .renormalize();
        mid.with(self.d_mid)
    }

    /// Completes the step of `model` (the one that began it) with `command` (fractions of full
    /// deflection) held over the second half and the environment `second_half` for the last
    /// two stages.
    pub fn finish<E: EnvSampler + ?Sized>(
        self,
        model: &SixDof,
        second_half: &E,
        command: &Controls,
    ) -> SixDofState {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.finish_avx2(model, second_half, command) };
        }
        self.finish_portable(model, second_half, command)
    }

    /// [`AcrossTick::finish`] compiled for AVX2 (module docs, "Instruction sets").
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn finish_avx2<E: EnvSampler + ?Sized>(
        self,
        model: &SixDof,
        second_half: &E,
        command: &Controls,
    ) -> SixDofState {
        self.finish_portable(model, second_half, command)
    }

    #[inline(always)]
    fn finish_portable<E: EnvSampler + ?Sized>(
        self,
        model: &SixDof,
        second_half: &E,
        command: &Controls,
    ) -> SixDofState {
        let (kin, mass, d_mid, t_s, dt_s) =
            (&self.kin, &self.mass, &self.d_mid, self.t_s, self.dt_s);
        let half = 0.5 * dt_s;
        let actuator = &model.vehicle.params().actuator;
        let d_end = actuator.advance_with_decay(d_mid, command, half, self.decay);
        let y3 = kin.advance(&self.k2, half);
        let k3 = model.stage(&y3, t_s + half, d_mid, second_half, mass);
        let y4 = kin.advance(&k3, dt_s);
        let k4 = model.stage(&y4, t_s + dt_s, &d_end, second_half, mass);
        let next = kin
            .rk4_combine(&self.k1, &self.k2, &k3, &k4, dt_s)
            .renormalize();
        next.with(d_end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
    fn quaternion_rate_matches_product() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1).into_inner();
        let w = Vector3::new(0.4, -0.1, 0.25);
        let reference = q * Quaternion::from_imag(w) * 0.5;
        assert!((quaternion_rate(&q, &w) - reference).norm() < 1e-16);
    }

    #[test]
    fn rotation_matrix_matches_nalgebra_and_ignores_scale() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        // Row-major entries as a nalgebra matrix.
        let nalgebra_of = |m: M3<f64>| Matrix3::from_row_slice(&m.0);
        let r = nalgebra_of(rotation_body_to_ned(q.quaternion()));
        assert!((r - q.to_rotation_matrix().into_inner()).abs().max() < 1e-15);
        let r2 = nalgebra_of(rotation_body_to_ned(&(q.quaternion() * 1.3)));
        assert!((r2 - r).abs().max() < 1e-15);
        // And `rotate` applies it.
        let v = Vector3::new(1.0, -2.0, 0.5);
        let rotated = rotate(&rotation_body_to_ned(q.quaternion()), &v);
        assert!((rotated - q * v).norm() < 1e-15);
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

    fn bits(s: &SixDofState) -> Vec<u64> {
        let q = s.attitude.quaternion();
        s.position_ned_m
            .iter()
            .chain(s.velocity_body_m_s.iter())
            .chain([q.i, q.j, q.k, q.w].iter())
            .chain(s.rates_body_rad_s.iter())
            .chain([s.deflection.delta_a, s.deflection.delta_s].iter())
            .map(|x| x.to_bits())
            .collect()
    }

    /// The public stepping functions (the AVX2 copies where the CPU has them, module docs
    /// "Instruction sets") against their baseline bodies, bit for bit, over a turning, braking
    /// descent in titan-env's nominal environment (density, gravity and wind vary along it).
    /// Without AVX2 both sides run the same code.
    #[test]
    fn dispatched_steps_give_the_baseline_bits() {
        let model = SixDof::new(&VehicleParams::default()).unwrap();
        let env = titan_env::Environment::nominal();
        let view = env.sampler(None);
        let mut s = SixDofState::from_euler(
            Vector3::new(0.0, 0.0, -10_000.0),
            Vector3::new(6.0, 0.0, 3.0),
            0.0,
            0.0,
            0.0,
        );
        let dt = DEFAULT_STEP_S;
        for i in 0..300 {
            let t = i as f64 * dt;
            let cmd = Controls::new(if i % 100 < 50 { 0.4 } else { -0.2 }, 0.1 * (i % 3) as f64);
            let first = view.sample(t, &s.position_ned_m, &s.velocity_ned_m_s());
            let stepped = model.step(&s, &cmd, t, dt, &view);
            assert_eq!(
                bits(&stepped),
                bits(&model.step_portable(&s, &cmd, t, dt, &view)),
                "step {i}"
            );
            assert_eq!(
                bits(&model.step_from(&s, &cmd, t, dt, &view, &first)),
                bits(&model.step_from_portable(&s, &cmd, t, dt, &view, &first)),
                "step_from {i}"
            );
            let half = model
                .begin_across_tick(&s, &cmd, t, dt, &view, &first)
                .unwrap();
            let baseline = model
                .begin_across_tick_portable(&s, &cmd, t, dt, &view, &first)
                .unwrap();
            assert_eq!(
                bits(&half.midpoint()),
                bits(&baseline.midpoint()),
                "mid {i}"
            );
            let second = Controls::new(-cmd.delta_a, cmd.delta_s);
            assert_eq!(
                bits(&half.finish(&model, &view, &second)),
                bits(&baseline.finish_portable(&model, &view, &second)),
                "finish {i}"
            );
            s = stepped;
        }
        assert!(
            s.is_finite() && s.position_ned_m.z > -10_000.0 + 50.0,
            "{s:?}"
        );
    }
}
