//! Multibody canopy-payload dynamics (docs/physics.md section 27): the canopy and the payload
//! as two rigid bodies joined at the confluence point Q of the lines.
//!
//! * 9-DOF ([`JointKind::NineDof`]): both attitudes free (Prakash & Ananthkrishnan 2006; Slegers
//!   & Costello 2003). The joint transmits force; about the lines' yaw axis (the payload's z
//!   axis) it has a torsional spring and damper, about the other two axes an optional bending
//!   spring and damper (zero by default: a ball joint, so pitch and roll couple only through
//!   the constraint force).
//! * 8-DOF ([`JointKind::EightDof`]): the canopy may only yaw relative to the payload, about
//!   the payload's z axis (pitch and roll shared), with the same torsional spring and damper.
//!
//! The masses and geometry are the [`Vehicle`]'s (no second copy): the canopy body is the
//! shell, the enclosed air and the apparent mass, all at the canopy centroid K; the payload
//! body is the box at P, with its drag, buoyancy and Froude-Krylov force. Both body frames are
//! forward-right-down and coincide with the rigid model's body frame when the joint is
//! undeflected. The state's position, velocity, attitude and rates are the payload's (where an
//! IMU would be mounted).
//!
//! Integration: [`crate::rk4`]'s step, with the deflections advanced by the actuator once per
//! step and interpolated across the stages as in the 6-DOF stepper. One vehicle, `f64`.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use titan_env::{EnvSample, EnvSampler};

use crate::actuator::Controls;
use crate::aero::{AeroOutput, loads};
use crate::equations::StageEnv;
use crate::error::DynError;
use crate::params::{ActuatorParams, VehicleParams};
use crate::rk4::{Rk4Midpoint, Stage};
use crate::state::SixDofState;
use crate::vehicle::Vehicle;
use crate::vehicle_constants::VehicleConstants;

pub mod equations;
pub mod modes;
mod state;

use equations::{
    CanopyMass, MultibodyKinematics, canopy_motion, derivative, relative_rotation_vector,
};
pub use state::MultibodyState;

/// Which relative motion the joint allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Both attitudes free (9 degrees of freedom).
    NineDof,
    /// Relative yaw about the payload's z axis only.
    EightDof,
}

/// The joint at the confluence point: kind, and torsional spring and damper constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointParams {
    /// Relative motion allowed.
    pub kind: JointKind,
    /// Torsional stiffness about the payload's z axis (the lines' yaw axis), N m/rad.
    pub yaw_stiffness_n_m_rad: f64,
    /// Torsional damping about the payload's z axis, N m s/rad.
    pub yaw_damping_n_m_s_rad: f64,
    /// Bending stiffness about the payload's x and y axes (9-DOF only), N m/rad; 0 is a ball
    /// joint.
    pub bend_stiffness_n_m_rad: f64,
    /// Bending damping about the payload's x and y axes (9-DOF only), N m s/rad.
    pub bend_damping_n_m_s_rad: f64,
}

impl JointParams {
    /// A joint of `kind` with the default constants: yaw stiffness 17 N m/rad (line tension
    /// m_p g times the harness spread squared over its length, 271 N x (0.25 m)^2 / 1 m,
    /// docs/physics.md section 27), yaw damping 1 N m s/rad and a ball joint in pitch and roll.
    pub fn new(kind: JointKind) -> Self {
        Self {
            kind,
            yaw_stiffness_n_m_rad: 17.0,
            yaw_damping_n_m_s_rad: 1.0,
            bend_stiffness_n_m_rad: 0.0,
            bend_damping_n_m_s_rad: 0.0,
        }
    }

    fn validate(&self) -> Result<(), DynError> {
        let checks = [
            ("joint.yaw_stiffness_n_m_rad", self.yaw_stiffness_n_m_rad),
            ("joint.yaw_damping_n_m_s_rad", self.yaw_damping_n_m_s_rad),
            ("joint.bend_stiffness_n_m_rad", self.bend_stiffness_n_m_rad),
            ("joint.bend_damping_n_m_s_rad", self.bend_damping_n_m_s_rad),
        ];
        for (field, value) in checks {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DynError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        Ok(())
    }
}

/// Loads on the two bodies besides aerodynamics, gravity and buoyancy (a test rig's support,
/// a tether), NED frame, N; the canopy's acts at K, the payload's at P.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalLoads {
    /// Force on the canopy at K, NED, N.
    pub canopy_force_ned_n: Vector3<f64>,
    /// Force on the payload at P, NED, N.
    pub payload_force_ned_n: Vector3<f64>,
}

