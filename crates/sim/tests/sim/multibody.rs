//! `vehicle.model: multibody_9dof | multibody_8dof`: canopy and payload as two bodies fly the
//! default campaign through the product's campaign loop with the rigid body's GNC and
//! sensors (docs/physics.md section 27).

use crate::gnc_support;

use gnc_support::{held_out_campaign as campaign, mean_flight_time, scenario};
use titan_sim::RunStatus;
use titan_sim::campaign::CampaignRun;

fn all_landed(c: &CampaignRun) {
    assert!(
        c.rows.iter().all(|r| r.result.status == RunStatus::Landed),
        "{:?}",
        c.summary.status_counts
    );
}

/// 20 held-out runs of each model from the same draws. The joint carries the same weight on
/// the same wing, but the payload hangs free under the canopy instead of at the rigged
/// attitude, which moves the canopy's trim: the mean flight time stays within 5% of the rigid
/// body's (2.6% longer on these runs), and the GNC lands both with CEP50 within a factor of
/// two (400 runs of seed 20261220: CEP50 9.1 against 9.5 m).
#[test]
fn nine_dof_lands_like_the_rigid_body_on_the_default_campaign() {
    let rigid = campaign(&scenario(""), 20, 2);
    let nine = campaign(&scenario("vehicle: {model: multibody_9dof}"), 20, 2);
    all_landed(&rigid);
    all_landed(&nine);
    let (tr, tn) = (mean_flight_time(&rigid), mean_flight_time(&nine));
    assert!(
        (tn / tr - 1.0).abs() < 0.05,
        "flight time {tn:.1} vs {tr:.1} s"
    );
    let cep = |c: &CampaignRun| c.summary.landing.as_ref().unwrap().cep50_target_m;
    let (c_r, c_n) = (cep(&rigid), cep(&nine));
    assert!(
        c_n < 2.0 * c_r && c_r < 2.0 * c_n,
        "CEP50 9-DOF {c_n:.1} m, rigid {c_r:.1} m"
    );
}

/// The 8-DOF variant lands too, and multibody runs are bit-identical for any thread count.
#[test]
fn eight_dof_lands_and_multibody_runs_do_not_depend_on_threads() {
    let s = scenario("vehicle: {model: multibody_8dof}");
    let (one, two) = (campaign(&s, 3, 1), campaign(&s, 3, 2));
    all_landed(&one);
    for (a, b) in one.rows.iter().zip(&two.rows) {
        assert_eq!(format!("{:?}", a.result), format!("{:?}", b.result));
    }
}
