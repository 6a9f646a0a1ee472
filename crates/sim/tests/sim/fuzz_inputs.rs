//! Structure-aware random mutation of valid inputs (issue 25, section 2): the scenario
//! parser, the CSV table readers, a campaign folder's campaign.json and runs.csv as `merge`,
//! `rerun` and `mc --resume` read them, and `inspect`'s MCAP reader. No input may panic, and
//! every refusal names the field or file (and line where there is one).
//!
//! Each property runs a few hundred cases by default (seconds in the debug test profile);
//! `PROPTEST_CASES=N` runs N per property (README, "Fuzzing the inputs").

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use proptest::prelude::*;
use titan_sim::campaign::output::{
    CampaignInfo, outcomes_from_csv, read_runs_csv, read_runs_prefix, run_columns,
};
use titan_sim::record::{McapRecorder, inspect, read_json_messages};
use titan_sim::{Scenario, ScenarioError, fly};

/// Cases per property: `PROPTEST_CASES` when set, else `default`.
fn config(default: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default);
    ProptestConfig {
        cases,
        // Failures are kept below as regression tests, not in a side file.
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// One edit of a text: what a user (or a truncated copy) could do to a valid file.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the value after the `:` on line `line` (mod the line count) by a nasty one.
    Value(usize, &'static str),
    /// Delete a line.
    DeleteLine(usize),
    /// Duplicate a line.
    DuplicateLine(usize),
    /// Swap two lines.
    SwapLines(usize, usize),
    /// Change a line's indentation by this many spaces (negative: remove).
    Indent(usize, i8),
    /// Insert a string at a byte position (mod the length, on a char boundary).
    Insert(usize, &'static str),
    /// Cut the text at a byte position.
    Truncate(usize),
    /// Replace one byte by another.
    Byte(usize, u8),
}

const NASTY: &[&str] = &[
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    ".nan",
    ".inf",
    "-.inf",
    "NaN",
    "",
    "~",
    "[",
    "]",
    "{",
    "{a: 1}",
    "[1, 2]",
    "true",
    "'x'",
    "\"",
    "99999999999999999999999",
    "-0",
    "0x10",
    "&a",
    "*a",
    "!!binary x",
    "|",
    ">",
    "- 1",
    "#",
    ",",
    "\t",
    "1.5e6",
    "2",
    "0.5",
    "1000",
    "table",
    "point_mass",
    "calm",
    "huygens",
    "off",
    "normal",
    "disk",
];

const INSERTS: &[&str] = &[
    "\n", ":", ": ", "- ", "{", "}", "[", "]", "'", "\"", "#", "&", "*", "!", "%", "\t", "  ",
    "\u{0}", "\u{feff}", "é", ",", "\r\n", "---\n", "...\n", "<<: *a\n",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), prop::sample::select(NASTY)).prop_map(|(l, v)| Edit::Value(l, v)),
        1 => any::<usize>().prop_map(Edit::DeleteLine),
        1 => any::<usize>().prop_map(Edit::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        1 => (any::<usize>(), -4i8..4).prop_map(|(l, d)| Edit::Indent(l, d)),
        2 => (any::<usize>(), prop::sample::select(INSERTS)).prop_map(|(p, s)| Edit::Insert(p, s)),
        1 => any::<usize>().prop_map(Edit::Truncate),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Byte(p, b)),
    ]
}

/// Applies `edits` in turn to a text, as bytes (the result may not be UTF-8).
fn apply(text: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut t = text.to_vec();
    for e in edits {
        let mut lines: Vec<Vec<u8>> = t.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
        let n = lines.len().max(1);
        match *e {
            Edit::Value(l, v) => {
                let line = &mut lines[l % n];
                if let Some(i) = line.iter().position(|&b| b == b':') {
                    line.truncate(i + 1);
                    line.push(b' ');
                    line.extend_from_slice(v.as_bytes());
                }
            }
            Edit::DeleteLine(l) => {
                if !lines.is_empty() {
                    lines.remove(l % n);
                }
            }
            Edit::DuplicateLine(l) => {
                let line = lines[l % n].clone();
                lines.insert(l % n, line);
            }
            Edit::SwapLines(a, b) => lines.swap(a % n, b % n),
            Edit::Indent(l, d) => {
                let line = &mut lines[l % n];
                if d >= 0 {
                    line.splice(0..0, std::iter::repeat_n(b' ', d as usize));
                } else {
                    let k = line
                        .iter()
                        .take(d.unsigned_abs() as usize)
                        .take_while(|&&b| b == b' ')
                        .count();
                    line.drain(..k);
                }
            }
            Edit::Insert(..) | Edit::Truncate(_) | Edit::Byte(..) => {}
        }
        t = lines.join(&b'\n');
        let len = t.len().max(1);
        match *e {
            Edit::Insert(p, s) => {
                let p = p % len;
                t.splice(p.min(t.len())..p.min(t.len()), s.bytes());
            }
            Edit::Truncate(p) => t.truncate(p % len),
            Edit::Byte(p, b) if !t.is_empty() => t[p % len] = b,
            _ => {}
        }
    }
    t
}

