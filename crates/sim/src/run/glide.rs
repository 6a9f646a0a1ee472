//! One descent of the point-mass vehicle (`vehicle.model: point_mass`): the run loop of
//! [`super::flight`] with the 3-DOF plant of [`parafoil_dyn::glider`] in place of the 6-DOF
//! body. Deployment, drogue, sensors, GNC, turbulence clock, events and results are the 6-DOF
//! run's ([`super::flight::deploy`], [`super::ticker`]); only the dynamics differ.
//!
//! The point mass has no fast modes, so a step spans one GNC period (or the requested step,
//! if shorter), and its RK4 stages see the environment of the step's start (docs/physics.md
//! section 25).

use nalgebra::Vector3;
use parafoil_dyn::glider::{PointMassVehicle, PointMassVehicleState};
use parafoil_dyn::point_mass::PointMassState;
use parafoil_dyn::{AeroOutput, Controls};
use titan_env::{EnvSample, EnvSampler};

use super::descent::crossing_fraction;
use super::flight::{Deployment, Started, StepPlan, deploy};
use super::ticker::command_of;
use super::{EventKind, Observer, RunResult, RunStatus, Sample};
use crate::{Scenario, ScenarioError};

/// Flies one descent of `scenario` with the point-mass vehicle, random streams of campaign
/// `seed`, run `run`, reporting to `observer` (as [`crate::fly`]).
pub(super) fn fly_point_mass<O: Observer + ?Sized>(
    scenario: &Scenario,
    seed: u64,
    run: u64,
    observer: &mut O,
) -> Result<RunResult, ScenarioError> {
    let mut d = match deploy(scenario, seed, run, observer)? {
        Started::Flying(d) => d,
        Started::Ended(result) => return Ok(result),
    };
    let payload = &scenario.vehicle.payload;
    let volume = payload.length_m * payload.width_m * payload.height_m;
    // The deployment's straight trim is the point mass's straight glide; the turn and brake
    // tables are the nominal vehicle's, rescaled.
    let plant = match &scenario.point_mass {
        Some(nominal) => nominal.rescaled(&d.model, &d.trim, volume),
        None => PointMassVehicle::from_straight_trim(&d.model, &d.trim, volume),
    };
    let mut state = PointMassVehicleState {
        glide: PointMassState::from_ned(
            &d.position_ned_m,
            d.airspeed_m_s,
            -d.trim.glide_angle_rad,
            d.heading_rad,
        ),
        bank_rad: 0.0,
        deflection: Controls::NEUTRAL,
    };
    let period = d.ticker.gnc.period_s();
    let plan = StepPlan::new(period, scenario.integration.step_s);
    let (h, substeps) = if plan.across_tick {
        (period, 1)
    } else {
        (plan.step_s, plan.substeps)
    };
    let env = &scenario.environment;
    let max_time = scenario.mission.max_flight_time_s;
    let mut t = d.t;
    loop {
        let mut out = None;
        for _ in 0..substeps {
            let p = state.glide.position_ned();
            // The turbulence drawn to the step's end takes its AR(1) coefficient from the
            // airspeed now, as in the 6-DOF run (`flight::extend_and_expand`); the point mass
            // knows its airspeed, so one sample of the environment serves the sensors and
            // the step.
            d.perturbation.advance(
                t + h,
                state.glide.airspeed_m_s,
                state.glide.altitude_m(),
                &mut d.turbulence_rng,
            );
            let here =
                env.sampler(Some(&d.perturbation))
                    .sample(t, &p, &state.glide.air_velocity_ned());
            if out.is_none() {
                out = Some(tick(&mut d, &plant, &state, &here, t));
            }
            let command = command_of(out.as_ref().expect("ticked"));
            // The environment is held at the step's start over its stages: a step moves the
            // point a couple of metres, over which density, wind and gravity change by parts
            // in 1e4 of what the point mass is sensitive to, and sampling it is most of a
            // stage's cost.
            let next = plant.step(&state, &command, t, h, |_, _, _| here);
            let unreachable = out.as_ref().is_some_and(|o| o.unreachable);
            if let Some(result) =
                step_end(&mut d, &plant, (&state, &next), t, h, unreachable, scenario)
            {
                return Ok(result);
            }
            state = next;
            t += h;
        }
        if t >= max_time {
            let reason = format!("still flying after {max_time:.0} s");
            let reason = d.ticker.end(t, EventKind::Timeout, reason);
            let p = state.glide.position_ned();
            let air = state.glide.air_velocity_ned();
            let v = air
                + env
                    .sampler(Some(&d.perturbation))
                    .sample(t, &p, &air)
                    .wind_ned_m_s;
            return Ok(result(&mut d, RunStatus::Timeout, Some(reason), t, p, v));
        }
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

/// The aerodynamic breakdown of the point mass for recorders: its whole force on the
/// canopy, no moments.
fn aero_output(
    plant: &PointMassVehicle,
    state: &PointMassVehicleState,
    six: &parafoil_dyn::SixDofState,
    env: &EnvSample,
) -> AeroOutput {
    let (force_ned, q, alpha) = plant.aero_force_ned(state, env);
    let force_body = six.attitude.inverse() * force_ned;
    AeroOutput {
        force_body_n: force_body,
        moment_body_n_m: Vector3::zeros(),
        canopy_force_body_n: force_body,
        canopy_moment_n_m: Vector3::zeros(),
        payload_force_body_n: Vector3::zeros(),
        airspeed_m_s: state.glide.airspeed_m_s,
        alpha_rad: alpha,
        beta_rad: 0.0,
        dynamic_pressure_pa: q,
    }
}

/// The GNC tick at `t` (s) on the point mass's truth, in the environment `here`.
fn tick<O: Observer + ?Sized>(
    d: &mut Deployment<'_, O>,
    plant: &PointMassVehicle,
    state: &PointMassVehicleState,
    here: &EnvSample,
    t: f64,
) -> gnc::GncOutput {
    let p = state.glide.position_ned();
    let v = state.glide.air_velocity_ned() + here.wind_ned_m_s;
    d.ticker.tick_with(t, p, v, here, || {
        let six = plant.six_dof_state(state, &here.wind_ned_m_s);
        let aero = aero_output(plant, state, &six, here);
        (six, aero)
    })
}

/// The end of a step from `state` to `next` (from `t`, of `h` s, the GNC judging the target
/// `unreachable` or not): the run's result if it diverged or touched down in the step (the
/// crossing interpolated), else None.
fn step_end<O: Observer + ?Sized>(
    d: &mut Deployment<'_, O>,
    plant: &PointMassVehicle,
    (state, next): (&PointMassVehicleState, &PointMassVehicleState),
    t: f64,
    h: f64,
    unreachable: bool,
    scenario: &Scenario,
) -> Option<RunResult> {
    let g = &next.glide;
    let finite = [
        g.airspeed_m_s,
        g.flight_path_angle_rad,
        g.heading_rad,
        g.radius_m,
        g.latitude_rad,
        g.longitude_rad,
        next.bank_rad,
    ]
    .iter()
    .all(|x| x.is_finite());
    if !finite || g.airspeed_m_s > 1.0e3 || g.airspeed_m_s <= 0.0 {
        let reason = format!(
            "state became {} at t = {:.2} s",
            if finite {
                "unphysical (airspeed outside 0 to 1 km/s)"
            } else {
                "non-finite"
            },
            t + h
        );
        let reason = d.ticker.end(t + h, EventKind::Diverged, reason);
        let p = state.glide.position_ned();
        let v = state.glide.air_velocity_ned();
        return Some(result(d, RunStatus::Diverged, Some(reason), t, p, v));
    }
    let (alt_before, alt_after) = (state.glide.altitude_m(), g.altitude_m());
    if alt_after > 0.0 {
        return None;
    }
    let f = crossing_fraction(alt_before, alt_after, 0.0);
    let p = state.glide.position_ned().lerp(&g.position_ned(), f);
    let t_td = t + f * h;
    let air = state
        .glide
        .air_velocity_ned()
        .lerp(&g.air_velocity_ned(), f);
    let td_env = scenario
        .environment
        .sampler(Some(&d.perturbation))
        .sample(t_td, &p, &air);
    let v = air + td_env.wind_ned_m_s;
    let status = d.ticker.touchdown(t_td, &p, unreachable);
    if d.ticker.observer.wants_samples() {
        let td = PointMassVehicleState {
            glide: PointMassState {
                radius_m: titan_env::constants::MEAN_RADIUS_M,
                ..*g
            },
            ..*next
        };
        let mut six = plant.six_dof_state(&td, &td_env.wind_ned_m_s);
        six.position_ned_m = p;
        let aero = aero_output(plant, &td, &six, &td_env);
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
