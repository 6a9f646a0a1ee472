//! One descent from parafoil deployment to touchdown: the multirate run loop.
//!
//! The GNC ticks at its own rate; between ticks the commanded deflections are held and the
//! 6-DOF dynamics take whole RK4 steps (the step is shortened, if needed, so that a whole
//! number of steps fits in a GNC period), or one step spans two GNC periods with the second
//! tick at its midpoint ([`StepPlan`], [`SixDof::begin_across_tick`]). Turbulence and sensor
//! noise advance on their own clocks, never on the integration step. Touchdown is found by
//! interpolating within the step whose height above the scenario's terrain (the spherical
//! altitude less the elevation model's elevation under the vehicle) crosses zero.

use gnc::GncOutput;
use parafoil_dyn::{SixDof, SixDofState};
use rand_chacha::ChaCha8Rng;
use titan_env::{EnvSample, EnvSampler, LocalExpansion, WindPerturbation, frame};

use super::across::across_tick;
use super::deployment::{Started, StepPlan, deploy, extend_and_expand};
use super::ticker::{GroundCrossing, Ticker, command_of};
use super::{Observer, RunResult};
use crate::{Scenario, ScenarioError};

/// One run under its parafoil, between GNC periods: the truth, the models and random
/// streams it owns, and the GNC with what the run records. [`Flight::advance`] flies one
/// period (two for a step across a tick); its phases around the dynamics
/// ([`Flight::step_start`], [`Flight::tick_here`], [`Flight::mid_tick`],
/// [`Flight::end_step`]) are separate so that the protocol of a step across a tick
/// ([`super::across`]) serves one run and several runs stepped together in SIMD lanes
/// ([`super::batch`]) alike.
pub(super) struct Flight<'s, 'o, O: Observer + ?Sized> {
    scenario: &'s Scenario,
    pub(super) model: SixDof,
    pub(super) perturbation: WindPerturbation,
    turbulence_rng: ChaCha8Rng,
    ticker: Ticker<'o, O>,
    pub(super) state: SixDofState,
    /// Simulation time, s.
    pub(super) t: f64,
    pub(super) plan: StepPlan,
    /// Span of the turbulence draws at a step's start, s: one GNC period across a tick (the
    /// midpoint draws the rest), else the step.
    h_draw: f64,
}

impl<'s, 'o, O: Observer + ?Sized> Flight<'s, 'o, O> {
    /// Sets up run `run` of campaign `seed` ([`deploy`]) with the canopy open in its trimmed
    /// glide attitude.
    pub(super) fn start(
        scenario: &'s Scenario,
        seed: u64,
        run: u64,
        observer: &'o mut O,
    ) -> Result<Started<Self>, ScenarioError> {
        let d = match deploy(scenario, seed, run, observer)? {
            Started::Flying(d) => d,
            Started::Ended(result) => return Ok(Started::Ended(result)),
        };
        let state = d.opening_state();

        let period = d.ticker.gnc.period_s();
        let plan = StepPlan::new(period, scenario.integration.step_s);
        let h = plan.step_s;
        // The actuator lag is advanced over one GNC period or one sub-step.
        let model = d
            .model
            .with_step_s(if plan.across_tick { period } else { h });
        Ok(Started::Flying(Self {
            scenario,
            model,
            perturbation: d.perturbation,
            turbulence_rng: d.turbulence_rng,
            ticker: d.ticker,
            state,
            t: d.t,
            plan,
            // A step across a tick draws the turbulence to its midpoint first, then to its end
            // from the midpoint's airspeed.
            h_draw: if plan.across_tick { period } else { h },
        }))
    }

    /// Flies one GNC period (two across a tick): the tick on the current truth, then the
    /// dynamics to the next tick. Some result when the run ended in it. Inlined so that a
    /// campaign driver compiled for a wider instruction set flies its lone runs in it too.
    #[inline(always)]
    pub(super) fn advance(&mut self) -> Option<RunResult> {
        if self.plan.across_tick {
            let mut ended = [None];
            // A copy: the flight is borrowed mutably beside it.
            let alone = *self.model.as_batch();
            across_tick(&mut [self], &alone, &mut ended);
            return ended[0].take();
        }
        let (mut local, here) = self.step_start();
        let out = self.tick_here(&here);
        for substep in 0..self.plan.substeps {
            let first = if substep == 0 {
                here
            } else {
                let (l, first) = self.step_start();
                local = l;
                first
            };
            let env_step = local.attach(&self.perturbation, self.t);
            let next = self.model.step_from(
                &self.state,
                &command_of(&out),
                self.t,
                self.plan.step_s,
                &env_step,
                &first,
            );
            if let Some(result) = self.step_end(next, &out) {
                return Some(result);
            }
        }
        self.timeout()
    }

    /// Whether this run and `other` step alike (one step across each tick pair, of the same
    /// length), so that a batch can step them together ([`super::batch`]).
    pub(super) fn pairs_with(&self, other: &Self) -> bool {
        self.plan.across_tick && self.plan == other.plan
    }

