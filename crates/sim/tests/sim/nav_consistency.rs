//! The navigation filter's consistency over a Monte Carlo: its normalised estimation error
//! squared (NEES) against the truth, averaged over the runs at each sampled time, lies in its
//! two-sided 95% chi-square interval (Bar-Shalom, Li & Kirubarajan, *Estimation with
//! Applications to Tracking and Navigation*, 2001, section 5.4.2) at at least 90% of the
//! sampled times; an overconfident filter fails the same test from above, a cautious one from
//! below.

use nalgebra::{Matrix3, Vector3};
use titan_sim::campaign::draws;
use titan_sim::{Observer, Sample, Scenario, fly};

use crate::gnc_support::{HELD_OUT_SEED, default_scenario};

/// Sampled times after deployment, s: every 100 s while every run is still flying (the
/// default descent lasts ~5500 s).
const TIMES: std::ops::RangeInclusive<u32> = 1..=50;
const STEP_S: f64 = 100.0;
const RUNS: u64 = 100;

/// The position and velocity NEES of one run at each sampled time.
#[derive(Default)]
struct Nees {
    next: usize,
    position: Vec<f64>,
    horizontal: Vec<f64>,
    velocity: Vec<f64>,
}

fn nees(e: &Vector3<f64>, p: &Matrix3<f64>) -> f64 {
    p.try_inverse()
        .map_or(f64::INFINITY, |inv| (e.transpose() * inv * e)[(0, 0)])
}

impl Observer for Nees {
    fn sample(&mut self, s: &Sample<'_>) {
        let due = (*TIMES.start() as usize + self.next) as f64 * STEP_S;
        if self.next >= TIMES.count() || s.time_s + 1e-9 < due {
            return;
        }
        let Some(n) = s.telemetry.nav else { return };
        let ep = n.position_ned_m - s.state.position_ned_m;
        let ev = n.velocity_ned_m_s - s.state.velocity_ned_m_s();
        self.position.push(nees(&ep, &n.position_cov_m2));
        let ph = n.position_cov_m2.fixed_view::<2, 2>(0, 0).into_owned();
        self.horizontal
            .push(ph.try_inverse().map_or(f64::INFINITY, |inv| {
                (ep.xy().transpose() * inv * ep.xy())[(0, 0)]
            }));
        self.velocity.push(nees(&ev, &n.velocity_cov_m2_s2));
        self.next += 1;
    }
}

/// The chi-square quantile `z` standard normals out, `k` degrees of freedom
/// (Wilson-Hilferty; within 0.1% for k = 300).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Of one NEES: the share of sampled times whose run average lies in the two-sided 95%
/// interval of its degrees of freedom, and the median of the run averages.
#[derive(Debug, Clone, Copy)]
struct Verdict {
    inside: f64,
    median: f64,
}

