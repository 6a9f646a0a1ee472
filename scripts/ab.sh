#!/usr/bin/env bash
# A/B comparison of two titan-sim builds on this host (docs/PERFORMANCE.md, "A/B protocol").
#
#   scripts/ab.sh [--paired | --alternate] [--rounds N] [--runs N] [--threads N]
#                 [--b-scenario FILE] A_BINARY B_BINARY [SCENARIO]
#
# Default: A B B A rounds, one campaign at a time (`mc --runs 400 --threads 2`).
# --paired: A and B at the same time, one per core with one thread each, then the cores
# swapped; both see the same host state, which drifts within minutes here.
# --alternate: one short campaign of each per round on CPU 1 with one thread, the order
# swapped every round (no co-running campaign; use many rounds of few runs, e.g.
# --rounds 60 --runs 20).
# --b-scenario: B flies this file instead of SCENARIO (builds whose files differ).
# Prints each campaign's CPU per run, the per-round ratios B/A and their geometric mean, and
# checks that both wrote the same runs.csv.
set -euo pipefail

paired=0 alternate=0 rounds=3 runs=400 threads=2 b_scenario=
while [[ $# -gt 0 ]]; do
    case "$1" in
        --paired) paired=1; shift ;;
        --alternate) alternate=1; shift ;;
        --b-scenario) b_scenario=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        --runs) runs=$2; shift 2 ;;
        --threads) threads=$2; shift 2 ;;
        -*) echo "ab.sh: unknown option $1" >&2; exit 2 ;;
        *) break ;;
    esac
done
if [[ $# -lt 2 ]]; then
    echo "usage: ab.sh [--paired | --alternate] [--rounds N] [--runs N] [--threads N] [--b-scenario FILE] A B [SCENARIO]" >&2
    exit 2
fi
a=$1 b=$2 scenario=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Runs one campaign of binary $1 into $work/$2 (pinned to CPU $3 if given); prints ms CPU/run.
campaign() {
    local bin=$1 tag=$2 cpu=${3:-} t=$threads
    local pin=()
    [[ -n $cpu ]] && pin=(taskset -c "$cpu") && t=1
    local file=$scenario
    [[ $tag == B && -n $b_scenario ]] && file=$b_scenario
    rm -rf "${work:?}/$tag"
    "${pin[@]}" "$bin" mc $file --runs "$runs" --seed 9001 --threads "$t" --quiet \
        --out "$work/$tag" >/dev/null 2>&1
    python3 -c "import json,sys; print(1e3*json.load(open(sys.argv[1]))['timing']['cpu_per_run_mean_s'])" \
        "$work/$tag/summary.json"
}

ratios=()
for r in $(seq "$rounds"); do
    if [[ $alternate == 1 ]]; then
        if (( r % 2 )); then
            ma=$(campaign "$a" A 1) mb=$(campaign "$b" B 1)
        else
            mb=$(campaign "$b" B 1) ma=$(campaign "$a" A 1)
        fi
        ratios+=("$(python3 -c "print($mb / $ma)")")
        printf 'round %d: A %.1f ms  B %.1f ms  B/A %.3f  load %s\n' \
            "$r" "$ma" "$mb" "${ratios[-1]}" "$(cut -d' ' -f1 /proc/loadavg)"
    elif [[ $paired == 1 ]]; then
        for swap in 0 1; do
            campaign "$a" A "$swap" >"$work/a.ms" &
            campaign "$b" B "$((1 - swap))" >"$work/b.ms" &
            wait
            ma=$(cat "$work/a.ms") mb=$(cat "$work/b.ms")
            ratios+=("$(python3 -c "print($mb / $ma)")")
            printf 'round %d, A on cpu %d: A %.1f ms  B %.1f ms  B/A %.3f  load %s\n' \
                "$r" "$swap" "$ma" "$mb" "${ratios[-1]}" "$(cut -d' ' -f1 /proc/loadavg)"
        done
    else
        a1=$(campaign "$a" A) b1=$(campaign "$b" B) b2=$(campaign "$b" B) a2=$(campaign "$a" A)
        ratios+=("$(python3 -c "print(($b1 + $b2) / ($a1 + $a2))")")
        printf 'round %d: A %.1f %.1f ms  B %.1f %.1f ms  B/A %.3f  load %s\n' \
            "$r" "$a1" "$a2" "$b1" "$b2" "${ratios[-1]}" "$(cut -d' ' -f1 /proc/loadavg)"
    fi
done
python3 -c "
import math, statistics, sys
x = sorted(float(v) for v in sys.argv[1:])
q = lambda f: x[min(len(x) - 1, int(f * len(x)))]
print(f'B/A geometric mean {math.exp(sum(map(math.log, x)) / len(x)):.3f}, median '
      f'{statistics.median(x):.3f}, quartiles {q(0.25):.3f}-{q(0.75):.3f} over {len(x)} '
      f'ratios, range {x[0]:.3f}-{x[-1]:.3f}')" "${ratios[@]}"
if [[ -n $b_scenario ]]; then
    echo "runs.csv not compared (B flies $b_scenario)"
elif cmp -s "$work/A/runs.csv" "$work/B/runs.csv"; then
    echo "runs.csv identical"
else
    echo "runs.csv DIFFERS"
fi
