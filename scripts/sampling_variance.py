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
      campaign reports.
"""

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


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "run":
        run(sys.argv[2], Path(sys.argv[3]),
            int(sys.argv[4]) if len(sys.argv) > 4 else 400,
            int(sys.argv[5]) if len(sys.argv) > 5 else 8)
    elif len(sys.argv) == 3 and sys.argv[1] == "table":
        table(Path(sys.argv[2]))
    else:
        sys.exit(__doc__)