/// A NEES by name, its degrees of freedom and where a run keeps it.
type Pick = (&'static str, f64, fn(&Nees) -> &Vec<f64>);

/// The verdicts of the horizontal-position (2 dof), position (3 dof) and velocity (3 dof)
/// NEES over `RUNS` dispersed runs of `nominal`.
fn consistency(nominal: &Scenario) -> [Verdict; 3] {
    let mut per_run = Vec::new();
    for run in 0..RUNS {
        let inputs = draws::draw_inputs(&nominal.dispersions, HELD_OUT_SEED, run);
        let s = draws::apply(nominal, &inputs);
        let mut obs = Nees::default();
        fly(&s, HELD_OUT_SEED, run, &mut obs).expect("flies");
        assert_eq!(obs.position.len(), TIMES.count(), "run {run} ended early");
        per_run.push(obs);
    }
    let n = RUNS as f64;
    let times = TIMES.count();
    let pick: [Pick; 3] = [
        ("horizontal position", 2.0, |r| &r.horizontal),
        ("position", 3.0, |r| &r.position),
        ("velocity", 3.0, |r| &r.velocity),
    ];
    pick.map(|(name, dof, f)| {
        let (lo, hi) = (
            chi2_quantile(dof * n, -1.959_964) / n,
            chi2_quantile(dof * n, 1.959_964) / n,
        );
        let mut avgs: Vec<f64> = (0..times)
            .map(|i| per_run.iter().map(|r| f(r)[i]).sum::<f64>() / n)
            .collect();
        let inside = avgs.iter().filter(|m| (lo..=hi).contains(*m)).count();
        avgs.sort_by(f64::total_cmp);
        let v = Verdict {
            inside: inside as f64 / times as f64,
            median: avgs[times / 2],
        };
        eprintln!(
            "{name} NEES ({dof} dof, {RUNS} runs): interval [{lo:.3}, {hi:.3}], inside at \
             {inside}/{times} times, median {:.2}",
            v.median
        );
        v
    })
}

#[test]
fn the_navigation_is_consistent_over_100_dispersed_runs() {
    // 100 runs: the run average of a consistent filter's NEES lies in [1.63, 2.41] (2 dof)
    // or [2.54, 3.50] (3 dof) with 95% probability at each time; at least 90% of the 50
    // sampled times must. The filter was tuned on campaign seeds 1-6 (`nav_nees` example);
    // this is the held-out seed.
    let verdicts = consistency(&default_scenario());
    for (name, v) in ["horizontal position", "position", "velocity"]
        .iter()
        .zip(verdicts)
    {
        assert!(
            v.inside >= 0.9,
            "{name} NEES inside its interval at {:.2} of the times (median {:.2})",
            v.inside,
            v.median
        );
    }
}

#[test]
fn an_overconfident_filter_fails_the_consistency_test() {
    // The flight computer assumes a camera and an IMU ten times better than the hardware: its
    // covariance is too small, and the NEES far above its interval.
    let overconfident = default_scenario()
        .with_gnc(|g| {
            let s = &mut g.sensors;
            s.nav_fix.match_sigma_px *= 0.1;
            s.nav_fix.floor_sigma_m *= 0.1;
            s.nav_fix.registration_sigma_m *= 0.1;
            s.imu = s.imu.scaled(0.1);
        })
        .unwrap();
    let [h, p, _] = consistency(&overconfident);
    assert!(h.inside < 0.9 && h.median > 2.41, "{h:?}");
    assert!(p.inside < 0.9 && p.median > 3.5, "{p:?}");
}

#[test]
fn a_cautious_filter_fails_the_consistency_test_from_below() {
    // The flight computer assumes a camera three times worse than the hardware: its claimed
    // position covariance is too large, and the NEES below its interval.
    let cautious = default_scenario()
        .with_gnc(|g| {
            let f = &mut g.sensors.nav_fix;
            f.match_sigma_px *= 3.0;
            f.floor_sigma_m *= 3.0;
            f.registration_sigma_m *= 3.0;
        })
        .unwrap();
    let [h, p, _] = consistency(&cautious);
    assert!(h.inside < 0.9 && h.median < 1.63, "{h:?}");
    assert!(p.inside < 0.9 && p.median < 2.54, "{p:?}");
}

#[test]
fn a_run_reports_its_navigation_error_and_the_fixes_it_took() {
    // The short descent (5 km, ~1000 s) with the camera fixing at 1 Hz from 40 km, 5% of the
    // fixes lost: about 0.95 fixes per second of flight, none rejected by a consistent
    // filter, and a touchdown navigation error of the fix's 5 m floor and the map's 10 m
    // registration (1 sigma each), far below 60 m. A camera that acquires only at 1 km takes
    // those of the last ~200 s, about a fifth, fewer than a quarter.
    use crate::gnc_support::{SHORT_DESCENT, held_out_campaign, scenario};
    let all = held_out_campaign(&scenario(SHORT_DESCENT), 8, 2);
    let late = held_out_campaign(
        &scenario(&format!(
            "{SHORT_DESCENT}gnc:\n  sensors:\n    nav_fix: {{max_altitude_m: 1000}}\n"
        )),
        8,
        2,
    );
    for (a, l) in all.rows.iter().zip(&late.rows) {
        let (a, l) = (&a.result, &l.result);
        let rate = f64::from(a.nav_fixes_used) / a.flight_time_s;
        assert!((0.85..=1.0).contains(&rate), "{rate} fixes per second");
        assert_eq!(a.nav_fixes_rejected, 0);
        assert!(a.final_nav_error_m < 60.0, "{}", a.final_nav_error_m);
        assert!(
            4 * l.nav_fixes_used < a.nav_fixes_used,
            "{} fixes from 1 km against {}",
            l.nav_fixes_used,
            a.nav_fixes_used
        );
    }
}
