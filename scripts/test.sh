#!/usr/bin/env bash
# Runs every check and test of titan-sim: formatting, lints, Rust tests, Python package tests.
# Needs only Rust, Python >= 3.11 and pip; installs the rest (into .venv) itself.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (all crates, all targets, warnings are errors)"
cargo clippy --workspace --all-targets --locked --profile ci -- -D warnings

step "cargo doc (API documentation, broken links are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --profile ci

# One optimised build serves the lints, the Rust tests, the CLI the Python tests call and the
# Python package: the `ci` profile (Cargo.toml) is release without link-time optimisation.
# `--workspace` puts the Python package's dependencies into the same feature resolution, so
# the pip install below reuses these artifacts (crates/py/Cargo.toml names the rest).
step "cargo test --profile ci (Rust workspace)"
cargo test --workspace --locked --profile ci
export TITAN_SIM_CLI="$PWD/target/ci/titan-sim"

step "Python package (venv, pip install ./crates/py, pytest, stubtest)"
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet numpy pytest mypy pandas matplotlib "dask[distributed]"
MATURIN_PEP517_ARGS="--profile ci" \
  .venv/bin/python -m pip install --quiet --force-reinstall --no-deps ./crates/py
.venv/bin/python -m pytest -q tests/python
.venv/bin/python -m mypy.stubtest titan_sim --concise
echo
echo "all checks passed"