/// What the multibody equations read of a vehicle and its joint (SI, body frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyConstants {
    pub(crate) vehicle: VehicleConstants<f64>,
    pub(crate) joint: JointParams,
    pub(crate) external: ExternalLoads,
    pub(crate) munk: bool,
    /// z of Q from P (payload axes) and from K (canopy axes), m.
    pub(crate) ep_z: f64,
    pub(crate) ec_z: f64,
    pub(crate) canopy_mass: f64,
    pub(crate) canopy_inertia: Matrix3<f64>,
    pub(crate) enclosed_air_volume: f64,
    pub(crate) enclosed_air_inertia_unit: Matrix3<f64>,
    pub(crate) apparent_mass_unit: Matrix3<f64>,
    pub(crate) apparent_inertia_unit: Matrix3<f64>,
    pub(crate) payload_mass: f64,
    pub(crate) payload_inertia: Matrix3<f64>,
    pub(crate) payload_inertia_inv: Matrix3<f64>,
    /// (1/m_p) 1 - S(e_p) I_p^-1 S(e_p): the payload's compliance at Q, 1/kg.
    pub(crate) payload_compliance: Matrix3<f64>,
    pub(crate) payload_volume: f64,
}

/// The multibody parafoil-payload model: a [`Vehicle`] and its joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Multibody {
    vehicle: Vehicle,
    constants: MultibodyConstants,
    actuator: ActuatorParams,
}

impl Multibody {
    /// Validates `params` and `joint` and builds the model.
    ///
    /// # Errors
    /// [`DynError::InvalidParameter`] naming the offending field.
    pub fn new(params: &VehicleParams, joint: JointParams) -> Result<Self, DynError> {
        joint.validate()?;
        Ok(Self::from_vehicle(Vehicle::new(params)?, joint))
    }

    /// The model of an already validated vehicle with a validated `joint`.
    pub fn from_vehicle(vehicle: Vehicle, joint: JointParams) -> Self {
        let p = vehicle.params();
        let unit = *vehicle.canopy_unit_inertia_m2();
        let z_q = vehicle.r_confluence_m().z;
        let payload_inertia_inv = vehicle
            .payload_inertia_kg_m2()
            .try_inverse()
            .unwrap_or_else(|| Matrix3::from_element(f64::NAN));
        let sp = equations::skew(&Vector3::new(0.0, 0.0, z_q - vehicle.z_payload_m()));
        let constants = MultibodyConstants {
            vehicle: VehicleConstants::of(&vehicle),
            joint,
            external: ExternalLoads::default(),
            munk: p.munk_moment,
            ep_z: z_q - vehicle.z_payload_m(),
            ec_z: z_q - vehicle.z_canopy_m(),
            canopy_mass: p.canopy.mass_kg,
            canopy_inertia: unit * p.canopy.mass_kg,
            enclosed_air_volume: vehicle.enclosed_air_volume_m3(),
            enclosed_air_inertia_unit: unit * vehicle.enclosed_air_volume_m3(),
            apparent_mass_unit: vehicle.apparent_mass_kg(1.0),
            apparent_inertia_unit: vehicle.apparent_inertia_kg_m2(1.0),
            payload_mass: p.payload.mass_kg,
            payload_inertia: *vehicle.payload_inertia_kg_m2(),
            // A box of positive edges (validated): diagonal and positive.
            payload_inertia_inv,
            payload_compliance: Matrix3::identity() / p.payload.mass_kg
                - sp * payload_inertia_inv * sp,
            payload_volume: vehicle.payload_volume_m3(),
        };
        Self {
            actuator: p.actuator,
            vehicle,
            constants,
        }
    }

    /// The same model with `loads` (NED, N) added to the bodies at every stage.
    pub fn with_external_loads(mut self, loads: ExternalLoads) -> Self {
        self.constants.external = loads;
        self
    }