/// Valid scenario texts to mutate: the embedded scenarios, and the default and the shoreline
/// scenario with every field written out (what `scenario show` prints; the shoreline's map
/// named as the embedded file it is, which resolves from any folder).
fn scenario_seeds() -> &'static [String] {
    static SEEDS: OnceLock<Vec<String>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut v: Vec<String> = titan_sim::scenario::EMBEDDED_SCENARIOS
            .iter()
            .map(|(_, y)| (*y).to_owned())
            .collect();
        v.push(Scenario::default_scenario().unwrap().to_yaml());
        v.push(
            Scenario::embedded("titan-shoreline")
                .unwrap()
                .unwrap()
                .to_yaml(),
        );
        v
    })
}

/// A refusal must say where: a line for parse and table errors, a field otherwise.
fn check_names_a_place(e: &ScenarioError) {
    let text = e.to_string();
    match e {
        ScenarioError::Parse { field, line, .. } => {
            assert!(!field.is_empty() && *line > 0, "{text}");
        }
        ScenarioError::Table { path, field, .. } => {
            assert!(!field.is_empty() && !path.as_os_str().is_empty(), "{text}");
        }
        ScenarioError::Invalid { field, .. } => assert!(!field.is_empty(), "{text}"),
        ScenarioError::Io { path, .. } => assert!(!path.as_os_str().is_empty(), "{text}"),
    }
    assert!(!text.contains("DuplicateKeyPolicy"), "{text}");
}

fn tempdir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

proptest! {
    #![proptest_config(config(1500))]
    #[test]
    fn mutated_scenarios_never_panic_and_refusals_name_the_field(
        seed in 0usize..6,
        edits in prop::collection::vec(edit(), 1..5),
    ) {
        let seeds = scenario_seeds();
        let bytes = apply(seeds[seed % seeds.len()].as_bytes(), &edits);
        let text = String::from_utf8_lossy(&bytes);
        match Scenario::from_yaml_str(&text, "fuzz.yaml", Some(tempdir())) {
            Ok(s) => {
                // What parses serialises and parses back to the same file.
                let again = Scenario::from_yaml_str(&s.to_yaml(), "again.yaml", Some(tempdir()));
                prop_assert!(again.is_ok(), "{:?}\n{}", again.err(), s.to_yaml());
            }
            Err(e) => check_names_a_place(&e),
        }
    }
}

const ATMOSPHERE_CSV: &str = "# altitude above the sphere, density, temperature\n\
altitude_m,density_kg_m3,temperature_k,pressure_pa\n\
0,5.43,93.5,146700\n\
10000,3.1,80.0,82000\n\
40000,0.69,70.5,14000\n\
140000,0.001,160,10\n";

const WIND_CSV: &str = "altitude_m,north_m_s,east_m_s\n0,0,0.5\n5000,0.1,1.5\n40000,0,17.7\n";

proptest! {
    #![proptest_config(config(800))]
    #[test]
    fn mutated_tables_never_panic_and_refusals_name_file_and_line(
        wind in any::<bool>(),
        edits in prop::collection::vec(edit(), 1..5),
        case in any::<u64>(),
    ) {
        let (seed, name, yaml) = if wind {
            (WIND_CSV, "wind", "environment:\n  wind:\n    profile: {model: table, file: TABLE}\n")
        } else {
            (ATMOSPHERE_CSV, "atmosphere", "environment:\n  atmosphere: {model: table, file: TABLE}\n")
        };
        let path = tempdir().join(format!("{name}-{case}.csv"));
        std::fs::write(&path, apply(seed.as_bytes(), &edits)).unwrap();
        let yaml = yaml.replace("TABLE", &path.display().to_string());
        let result = Scenario::from_yaml_str(&yaml, "tables.yaml", None);
        std::fs::remove_file(&path).unwrap();
        if let Err(e) = result {
            check_names_a_place(&e);
            if let ScenarioError::Table { path: p, .. } = &e {
                prop_assert_eq!(p, &path);
            }
        }
    }
}