    /// The GNC tick at the step's start on the current truth, in the environment `here`
    /// sampled there.
    pub(super) fn tick_here(&mut self, here: &EnvSample) -> GncOutput {
        self.ticker.tick(self.t, &self.state, here, &self.model)
    }

    /// The end of a step across a tick at `next` (commanded by `out`): the run's result if
    /// it touched down, diverged or timed out, as [`Flight::advance`] ends a period.
    pub(super) fn end_step(&mut self, next: SixDofState, out: &GncOutput) -> Option<RunResult> {
        self.step_end(next, out).or_else(|| self.timeout())
    }

    /// The run's result if it is still flying at the scenario's maximum flight time.
    fn timeout(&mut self) -> Option<RunResult> {
        let max_time = self.scenario.mission.max_flight_time_s;
        (self.t >= max_time).then(|| {
            let (p, v) = (self.state.position_ned_m, self.state.velocity_ned_m_s());
            self.ticker.timed_out(self.t, max_time, p, v)
        })
    }

    /// Draws the turbulence over the coming interval and expands the environment about the
    /// current point ([`extend_and_expand`]): the expansion and the sample at the step's start.
    #[inline(always)]
    pub(super) fn step_start(&mut self) -> (LocalExpansion, EnvSample) {
        let v_ned = self.state.velocity_ned_m_s();
        extend_and_expand(
            &self.scenario.environment,
            &mut self.perturbation,
            &mut self.turbulence_rng,
            self.t,
            self.h_draw,
            &self.state.position_ned_m,
            &v_ned,
        )
    }

    /// [`Flight::step_start`] written into `out`: a batch's lanes fill their slots in place
    /// rather than copy the large pair from a returned temporary.
    pub(super) fn step_start_into(&mut self, out: &mut (LocalExpansion, EnvSample)) {
        *out = self.step_start();
    }

    /// The tick inside a step across a tick, at its midpoint state `mid` (time `t_mid`, s):
    /// draws the turbulence to the step's end from the airspeed there (in the first half's
    /// environment `local`), then ticks the GNC, which replaces `out`. No tick on a state that
    /// touched down on the terrain (the step's end is then below it and the crossing is
    /// interpolated) or went non-finite (the step's end is then reported as diverged).
    pub(super) fn mid_tick(
        &mut self,
        local: &LocalExpansion,
        mid: &SixDofState,
        t_mid: f64,
        out: &mut GncOutput,
    ) {
        let mid_v = mid.velocity_ned_m_s();
        let mid_wind = local
            .attach(&self.perturbation, self.t)
            .sample(t_mid, &mid.position_ned_m, &mid_v)
            .wind_ned_m_s;
        let mid_p = &mid.position_ned_m;
        let mid_alt = frame::altitude_m(mid_p);
        self.perturbation.advance(
            self.t + self.plan.step_s,
            (mid_v - mid_wind).norm(),
            mid_alt,
            &mut self.turbulence_rng,
        );
        let above_ground = self
            .scenario
            .surface()
            .height_above_ground_m(mid_alt, mid_p.x, mid_p.y)
            > 0.0;
        if mid.is_finite() && above_ground {
            let e =
                local
                    .attach(&self.perturbation, t_mid)
                    .sample(t_mid, &mid.position_ned_m, &mid_v);
            *out = self.ticker.tick(t_mid, mid, &e, &self.model);
        }
    }

    /// Takes the step's end state `next` (commanded by `out`): the run's result if it
    /// diverged or touched down in the step (the crossing interpolated), else None with the
    /// truth and time moved to the step's end.
    fn step_end(&mut self, next: SixDofState, out: &GncOutput) -> Option<RunResult> {
        let (t, h) = (self.t, self.plan.step_s);
        let (p, v) = (self.state.position_ned_m, self.state.velocity_ned_m_s());
        if !next.is_finite() || next.velocity_body_m_s.norm() > 1.0e3 {
            let unphysical = next.is_finite().then_some("speed > 1 km/s");
            return Some(self.ticker.diverged(t, h, unphysical, p, v));
        }
        let v_next = next.velocity_ned_m_s();
        let alt = (
            frame::altitude_m(&p),
            frame::altitude_m(&next.position_ned_m),
        );
        let ground = &**self.scenario.surface();
        if let Some(c) =
            GroundCrossing::of_step(t, h, ground, alt, (&p, &next.position_ned_m), (&v, &v_next))
        {
            let (scenario, model, perturbation) = (self.scenario, &self.model, &self.perturbation);
            return Some(self.ticker.landed(&c, out.unreachable, || {
                let state = SixDofState {
                    position_ned_m: c.position_ned_m,
                    ..next
                };
                let env = scenario.environment.sampler(Some(perturbation)).sample(
                    c.time_s,
                    &c.position_ned_m,
                    &c.velocity_ned_m_s,
                );
                let aero = model.aero(&state, &env);
                (state, env, aero, None)
            }));
        }
        self.state = next;
        self.t = t + h;
        None
    }
}
