//! One descent of the multibody vehicle (`vehicle.model: multibody_9dof | multibody_8dof`):
//! the run loop of [`super::flight`] with [`parafoil_dyn::Multibody`] in place of the rigid
//! body. Deployment, drogue, sensors, GNC, turbulence clock, events and results are the rigid
//! run's ([`super::flight::deploy`], [`super::ticker`]); the sensors read the payload's motion.
//!
//! The canopy's own pitch and roll modes are fast, so a step never spans two GNC periods and
//! is at most [`MAX_STEP_S`]: the requested step if shorter (rounded to divide the GNC period). The environment of the stages is the rigid run's first-order
//! expansion about the step's start ([`super::flight::extend_and_expand`]).

use nalgebra::{UnitQuaternion, Vector3};
use parafoil_dyn::{Controls, JointKind, JointParams, Multibody, MultibodyState, SixDofState};
use titan_env::{EnvSample, EnvSampler, frame};

use super::descent::crossing_fraction;
use super::flight::{Deployment, Started, StepPlan, deploy, extend_and_expand};
use super::ticker::command_of;
use super::{EventKind, Observer, RunResult, RunStatus, Sample};
use crate::{Scenario, ScenarioError};

/// The longest step the multibody model takes, s. At 0.1 s the canopy's fast relative modes
/// at deployment altitude make RK4 diverge within a second; at 0.05 s halving the step moves
/// the landings of 20 runs of the default scenario by at most 2.2 m (median 0.2 m), against the
/// 10 m requirement (docs/physics.md section 27).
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
    let mut d = match deploy(scenario, seed, run, observer)? {
        Started::Flying(d) => d,
        Started::Ended(result) => return Ok(result),
    };
    let model = Multibody::from_vehicle(d.model.vehicle().clone(), joint);
    // The rigid run's deployment state (flight::Flight::start), in the rigid configuration.
    let (roll, pitch, _) = d.trim.state.attitude.euler_angles();
    let attitude = UnitQuaternion::from_euler_angles(roll, pitch, d.heading_rad);
    let air_body = d.trim.state.velocity_body_m_s * (d.airspeed_m_s / d.trim.airspeed_m_s);
    let rigid = SixDofState {
        position_ned_m: d.position_ned_m,
        velocity_body_m_s: air_body + attitude.inverse() * d.wind_ned_m_s,
        attitude,
        rates_body_rad_s: Vector3::zeros(),
        deflection: Controls::NEUTRAL,
    };
    let mut state = model.from_rigid(&rigid);
    let period = d.ticker.gnc.period_s();
    let plan = StepPlan::new(period, scenario.integration.step_s.min(MAX_STEP_S));
    let (h, substeps) = (plan.step_s, plan.substeps);
    let env = &scenario.environment;
    let max_time = scenario.mission.max_flight_time_s;
    let mut t = d.t;
    loop {
        let mut out = None;
        for _ in 0..substeps {
            let v_ned = state.velocity_ned_m_s();
            let (expansion, here) = extend_and_expand(
                env,
                &mut d.perturbation,
                &mut d.turbulence_rng,
                t,
                h,
                &state.position_ned_m,
                &v_ned,
            );
            if out.is_none() {
                out = Some(
                    d.ticker
                        .tick_with(t, state.position_ned_m, v_ned, &here, || {
                            (model.payload_state(&state), model.aero(&state, &here))
                        }),
                );
            }
            let command = command_of(out.as_ref().expect("ticked"));
            let stages = expansion.attach(&d.perturbation, t);
            let next = model.step_from(&state, &command, t, h, &stages, &here);
            let unreachable = out.as_ref().is_some_and(|o| o.unreachable);
            if let Some(result) =
                step_end(&mut d, &model, (&state, &next), t, h, unreachable, scenario)
            {
                return Ok(result);
            }
            state = next;
            t += h;
        }
        if t >= max_time {
            let reason = format!("still flying after {max_time:.0} s");
            let reason = d.ticker.end(t, EventKind::Timeout, reason);
            let (p, v) = (state.position_ned_m, state.velocity_ned_m_s());
            return Ok(result(&mut d, RunStatus::Timeout, Some(reason), t, p, v));
        }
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

fn result<O: Observer + ?Sized>(
    d: &mut Deployment<'_, O>,
    status: RunStatus,
    reason: Option<String>,
    t_end: f64,
    p: Vector3<f64>,
    v: Vector3<f64>,
) -> RunResult {
    let (deploy_ned_m, deploy_altitude_m) = (d.position_ned_m, d.altitude_m);
    d.ticker
        .result(status, reason, t_end, p, v, deploy_ned_m, deploy_altitude_m)
}

/// The end of a step from `state` to `next` (from `t`, of `h` s): the run's result if it
/// diverged or the payload centre touched down in the step (the crossing interpolated), else
/// None.
fn step_end<O: Observer + ?Sized>(
    d: &mut Deployment<'_, O>,
    model: &Multibody,
    (state, next): (&MultibodyState, &MultibodyState),
    t: f64,
    h: f64,
    unreachable: bool,
    scenario: &Scenario,
) -> Option<RunResult> {
    let speed = next.velocity_body_m_s.norm();
    if !next.is_finite() || speed > 1.0e3 {
        let reason = format!(
            "state became {} at t = {:.2} s",
            if next.is_finite() {
                "unphysical (speed above 1 km/s)"
            } else {
                "non-finite"
            },
            t + h
        );
        let reason = d.ticker.end(t + h, EventKind::Diverged, reason);
        let (p, v) = (state.position_ned_m, state.velocity_ned_m_s());
        return Some(result(d, RunStatus::Diverged, Some(reason), t, p, v));
    }
    let alt_before = frame::altitude_m(&state.position_ned_m);
    let alt_after = frame::altitude_m(&next.position_ned_m);
    if alt_after > 0.0 {
        return None;
    }
    let f = crossing_fraction(alt_before, alt_after, 0.0);
    let p = state.position_ned_m.lerp(&next.position_ned_m, f);
    let v = state.velocity_ned_m_s().lerp(&next.velocity_ned_m_s(), f);
    let t_td = t + f * h;
    let status = d.ticker.touchdown(t_td, &p, unreachable);
    if d.ticker.observer.wants_samples() {
        let td_env: EnvSample = scenario
            .environment
            .sampler(Some(&d.perturbation))
            .sample(t_td, &p, &v);
        let mut six = model.payload_state(next);
        six.position_ned_m = p;
        six.velocity_body_m_s = next.attitude.inverse() * v;
        let aero = model.aero(next, &td_env);
        let telemetry = d.ticker.gnc.telemetry();
        d.ticker.observer.sample(&Sample {
            time_s: t_td,
            altitude_m: 0.0,
            state: &six,
            env: &td_env,
            aero: &aero,
            command: d.ticker.last_cmd,
            phase: d.ticker.gnc.phase(),
            telemetry: &telemetry,
        });
    }
    Some(result(d, status, None, t_td, p, v))
}
