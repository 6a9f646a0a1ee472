//! Several runs flown together, two at a time in the SIMD lanes of
//! [`parafoil_dyn::lanes::F64x2`]: each run keeps its own truth, time, GNC and random streams
//! ([`Flight`]), and only the RK4 steps between its ticks are taken together
//! ([`parafoil_dyn::lane_step`]). A lane whose run ends takes the next run of the batch.
//!
//! Each lane's arithmetic is the one-run step's, operation for operation, so a run flown in a
//! batch is bit-identical to the same run flown alone ([`crate::fly`]): batching, like the
//! thread count, changes no row of a campaign (tests below and in `tests/`).

use parafoil_dyn::lane_step::LaneVehicles;
use parafoil_dyn::lanes::F64x2;

use crate::runner::{Flight, Started, command_of};
use crate::{RunResult, Scenario, ScenarioError};

/// Flies `jobs` (run index and its scenario) of campaign `seed`, two at a time, and hands
/// each run's outcome to `done` with the run's position in `jobs`, in the order they end.
pub(crate) fn fly_batch(
    jobs: &[(u64, Scenario)],
    seed: u64,
    mut done: impl FnMut(usize, Result<RunResult, ScenarioError>),
) {
    // The Monte Carlo records nothing while flying: one unit observer per run.
    let mut observers = vec![(); jobs.len()];
    let mut observers = observers.iter_mut();
    let mut next = 0;
    let mut lanes: [Option<(usize, Flight<'_, '_, ()>)>; 2] = [None, None];
    // The two lanes' vehicle constants, packed again whenever a lane takes a new run.
    let mut vehicles: Option<LaneVehicles<F64x2, 2>> = None;
    loop {
        for lane in &mut lanes {
            while lane.is_none() && next < jobs.len() {
                let (run, scenario) = &jobs[next];
                let observer = observers.next().expect("one observer per job");
                match Flight::start(scenario, seed, *run, observer) {
                    Err(e) => done(next, Err(e)),
                    Ok(Started::Ended(result)) => done(next, Ok(result)),
                    Ok(Started::Flying(flight)) => {
                        *lane = Some((next, flight));
                        vehicles = None;
                    }
                }
                next += 1;
            }
        }
        let ended = match &mut lanes {
            [Some((_, a)), Some((_, b))] if a.pairs_with(b) => {
                let batch =
                    *vehicles.get_or_insert_with(|| LaneVehicles::new([&a.model, &b.model]));
                advance_pair(a, b, &batch)
            }
            [Some((_, a)), Some((_, b))] => [a.advance(), b.advance()],
            [Some((_, a)), None] => [a.advance(), None],
            [None, Some((_, b))] => [None, b.advance()],
            [None, None] => break,
        };
        for (lane, result) in lanes.iter_mut().zip(ended) {
            if let Some(result) = result {
                let (index, _) = lane.take().expect("a run that ended was flying");
                done(index, Ok(result));
            }
        }
    }
}

/// [`Flight::advance`] for two runs that pair ([`Flight::pairs_with`]): one RK4 step across
/// a tick for each, the two steps' dynamics in lanes. Each run's results, if it ended.
fn advance_pair(
    a: &mut Flight<'_, '_, ()>,
    b: &mut Flight<'_, '_, ()>,
    batch: &LaneVehicles<F64x2, 2>,
) -> [Option<RunResult>; 2] {
    let (local_a, here_a) = a.step_start();
    let mut out_a = a.tick_here(&here_a);
    let (local_b, here_b) = b.step_start();
    let mut out_b = b.tick_here(&here_b);
    let h = a.plan.step_s;
    let begun = batch.begin_across_tick(
        [&a.model, &b.model],
        &[a.state, b.state],
        &[command_of(&out_a), command_of(&out_b)],
        [a.t, b.t],
        h,
        [
            &local_a.attach(&a.perturbation, a.t),
            &local_b.attach(&b.perturbation, b.t),
        ],
        &[here_a, here_b],
    );
    let Some(half) = begun else {
        // A step-start density the mass matrix rejects: each run alone, which reports it.
        let next_a = a.across_tick_alone(&local_a, &here_a, &mut out_a);
        let next_b = b.across_tick_alone(&local_b, &here_b, &mut out_b);
        return [end(a, next_a, &out_a), end(b, next_b, &out_b)];
    };
    let mids = half.midpoints();
    let (t_mid_a, t_mid_b) = (half.midpoint_time_s(0), half.midpoint_time_s(1));
    a.mid_tick(&local_a, &mids[0], t_mid_a, &mut out_a);
    b.mid_tick(&local_b, &mids[1], t_mid_b, &mut out_b);
    let next = half.finish(
        batch,
        [&a.model, &b.model],
        [
            &local_a.attach(&a.perturbation, t_mid_a),
            &local_b.attach(&b.perturbation, t_mid_b),
        ],
        &[command_of(&out_a), command_of(&out_b)],
    );
    [end(a, next[0], &out_a), end(b, next[1], &out_b)]
}

/// The end of one run's step: touchdown, divergence or timeout, as [`Flight::advance`] ends.
fn end(
    flight: &mut Flight<'_, '_, ()>,
    next: parafoil_dyn::SixDofState,
    out: &gnc::GncOutput,
) -> Option<RunResult> {
    flight.step_end(next, out).or_else(|| flight.timeout())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispersion::{apply, draw_inputs};

    /// Dispersed runs of the default scenario flown in a batch against each flown alone: the
    /// same rows, bit for bit (`RunResult` compares every float exactly), with lanes refilled
    /// as runs of different lengths end, and every run reported once.
    #[test]
    fn a_batch_changes_no_run() {
        let nominal = Scenario::default_scenario().unwrap();
        let seed = 7;
        let jobs: Vec<(u64, Scenario)> = (0..5)
            .map(|run| {
                (
                    run,
                    apply(&nominal, &draw_inputs(&nominal.dispersions, seed, run)),
                )
            })
            .collect();
        let mut batched: Vec<Option<RunResult>> = vec![None; jobs.len()];
        fly_batch(&jobs, seed, |i, r| {
            assert!(batched[i].is_none(), "run {i} reported twice");
            batched[i] = Some(r.unwrap());
        });
        let mut times = Vec::new();
        for (i, (run, scenario)) in jobs.iter().enumerate() {
            let alone = crate::fly(scenario, seed, *run, &mut ()).unwrap();
            times.push(alone.flight_time_s);
            assert_eq!(batched[i].as_ref(), Some(&alone), "run {run}");
        }
        // The runs differ, so the lanes did hold different vehicles and did refill.
        times.dedup();
        assert_eq!(times.len(), jobs.len(), "flight times {times:?}");
    }
}
