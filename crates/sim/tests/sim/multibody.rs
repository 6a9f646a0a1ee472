//! `vehicle.model: multibody_9dof | multibody_8dof`: canopy and payload as two bodies fly the
//! default campaign through the product's campaign loop with the rigid body's GNC and
//! sensors (docs/physics.md section 27).

use crate::gnc_support;

use gnc_support::{held_out_campaign as campaign, mean_flight_time, scenario};
use titan_sim::campaign::CampaignRun;
use titan_sim::{RunStatus, Scenario};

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

/// `vehicle.joint` reaches the model: absent and spelled out at its defaults fly the same
/// bits, a ten times stiffer yaw spring flies a different descent, and the section parses
/// into the resolved joint with unset fields at `JointParams::new`'s values.
#[test]
fn the_scenario_joint_is_parsed_and_flown() {
    use gnc_support::SHORT_DESCENT;
    use parafoil_dyn::{JointKind, JointParams};
    let with = |joint: &str| {
        scenario(&format!(
            "{SHORT_DESCENT}vehicle: {{model: multibody_9dof{joint}}}"
        ))
    };
    let absent = with("");
    let spelled = with(
        ", joint: {yaw_stiffness_n_m_rad: 17, yaw_damping_n_m_s_rad: 1, \
         bend_stiffness_n_m_rad: 0, bend_damping_n_m_s_rad: 0}",
    );
    let stiff = with(", joint: {yaw_stiffness_n_m_rad: 170}");
    assert_eq!(absent.joint, Some(JointParams::new(JointKind::NineDof)));
    assert_eq!(spelled.joint, absent.joint);
    assert_eq!(
        stiff.joint,
        Some(JointParams {
            yaw_stiffness_n_m_rad: 170.0,
            ..JointParams::new(JointKind::NineDof)
        })
    );
    let eight = scenario("vehicle: {model: multibody_8dof, joint: {yaw_damping_n_m_s_rad: 3}}");
    assert_eq!(eight.joint.unwrap().kind, JointKind::EightDof);
    assert_eq!(eight.joint.unwrap().yaw_damping_n_m_s_rad, 3.0);
    assert_eq!(scenario("").joint, None);

    let fly = |s: &Scenario| titan_sim::fly(s, 7, 0, &mut ()).unwrap();
    let (a, b, c) = (fly(&absent), fly(&spelled), fly(&stiff));
    assert_eq!(a.status, RunStatus::Landed);
    assert_eq!(c.status, RunStatus::Landed);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_ne!(format!("{a:?}"), format!("{c:?}"));
}

/// Bad joint input is refused at parse or resolve time with the field's dotted path (and for
/// a bad number the line), never flown or ignored.
#[test]
fn bad_joint_input_is_refused_naming_the_field() {
    let refused = |yaml: &str| {
        Scenario::from_yaml_str(yaml, "s.yaml", None)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let negative =
        refused("vehicle:\n  model: multibody_9dof\n  joint:\n    yaw_stiffness_n_m_rad: -3\n");
    assert!(
        negative.contains("vehicle.joint.yaw_stiffness_n_m_rad")
            && negative.contains("s.yaml:4:")
            && negative.contains(">= 0"),
        "{negative}"
    );
    let unknown = refused("vehicle: {model: multibody_9dof, joint: {yaw_spring: 3}}");
    assert!(unknown.contains("yaw_spring"), "{unknown}");
    for model in ["rigid_6dof", "point_mass"] {
        let text = refused(&format!(
            "vehicle: {{model: {model}, joint: {{yaw_stiffness_n_m_rad: 3}}}}"
        ));
        assert!(
            text.contains("vehicle.joint") && text.contains(model),
            "{text}"
        );
    }
    let bend = refused("vehicle: {model: multibody_8dof, joint: {bend_stiffness_n_m_rad: 5}}");
    assert!(
        bend.contains("vehicle.joint.bend_stiffness_n_m_rad") && bend.contains("multibody_8dof"),
        "{bend}"
    );
}

/// `trim_report` trims the scenario's own model: a multibody scenario reports its relative
/// attitude and the relative modes, a fixed point of its dynamics; the rigid one neither.
#[test]
fn trim_report_follows_the_vehicle_model() {
    let rigid = titan_sim::trim_report(&scenario(""), 0.0, 0.3, 0.0).unwrap();
    assert_eq!(rigid.model, "rigid_6dof");
    assert!(rigid.relative_rotation_deg.is_none());
    assert!(!rigid.modes.iter().any(|m| m.name.starts_with("relative")));
    for model in ["multibody_9dof", "multibody_8dof"] {
        let s = scenario(&format!("vehicle: {{model: {model}}}"));
        let r = titan_sim::trim_report(&s, 0.0, 0.3, 0.0).unwrap();
        assert_eq!(r.model, model);
        assert!(r.residual < 1e-8, "{model}: residual {}", r.residual);
        assert!(r.relative_rotation_deg.is_some());
        assert!(r.turn_rate_deg_s > 0.5, "{model}: {}", r.turn_rate_deg_s);
        assert!(
            r.modes.iter().any(|m| m.name == "relative yaw"),
            "{model}: {:?}",
            r.modes
        );
        // In a steady turn the payload carries no yaw moment (drag through its centre, a
        // diagonal inertia), so the 8-DOF yaw spring carries none: with pitch and roll shared
        // its trim is the rigid one to the trims' tolerance. The 9-DOF canopy finds its own
        // pitch on the ball joint: its trim differs.
        let same = (r.turn_rate_deg_s / rigid.turn_rate_deg_s - 1.0).abs() < 1e-6
            && (r.airspeed_m_s / rigid.airspeed_m_s - 1.0).abs() < 1e-6;
        assert_eq!(same, model == "multibody_8dof", "{model}: {r:?}");
    }
}
