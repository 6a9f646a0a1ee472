"""Guided parafoil against a Huygens-like unguided parachute from the same deployments (PNG).

    python examples/guided_vs_unguided.py --runs 200 --out guided_vs_unguided.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import titan_sim


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--scenario", default=None, help="YAML file or embedded name")
    p.add_argument("--out", default="guided_vs_unguided.png")
    a = p.parse_args()
    if a.scenario is None:
        sc = titan_sim.Scenario.default()
    elif a.scenario.endswith(".yaml"):
        sc = titan_sim.Scenario.from_yaml(a.scenario)
    else:
        sc = titan_sim.Scenario.embedded(a.scenario)
    mc = titan_sim.monte_carlo(sc, runs=a.runs, seed=a.seed, baseline=True)
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.scatter(mc["baseline_east_m"] / 1000, mc["baseline_north_m"] / 1000, s=6, c="C3",
               label="unguided parachute")
    ax.scatter(mc["landing_east_m"] / 1000, mc["landing_north_m"] / 1000, s=6, c="C0",
               label="guided parafoil")
    ax.plot(0, 0, "k+", ms=12, label="target")
    b = mc.summary["baseline"]
    ax.set_title(f"delivery error reduced by {b['delivery_error_reduction_m'] / 1000:.1f} km")
    ax.set_xlabel("east of target [km]")
    ax.set_ylabel("north of target [km]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    fig.savefig(a.out, dpi=120)
    print(f"guided median miss {np.nanmedian(mc['miss_m']):.0f} m, "
          f"unguided {np.nanmedian(mc['baseline_miss_m']) / 1000:.1f} km; wrote {a.out}")


if __name__ == "__main__":
    main()
