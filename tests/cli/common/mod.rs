//! Helpers shared by the CLI integration tests (each test binary uses a subset).
#![allow(dead_code)]

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

/// The `titan-sim` binary of this build.
pub fn titan_sim() -> Command {
    Command::cargo_bin("titan-sim").expect("binary built")
}

/// Writes the scenario `text` to `s.yaml` in `dir` and returns its path.
pub fn scenario(dir: &Path, text: &str) -> String {
    let p = dir.join("s.yaml");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

/// The number at `key` in the JSON object `v`, panicking with the object if it is absent.
pub fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}
