"""The navigation section's table in docs/trade-study.md, printed from its data.

Usage:
  python3 scripts/navigation_sweep_table.py reduce SWEEP_DIR OUT.csv
      keeps of a `titan-sim sweep` output folder what the table needs: per point its grid
      values, per run whether the GNC judged the target out of reach and the miss;
  python3 scripts/navigation_sweep_table.py table SCREENED.csv CONFIRMED.csv
      prints the Markdown table: per grid point the reachable share with its 95% Wilson
      interval and the CEP50 of the reachable landings with its 95% distribution-free interval
      (binomial order statistics), screened and confirmed with the 6-DOF.
"""

import csv
import math
import sys
from pathlib import Path

GRADE = "gnc.sensors.imu.grade"
ALTITUDE = "gnc.sensors.nav_fix.max_altitude_m"
Z95 = 1.959964


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return c - h, c + h


def binom_cdf(k: int, n: int) -> float:
    return sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n


def median_interval(xs: list[float]) -> tuple[float, float, float]:
    """The median and the order statistics bracketing it with at least 95% coverage."""
    xs = sorted(xs)
    n = len(xs)
    med = xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])
    lo = 0
    # The largest j with P(Bin(n, 1/2) <= j - 1) <= 2.5%: [x_(j), x_(n+1-j)] covers >= 95%.
    while lo + 1 < n and binom_cdf(lo, n) <= 0.025:
        lo += 1
    return med, xs[max(lo - 1, 0)], xs[min(n - lo, n - 1)]


def reduce(sweep_dir: Path, out: Path) -> None:
    points = list(csv.DictReader(open(sweep_dir / "sweep.csv")))
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["point", GRADE, ALTITUDE, "run", "status", "gnc_unreachable", "miss_m"])
        for p in points:
            runs = sweep_dir / "points" / f"p{int(p['point']):04d}" / "runs.csv"
            for r in csv.DictReader(open(runs)):
                w.writerow(
                    [p["point"], p[GRADE], p[ALTITUDE], r["run"], r["status"],
                     r["gnc_unreachable"], r["miss_m"]]
                )


def cells(rows: list[dict]) -> tuple[str, str]:
    n = len(rows)
    reach = [r for r in rows if r["status"] == "landed" and r["gnc_unreachable"] == "0"]
    lo, hi = wilson(len(reach), n)
    share = f"{100 * len(reach) / n:.0f}% ({100 * lo:.0f}-{100 * hi:.0f}%)"
    if len(reach) < 3:
        return share, "-"
    med, mlo, mhi = median_interval([float(r["miss_m"]) for r in reach])
    return share, f"{med:.0f} m ({mlo:.0f}-{mhi:.0f})"


def table(screened: Path, confirmed: Path) -> None:
    def by_point(path: Path) -> dict:
        out: dict = {}
        for r in csv.DictReader(open(path)):
            out.setdefault((r[GRADE], float(r[ALTITUDE])), []).append(r)
        return out

    s, c = by_point(screened), by_point(confirmed)
    n_s = len(next(iter(s.values())))
    n_c = len(next(iter(c.values())))
    print(
        f"| IMU grade | TRN from | reachable, screened ({n_s} runs) | CEP50 reachable, screened "
        f"| reachable, 6-DOF ({n_c} runs) | CEP50 reachable, 6-DOF |"
    )
    print("|---|---|---|---|---|---|")
    for key in c:
        grade, alt = key
        print(f"| `{grade}` | {alt / 1000:.0f} km | " + " | ".join(cells(s[key]) + cells(c[key])) + " |")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "reduce":
        reduce(Path(sys.argv[2]), Path(sys.argv[3]))
    elif len(sys.argv) == 4 and sys.argv[1] == "table":
        table(Path(sys.argv[2]), Path(sys.argv[3]))
    else:
        sys.exit(__doc__)
