"""The paper's figures 6 and 9-17, regenerated with titan-sim (PNGs for docs/paper.md).

    python examples/paper_figures.py --out docs/paper

- Fig. 6: the canopy's apparent masses and inertias against altitude (paper eq. 5 in the
  scenario's atmosphere), with the enclosed air and the solid mass for scale.
- Figs. 9-11: the zonal and meridional wind estimates and the density estimate of one guided
  6-DOF descent (the embedded default, seed 1) against the truth, the raw measurements (the
  eq. 9 wind samples, the onboard model at the raw altimeter altitude) and the onboard model
  (corrected eq. 2).
- Figs. 12-15: the paper's 3-DOF guidance study. The point-mass vehicle flies the paper's
  line-of-sight law (bank limit 0.7 rad) from 16 entries on a 5 km circle about the nominal
  entry at 40 km, all else nominal. The figures show the planned path of the nominal entry in
  latitude and longitude with its waypoints (Fig. 13), the trajectories and the touchdown
  points with their extent.
- Figs. 16-17: the 6-DOF trajectory of the same descent in the horizontal and vertical
  planes, and against the plans the GNC made in flight with their waypoints.

Options make it quick for tests: `--entries 4` flies four entries, and `--scenario FILE`
replaces the embedded default.
"""

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import titan_sim

# The onboard density model, corrected eq. 2 (docs/physics.md correction 1).
RHO0, SCALE_HEIGHT = 5.43, 1000.0 / 0.0512
# Titan's mean radius, m (docs/physics.md constants), for latitude and longitude.
RADIUS_M = 2_574_760.0


def lat_lon_deg(base, north_m, east_m):
    """Latitude and longitude (deg) of target-NED points, on the sphere about the target."""
    lat0 = math.radians(base["mission.target.latitude_deg"])
    lon0 = base["mission.target.longitude_deg"]
    lat = np.degrees(lat0 + np.asarray(north_m) / RADIUS_M)
    lon = lon0 + np.degrees(np.asarray(east_m) / (RADIUS_M * math.cos(lat0)))
    return lat, lon


def apparent_masses(base, out: Path) -> None:
    grid = np.linspace(0.0, 60_000.0, 121)
    v = titan_sim.vehicle_profile(base, list(grid))
    alt = grid / 1000
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5), constrained_layout=True, sharey=True)
    for key, name in [("apparent_mass_a_kg", "A (chord)"), ("apparent_mass_b_kg", "B (span)"),
                      ("apparent_mass_c_kg", "C (normal)"), ("enclosed_air_kg", "enclosed air")]:
        a.semilogx(v[key], alt, label=name)
    a.axvline(v["solid_mass_kg"][0], color="k", lw=0.8, ls="--", label="solid mass")
    a.set_xlabel("mass [kg]")
    a.set_ylabel("altitude [km]")
    a.set_title("apparent masses")
    a.legend(fontsize=8)
    for key, name in [("apparent_inertia_a_kg_m2", "I_A (roll)"), ("apparent_inertia_b_kg_m2", "I_B (pitch)"),
                      ("apparent_inertia_c_kg_m2", "I_C (yaw)")]:
        b.semilogx(v[key], alt, label=name)
    b.set_xlabel("inertia [kg m$^2$]")
    b.set_title("apparent inertias (canopy frame)")
    b.legend(fontsize=8)
    for ax in (a, b):
        ax.grid(alpha=0.3, which="both")
    fig.suptitle("Fig. 6: apparent masses during the Titan descent (the paper's parafoil, eq. 5)")
    fig.savefig(out / "fig06_apparent_masses.png", dpi=110)
    plt.close(fig)


