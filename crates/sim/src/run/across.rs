//! The run protocol of one RK4 step across a GNC tick, written once: for one run
//! ([`Alone`], from [`Flight::advance`]) and for several runs whose dynamics step together
//! in SIMD lanes ([`super::batch`]). Only the dynamics differ ([`AcrossTickDynamics`]); the
//! run's phases around them (the step's start and tick, the midpoint tick, the step's end)
//! are [`Flight`]'s own.

use gnc::GncOutput;
use parafoil_dyn::SixDofState;
use parafoil_dyn::sixdof::AcrossTick;
use titan_env::{EnvSample, LocalExpansion};

use super::flight::{Flight, command_of};
use super::{Observer, RunResult};

/// Each lane's environment expansion and sample at its step's start
/// ([`Flight::step_start`]).
pub(super) type Starts<const N: usize> = [(LocalExpansion, EnvSample); N];

/// The dynamics of one RK4 step across a tick for `N` runs, between the runs' phases.
pub(super) trait AcrossTickDynamics<O: Observer + ?Sized, const N: usize> {
    /// The lanes' step up to its midpoint.
    type Half;

    /// Begins every lane's step from its start (`starts`) with the commands `outs` of the
    /// ticks there; None if the step cannot begin (a step-start density the mass matrix
    /// rejects).
    fn begin(
        &self,
        flights: &[&mut Flight<'_, '_, O>; N],
        starts: &Starts<N>,
        outs: &[GncOutput; N],
    ) -> Option<Self::Half>;

    /// Each lane's state at the midpoint.
    fn midpoints(half: &Self::Half) -> [SixDofState; N];

    /// Lane `i`'s midpoint time, s.
    fn midpoint_time_s(half: &Self::Half, i: usize) -> f64;

    /// Completes every lane's step with the commands `outs` of the midpoint ticks: the
    /// states at the step's end.
    fn finish(
        &self,
        half: &Self::Half,
        flights: &[&mut Flight<'_, '_, O>; N],
        starts: &Starts<N>,
        outs: &[GncOutput; N],
    ) -> [SixDofState; N];

    /// The states at the step's end when it could not begin (`outs` as for the midpoint).
    fn rejected(
        &self,
        flights: &mut [&mut Flight<'_, '_, O>; N],
        starts: &Starts<N>,
        outs: &mut [GncOutput; N],
    ) -> [SixDofState; N];
}

/// One period of `N` runs that step across a tick alike ([`Flight::pairs_with`]): each
/// run's step start and tick, the step through `dynamics`, each run's end (touchdown,
/// divergence or timeout). Each run's result, if it ended, in `ended` (which must hold None
/// for every lane).
#[inline(always)]
pub(super) fn across_tick<O, D, const N: usize>(
    flights: &mut [&mut Flight<'_, '_, O>; N],
    dynamics: &D,
    ended: &mut [Option<RunResult>; N],
) where
    O: Observer + ?Sized,
    D: AcrossTickDynamics<O, N>,
{
    // Lane 0 seeds the arrays (no placeholder values, no Options to unwrap and copy); the
    // runs are independent, so the order of their steps' starts and ticks does not matter.
    let start = flights[0].step_start();
    let mut starts = [start; N];
    let mut outs = [flights[0].tick_here(&start.1); N];
    for i in 1..N {
        starts[i] = flights[i].step_start();
        outs[i] = flights[i].tick_here(&starts[i].1);
    }
    let next = step_across(flights, dynamics, &starts, &mut outs);
    for i in 0..N {
        ended[i] = flights[i].end_step(next[i], &outs[i]);
    }
}

/// The dynamics of the step across a tick with the midpoint ticks between its halves, which
/// replace `outs`: the states at the step's end.
#[inline(always)]
pub(super) fn step_across<O, D, const N: usize>(
    flights: &mut [&mut Flight<'_, '_, O>; N],
    dynamics: &D,
    starts: &Starts<N>,
    outs: &mut [GncOutput; N],
) -> [SixDofState; N]
where
    O: Observer + ?Sized,
    D: AcrossTickDynamics<O, N>,
{
    // Borrowed, not moved out: the lanes' half-step state is large.
    let begun = dynamics.begin(flights, starts, outs);
    let Some(half) = &begun else {
        return dynamics.rejected(flights, starts, outs);
    };
    let mids = D::midpoints(half);
    for i in 0..N {
        let t_mid = D::midpoint_time_s(half, i);
        flights[i].mid_tick(&starts[i].0, &mids[i], t_mid, &mut outs[i]);
    }
    dynamics.finish(half, flights, starts, outs)
}

/// One run's own dynamics ([`parafoil_dyn::SixDof::begin_across_tick`]).
pub(super) struct Alone;

impl<O: Observer + ?Sized> AcrossTickDynamics<O, 1> for Alone {
    type Half = AcrossTick;

    #[inline(always)]
    fn begin(
        &self,
        flights: &[&mut Flight<'_, '_, O>; 1],
        starts: &Starts<1>,
        outs: &[GncOutput; 1],
    ) -> Option<AcrossTick> {
        let (f, (local, first)) = (&flights[0], &starts[0]);
        f.model.begin_across_tick(
            &f.state,
            &command_of(&outs[0]),
            f.t,
            f.plan.step_s,
            &local.attach(&f.perturbation, f.t),
            first,
        )
    }

    #[inline(always)]
    fn midpoints(half: &AcrossTick) -> [SixDofState; 1] {
        [half.midpoint()]
    }

    #[inline(always)]
    fn midpoint_time_s(half: &AcrossTick, _i: usize) -> f64 {
        half.midpoint_time_s()
    }

    #[inline(always)]
    fn finish(
        &self,
        half: &AcrossTick,
        flights: &[&mut Flight<'_, '_, O>; 1],
        starts: &Starts<1>,
        outs: &[GncOutput; 1],
    ) -> [SixDofState; 1] {
        let f = &flights[0];
        [half.finish(
            &f.model,
            &starts[0].0.attach(&f.perturbation, half.midpoint_time_s()),
            &command_of(&outs[0]),
        )]
    }

    /// A run whose step cannot begin diverges: a non-finite end state, which
    /// [`Flight::end_step`] reports.
    fn rejected(
        &self,
        _flights: &mut [&mut Flight<'_, '_, O>; 1],
        _starts: &Starts<1>,
        _outs: &mut [GncOutput; 1],
    ) -> [SixDofState; 1] {
        [SixDofState::nan()]
    }
}
