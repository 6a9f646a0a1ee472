#!/usr/bin/env bash
# Regenerates the tables and plots of docs/sensitivity.md from `titan-sim sensitivity`:
# runs the four analyses, pastes each one's sensitivity.md between the page's
# `<!-- generated:NAME begin -->` / `<!-- generated:NAME end -->` markers (nothing is
# retyped) and copies its tornado.svg to docs/sensitivity/NAME.svg.
#
# Usage: bash scripts/sensitivity_doc.sh [path/to/titan-sim]
#   (default: target/release/titan-sim; build it with `cargo build --release -p titan-sim-cli`)
# Cost on the 2-core machine: about 5 min of wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/titan-sim}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
page=docs/sensitivity.md
seed=2027

run() { # NAME ARGS...
  local name=$1
  shift
  echo "== $name: titan-sim sensitivity $* --seed $seed" >&2
  local start=$SECONDS
  "$bin" sensitivity "$@" --seed "$seed" --quiet --out "$work/$name" >/dev/null
  echo "   $((SECONDS - start)) s" >&2
  cp "$work/$name/tornado.svg" "docs/sensitivity/$name.svg"
  python3 - "$page" "$name" "$work/$name/sensitivity.md" "$*" "$seed" <<'PY'
import sys
page, name, table, args, seed = sys.argv[1:]
text = open(page).read()
begin, end = f"<!-- generated:{name} begin -->", f"<!-- generated:{name} end -->"
i, j = text.index(begin) + len(begin), text.index(end)
body = open(table).read().rstrip()
block = (f"\n`titan-sim sensitivity {args} --seed {seed}`\n\n{body}\n\n"
         f"![tornado plot: {name}](sensitivity/{name}.svg)\n")
open(page, "w").write(text[:i] + block + text[j:])
PY
}

run default-srrc --runs 400
run default-sobol --method sobol --runs 128
run mission-srrc titan-mission --runs 400
run mission-sobol titan-mission --method sobol --runs 96
echo "updated $page and docs/sensitivity/*.svg" >&2
