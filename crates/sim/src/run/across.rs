//! The run protocol of one RK4 step across a GNC tick, written once for `N` runs whose
//! vehicles step together in the lanes of a [`VehicleBatch`]: one run ([`Flight::advance`])
//! is the batch of one `f64` lane, a Monte Carlo batch ([`super::batch`]) four or two lanes.
//! The run's phases around the dynamics (the step's start and tick, the midpoint tick, the
//! step's end) are [`Flight`]'s own.

use gnc::GncOutput;
use parafoil_dyn::real::{F64x2, F64x4, Real, per_lane};
use parafoil_dyn::{Controls, HalfStep, SixDofState, VehicleBatch};
use titan_env::{EnvSample, LocalEnv, LocalExpansion};

use super::flight::Flight;
use super::ticker::command_of;
use super::{Observer, RunResult};

/// How the dynamics of `N` runs in the lanes of a type are stepped: each lane type's step
/// is compiled once, out of line, and the four-lane one with AVX2, so that neither the
/// campaign driver nor a single run inlines its own copy of the whole right-hand side (each
/// copy costs compile time, and only these functions choose the instruction set the stepper
/// is compiled for). One `f64` vehicle calls the stepper's one-vehicle entries.
///
/// # Safety
/// [`F64x4`]'s methods are compiled for AVX2: call them only where the CPU has it
/// ([`super::batch::fly_batch`] checks). The other lane types have no requirement.
pub(super) trait Lanes<const N: usize>: Real {
    /// [`VehicleBatch::begin_across_tick`].
    ///
    /// # Safety
    /// The CPU has the lane type's instruction set (see the trait).
    unsafe fn begin(
        batch: &VehicleBatch<Self, N>,
        states: [&SixDofState; N],
        commands: &[Controls; N],
        t_s: [f64; N],
        dt_s: f64,
        first_half: [&LocalEnv<'_>; N],
        first: [&EnvSample; N],
    ) -> Option<HalfStep<Self, N>>;

    /// [`HalfStep::finish`].
    ///
    /// # Safety
    /// The CPU has the lane type's instruction set (see the trait).
    unsafe fn finish(
        half: &HalfStep<Self, N>,
        batch: &VehicleBatch<Self, N>,
        second_half: [&LocalEnv<'_>; N],
        commands: &[Controls; N],
    ) -> [SixDofState; N];
}

impl Lanes<1> for f64 {
    #[inline(always)]
    unsafe fn begin(
        batch: &VehicleBatch<f64, 1>,
        [state]: [&SixDofState; 1],
        [command]: &[Controls; 1],
        [t_s]: [f64; 1],
        dt_s: f64,
        [first_half]: [&LocalEnv<'_>; 1],
        [first]: [&EnvSample; 1],
    ) -> Option<HalfStep<f64, 1>> {
        batch.begin_one(state, command, t_s, dt_s, first_half, first)
    }

    #[inline(always)]
    unsafe fn finish(
        half: &HalfStep<f64, 1>,
        batch: &VehicleBatch<f64, 1>,
        [second_half]: [&LocalEnv<'_>; 1],
        [command]: &[Controls; 1],
    ) -> [SixDofState; 1] {
        [half.finish_one(batch, second_half, command)]
    }
}

/// The step of a lane type that is not one vehicle: the stepper, out of line, compiled with
/// the target features listed (`$feature`, if any).
macro_rules! batch_lanes {
    ($t:ty, $n:literal $(, $feature:literal)?) => {
        impl Lanes<$n> for $t {
            $(#[target_feature(enable = $feature)])?
            #[inline(never)]
            unsafe fn begin(
                batch: &VehicleBatch<$t, $n>,
                states: [&SixDofState; $n],
                commands: &[Controls; $n],
                t_s: [f64; $n],
                dt_s: f64,
                first_half: [&LocalEnv<'_>; $n],
                first: [&EnvSample; $n],
            ) -> Option<HalfStep<$t, $n>> {
                batch.begin_across_tick(states, commands, t_s, dt_s, first_half, first)
            }

            $(#[target_feature(enable = $feature)])?
            #[inline(never)]
            unsafe fn finish(
                half: &HalfStep<$t, $n>,
                batch: &VehicleBatch<$t, $n>,
                second_half: [&LocalEnv<'_>; $n],
                commands: &[Controls; $n],
            ) -> [SixDofState; $n] {
                half.finish(batch, second_half, commands)
            }
        }
    };
}
batch_lanes!(F64x2, 2);
// AVX2 without FMA: every operation rounds as the scalar code's does.
#[cfg(target_arch = "x86_64")]
batch_lanes!(F64x4, 4, "avx2");

/// Each lane's environment expansion and sample at its step's start
/// ([`Flight::step_start`]).
pub(super) type Starts<const N: usize> = [(LocalExpansion, EnvSample); N];

/// One period of `N` runs that step across a tick alike ([`Flight::pairs_with`]): each
/// run's step start and tick, the step of their vehicles `batch` (lane `i` flying run `i`),
/// each run's end (touchdown, divergence or timeout). Each run's result, if it ended, in
/// `ended` (which must hold None for every lane).
#[inline(always)]
pub(super) fn across_tick<O, T, const N: usize>(
    flights: &mut [&mut Flight<'_, '_, O>; N],
    batch: &VehicleBatch<T, N>,
    ended: &mut [Option<RunResult>; N],
) where
    O: Observer + ?Sized,
    T: Lanes<N>,
{
    // Lane 0 seeds the arrays (no placeholder values, no Options to unwrap and copy); the
    // runs are independent, so the order of their steps' starts and ticks does not matter.
    let start = flights[0].step_start();
    let mut starts = [start; N];
    let mut outs = [flights[0].tick_here(&start.1); N];
    for i in 1..N {
        flights[i].step_start_into(&mut starts[i]);
        outs[i] = flights[i].tick_here(&starts[i].1);
    }
    let next = step_across(flights, batch, &starts, &mut outs);
    for i in 0..N {
        ended[i] = flights[i].end_step(next[i], &outs[i]);
    }
}

/// The dynamics of the step across a tick, with the midpoint ticks between its halves, which
/// replace `outs`: the states at the step's end.
#[inline(always)]
fn step_across<O, T, const N: usize>(
    flights: &mut [&mut Flight<'_, '_, O>; N],
    batch: &VehicleBatch<T, N>,
    starts: &Starts<N>,
    outs: &mut [GncOutput; N],
) -> [SixDofState; N]
where
    O: Observer + ?Sized,
    T: Lanes<N>,
{
    let begun = {
        let firsts = attached(starts, flights, |i| flights[i].t);
        // SAFETY: the batch driver flies a lane type only on a CPU with its instruction set.
        unsafe {
            T::begin(
                batch,
                per_lane(&flights[0].state, |i| &flights[i].state),
                &commands(outs),
                per_lane(0.0, |i| flights[i].t),
                flights[0].plan.step_s,
                per_lane(&firsts[0], |i| &firsts[i]),
                per_lane(&starts[0].1, |i| &starts[i].1),
            )
        }
    };
    // Borrowed, not moved out: the lanes' half-step state is large.
    let Some(half) = &begun else {
        return rejected(flights, starts, outs);
    };
    let mids = half.midpoints();
    for i in 0..N {
        let t_mid = half.midpoint_time_s(i);
        flights[i].mid_tick(&starts[i].0, &mids[i], t_mid, &mut outs[i]);
    }
    let seconds = attached(starts, flights, |i| half.midpoint_time_s(i));
    // SAFETY: as for the first half.
    unsafe {
        T::finish(
            half,
            batch,
            per_lane(&seconds[0], |i| &seconds[i]),
            &commands(outs),
        )
    }
}

/// The step when a lane's step-start density is one the mass matrix rejects: one run alone
/// diverges (a non-finite end state, which [`Flight::end_step`] reports); of several, each
/// is stepped alone, so that only the bad one diverges.
#[cold]
#[inline(never)]
fn rejected<O: Observer + ?Sized, const N: usize>(
    flights: &mut [&mut Flight<'_, '_, O>; N],
    starts: &Starts<N>,
    outs: &mut [GncOutput; N],
) -> [SixDofState; N] {
    let mut next = [SixDofState::nan(); N];
    if N > 1 {
        for i in 0..N {
            let alone = *flights[i].model.as_batch();
            let mut out = [outs[i]];
            next[i] = step_across(&mut [&mut *flights[i]], &alone, &[starts[i]], &mut out)[0];
            outs[i] = out[0];
        }
    }
    next
}

// The per-lane arguments of a step, built with `per_lane` and as references where a value is
// large: `array::map` and `from_fn` were not inlined in the batch, and copied whole states
// and samples.

/// Each lane's command for the next (half) step.
#[inline(always)]
fn commands<const N: usize>(outs: &[GncOutput; N]) -> [Controls; N] {
    per_lane(Controls::NEUTRAL, |i| command_of(&outs[i]))
}

/// Each lane's step-start expansion attached to its perturbation at time `t_s(i)` (s).
#[inline(always)]
fn attached<'a, O: Observer + ?Sized, const N: usize>(
    starts: &Starts<N>,
    flights: &'a [&mut Flight<'_, '_, O>; N],
    t_s: impl Fn(usize) -> f64,
) -> [LocalEnv<'a>; N] {
    // Lane 0 seeds the array and is not attached a second time.
    let attach = |i: usize| starts[i].0.attach(&flights[i].perturbation, t_s(i));
    let mut out = [attach(0); N];
    for (i, o) in out.iter_mut().enumerate().skip(1) {
        *o = attach(i);
    }
    out
}