/// A runs.csv as a campaign of the default scenario writes it, with `rows` rows from 3 on.
fn runs_csv(rows: u64) -> (Vec<String>, String) {
    let scenario = Scenario::default_scenario().unwrap();
    let columns = run_columns(&scenario, true);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&columns).unwrap();
    for k in 3..3 + rows {
        let fields: Vec<String> = columns
            .iter()
            .enumerate()
            .map(|(i, c)| match c.as_str() {
                "run" => k.to_string(),
                "status" => ["landed", "unreachable", "diverged", "timeout", "error"]
                    [k as usize % 5]
                    .to_owned(),
                "reason" if k % 5 == 4 => "no trimmed glide, \"quoted\"".to_owned(),
                "reason" => String::new(),
                "baseline_north_m" if k % 2 == 0 => String::new(),
                _ => format!("{}", (i as f64 + 0.25) * (k as f64 - 4.5)),
            })
            .collect();
        w.write_record(&fields).unwrap();
    }
    (columns, String::from_utf8(w.into_inner().unwrap()).unwrap())
}

const CAMPAIGN_JSON: &str = "{\n  \"scenario\": \"titan-default\",\n  \"seed\": 1,\n  \
\"run_start\": 3,\n  \"run_end\": 9,\n  \"baseline\": true,\n  \"version\": \"0.1.0\"\n}\n";

proptest! {
    #![proptest_config(config(800))]
    #[test]
    fn mutated_campaign_folders_never_panic_and_a_prefix_is_whole_rows(
        edits in prop::collection::vec(edit(), 1..5),
        info_edits in prop::collection::vec(edit(), 1..3),
        case in any::<u64>(),
    ) {
        let (columns, text) = runs_csv(6);
        let path = tempdir().join(format!("runs-{case}.csv"));
        std::fs::write(&path, apply(text.as_bytes(), &edits)).unwrap();
        // merge and rerun: the whole file, then the summary inputs rebuilt from it.
        if let Ok((header, rows)) = read_runs_csv(&path) {
            for r in &rows {
                prop_assert_eq!(r.len(), header.len());
            }
            if let Err(e) = outcomes_from_csv(&path, &header, &rows) {
                prop_assert!(e.to_string().contains(&path.display().to_string()), "{}", e);
            }
        }
        // mc --resume: the prefix of whole rows of this campaign, never more than the file.
        match read_runs_prefix(&path, &columns, 3, 9, 2) {
            Ok(prefix) => {
                let len = std::fs::metadata(&path).unwrap().len();
                prop_assert!(prefix.bytes <= len);
                for (k, o) in prefix.outcomes.iter().enumerate() {
                    prop_assert_eq!(o.run, 3 + k as u64);
                }
                prop_assert!(prefix.failures.len() <= 2);
            }
            Err(e) => prop_assert!(e.to_string().contains(&path.display().to_string()), "{}", e),
        }
        std::fs::remove_file(&path).unwrap();
        let info = apply(CAMPAIGN_JSON.as_bytes(), &info_edits);
        let _ = serde_json::from_slice::<CampaignInfo>(&info);
    }
}

#[test]
fn a_runs_csv_cut_anywhere_keeps_exactly_its_whole_rows() {
    let (columns, text) = runs_csv(6);
    let path = tempdir().join("cut.csv");
    let line_ends: Vec<usize> = text.match_indices('\n').map(|(i, _)| i + 1).collect();
    for cut in 0..=text.len() {
        std::fs::write(&path, &text.as_bytes()[..cut]).unwrap();
        let prefix = read_runs_prefix(&path, &columns, 3, 9, 0).unwrap();
        // Whole rows are those whose newline is inside the cut (the header is the first).
        let whole = line_ends
            .iter()
            .filter(|&&e| e <= cut)
            .count()
            .saturating_sub(1);
        assert_eq!(prefix.outcomes.len(), whole, "cut at {cut}");
        let expected_bytes = if whole == 0 && cut < line_ends[0] {
            0
        } else {
            line_ends[whole]
        };
        assert_eq!(prefix.bytes as usize, expected_bytes, "cut at {cut}");
    }
}