def estimates(base, tr, out: Path) -> None:
    alt = tr.altitude_m / 1000
    w, west = tr.wind_ned_m_s, tr.wind_est_ned_m_s
    grid = np.linspace(0.0, float(tr.altitude_m.max()), 200)
    mean = titan_sim.env_profile(base, list(grid))
    for k, (fig_no, name) in enumerate([(10, "meridional (north)"), (9, "zonal (east)")][::-1]):
        comp = 1 - k  # east first (Fig. 9), then north (Fig. 10)
        fig, ax = plt.subplots(figsize=(6, 5), constrained_layout=True)
        raw = tr.wind_sample_ned_m_s[:, comp]
        ax.plot(raw, alt, ".", ms=0.6, color="0.6", label="raw eq. 9 samples (unfiltered)")
        ax.plot(west[:, comp], alt, lw=2.5, color="C0", alpha=0.5, label="onboard estimate")
        ax.plot(w[:, comp], alt, lw=0.5, color="k", label="truth (mean profile + perturbations)")
        key = "wind_east_m_s" if comp == 1 else "wind_north_m_s"
        ax.plot(mean[key], grid / 1000, lw=1.0, color="C3", ls="--", label="mean profile (scenario)")
        ax.set_xlabel(f"{name} wind [m/s]")
        ax.set_ylabel("altitude [km]")
        ax.set_title(f"Fig. {fig_no}: {name} wind estimation")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.savefig(out / f"fig{fig_no:02d}_wind_{'east' if comp == 1 else 'north'}.png", dpi=110)
        plt.close(fig)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 5), constrained_layout=True, sharey=True)
    h = tr.altitude_m
    ax.semilogx(tr.density_kg_m3, alt, lw=1.5, color="0.5", label="truth (the scenario's atmosphere)")
    ax.semilogx(tr.density_meas_kg_m3, alt, ".", ms=0.6, color="C0", label="unfiltered measurement")
    ax.semilogx(tr.density_est_kg_m3, alt, lw=1.0, color="C1", ls="--", label="onboard estimate")
    ax.semilogx(RHO0 * np.exp(-h / SCALE_HEIGHT), alt, lw=0.8, color="C2", ls=":", label="onboard model, eq. (2)")
    ax.set_xlabel("density [kg/m$^3$]")
    ax.set_ylabel("altitude [km]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax2.plot(100 * (tr.density_meas_kg_m3 / tr.density_kg_m3 - 1), alt, ".", ms=0.6, color="C0",
             label="unfiltered measurement")
    ax2.plot(100 * (tr.density_est_kg_m3 / tr.density_kg_m3 - 1), alt, lw=0.6, color="C1", label="estimate")
    ax2.legend(fontsize=8)
    ax2.set_xlabel("estimate / truth - 1 [%]")
    ax2.grid(alpha=0.3)
    fig.suptitle("Fig. 11: air density estimation")
    fig.savefig(out / "fig11_density.png", dpi=110)
    plt.close(fig)


def six_dof_trajectory(tr, out: Path) -> None:
    p = tr.position_ned_m / 1000
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5), constrained_layout=True)
    a.plot(p[:, 1], p[:, 0], lw=0.8)
    a.plot([0], [0], "k+", ms=12)
    a.set_xlabel("east [km]")
    a.set_ylabel("north [km]")
    a.set_aspect("equal")
    a.set_title("horizontal plane")
    dist = np.hypot(p[:, 0], p[:, 1])
    b.plot(dist, tr.altitude_m / 1000, lw=0.8)
    b.set_xlabel("distance from the target [km]")
    b.set_ylabel("altitude [km]")
    b.set_title("vertical plane")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 16: six-DOF guided descent (default scenario, seed 1)")
    fig.savefig(out / "fig16_six_dof.png", dpi=110)
    plt.close(fig)


