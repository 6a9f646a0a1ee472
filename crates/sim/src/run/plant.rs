//! The run loop of the models other than the rigid 6-DOF body (the point mass, the multibody
//! vehicle): from deployment, a GNC tick at the start of each period, then whole steps of the
//! model's dynamics to the next tick, until touchdown, divergence or the time limit. The rigid
//! body has its own loop ([`super::flight::Flight`]) because it also steps across a tick and
//! flies in SIMD batches.

use gnc::GncOutput;
use nalgebra::Vector3;
use parafoil_dyn::Controls;

use super::deployment::Deployment;
use super::ticker::command_of;
use super::{Observer, RunResult};

/// What a model gives the shared run loop: its environment at a step's start, the GNC tick
/// on its truth, its step, and how a step ends.
pub(super) trait Plant {
    /// The model's state.
    type State;
    /// What a step needs of the environment (drawn and sampled at its start).
    type StepEnv;

    /// Draws the turbulence for the step from `t` (s) of `h` (s) and samples the environment
    /// at its start for `state`.
    fn step_env<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        state: &Self::State,
        t: f64,
        h: f64,
    ) -> Self::StepEnv;

    /// The GNC tick at `t` (s) on the truth of `state` in `env`.
    fn tick<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        state: &Self::State,
        env: &Self::StepEnv,
        t: f64,
    ) -> GncOutput;

    /// One step of `h` (s) from `state` at `t` (s) under `command`.
    fn step<O: Observer + ?Sized>(
        &self,
        d: &Deployment<'_, O>,
        state: &Self::State,
        command: &Controls,
        t: f64,
        h: f64,
        env: &Self::StepEnv,
    ) -> Self::State;

    /// The end of a step from `state` to `next` (from `t`, of `h` s, the GNC judging the
    /// target `unreachable` or not): the run's result if it diverged or touched down in the
    /// step (the crossing interpolated), else None.
    fn step_end<O: Observer + ?Sized>(
        &self,
        d: &mut Deployment<'_, O>,
        states: (&Self::State, &Self::State),
        t: f64,
        h: f64,
        unreachable: bool,
    ) -> Option<RunResult>;

    /// Position (m, NED) and ground velocity (m/s, NED) of `state` at `t` (s), for the row
    /// of a run that timed out.
    fn ground_motion<O: Observer + ?Sized>(
        &self,
        d: &Deployment<'_, O>,
        state: &Self::State,
        t: f64,
    ) -> (Vector3<f64>, Vector3<f64>);
}

/// Flies `plant` from `state` at deployment `d`: per GNC period a tick, then `substeps`
/// steps of `h` (s), until the run ends (at the latest at `max_time`, s).
pub(super) fn fly_plant<O: Observer + ?Sized, P: Plant>(
    mut d: Deployment<'_, O>,
    plant: &P,
    mut state: P::State,
    (h, substeps): (f64, usize),
    max_time: f64,
) -> RunResult {
    let mut t = d.t;
    loop {
        let mut out: Option<GncOutput> = None;
        for _ in 0..substeps {
            let env = plant.step_env(&mut d, &state, t, h);
            let out = &*out.get_or_insert_with(|| plant.tick(&mut d, &state, &env, t));
            let next = plant.step(&d, &state, &command_of(out), t, h, &env);
            let states = (&state, &next);
            if let Some(result) = plant.step_end(&mut d, states, t, h, out.unreachable) {
                return result;
            }
            state = next;
            t += h;
        }
        if t >= max_time {
            let (p, v) = plant.ground_motion(&d, &state, t);
            return d.ticker.timed_out(t, max_time, p, v);
        }
    }
}
