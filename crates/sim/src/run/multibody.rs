//! One descent of the multibody vehicle (`vehicle.model: multibody_9dof | multibody_8dof`):
//! the run loop of [`super::flight`] with [`parafoil_dyn::Multibody`] in place of the rigid
//! body. Deployment, drogue, sensors, GNC, turbulence clock, events and results are the rigid
//! run's ([`super::deployment::deploy`], [`super::ticker`]); the sensors read the payload's motion.
//!
//! The canopy's own pitch and roll modes are fast, so a step never spans two GNC periods and
//! is at most [`MAX_STEP_S`]: the requested step if shorter (rounded to divide the GNC period). The environment of the stages is the rigid run's first-order
//! expansion about the step's start ([`super::deployment::extend_and_expand`]).

use gnc::GncOutput;
use nalgebra::Vector3;
use parafoil_dyn::{Controls, JointKind, JointParams, Multibody, MultibodyState};
use titan_env::{EnvSample, EnvSampler, LocalExpansion, frame};

use super::deployment::{Deployment, Started, StepPlan, deploy, extend_and_expand};
use super::plant::{Plant, fly_plant};
use super::ticker::GroundCrossing;
use super::{CanopyPose, Observer, RunResult};
use crate::{Scenario, ScenarioError};

/// The longest step the multibody model takes, s: longer steps put the canopy's fast relative
/// modes at deployment altitude outside RK4's stability region, and at this one step halving
/// moves the landings by less than the 10 m requirement (docs/physics.md section 27).
pub(super) const MAX_STEP_S: f64 = 0.05;

/// Flies one descent of `scenario` with the multibody vehicle of joint `kind`, random streams
/// of campaign `seed`, run `run`, reporting to `observer` (as [`crate::fly`]).
pub(super) fn fly_multibody<O: Observer + ?Sized>(
    scenario: &Scenario,
    kind: JointKind,
    seed: u64,
    run: u64,
    observer: &mut O,
) -> Result<RunResult, ScenarioError> {
    let joint = joint_of(scenario, kind)?;
    let d = match deploy(scenario, seed, run, observer)? {
        Started::Flying(d) => d,
        Started::Ended(result) => return Ok(result),
    };
    let model = Multibody::from_vehicle(d.model.vehicle().clone(), joint);
    // The rigid run's opening state, in the undeflected configuration.
    let rigid = d.opening_state();
    let state = model.from_rigid(&rigid);
    let period = d.ticker.gnc.period_s();
    let plan = StepPlan::new(period, scenario.integration.step_s.min(MAX_STEP_S));
    let plant = MultibodyPlant { model, scenario };
    let max_time = scenario.mission.max_flight_time_s;
    Ok(fly_plant(
        d,
        &plant,
        state,
        (plan.step_s, plan.substeps),
        max_time,
    ))
}

/// The multibody vehicle in the scenario it flies.
struct MultibodyPlant<'s> {
    model: Multibody,
    scenario: &'s Scenario,
}

impl MultibodyPlant<'_> {
    /// The canopy's pose in `state`, for the observer's samples.
    fn canopy_pose(&self, state: &MultibodyState) -> CanopyPose {
        CanopyPose {
            position_ned_m: self.model.canopy_position_ned_m(state),
            attitude: state.canopy_attitude,
        }
    }
}

impl Plant for MultibodyPlant<'_> {
    type State = MultibodyState;
    type StepEnv = (LocalExpansion, EnvSample);

    fn step_env<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        state: &MultibodyState,
        t: f64,
        h: f64,
    ) -> Self::StepEnv {
        extend_and_expand(
            &self.scenario.environment,
            &mut d.perturbation,
            &mut d.turbulence_rng,
            t,
            h,
            &state.position_ned_m,
            &state.velocity_ned_m_s(),
        )
    }

    fn tick<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        state: &MultibodyState,
        (_, here): &Self::StepEnv,
        t: f64,
    ) -> GncOutput {
        let v_ned = state.velocity_ned_m_s();
        d.ticker
            .tick_with(t, state.position_ned_m, v_ned, state.attitude, here, || {
                (
                    self.model.payload_state(state),
                    self.model.aero(state, here),
                    Some(self.canopy_pose(state)),
                )
            })
    }

    fn step<O: Observer + ?Sized>(
        &self,
        d: &Deployment<'_, O>,
        state: &MultibodyState,
        command: &Controls,
        t: f64,
        h: f64,
        (expansion, here): &Self::StepEnv,
    ) -> MultibodyState {
        let stages = expansion.attach(&d.perturbation, t);
        self.model.step_from(state, command, t, h, &stages, here)
    }

    fn step_end<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        (state, next): (&MultibodyState, &MultibodyState),
        t: f64,
        h: f64,
        unreachable: bool,
    ) -> Option<RunResult> {
        let (p, v) = (state.position_ned_m, state.velocity_ned_m_s());
        if !next.is_finite() || next.velocity_body_m_s.norm() > 1.0e3 {
            let unphysical = next.is_finite().then_some("speed above 1 km/s");
            return Some(d.ticker.diverged(t, h, unphysical, p, v));
        }
        let v_next = next.velocity_ned_m_s();
        let alt = (
            frame::altitude_m(&p),
            frame::altitude_m(&next.position_ned_m),
        );
        // The touchdown of the payload centre on the scenario's terrain.
        let ground = &**self.scenario.surface();
        let c =
            GroundCrossing::of_step(t, h, ground, alt, (&p, &next.position_ned_m), (&v, &v_next))?;
        let perturbation = &d.perturbation;
        Some(d.ticker.landed(&c, unreachable, || {
            let env = self
                .scenario
                .environment
                .sampler(Some(perturbation))
                .sample(c.time_s, &c.position_ned_m, &c.velocity_ned_m_s);
            let mut six = self.model.payload_state(next);
            six.position_ned_m = c.position_ned_m;
            six.velocity_body_m_s = next.attitude.inverse() * c.velocity_ned_m_s;
            let aero = self.model.aero(next, &env);
            // The canopy where the payload touches down: the end state moved back with P.
            let mut canopy = self.canopy_pose(next);
            canopy.position_ned_m += c.position_ned_m - next.position_ned_m;
            (six, env, aero, Some(canopy))
        }))
    }

    fn ground_motion<O: Observer + ?Sized>(
        &self,
        _d: &Deployment<'_, O>,
        state: &MultibodyState,
        _t: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        (state.position_ned_m, state.velocity_ned_m_s())
    }
}

/// The scenario's joint (`vehicle.joint`, set by `scenario::resolve` for a multibody model).
fn joint_of(scenario: &Scenario, kind: JointKind) -> Result<JointParams, ScenarioError> {
    match scenario.joint {
        Some(j) if j.kind == kind => Ok(j),
        _ => Err(ScenarioError::Invalid {
            field: "vehicle.joint".to_owned(),
            message: format!("no {kind:?} joint resolved for vehicle.model"),
        }),
    }
}