    /// The vehicle.
    #[inline]
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The joint.
    #[inline]
    pub fn joint(&self) -> &JointParams {
        &self.constants.joint
    }

    /// Arm from the payload centre P to the confluence point Q, payload axes, m.
    #[inline]
    pub fn payload_to_confluence_m(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.constants.ep_z)
    }

    /// Arm from the canopy centroid K to the confluence point Q, canopy axes, m.
    #[inline]
    pub fn canopy_to_confluence_m(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.constants.ec_z)
    }

    /// The multibody state of a rigid 6-DOF state `rigid` of the same vehicle: both bodies in
    /// the rigid configuration, moving with it.
    pub fn from_rigid(&self, rigid: &SixDofState) -> MultibodyState {
        let r_p = self.vehicle.r_payload_m();
        let w = rigid.rates_body_rad_s;
        MultibodyState {
            position_ned_m: rigid.position_ned_m + rigid.attitude * r_p,
            velocity_body_m_s: rigid.velocity_body_m_s + w.cross(r_p),
            attitude: rigid.attitude,
            rates_body_rad_s: w,
            canopy_attitude: rigid.attitude,
            canopy_rates_rad_s: w,
            deflection: rigid.deflection,
        }
    }

    /// Position of the canopy centroid K, NED, m.
    pub fn canopy_position_ned_m(&self, s: &MultibodyState) -> Vector3<f64> {
        s.position_ned_m + s.attitude * self.payload_to_confluence_m()
            - s.canopy_attitude * self.canopy_to_confluence_m()
    }

    /// Ground velocity of the canopy centroid K, NED, m/s.
    pub fn canopy_velocity_ned_m_s(&self, s: &MultibodyState) -> Vector3<f64> {
        s.attitude
            * (s.velocity_body_m_s + s.rates_body_rad_s.cross(&self.payload_to_confluence_m()))
            - s.canopy_attitude * s.canopy_rates_rad_s.cross(&self.canopy_to_confluence_m())
    }

    /// The payload's motion as a 6-DOF state (position of P, velocity and rates in payload
    /// axes, payload attitude, the deflections): what sensors mounted on the payload measure.
    pub fn payload_state(&self, s: &MultibodyState) -> SixDofState {
        SixDofState {
            position_ned_m: s.position_ned_m,
            velocity_body_m_s: s.velocity_body_m_s,
            attitude: s.attitude,
            rates_body_rad_s: s.rates_body_rad_s,
            deflection: s.deflection,
        }
    }

    /// Aerodynamic loads of `s` in the environment `env` (for logging), in the payload frame:
    /// the canopy's force and moment (about K) rotated from the canopy frame, the payload's
    /// drag, their sum, and the total moment about P. Air data are the canopy's.
    pub fn aero(&self, s: &MultibodyState, env: &EnvSample) -> AeroOutput {
        let r_pc = (s.attitude.inverse() * s.canopy_attitude).to_rotation_matrix();
        let v_k = s.canopy_attitude.inverse() * self.canopy_velocity_ned_m_s(s)
            - s.canopy_attitude
                .inverse_transform_vector(&env.wind_ned_m_s);
        let v_p = s.velocity_body_m_s - s.attitude.inverse_transform_vector(&env.wind_ned_m_s);
        let d = s.deflection;
        let l = loads(
            &self.constants.vehicle,
            &v_k.into(),
            &v_p.into(),
            &s.canopy_rates_rad_s.into(),
            &[d.delta_a, d.delta_s],
            env.density_kg_m3,
        );
        let canopy_force = r_pc * Vector3::from(l.canopy_force);
        let canopy_moment = r_pc * Vector3::from(l.canopy_moment);
        let payload_force = Vector3::from(l.payload_force);
        // K from P in payload axes: the arm to Q minus the canopy's arm to Q.
        let r_k = self.payload_to_confluence_m() - r_pc * self.canopy_to_confluence_m();
        AeroOutput {
            force_body_n: canopy_force + payload_force,
            moment_body_n_m: canopy_moment + r_k.cross(&canopy_force),
            canopy_force_body_n: canopy_force,
            canopy_moment_n_m: canopy_moment,
            payload_force_body_n: payload_force,
            airspeed_m_s: l.airspeed,
            alpha_rad: l.alpha,
            beta_rad: l.beta,
            dynamic_pressure_pa: l.qbar,
        }
    }

    /// Rotation vector of the canopy relative to the payload, payload axes, rad (its z
    /// component is the relative yaw).
    pub fn relative_rotation_rad(&self, s: &MultibodyState) -> Vector3<f64> {
        relative_rotation_vector(s.attitude.quaternion(), s.canopy_attitude.quaternion())
    }

    fn kinematics(&self, s: &MultibodyState) -> MultibodyKinematics {
        let phi = self.relative_rotation_rad(s);
        let w_rel =
            s.attitude.inverse() * (s.canopy_attitude * s.canopy_rates_rad_s) - s.rates_body_rad_s;
        MultibodyKinematics {
            pos: s.position_ned_m,
            vel: s.velocity_body_m_s,
            qp: *s.attitude.quaternion(),
            wp: s.rates_body_rad_s,
            qc: *s.canopy_attitude.quaternion(),
            wc: s.canopy_rates_rad_s,
            yaw: phi.z,
            yaw_rate: w_rel.z,
        }
    }

    fn state_of(&self, k: &MultibodyKinematics, deflection: Controls) -> MultibodyState {
        let (qc, wc) = canopy_motion(&self.constants, k);
        MultibodyState {
            position_ned_m: k.pos,
            velocity_body_m_s: k.vel,
            attitude: UnitQuaternion::new_normalize(k.qp),
            rates_body_rad_s: k.wp,
            canopy_attitude: UnitQuaternion::new_normalize(qc),
            canopy_rates_rad_s: wc,
            deflection,
        }
    }

    /// Time derivative of `s` (with its own deflection) in the environment `env`, as the
    /// state's rate of change: position (NED, m/s), payload velocity (payload axes, m/s^2),
    /// payload and canopy angular accelerations (own axes, rad/s^2).
    pub fn accelerations(
        &self,
        s: &MultibodyState,
        env: &EnvSample,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let k = self.kinematics(s);
        let d = s.deflection;
        let nan = Vector3::repeat(f64::NAN);
        let Some(mass) = CanopyMass::at(&self.constants, env.density_kg_m3) else {
            return (nan, nan, nan, nan);
        };
        let r = derivative(
            &self.constants,
            &mass,
            &k,
            &[d.delta_a, d.delta_s],
            &StageEnv::from(env),
        );
        let dwc = match self.constants.joint.kind {
            JointKind::NineDof => r.wc,
            JointKind::EightDof => {
                // dw_c/dt = R_cp (dw_p/dt + dsigma/dt z + sigma w_p x z).
                let r_cp = (s.canopy_attitude.inverse() * s.attitude).to_rotation_matrix();
                let z = Vector3::z();
                r_cp * (r.wp + z * r.yaw_rate + k.wp.cross(&z) * k.yaw_rate)
            }
        };
        (r.pos, r.vel, r.wp, dwc)
    }

    /// One RK4 step of `dt_s` (s, > 0) from `state` at `t_s` (s) with `command` held over the
    /// step, sampling `env` at each stage at the payload's position and NED velocity.
    /// Allocation-free; a non-finite state if the dynamics are (a bad density, a singular
    /// mass matrix).
    pub fn step<E: EnvSampler + ?Sized>(
        &self,
        state: &MultibodyState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
    ) -> MultibodyState {
        let first = env.sample(t_s, &state.position_ned_m, &state.velocity_ned_m_s());
        self.step_from(state, command, t_s, dt_s, env, &first)
    }

    /// [`Multibody::step`] with the first stage's sample `first` =
    /// `env.sample(t_s, &state.position_ned_m, &state.velocity_ned_m_s())` supplied.
    pub fn step_from<E: EnvSampler + ?Sized>(
        &self,
        state: &MultibodyState,
        command: &Controls,
        t_s: f64,
        dt_s: f64,
        env: &E,
        first: &EnvSample,
    ) -> MultibodyState {
        let mass = match CanopyMass::at(&self.constants, first.density_kg_m3) {
            Some(m) if first.density_kg_m3 >= 0.0 => m,
            _ => return nan_state(),
        };
        let d0 = state.deflection;
        let d1 = self.actuator.advance(&d0, command, dt_s);
        let inv_dt = if dt_s != 0.0 { 1.0 / dt_s } else { 0.0 };
        let at_start = StageEnv::from(first);
        let mut f = |stage: Stage, k: &MultibodyKinematics| {
            let d = d0.lerp(&d1, stage.offset_s * inv_dt);
            let e = if stage.index == 1 {
                at_start
            } else {
                let v_ned = equations::rotation(&k.qp) * k.vel;
                StageEnv::from(&env.sample(t_s + stage.offset_s, &k.pos, &v_ned))
            };
            derivative(&self.constants, &mass, k, &[d.delta_a, d.delta_s], &e)
        };
        let k0 = self.kinematics(state);
        let next = Rk4Midpoint::begin(&k0, dt_s, &mut f).finish(&mut f);
        self.state_of(&next, d1)
    }

    /// Linear momentum (kg m/s) and angular momentum about the NED origin (kg m^2/s) of both
    /// bodies plus the canopy's apparent (fluid) impulse, NED, at density `density_kg_m3`
    /// (kg/m^3) in still air. Conserved in free motion with the Munk moment on.
    pub fn momentum_ned(
        &self,
        s: &MultibodyState,
        density_kg_m3: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let c = &self.constants;
        let rho = density_kg_m3;
        let v_p = s.velocity_ned_m_s();
        let p_p = v_p * c.payload_mass;
        let v_k = s.canopy_attitude.inverse() * self.canopy_velocity_ned_m_s(s);
        let m_k = Matrix3::identity() * (c.canopy_mass + c.enclosed_air_volume * rho)
            + c.apparent_mass_unit * rho;
        let p_k = s.canopy_attitude * (m_k * v_k);
        let i_k = c.canopy_inertia + (c.enclosed_air_inertia_unit + c.apparent_inertia_unit) * rho;
        let h = s.attitude * (c.payload_inertia * s.rates_body_rad_s)
            + s.position_ned_m.cross(&p_p)
            + s.canopy_attitude * (i_k * s.canopy_rates_rad_s)
            + self.canopy_position_ned_m(s).cross(&p_k);
        (p_p + p_k, h)
    }

    /// Kinetic energy of both bodies and the canopy's fluid (J) plus the joint's spring
    /// energy for an isotropic joint (J), at density `density_kg_m3` (kg/m^3) in still air.
    pub fn energy_j(&self, s: &MultibodyState, density_kg_m3: f64) -> f64 {
        let c = &self.constants;
        let rho = density_kg_m3;
        let v_k = s.canopy_attitude.inverse() * self.canopy_velocity_ned_m_s(s);
        let m_k = Matrix3::identity() * (c.canopy_mass + c.enclosed_air_volume * rho)
            + c.apparent_mass_unit * rho;
        let i_k = c.canopy_inertia + (c.enclosed_air_inertia_unit + c.apparent_inertia_unit) * rho;
        let wp = s.rates_body_rad_s;
        let wc = s.canopy_rates_rad_s;
        let phi = self.relative_rotation_rad(s);
        let j = &c.joint;
        0.5 * c.payload_mass * s.velocity_body_m_s.norm_squared()
            + 0.5 * wp.dot(&(c.payload_inertia * wp))
            + 0.5 * v_k.dot(&(m_k * v_k))
            + 0.5 * wc.dot(&(i_k * wc))
            + 0.5
                * (j.bend_stiffness_n_m_rad * (phi.x * phi.x + phi.y * phi.y)
                    + j.yaw_stiffness_n_m_rad * phi.z * phi.z)
    }
}

fn nan_state() -> MultibodyState {
    let n = Vector3::repeat(f64::NAN);
    let q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
        f64::NAN,
        f64::NAN,
        f64::NAN,
        f64::NAN,
    ));
    MultibodyState {
        position_ned_m: n,
        velocity_body_m_s: n,
        attitude: q,
        rates_body_rad_s: n,
        canopy_attitude: q,
        canopy_rates_rad_s: n,
        deflection: Controls::new(f64::NAN, f64::NAN),
    }
}
