"""Landing dispersion of a Monte Carlo campaign, with its 50% and 99% ellipses (PNG).

    python examples/dispersion_plot.py --runs 500 --out dispersion.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse

import titan_sim


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--scenario", default=None, help="YAML file (default: embedded)")
    p.add_argument("--out", default="dispersion.png")
    a = p.parse_args()
    sc = titan_sim.Scenario.from_yaml(a.scenario) if a.scenario else titan_sim.Scenario.default()
    mc = titan_sim.monte_carlo(sc, runs=a.runs, seed=a.seed)
    ok = np.isin(mc["status"], ["landed", "unreachable"])
    north, east = mc["landing_north_m"][ok], mc["landing_east_m"][ok]
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.scatter(east, north, s=6, label=f"landings ({ok.sum()})")
    ax.plot(0, 0, "k+", ms=12, label="target")
    land = mc.summary["landing"]
    for e in land["ellipses"]:
        if e["probability"] in (0.5, 0.99):
            ax.add_patch(Ellipse(
                (land["mean_east_m"], land["mean_north_m"]), 2 * e["semi_major_m"], 2 * e["semi_minor_m"],
                # matplotlib's angle is counter-clockwise from +x (east); azimuth is from north.
                angle=90.0 - e["azimuth_deg"], fill=False, color="C2",
                label=f"{e['probability']:.0%} ellipse"))
    ax.set_xlabel("east of target [m]")
    ax.set_ylabel("north of target [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{sc.name}: CEP50 {mc.summary['cep50_target_m']:.0f} m")
    ax.legend()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
