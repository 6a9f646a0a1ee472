"""The variance reduction of `mc --sampling lhs|sobol`, measured (docs/physics.md section 24).

Usage:
  python3 scripts/sampling_variance.py run BINARY OUT_DIR [RUNS] [SEEDS]
      flies `BINARY mc --runs RUNS` (default 400) of the default scenario for seeds 1..SEEDS
      (default 8) and every sampling, keeping each campaign's summary.json in OUT_DIR
      (a campaign already there is not flown again);
  python3 scripts/sampling_variance.py table OUT_DIR
      prints the Markdown table: per sampling, the mean of CEP50 and R99 over the seeds, their
      spread (sample standard deviation over the seeds, the error of one campaign's estimate)
      with its ratio to random sampling's, and the mean width of the 95% interval each
      campaign reports;
  python3 scripts/sampling_variance.py explain OUT_DIR
      why: pools the runs.csv of the random campaigns and prints the share of the variance
      (R^2 of a least-squares fit on the dispersed inputs, their squares and an intercept) of
      the miss and of the indicators the CEP50 and R99 estimates count (miss below the pooled
      median, below the pooled 99th percentile). Stratifying the inputs (LHS) can remove at
      most about that share of an estimate's variance; the rest comes from the random
      processes that are not dispersions (turbulence, wind offset profile, sensor noise).
"""
import csv

import json
import math
import subprocess
import sys
from pathlib import Path

SAMPLINGS = ["random", "lhs", "sobol"]


def run(binary: str, out: Path, runs: int, seeds: int) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for seed in range(1, seeds + 1):
        for sampling in SAMPLINGS:
            dest = out / f"{sampling}-{seed}.json"
            if dest.exists():
                continue
            folder = out / f"{sampling}-{seed}"
            subprocess.run(
                [binary, "mc", "--runs", str(runs), "--seed", str(seed), "--sampling",
                 sampling, "--out", str(folder), "--quiet"],
                check=True, stdout=subprocess.DEVNULL,
            )
            (folder / "summary.json").rename(dest)


def std(xs: list[float]) -> float:
    m = sum(xs) / len(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def table(out: Path) -> None:
    rows = {}
    for sampling in SAMPLINGS:
        summaries = [json.loads(p.read_text()) for p in sorted(out.glob(f"{sampling}-*.json"))]
        if not summaries:
            continue
        stats = {}
        for key, ci in [("cep50_target_m", "cep50_target_m_ci95"), ("p99_miss_m", "p99_miss_m_ci95")]:
            values = [s[key] for s in summaries]
            widths = [s[ci][1] - s[ci][0] for s in summaries if None not in s[ci]]
            stats[key] = (sum(values) / len(values), std(values),
                          sum(widths) / len(widths) if widths else math.nan)
        rows[sampling] = (len(summaries), summaries[0]["runs"], stats)
    base = rows["random"][2]
    print("| sampling | seeds x runs | CEP50 mean, m | CEP50 spread, m (ratio) | CEP50 95% width, m "
          "| R99 mean, m | R99 spread, m (ratio) | R99 95% width, m |")
    print("|---|---|---|---|---|---|---|---|")
    for sampling, (seeds, runs, s) in rows.items():
        cells = []
        for key in ["cep50_target_m", "p99_miss_m"]:
            mean, spread, width = s[key]
            ratio = spread / base[key][1]
            cells += [f"{mean:.1f}", f"{spread:.2f} ({ratio:.2f})", f"{width:.1f}"]
        print(f"| {sampling} | {seeds} x {runs} | " + " | ".join(cells) + " |")


def solve(a: list[list[float]], b: list[float]) -> list[float]:
    """Solves a x = b by Gaussian elimination with partial pivoting."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c and m[c][c] != 0.0:
                f = m[r][c] / m[c][c]
                m[r] = [x - f * y for x, y in zip(m[r], m[c])]
    return [m[i][n] / m[i][i] if m[i][i] != 0.0 else 0.0 for i in range(n)]


def r_squared(x: list[list[float]], y: list[float]) -> float:
    k = len(x[0])
    a = [[sum(r[i] * r[j] for r in x) for j in range(k)] for i in range(k)]
    b = [sum(r[i] * v for r, v in zip(x, y)) for i in range(k)]
    beta = solve(a, b)
    mean = sum(y) / len(y)
    ss_res = sum((v - sum(bi * ri for bi, ri in zip(beta, r))) ** 2 for r, v in zip(x, y))
    ss_tot = sum((v - mean) ** 2 for v in y)
    return 1.0 - ss_res / ss_tot


def explain(out: Path) -> None:
    rows = []
    inputs = None
    for folder in sorted(out.glob("random-*")):
        if not folder.is_dir():
            continue
        with open(folder / "runs.csv") as f:
            reader = csv.DictReader(f)
            if inputs is None:
                fields = reader.fieldnames or []
                inputs = fields[3:fields.index("deploy_north_m")]
            rows += [r for r in reader if r["miss_m"]]
    assert inputs is not None, "no random campaign in " + str(out)
    cols = [[float(r[c]) for r in rows] for c in inputs]
    std_cols = []
    for col in cols:
        m = sum(col) / len(col)
        sd = math.sqrt(sum((v - m) ** 2 for v in col) / len(col)) or 1.0
        std_cols.append([(v - m) / sd for v in col])
    x = [[1.0] + [c[i] for c in std_cols] + [c[i] ** 2 for c in std_cols]
         for i in range(len(rows))]
    miss = [float(r["miss_m"]) for r in rows]
    srt = sorted(miss)
    med, p99 = srt[len(srt) // 2], srt[int(0.99 * len(srt))]
    print(f"{len(rows)} runs of {len(list(out.glob('random-*.json')))} random campaigns; "
          f"inputs: {', '.join(inputs)}")
    print("| response | R^2 on the dispersed inputs (linear + squares) |")
    print("|---|---|")
    for name, y in [("miss, m", miss),
                    (f"miss <= pooled median ({med:.1f} m)", [float(v <= med) for v in miss]),
                    (f"miss <= pooled p99 ({p99:.1f} m)", [float(v <= p99) for v in miss])]:
        print(f"| {name} | {r_squared(x, y):.3f} |")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "run":
        run(sys.argv[2], Path(sys.argv[3]),
            int(sys.argv[4]) if len(sys.argv) > 4 else 400,
            int(sys.argv[5]) if len(sys.argv) > 5 else 8)
    elif len(sys.argv) == 3 and sys.argv[1] == "table":
        table(Path(sys.argv[2]))
    elif len(sys.argv) == 3 and sys.argv[1] == "explain":
        explain(Path(sys.argv[2]))
    else:
        sys.exit(__doc__)
