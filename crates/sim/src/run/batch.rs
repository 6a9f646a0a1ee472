//! Several runs flown together in the SIMD lanes of [`parafoil_dyn::real`] (four with
//! AVX2, else two): each run keeps its own truth, time, GNC and random streams
//! (a `Flight`), and only the RK4 steps between its ticks are taken together
//! ([`parafoil_dyn::stepper`]). A lane whose run ends takes the next run of the batch.
//!
//! Each lane's arithmetic is the one-run step's, operation for operation, so a run flown in a
//! batch is bit-identical to the same run flown alone ([`crate::fly`]): batching, like the
//! thread count, changes no row of a campaign (tests below and in `tests/`).

use parafoil_dyn::real::{F64x2, F64x4, per_lane};
use parafoil_dyn::{SixDof, VehicleBatch};

use super::across::{Lanes, across_tick};
use super::deployment::Started;
use super::flight::Flight;
use crate::scenario::file::VehicleModel;
use crate::{RunResult, Scenario, ScenarioError};

/// What a batch calls as each run ends: the run's position in the jobs and its outcome.
type Done<'a> = dyn FnMut(usize, Result<RunResult, ScenarioError>) + 'a;

/// The batch's entry point, and the one place it picks an instruction set: flies `jobs`
/// (run index and its scenario) of campaign `seed` in lanes (four of
/// [`F64x4`] where the CPU has AVX2, else two of [`F64x2`]), and hands each run's outcome
/// to `done` with the run's position in `jobs`, in the order they end.
pub fn fly_batch(
    jobs: &[(u64, Scenario)],
    seed: u64,
    mut done: impl FnMut(usize, Result<RunResult, ScenarioError>),
) {
    // Only the rigid model has lanes: the point mass's and the multibody model's runs fly
    // one by one.
    if jobs
        .first()
        .is_some_and(|(_, s)| s.vehicle_model != VehicleModel::Rigid6Dof)
    {
        for (i, (run, scenario)) in jobs.iter().enumerate() {
            done(i, crate::fly(scenario, seed, *run, &mut ()));
        }
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { fly_avx2(jobs, seed, &mut done) };
        return;
    }
    fly_lanes::<F64x2, 2>(jobs, seed, &mut done);
}

/// [`fly_lanes`] in four lanes, compiled for AVX2 (one 256-bit register per lane value).
/// AVX2 without FMA: every operation rounds as the scalar code's does.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fly_avx2(jobs: &[(u64, Scenario)], seed: u64, done: &mut Done<'_>) {
    fly_lanes::<F64x4, 4>(jobs, seed, done);
}

/// Flies `jobs` (run index and its scenario) of campaign `seed`, `N` at a time in the lanes
/// of `T`, and hands each run's outcome to `done` with the run's position in `jobs`, in the
/// order they end.
#[inline(always)]
fn fly_lanes<T: Lanes<N>, const N: usize>(
    jobs: &[(u64, Scenario)],
    seed: u64,
    done: &mut Done<'_>,
) {
    // The Monte Carlo records nothing while flying: one unit observer per run.
    let mut observers = vec![(); jobs.len()];
    let mut observers = observers.iter_mut();
    let mut next = 0;
    let mut lanes: [Option<(usize, Flight<'_, '_, ()>)>; N] = [const { None }; N];
    // The lanes' vehicle constants, packed again whenever a lane takes a new run.
    let mut vehicles: Option<VehicleBatch<T, N>> = None;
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
        let flying = lanes.iter().filter(|l| l.is_some()).count();
        if flying == 0 {
            break;
        }
        let together = flying == N && {
            let first = &lanes[0].as_ref().expect("flying").1;
            lanes
                .iter()
                .all(|l| l.as_ref().is_some_and(|(_, f)| f.pairs_with(first)))
        };
        // Filled in place: an array of run results is large, and moving it costs a memcpy per
        // step.
        let mut ended: [Option<RunResult>; N] = [const { None }; N];
        if together {
            let mut flights = lanes.each_mut().map(|l| &mut l.as_mut().expect("flying").1);
            let batch = vehicles.get_or_insert_with(|| VehicleBatch::new(models(&flights)));
            across_tick(&mut flights, batch, &mut ended);
        } else {
            for (lane, e) in lanes.iter_mut().zip(ended.iter_mut()) {
                if let Some((_, flight)) = lane {
                    *e = flight.advance();
                }
            }
        }
        for (lane, result) in lanes.iter_mut().zip(&mut ended) {
            if let Some(result) = result.take() {
                let (index, _) = lane.take().expect("a run that ended was flying");
                done(index, Ok(result));
            }
        }
    }
}

/// Each lane's model.
#[inline(always)]
fn models<'a, const N: usize>(flights: &'a [&mut Flight<'_, '_, ()>; N]) -> [&'a SixDof; N] {
    per_lane(&flights[0].model, |i| &flights[i].model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::draws::{apply, draw_inputs};

    /// Dispersed runs of the default scenario flown in batches (the dispatched lanes, four
    /// with AVX2, and two lanes explicitly) against each flown alone: the same rows, bit for
    /// bit (`RunResult` compares every float exactly), with lanes refilled as runs of
    /// different lengths end, and every run reported once.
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
        let alone: Vec<RunResult> = jobs
            .iter()
            .map(|(run, scenario)| crate::fly(scenario, seed, *run, &mut ()).unwrap())
            .collect();
        let collect = |fly: &dyn Fn(&mut Done<'_>)| {
            let mut batched: Vec<Option<RunResult>> = vec![None; jobs.len()];
            fly(&mut |i, r| {
                assert!(batched[i].is_none(), "run {i} reported twice");
                batched[i] = Some(r.unwrap());
            });
            batched
        };
        let dispatched = collect(&|done| fly_batch(&jobs, seed, done));
        let two = collect(&|done| fly_lanes::<F64x2, 2>(&jobs, seed, done));
        for (i, a) in alone.iter().enumerate() {
            // Compared as printed: a reachable run's predicted miss is NaN, never `==` itself.
            let same = |r: &Option<RunResult>| format!("{r:?}") == format!("{:?}", Some(a));
            assert!(same(&dispatched[i]), "run {i}, dispatched lanes");
            assert!(same(&two[i]), "run {i}, two lanes");
        }
        // The runs differ, so the lanes did hold different vehicles and did refill.
        let mut times: Vec<f64> = alone.iter().map(|r| r.flight_time_s).collect();
        times.dedup();
        assert_eq!(times.len(), jobs.len(), "flight times {times:?}");
    }
}
