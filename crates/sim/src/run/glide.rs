//! One descent of the point-mass vehicle (`vehicle.model: point_mass`): the run loop of
//! [`super::flight`] with the 3-DOF plant of [`parafoil_dyn::glider`] in place of the 6-DOF
//! body. Deployment, drogue, sensors, GNC, turbulence clock, events and results are the 6-DOF
//! run's ([`super::deployment::deploy`], [`super::ticker`]); only the dynamics differ.
//!
//! The point mass has no fast modes, so a step spans one GNC period (or the requested step,
//! if shorter), and its RK4 stages see the environment of the step's start (docs/physics.md
//! section 25).

use nalgebra::Vector3;
use parafoil_dyn::glider::{PointMassVehicle, PointMassVehicleState};
use parafoil_dyn::point_mass::PointMassState;
use parafoil_dyn::{AeroOutput, Controls};
use titan_env::{EnvSample, EnvSampler};

use super::deployment::{Deployment, Started, StepPlan, deploy};
use super::plant::{Plant, fly_plant};
use super::ticker::GroundCrossing;
use super::{Observer, RunResult};
use crate::{Scenario, ScenarioError};

/// Flies one descent of `scenario` with the point-mass vehicle, random streams of campaign
/// `seed`, run `run`, reporting to `observer` (as [`crate::fly`]).
pub(super) fn fly_point_mass<O: Observer + ?Sized>(
    scenario: &Scenario,
    seed: u64,
    run: u64,
    observer: &mut O,
) -> Result<RunResult, ScenarioError> {
    let d = match deploy(scenario, seed, run, observer)? {
        Started::Flying(d) => d,
        Started::Ended(result) => return Ok(result),
    };
    let payload = &scenario.vehicle.payload;
    let volume = payload.length_m * payload.width_m * payload.height_m;
    // The deployment's straight trim is the point mass's straight glide; the turn and brake
    // tables are the nominal vehicle's, rescaled.
    let vehicle = match &scenario.point_mass {
        Some(nominal) => nominal.rescaled(&d.model, &d.trim, volume),
        None => PointMassVehicle::from_straight_trim(&d.model, &d.trim, volume),
    };
    let state = Located::new(PointMassVehicleState {
        glide: PointMassState::from_ned(
            &d.position_ned_m,
            d.airspeed_m_s,
            -d.trim.glide_angle_rad,
            d.heading_rad,
        ),
        bank_rad: 0.0,
        deflection: Controls::NEUTRAL,
    });
    let period = d.ticker.gnc.period_s();
    let plan = StepPlan::new(period, scenario.integration.step_s);
    let steps = if plan.across_tick {
        (period, 1)
    } else {
        (plan.step_s, plan.substeps)
    };
    let plant = PointMassPlant { vehicle, scenario };
    let max_time = scenario.mission.max_flight_time_s;
    Ok(fly_plant(d, &plant, state, steps, max_time))
}

/// A point-mass state with its target-NED position (m) and air-relative velocity (m/s),
/// evaluated once: a step's end state is the next step's start, its tick's truth and the
/// end of its ground-crossing test.
#[derive(Debug, Clone, Copy)]
struct Located {
    vehicle: PointMassVehicleState,
    position_ned_m: Vector3<f64>,
    air_velocity_ned_m_s: Vector3<f64>,
}

impl Located {
    fn new(vehicle: PointMassVehicleState) -> Self {
        Self {
            position_ned_m: vehicle.glide.position_ned(),
            air_velocity_ned_m_s: vehicle.glide.air_velocity_ned(),
            vehicle,
        }
    }
}

/// The point-mass vehicle in the scenario it flies.
struct PointMassPlant<'s> {
    vehicle: PointMassVehicle,
    scenario: &'s Scenario,
}

