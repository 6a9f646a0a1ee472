//! A resumed campaign holds each earlier run's record once: read back from runs.csv into
//! room for the whole slice, the new runs' records appended in place, the summary taken over
//! them where they lie.

use std::sync::atomic::AtomicBool;

use titan_sim::Scenario;
use titan_sim::campaign::output::{read_runs_prefix, run_columns, run_fields};
use titan_sim::campaign::{ArgumentNames, Campaign, StreamedRun};

const SHORT: &str = "name: short
mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}
dispersions:
  deploy_position: {model: disk, radius_m: 300}
";

const NAMES: ArgumentNames = ArgumentNames {
    runs: "runs",
    run_range: "run_range",
    threads: "threads",
};

/// Flies `range` of a 6-run campaign after the `prior` outcomes, its rows appended to `csv`.
fn fly(
    s: &Scenario,
    range: std::ops::Range<u64>,
    prior: Vec<titan_sim::campaign::Outcome>,
    csv: &mut csv::Writer<Vec<u8>>,
) -> StreamedRun {
    let stop = AtomicBool::new(false);
    Campaign::new(s, 6, Some(range), 5, false, Some(2), NAMES)
        .unwrap()
        .run_streamed(prior, &|| {}, &stop, &mut |row| {
            csv.write_record(run_fields(row, false))
                .map_err(std::io::Error::other)
        })
        .unwrap()
}

#[test]
fn a_resume_holds_each_earlier_record_once_and_matches_the_whole_campaign() {
    let s = Scenario::from_yaml_str(SHORT, "short", None).unwrap();
    let columns = run_columns(&s, false);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&columns).unwrap();
    let whole = fly(&s, 0..6, Vec::new(), &mut w);
    let text = w.into_inner().unwrap();

    // Killed after run 3: the header and four rows, and half of the fifth, on disk.
    let ends: Vec<usize> = (0..text.len()).filter(|&i| text[i] == b'\n').collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    std::fs::write(&path, &text[..ends[4] + 1 + (ends[5] - ends[4]) / 2]).unwrap();
    let prefix = read_runs_prefix(&path, &columns, 0, 6, 5).unwrap();
    assert_eq!(prefix.outcomes.len(), 4);
    assert_eq!(prefix.bytes as usize, ends[4] + 1);
    assert!(prefix.outcomes.capacity() >= 6, "room for the whole slice");
    let earlier = prefix.outcomes.as_ptr();

    let mut w = csv::Writer::from_writer(Vec::new());
    let resumed = fly(&s, 4..6, prefix.outcomes, &mut w);
    assert_eq!(
        resumed.outcomes.as_ptr(),
        earlier,
        "the earlier records were copied"
    );
    assert_eq!(resumed.outcomes, whole.outcomes);
    // As JSON: the summary holds NaN bounds, which no float equals.
    let no_timing = |r: StreamedRun| {
        let mut s = r.summary.expect("complete");
        s.timing = None;
        serde_json::to_string(&s).unwrap()
    };
    assert_eq!(no_timing(resumed), no_timing(whole));
    // The resumed rows are the whole campaign's last two, byte for byte.
    assert_eq!(w.into_inner().unwrap(), &text[ends[4] + 1..]);
}
