"""The trade study of docs/trade-study.md from a two-parameter `titan-sim sweep` (PNG + table).

    titan-sim sweep titan-mission --baseline --runs 200 --seed 2026 --out study \\
        --param mission.drogue.parafoil_deploy_altitude_m=10000:60000:12500 \\
        --param mission.drogue.mass_per_drag_area_kg_m2=20,41.6,80
    python examples/trade_study.py study --out docs/trade

Reads `study/sweep.csv` and writes `trade-study.png` into `--out`. It prints the table of
docs/trade-study.md and the recommended design point: the most reachable landings among
the points whose p99 touchdown vertical speed is within `--touchdown-limit-m-s`.
"""

import argparse
import csv
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

ALT = "mission.drogue.parafoil_deploy_altitude_m"
DROGUE = "mission.drogue.mass_per_drag_area_kg_m2"


def num(row: dict[str, str], key: str) -> float:
    return float(row[key]) if row[key] != "" else math.nan


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep", type=Path, help="folder written by `titan-sim sweep`")
    p.add_argument("--out", type=Path, default=Path("."))
    p.add_argument("--touchdown-limit-m-s", type=float, default=5.0)
    a = p.parse_args()
    rows = list(csv.DictReader(open(a.sweep / "sweep.csv")))
    drogues = sorted({float(r[DROGUE]) for r in rows})

    print("| deploy km | drogue kg/m^2 | reachable | reachable CEP50 m | guided 99% major km "
          "| unguided 99% major km | delivery error reduction km | p99 touchdown m/s | flight h |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        reach = num(r, "landed") / num(r, "runs")
        print(
            f"| {num(r, ALT) / 1000:.1f} | {num(r, DROGUE):g} | {reach:.0%} "
            f"| {num(r, 'cep50_reachable_m'):.0f} | {num(r, 'ellipse99_major_m') / 1000:.1f} "
            f"| {num(r, 'unguided_ellipse99_major_m') / 1000:.0f} "
            f"| {num(r, 'delivery_error_reduction_m') / 1000:.1f} "
            f"| {num(r, 'p99_touchdown_vertical_m_s'):.2f} | {num(r, 'mean_flight_time_s') / 3600:.2f} |"
        )

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)
    panels = [
        ("landed", "reachable fraction of the runs", lambda r: num(r, "landed") / num(r, "runs")),
        ("ellipse", "99% ellipse major axis [km]", lambda r: num(r, "ellipse99_major_m") / 1000),
        ("reduction", "delivery-error reduction [km]", lambda r: num(r, "delivery_error_reduction_m") / 1000),
        ("touchdown", "p99 touchdown vertical speed [m/s]", lambda r: num(r, "p99_touchdown_vertical_m_s")),
    ]
    for ax, (key, label, f) in zip(axes.flat, panels):
        for d in drogues:
            sel = [r for r in rows if float(r[DROGUE]) == d]
            ax.plot([num(r, ALT) / 1000 for r in sel], [f(r) for r in sel], "o-",
                    label=f"drogue m/CdA {d:g} kg/m$^2$")
        if key == "ellipse":
            for d in drogues:
                sel = [r for r in rows if float(r[DROGUE]) == d]
                ax.plot([num(r, ALT) / 1000 for r in sel],
                        [num(r, "unguided_ellipse99_major_m") / 1000 for r in sel], "x:", alpha=0.6,
                        label=f"unguided, {d:g} kg/m$^2$")
            ax.set_yscale("log")
        if key == "touchdown":
            ax.axhline(a.touchdown_limit_m_s, color="k", ls="--", lw=0.8, label="limit")
        ax.set_xlabel("parafoil deployment altitude [km]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    axes.flat[1].legend(fontsize=7)
    a.out.mkdir(parents=True, exist_ok=True)
    out = a.out / "trade-study.png"
    fig.savefig(out, dpi=110)
    print(f"\nwrote {out}")

    ok = [r for r in rows if num(r, "p99_touchdown_vertical_m_s") <= a.touchdown_limit_m_s]
    if not ok:
        print(f"no point keeps the p99 touchdown vertical speed within {a.touchdown_limit_m_s} m/s")
        return
    best = max(ok, key=lambda r: (num(r, "landed"), -num(r, "cep50_reachable_m")))
    print(
        f"recommended: deploy at {num(best, ALT) / 1000:.1f} km with a drogue of "
        f"{num(best, DROGUE):g} kg/m^2: {num(best, 'landed') / num(best, 'runs'):.0%} reachable, "
        f"reachable CEP50 {num(best, 'cep50_reachable_m'):.0f} m, "
        f"99% ellipse {num(best, 'ellipse99_major_m') / 1000:.1f} km"
    )


if __name__ == "__main__":
    main()