/// A small real recording (`run --mcap` of a 300 m descent at 2 Hz).
fn mcap_bytes() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let scenario = Scenario::from_yaml_str(
            "name: tiny\nmission:\n  initial: {north_m: -100, east_m: -50, altitude_m: 300, airspeed_m_s: 9}\n",
            "tiny",
            None,
        )
        .unwrap();
        let path: PathBuf = tempdir().join("tiny.mcap");
        let mut rec = McapRecorder::create(&path, &scenario, 2.0).unwrap();
        fly(&scenario, 1, 0, &mut rec).unwrap();
        rec.finish().unwrap();
        std::fs::read(&path).unwrap()
    })
}

/// An edit of a binary file: overwrite, flip, cut, or splice in a length-like word.
#[derive(Debug, Clone)]
enum BinEdit {
    Byte(usize, u8),
    Flip(usize, u8),
    Truncate(usize),
    Delete(usize, usize),
    Word(usize, u64),
}

fn bin_edit() -> impl Strategy<Value = BinEdit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| BinEdit::Byte(p, b)),
        (any::<usize>(), 0u8..8).prop_map(|(p, b)| BinEdit::Flip(p, b)),
        any::<usize>().prop_map(BinEdit::Truncate),
        (any::<usize>(), 1usize..64).prop_map(|(p, n)| BinEdit::Delete(p, n)),
        (
            any::<usize>(),
            prop::sample::select(vec![0u64, 1, 0xFF, u32::MAX as u64, u64::MAX, 1 << 40])
        )
            .prop_map(|(p, w)| BinEdit::Word(p, w)),
    ]
}

proptest! {
    #![proptest_config(config(600))]
    #[test]
    fn mutated_recordings_never_panic_inspect(
        edits in prop::collection::vec(bin_edit(), 1..4),
        case in any::<u64>(),
    ) {
        let mut data = mcap_bytes().to_vec();
        for e in &edits {
            let len = data.len().max(1);
            match *e {
                BinEdit::Byte(p, b) if !data.is_empty() => data[p % len] = b,
                BinEdit::Flip(p, b) if !data.is_empty() => data[p % len] ^= 1 << b,
                BinEdit::Truncate(p) => data.truncate(p % len),
                BinEdit::Delete(p, n) => {
                    let p = p % len;
                    data.drain(p.min(data.len())..(p + n).min(data.len()));
                }
                BinEdit::Word(p, w) => {
                    let p = p % len;
                    for (i, b) in w.to_le_bytes().into_iter().enumerate() {
                        if let Some(slot) = data.get_mut(p + i) {
                            *slot = b;
                        }
                    }
                }
                _ => {}
            }
        }
        let path = tempdir().join(format!("m-{case}.mcap"));
        std::fs::write(&path, &data).unwrap();
        if let Err(e) = inspect(&path) {
            let text = e.to_string();
            prop_assert!(text.starts_with("cannot read") && text.contains("m-"), "{}", text);
        }
        let _ = read_json_messages(&path, "/truth/state");
        std::fs::remove_file(&path).unwrap();
    }
}

/// Regression of the fuzz campaign's one crash: a chunk whose uncompressed-size field says
/// 1 TiB made the message reader reserve that much and abort. It must be refused as damaged.
#[test]
fn a_chunk_claiming_a_terabyte_is_refused_not_allocated() {
    let mut data = mcap_bytes().to_vec();
    // MCAP: 8 magic bytes, then records of opcode (1 byte) and length (u64 LE); a chunk (0x06)
    // starts with its start and end times (u64 each), then its uncompressed size (u64).
    let mut pos = 8;
    let chunk = loop {
        let opcode = data[pos];
        let len = u64::from_le_bytes(data[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if opcode == 0x06 {
            break pos;
        }
        pos += 9 + len;
    };
    let size_at = chunk + 9 + 16;
    data[size_at..size_at + 8].copy_from_slice(&(1u64 << 40).to_le_bytes());
    let path = tempdir().join("terabyte-chunk.mcap");
    std::fs::write(&path, &data).unwrap();
    let e = read_json_messages(&path, "/truth/state").unwrap_err();
    assert!(e.to_string().starts_with("cannot read"), "{e}");
    std::fs::remove_file(&path).unwrap();
}
