//! Campaigns of any size either run in bounded memory or are refused up front.

use predicates::prelude::*;

use crate::common::titan_sim;

#[test]
fn a_campaign_too_large_to_summarise_is_refused_before_any_output() {
    let d = tempfile::tempdir().unwrap();
    for args in [
        &["--runs", "1000000000000"][..],
        &["--runs-range", "0..1000000000000"][..],
    ] {
        let out = d.path().join("o");
        titan_sim()
            .arg("mc")
            .args(args)
            .args(["--quiet", "--out"])
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains("too many runs to hold in memory"))
            .stderr(predicate::str::contains("88 bytes per run, 88.0 TB"))
            .stderr(predicate::str::contains(args.join(" ")))
            .stderr(predicate::str::contains("backtrace").not());
        assert!(!out.exists(), "no output folder for a refused campaign");
    }
}
