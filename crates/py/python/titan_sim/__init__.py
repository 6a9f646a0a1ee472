"""titan-sim: guided parafoil descent and precision landing on Titan.

The engine is Rust; this package re-exports its private extension module ``titan_sim._ext``
and wraps results in small dataclasses of numpy arrays. Units are SI (angles in radians) and
positions are North-East-Down at the target (x north, y east, z down).

>>> import titan_sim
>>> sc = titan_sim.Scenario.default()
>>> sc["dispersions.deploy_position.radius_m"] = 2000
>>> mc = titan_sim.monte_carlo(sc, runs=100, seed=1)
>>> mc.summary["cep50_target_m"]  # doctest: +SKIP
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any

from titan_sim._ext import Scenario, __version__, env_profile, vehicle_profile
from titan_sim import _ext

__all__ = [
    "MonteCarloResult",
    "Scenario",
    "Trajectory",
    "__version__",
    "env_profile",
    "monte_carlo",
    "run",
    "sweep",
    "vehicle_profile",
]


@dataclass(frozen=True)
class Trajectory:
    """One descent: arrays sampled at every GNC tick, and the landing summary.

    ``arrays`` holds ``time_s`` (N,), ``position_ned_m`` (N, 3), ``altitude_m``,
    ``velocity_ned_m_s`` (N, 3), ``euler_rad`` (N, 3: roll, pitch, yaw), ``rates_body_rad_s``
    (N, 3), ``airspeed_m_s``, ``alpha_rad``, ``beta_rad``, ``command`` and ``deflection``
    (N, 2: delta_a, delta_s), ``phase`` (list of str), ``density_kg_m3``,
    ``density_est_kg_m3``, ``wind_ned_m_s`` and ``wind_est_ned_m_s`` (N, 3),
    ``position_est_ned_m`` (N, 3), ``heading_cmd_rad``; the raw measurements
    ``wind_sample_ned_m_s`` (N, 3: the latest eq. 9 wind sample), ``altimeter_meas_m`` and
    ``density_meas_kg_m3`` (the onboard model at the raw altimeter altitude; NaN without
    lock); and ``carrot_m`` (N, 3: north, east, altitude of the waypoint aimed at; NaN when
    none). ``summary`` has the keys of ``titan-sim run --json`` (``status``,
    ``landing_north_m``, ``miss_m``, ...). ``plans`` lists the guidance plans the GNC made in
    flight, first at deployment then at every replan, as ``(time_s, waypoints)`` with
    ``waypoints`` an (n, 4) array: north (m), east (m), spherical altitude (m), planned time
    (s). Positions are NED at the target.
    """

    arrays: dict[str, Any]
    summary: dict[str, Any]
    plans: list[tuple[float, Any]] = field(default_factory=list)

    def __getattr__(self, name: str) -> Any:
        try:
            return self.arrays[name]
        except KeyError:
            raise AttributeError(name) from None


@dataclass(frozen=True)
class MonteCarloResult:
    """A campaign: the columns of ``runs.csv`` and the ``summary.json`` dict."""

    columns: dict[str, Any]
    summary: dict[str, Any]

    def __getitem__(self, name: str) -> Any:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["run"])

    def to_pandas(self) -> Any:
        """The runs as a pandas DataFrame (needs pandas)."""
        # Imported by name: pandas is optional, and so are its type stubs.
        pandas = importlib.import_module("pandas")
        return pandas.DataFrame(self.columns)


def run(scenario: Scenario, seed: int = 0) -> Trajectory:
    """Flies one case from deployment to touchdown (the GIL is released meanwhile)."""
    arrays, summary, plans = _ext._run(scenario, seed)
    return Trajectory(arrays=arrays, summary=summary, plans=plans)


def monte_carlo(
    scenario: Scenario,
    runs: int,
    seed: int = 0,
    threads: int | None = None,
    run_range: tuple[int, int] | None = None,
    baseline: bool = False,
    sampling: str = "random",
) -> MonteCarloResult:
    """Runs ``runs`` dispersed descents (or the slice ``run_range``) in parallel.

    The GIL is released while it runs. The same seed gives the same numbers as
    ``titan-sim mc``, bit for bit, whatever ``threads`` or the split into ranges.
    ``sampling`` is ``"random"``, ``"lhs"`` or ``"sobol"``, as ``mc --sampling`` (a Latin
    hypercube over ``runs``: a slice must give the campaign's ``runs``).
    """
    columns, summary = _ext._monte_carlo(
        scenario, runs, seed, threads, run_range, baseline, sampling
    )
    return MonteCarloResult(columns=columns, summary=summary)


def sweep(
    scenario: Scenario,
    params: dict[str, Any],
    runs: int,
    seed: int = 0,
    baseline: bool = False,
    threads: int | None = None,
    points_range: tuple[int, int] | None = None,
) -> Any:
    """A Monte Carlo campaign of ``runs`` runs at every point of a grid: a ``pandas.DataFrame``.

    ``params`` maps dotted scenario paths to their values, a list (``[180, 200, 220]``) or a
    ``"START:STOP:STEP"`` string (STOP included); the grid is their product, the first path
    varying slowest. One row per point, the columns of ``titan-sim sweep``'s ``sweep.csv``
    (``point``, the paths, ``seed``, ``landed``, ``cep50_m``, ``cep50_m_lo``, ``cep50_m_hi``,
    ``r90_m``, ``ellipse99_major_m``, ...; metres, m/s and seconds; ``_lo``/``_hi`` are 95%
    confidence bounds, NaN on a side too few runs bound). Point ``p`` flies with streams keyed
    by (seed, p, run): the same numbers as the CLI, whatever else the grid holds. The GIL is
    released while it runs.
    """
    # Imported by name: pandas is optional, and so are its type stubs.
    try:
        pd = importlib.import_module("pandas")
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("titan_sim.sweep returns a pandas.DataFrame: pip install pandas") from e

    columns = _ext._sweep(
        scenario, list(params.items()), runs, seed, threads, points_range, baseline
    )
    return pd.DataFrame(columns)
