"""How the 99% landing ellipse changes with the parafoil deployment altitude (PNG).

    python examples/deploy_altitude_sweep.py --runs 200 --out sweep.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import titan_sim


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--scenario", default=None, help="YAML file (default: embedded)")
    p.add_argument("--altitudes-m", default="20000,30000,40000")
    p.add_argument("--out", default="sweep.png")
    a = p.parse_args()
    base = titan_sim.Scenario.from_yaml(a.scenario) if a.scenario else titan_sim.Scenario.default()
    alts = [float(x) for x in a.altitudes_m.split(",")]
    major, minor = [], []
    for alt in alts:
        sc = base.with_value("mission.initial.altitude_m", alt)
        e99 = titan_sim.monte_carlo(sc, runs=a.runs, seed=a.seed).summary["ellipse_99"]
        major.append(e99["semi_major_m"])
        minor.append(e99["semi_minor_m"])
        print(f"{alt:8.0f} m: 99% ellipse {e99['semi_major_m']:.0f} x {e99['semi_minor_m']:.0f} m")
    fig, ax = plt.subplots()
    ax.plot([h / 1000 for h in alts], major, "o-", label="semi-major")
    ax.plot([h / 1000 for h in alts], minor, "s-", label="semi-minor")
    ax.set_xlabel("deployment altitude [km]")
    ax.set_ylabel("99% ellipse semi-axis [m]")
    ax.legend()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
