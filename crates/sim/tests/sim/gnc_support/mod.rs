//! Shared by the `gnc_*` tests, which fly the GNC through the product's runner
//! (`titan_sim::fly`): scenarios built from the embedded default, held-out seeds, and an
//! observer that keeps what the tests check.
#![allow(dead_code)]

use gnc::Phase;
use titan_sim::campaign::{ArgumentNames, Campaign, CampaignRun};
use titan_sim::{Observer, RunResult, RunStatus, Sample, Scenario, fly};

/// Campaign seed of the GNC tests. Held out: the guidance was tuned on campaign seed 1
/// (`titan-sim mc`) and on seeds 1..=20 of run 0 (`fly_seeds`); this seed is used nowhere else.
pub const HELD_OUT_SEED: u64 = 0x6e63_2021;

/// `runs` runs of `s` on the held-out seed through the product's campaign loop
/// (`titan_sim::campaign::Campaign`) on `threads` threads.
pub fn held_out_campaign(s: &Scenario, runs: u64, threads: usize) -> CampaignRun {
    const NAMES: ArgumentNames = ArgumentNames {
        runs: "runs",
        run_range: "run_range",
        threads: "threads",
    };
    Campaign::new(s, runs, None, HELD_OUT_SEED, false, Some(threads), NAMES)
        .unwrap()
        .run(&|| {})
        .unwrap()
}

/// Mean flight time of a campaign's runs, s.
pub fn mean_flight_time(c: &CampaignRun) -> f64 {
    c.rows.iter().map(|r| r.result.flight_time_s).sum::<f64>() / c.rows.len() as f64
}

/// The embedded default scenario with the YAML `overlay` on top (fields left out keep their
/// defaults, as in a scenario file).
pub fn scenario(overlay: &str) -> Scenario {
    Scenario::from_yaml_str(overlay, "gnc test", None).expect("valid test scenario")
}

/// The embedded default: the paper's vehicle deployed at 40 km, 30 km west and 30 km south of
/// the target, in the perturbed logistic wind (large-scale offsets and turbulence).
pub fn default_scenario() -> Scenario {
    Scenario::default_scenario().expect("embedded default scenario")
}

/// A short guided descent: deployment at 5 km, 2 km south and 3 km west of the target, heading
/// north, at the trim airspeed there, in the default perturbed wind.
pub const SHORT_DESCENT: &str = "
mission:
  initial: {north_m: -2000, east_m: -3000, altitude_m: 5000, airspeed_m_s: 9, heading_deg: 0}
";

/// What a run looked like from the GNC's side, gathered from the runner's samples.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Phase at every sample, with its first time: the phases in the order flown.
    pub phases: Vec<(f64, Phase)>,
    /// Largest |roll| above 20 km, rad.
    pub max_abs_roll_high_rad: f64,
    /// Plans made by the end of the run.
    pub plans: u32,
    /// Horizontal wind-estimate error (estimate minus truth), m/s, every 10 s after the first
    /// 20 s.
    pub wind_errors_m_s: Vec<f64>,
    /// Relative density-estimate error (estimate / truth - 1), every 10 s.
    pub density_errors: Vec<f64>,
    /// Every sample: (altitude m, whether a TRN fix arrived).
    pub nav_fixes: Vec<(f64, bool)>,
    /// Every sample's commanded (delta_a, delta_s).
    pub commands: Vec<(f64, f64)>,
    next_estimate_check_s: f64,
}

impl Trace {
    /// The phases flown, in order.
    pub fn phase_order(&self) -> Vec<Phase> {
        self.phases.iter().map(|p| p.1).collect()
    }

    /// The phase at the end of the run.
    pub fn final_phase(&self) -> Phase {
        self.phases.last().expect("at least one sample").1
    }
}

impl Observer for Trace {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.phases.last().is_none_or(|p| p.1 != s.phase) {
            self.phases.push((s.time_s, s.phase));
        }
        if s.altitude_m > 20_000.0 {
            let roll = s.state.attitude.euler_angles().0;
            self.max_abs_roll_high_rad = self.max_abs_roll_high_rad.max(roll.abs());
        }
        let tel = s.telemetry;
        self.plans = tel.plan_count;
        if s.time_s >= self.next_estimate_check_s {
            self.next_estimate_check_s = s.time_s + 10.0;
            if s.time_s > 20.0 {
                let e = tel.wind_est_ned_m_s - s.env.wind_ned_m_s;
                self.wind_errors_m_s.push(e.x.hypot(e.y));
            }
            self.density_errors
                .push(tel.density_est_kg_m3 / s.env.density_kg_m3 - 1.0);
        }
        self.nav_fixes.push((s.altitude_m, tel.nav_fix_received));
        self.commands.push((s.command.delta_a, s.command.delta_s));
    }
}

/// Flies run `run` of the held-out campaign seed on `scenario`, tracing it.
pub fn fly_traced(scenario: &Scenario, run: u64) -> (RunResult, Trace) {
    let mut trace = Trace::default();
    let r = fly(scenario, HELD_OUT_SEED, run, &mut trace).expect("the scenario runs");
    (r, trace)
}

/// Flies runs `runs` of the held-out seed on `scenario`; returns the misses, m, sorted, after
/// checking that each run landed (reachable) in the flare.
pub fn landed_misses(scenario: &Scenario, runs: std::ops::Range<u64>, label: &str) -> Vec<f64> {
    let mut misses: Vec<f64> = runs
        .map(|run| {
            let (r, trace) = fly_traced(scenario, run);
            eprintln!(
                "{label} run {run}: {} miss {:.1} m, {:.0} s, vz {:.2} m/s, {} plans",
                r.status.as_str(),
                r.miss_m,
                r.flight_time_s,
                r.touchdown_vertical_m_s,
                trace.plans
            );
            assert_eq!(r.status, RunStatus::Landed, "{label} run {run}: {r:?}");
            assert_eq!(trace.final_phase(), Phase::Flare, "{label} run {run}");
            r.miss_m
        })
        .collect();
    misses.sort_by(f64::total_cmp);
    misses
}

/// Median of sorted values.
pub fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}
