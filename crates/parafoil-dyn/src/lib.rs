//! Parafoil-payload vehicle dynamics for titan-sim: geometry, mass and apparent mass,
//! aerodynamics, 6-DOF equations of motion, RK4 integration, trim and linearisation.
//!
//! The model follows the paper's sections 4-7 (Tables 1-4, eqs. 3-7) with the corrections of
//! docs/physics.md sections 1-2. Units are SI; angles in radians. Positions and wind are in the NED
//! frame at the target (x north, y east, z down); body axes are forward-right-down with the origin
//! at the mass centre B of the solid parts.
//!
//! * [`params`]: plain parameter structs whose `Default` is the paper's vehicle.
//! * [`Vehicle`]: validated parameters with the derived geometry ([`vehicle`] explains it), mass
//!   properties ([`mass`]) and Lissaman & Brown apparent mass ([`apparent_mass`]).
//! * [`aero`]: paper eq. 6 plus payload drag; [`actuator`]: control sign convention (positive
//!   `delta_a` turns right), saturation, rate limit and lag.
//! * [`equations`]: the momentum-form 6-DOF equations of motion with apparent mass (derived
//!   there), on the mass matrix of [`mass_matrix`] and the constants of [`vehicle_constants`].
//! * [`SixDof`] ([`sixdof`]): the model and its state; [`rk4`] is the one Runge-Kutta step of
//!   the crate and [`stepper`] applies it to a batch of vehicles in SIMD lanes, one vehicle
//!   being the batch of one; [`DEFAULT_STEP_S`] is the recommended step.
//! * [`real`]: the numeric layer, `f64` or several values in lanes (the only place lanes
//!   appear).
//! * [`Multibody`] ([`multibody`]): canopy and payload as two rigid bodies joined at the
//!   confluence point, 9-DOF or 8-DOF (docs/physics.md section 27).
//! * [`trim()`] and [`linearize()`]: steady glide or turn and the eigen-modes about it (paper
//!   section 7).
//! * [`symmetric`] and [`spd6`]: the vehicle's mirror symmetry about its x-z plane, which the
//!   hot path exploits (two-term cross products, 4-entry tensors, the mass matrix factored as two
//!   3x3 blocks).
//! * [`point_mass`] and [`drogue`]: reduced models for planning and the drogue stage;
//!   [`glider`]: the point mass as a plant with the 6-DOF's controls, for cheap campaigns.
//!
//! Performance-relevant facts for the integrator: one RK4 step costs four derivative
//! evaluations and one environment sample per stage; the mass matrix is factored once per step.
//! The simulator's runner samples the full environment models once per step and hands the
//! stages their first-order expansion about the step's start ([`titan_env::LocalEnv`]). The
//! canopy coefficients of Table 3 give a glide ratio of about 1.2 (canopy alpha 25.6 deg); the
//! steady turn rate at a given deflection grows with airspeed (yaw-damping balance,
//! r ~ 2 V C_nda delta_a / (b C_nr)), so large deflections at high altitude end in steep spiral
//! dives.
//!
//! Minimal use:
//!
//! ```
//! use nalgebra::Vector3;
//! use parafoil_dyn::{Controls, SixDof, VehicleParams, DEFAULT_STEP_S, trim};
//! use titan_env::UniformEnv;
//!
//! let model = SixDof::new(&VehicleParams::default()).unwrap();
//! let t = trim(&model, 5.43, 1.354, &Controls::NEUTRAL).unwrap();
//! let env = UniformEnv::new(5.43, 1.354, Vector3::zeros());
//! let mut s = t.state;
//! for i in 0..20 {
//!     s = model.step(&s, &Controls::NEUTRAL, i as f64 * DEFAULT_STEP_S, DEFAULT_STEP_S, &env);
//! }
//! // Steady glide stays steady: the body velocity is unchanged.
//! assert!((s.velocity_body_m_s - t.state.velocity_body_m_s).norm() < 1e-6);
//! ```
#![warn(missing_docs)]

pub mod actuator;
pub mod aero;
pub mod apparent_mass;
pub mod equations;
pub mod error;
pub mod linearize;
pub mod mass;
pub mod mass_matrix;
pub mod multibody;
pub mod params;
pub mod real;
pub mod rk4;
pub mod sixdof;
pub mod spd6;
pub mod state;
pub mod stepper;
pub mod symmetric;
pub mod trim;
pub mod vehicle;
pub mod vehicle_constants;

pub use actuator::Controls;
pub use aero::{AeroOutput, aerodynamics};
pub use apparent_mass::ApparentMassShape;
pub use error::DynError;
pub use linearize::{Linearization, Mode, ModeKind, linearize};
pub use mass_matrix::MassMatrix;
pub use multibody::modes::{
    MultibodyLinearization, MultibodyMode, MultibodyModeKind, MultibodyTrim, linearize_multibody,
    trim_multibody,
};
pub use multibody::{ExternalLoads, JointKind, JointParams, Multibody, MultibodyState};
pub use params::{ActuatorParams, AeroCoefficients, CanopyParams, PayloadParams, VehicleParams};
pub use rk4::{Integrable, RightHandSide, Rk4Midpoint, rk4_step, rk4_step_from};
pub use sixdof::{AcrossTick, DEFAULT_STEP_S, SixDof, SixDofDerivative};
pub use state::SixDofState;
pub use stepper::{HalfStep, VehicleBatch};
pub use trim::{Trim, trim};
pub use vehicle::Vehicle;

pub mod drogue;
pub mod glider;
pub mod point_mass;