def every(w, markers: int = 30):
    """Every k-th waypoint, so that about `markers` of a long plan are marked."""
    return w[:: max(1, len(w) // markers)]


def planned_against_flown(tr, out: Path) -> None:
    """Fig. 17: the 6-DOF descent against the first plan and the last, with their waypoints."""
    p = tr.position_ned_m / 1000
    fig, (a, z, b) = plt.subplots(1, 3, figsize=(15, 5), constrained_layout=True)
    plans = [(tr.plans[0], "C3", "first plan"), (tr.plans[-1], "C2", "last plan")]
    for (t, w), color, name in plans:
        label = f"{name} (t = {t:.0f} s, {len(w)} waypoints)"
        for ax in (a, z):
            ax.plot(w[:, 1] / 1000, w[:, 0] / 1000, lw=1.5, color=color, alpha=0.6, label=label)
            m = every(w)
            ax.plot(m[:, 1] / 1000, m[:, 0] / 1000, "o", ms=3.5, color=color)
        b.plot(w[:, 3], w[:, 2] / 1000, lw=1.5, color=color, alpha=0.6, label=name)
        m = every(w)
        b.plot(m[:, 3], m[:, 2] / 1000, "o", ms=3.5, color=color)
    for ax in (a, z):
        ax.plot(p[:, 1], p[:, 0], lw=0.7, color="k", label="flown (6-DOF)", zorder=3)
        ax.plot([0], [0], "k+", ms=12)
        ax.set_xlabel("east [km]")
        ax.set_ylabel("north [km]")
        ax.set_aspect("equal", adjustable="datalim")
    a.set_title("horizontal plane")
    a.legend(fontsize=7)
    z.set_xlim(-2.5, 2.5)
    z.set_ylim(-2.5, 2.5)
    z.set_title("the last few km (energy-management loiter)")
    b.plot(tr.time_s, tr.altitude_m / 1000, lw=0.7, color="k", label="flown (6-DOF)")
    b.set_xlabel("time [s]")
    b.set_ylabel("altitude [km]")
    b.set_title(f"altitude against time ({len(tr.plans)} plans in flight)")
    b.legend(fontsize=7)
    for ax in (a, z, b):
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 17: the controlled 6-DOF trajectory against the planned one")
    fig.savefig(out / "fig17_planned_vs_flown.png", dpi=110)
    plt.close(fig)


def planned_path_lat_lon(base, tr, out: Path) -> None:
    """Fig. 13: the nominal entry's first plan and flight in latitude and longitude."""
    _, w = tr.plans[0]
    lat_w, lon_w = lat_lon_deg(base, w[:, 0], w[:, 1])
    m = every(np.column_stack([lat_w, lon_w]))
    lat_f, lon_f = lat_lon_deg(base, tr.position_ned_m[:, 0], tr.position_ned_m[:, 1])
    lat_t, lon_t = lat_lon_deg(base, [0.0], [0.0])
    fig, ax = plt.subplots(figsize=(6.5, 6), constrained_layout=True)
    ax.plot(lon_w, lat_w, lw=1.5, color="C3", alpha=0.6, label=f"planned path ({len(w)} waypoints)")
    ax.plot(m[:, 1], m[:, 0], "o", ms=3.5, color="C3", label="every waypoint in %d" % max(1, len(w) // 30))
    ax.plot(lon_f, lat_f, lw=0.8, color="k", label="flown (3-DOF, line of sight)", zorder=3)
    ax.plot(lon_t, lat_t, "k+", ms=12, label="target")
    ax.set_xlabel("longitude [deg east]")
    ax.set_ylabel("latitude [deg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig. 13: planned path of the nominal entry")
    fig.savefig(out / "fig13_planned_path.png", dpi=110)
    plt.close(fig)


def entry_study(base, entries: int, out: Path, law: dict | None = None) -> dict:
    """The entry study with `law` (the paper's line of sight by default); figures only for it."""
    paper = law is None
    sc = base.with_value("vehicle.model", "point_mass")
    sc = sc.with_value("gnc.guidance", law or {"law": "line_of_sight", "k": 1.0, "bank_max_rad": 0.7})
    # "Keeping all the other parameters equal": the mean wind, no perturbations.
    sc = sc.with_value("environment.wind.perturbations.large_scale.enabled", False)
    sc = sc.with_value("environment.wind.perturbations.turbulence.enabled", False)
    n0, e0 = sc["mission.initial.north_m"], sc["mission.initial.east_m"]
    if paper:
        planned_path_lat_lon(base, titan_sim.run(sc, seed=1), out)
    runs = []
    for i in range(entries):
        a = 2 * math.pi * i / entries
        s = sc.with_value("mission.initial.north_m", n0 + 5000 * math.cos(a))
        s = s.with_value("mission.initial.east_m", e0 + 5000 * math.sin(a))
        runs.append(titan_sim.run(s, seed=1))
    north = np.array([tr.summary["landing_north_m"] for tr in runs])
    east = np.array([tr.summary["landing_east_m"] for tr in runs])
    stats = {
        "north_extent_m": float(north.max() - north.min()),
        "east_extent_m": float(east.max() - east.min()),
        "median_miss_m": float(np.median(np.hypot(north, east))),
        "max_miss_m": float(np.max(np.hypot(north, east))),
        "statuses": sorted({tr.summary["status"] for tr in runs}),
    }
    if not paper:
        return stats
    fig, ax = plt.subplots(figsize=(6.5, 6), constrained_layout=True)
    for tr in runs:
        p = tr.position_ned_m / 1000
        ax.plot(p[:, 1], p[:, 0], lw=0.6)
    ax.plot([0], [0], "k+", ms=12, label="target")
    ax.set_xlabel("east [km]")
    ax.set_ylabel("north [km]")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(f"Figs. 12/14: 3-DOF line-of-sight guidance, {entries} entries on a 5 km circle")
    fig.savefig(out / "fig14_entry_trajectories.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 5.5), constrained_layout=True)
    ax.plot(east, north, "o", ms=5, label="touchdown")
    ax.plot([0], [0], "k+", ms=12, label="target")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig. 15: touchdown points of the entry study")
    fig.savefig(out / "fig15_entry_touchdown.png", dpi=110)
    plt.close(fig)
    return stats


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("docs/paper"))
    p.add_argument("--entries", type=int, default=16)
    p.add_argument("--scenario", default=None, help="YAML file (default: embedded)")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    base = titan_sim.Scenario.from_yaml(a.scenario) if a.scenario else titan_sim.Scenario.default()
    apparent_masses(base, a.out)
    tr = titan_sim.run(base, seed=1)
    estimates(base, tr, a.out)
    six_dof_trajectory(tr, a.out)
    planned_against_flown(tr, a.out)
    print(f"6-DOF descent: {tr.summary['status']}, miss {tr.summary['miss_m']:.1f} m")
    for name, law in [("line of sight (the paper's)", None), ("default planner", {"law": "planner"})]:
        st = entry_study(base, a.entries, a.out, law)
        print(
            f"entry study, {name}, {a.entries} entries: touchdowns span {st['north_extent_m']:.0f} m "
            f"north x {st['east_extent_m']:.0f} m east, median miss {st['median_miss_m']:.0f} m, "
            f"largest {st['max_miss_m']:.0f} m, statuses {st['statuses']}"
        )
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