impl Plant for PointMassPlant<'_> {
    type State = Located;
    type StepEnv = EnvSample;

    fn step_env<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        state: &Self::State,
        t: f64,
        h: f64,
    ) -> EnvSample {
        // The turbulence drawn to the step's end takes its AR(1) coefficient from the
        // airspeed now, as in the 6-DOF run (`deployment::extend_and_expand`); the point mass
        // knows its airspeed, so one sample of the environment serves the sensors and the
        // step.
        let glide = &state.vehicle.glide;
        d.perturbation.advance(
            t + h,
            glide.airspeed_m_s,
            glide.altitude_m(),
            &mut d.turbulence_rng,
        );
        self.scenario
            .environment
            .sampler(Some(&d.perturbation))
            .sample(t, &state.position_ned_m, &state.air_velocity_ned_m_s)
    }

    fn tick<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        state: &Self::State,
        here: &EnvSample,
        t: f64,
    ) -> gnc::GncOutput {
        let p = state.position_ned_m;
        let v = state.air_velocity_ned_m_s + here.wind_ned_m_s;
        let state = &state.vehicle;
        // The point mass has no attitude of its own: the IMU sees the one its bank, flight
        // path and trim pitch give.
        let six = self.vehicle.six_dof_state(state, &here.wind_ned_m_s);
        d.ticker.tick_with(t, p, v, six.attitude, here, || {
            let aero = aero_output(&self.vehicle, state, &six, here);
            (six, aero, None)
        })
    }

    fn step<O: Observer + ?Sized>(
        &self,
        _d: &Deployment<'_, O>,
        state: &Self::State,
        command: &Controls,
        t: f64,
        h: f64,
        here: &EnvSample,
    ) -> Self::State {
        // The environment is held at the step's start over its stages: a step moves the
        // point a couple of metres, over which density, wind and gravity change by parts in
        // 1e4 of what the point mass is sensitive to, and sampling it is most of a stage's
        // cost.
        Located::new(
            self.vehicle
                .step(&state.vehicle, command, t, h, |_, _, _| *here),
        )
    }

    fn step_end<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        (state, located): (&Self::State, &Self::State),
        t: f64,
        h: f64,
        unreachable: bool,
    ) -> Option<RunResult> {
        let next = &located.vehicle;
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
        let (p, air) = (state.position_ned_m, state.air_velocity_ned_m_s);
        if !finite || g.airspeed_m_s > 1.0e3 || g.airspeed_m_s <= 0.0 {
            let unphysical = finite.then_some("airspeed outside 0 to 1 km/s");
            return Some(d.ticker.diverged(t, h, unphysical, p, air));
        }
        // The crossing of the air-relative motion on the scenario's terrain; the ground
        // velocity adds the wind there.
        let mut c = GroundCrossing::of_step(
            t,
            h,
            self.scenario.surface(),
            (state.vehicle.glide.altitude_m(), g.altitude_m()),
            (&p, &located.position_ned_m),
            (&air, &located.air_velocity_ned_m_s),
        )?;
        let td_env = self
            .scenario
            .environment
            .sampler(Some(&d.perturbation))
            .sample(c.time_s, &c.position_ned_m, &c.velocity_ned_m_s);
        c.velocity_ned_m_s += td_env.wind_ned_m_s;
        Some(d.ticker.landed(&c, unreachable, || {
            let td = PointMassVehicleState {
                glide: PointMassState {
                    radius_m: titan_env::constants::MEAN_RADIUS_M + c.ground_altitude_m,
                    ..*g
                },
                ..*next
            };
            let mut six = self.vehicle.six_dof_state(&td, &td_env.wind_ned_m_s);
            six.position_ned_m = c.position_ned_m;
            let aero = aero_output(&self.vehicle, &td, &six, &td_env);
            (six, td_env, aero, None)
        }))
    }

    fn ground_motion<O: Observer + ?Sized>(
        &self,
        d: &Deployment<'_, O>,
        state: &Self::State,
        t: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (p, air) = (state.position_ned_m, state.air_velocity_ned_m_s);
        let wind = self
            .scenario
            .environment
            .sampler(Some(&d.perturbation))
            .sample(t, &p, &air)
            .wind_ned_m_s;
        (p, air + wind)
    }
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
