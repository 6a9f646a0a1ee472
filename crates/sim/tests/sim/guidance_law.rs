//! `gnc.guidance.law: line_of_sight`, the paper's law, against the default planner's laws on
//! held-out runs of the default campaign, through the product's campaign loop.

use crate::gnc_support;

use gnc_support::{HELD_OUT_SEED, scenario};
use titan_sim::Scenario;
use titan_sim::campaign::{ArgumentNames, Campaign};

fn cep50_and_landed(s: &Scenario, runs: u64) -> (f64, usize) {
    let names = ArgumentNames {
        runs: "runs",
        run_range: "run_range",
        threads: "threads",
    };
    let c = Campaign::new(s, runs, None, HELD_OUT_SEED, false, Some(2), names)
        .unwrap()
        .run(&|| {})
        .unwrap();
    let l = c.summary.landing.expect("landings");
    (l.cep50_target_m, l.count)
}

/// 30 held-out runs each. The line-of-sight law lands every run but an order of magnitude less
/// accurately than the planner (400 runs of seed 20261220: CEP50 119 m with k = 0.5, 395 m with
/// the paper's k = 1, against 9.5 m): it pursues waypoints the planner laid on its estimates,
/// with no terminal energy management of its own.
#[test]
fn line_of_sight_lands_but_the_planner_lands_closer() {
    let (planner, n_planner) = cep50_and_landed(&scenario(""), 30);
    let los = scenario("gnc: {guidance: {law: line_of_sight, k: 0.5, bank_max_rad: 0.7}}");
    let (line_of_sight, n_los) = cep50_and_landed(&los, 30);
    assert_eq!((n_planner, n_los), (30, 30));
    assert!(
        line_of_sight < 400.0,
        "line of sight CEP50 {line_of_sight:.1} m"
    );
    assert!(
        planner * 3.0 < line_of_sight,
        "planner {planner:.1} m, line of sight {line_of_sight:.1} m"
    );
}

#[test]
fn the_law_s_settings_default_to_the_paper_s_and_are_checked() {
    let s = scenario("gnc: {guidance: {law: line_of_sight}}");
    assert_eq!(
        s.gnc().guidance.law,
        gnc::guidance::GuidanceLaw::LineOfSight {
            k: 1.0,
            bank_max_rad: 0.7
        }
    );
    // Inside a tagged section the parser names the section and the line and column of the
    // value ("s.yaml:1:17: `gnc.guidance`: must be ... greater than zero, got -1").
    for (bad, field) in [
        (
            "{law: line_of_sight, k: -1}",
            "`gnc.guidance`: must be a finite number greater than zero, got -1",
        ),
        ("{law: line_of_sight, bank_max_rad: 2.0}", "bank_max_rad"),
        ("{law: pure_pursuit}", "pure_pursuit"),
    ] {
        let e = Scenario::from_yaml_str(&format!("gnc: {{guidance: {bad}}}"), "s.yaml", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{bad}: {e}");
    }
}
