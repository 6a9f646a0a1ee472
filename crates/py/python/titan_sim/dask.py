"""Monte Carlo campaigns spread over a Dask cluster.

The campaign is split into run ranges; each worker flies its slice with
``titan_sim.monte_carlo(..., run_range=(a, b))`` and the slices are concatenated in run order,
so the result is identical to the same campaign run on one machine.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from titan_sim import MonteCarloResult, Scenario, _ext, monte_carlo as _local_monte_carlo

__all__ = ["monte_carlo"]


def _slice(
    yaml: str, runs: int, seed: int, start: int, end: int, baseline: bool
) -> dict[str, Any]:
    scenario = Scenario.from_yaml(yaml)
    return _local_monte_carlo(
        scenario, runs, seed=seed, threads=1, run_range=(start, end), baseline=baseline
    ).columns


def monte_carlo(
    client: Any,
    scenario: Scenario,
    runs: int,
    seed: int = 0,
    chunk: int = 250,
    baseline: bool = False,
) -> MonteCarloResult:
    """Runs the campaign on a ``dask.distributed`` ``client`` in slices of ``chunk`` runs.

    The summary has the keys of ``summary.json``; ``timing`` is ``None`` (a cluster's wall
    time is the client's business).
    """
    if runs < 1:
        raise ValueError("runs: must be at least 1")
    if chunk < 1:
        raise ValueError("chunk: must be at least 1")
    yaml = scenario.to_yaml()
    starts = list(range(0, runs, chunk))
    futures = [
        client.submit(_slice, yaml, runs, seed, a, min(a + chunk, runs), baseline, pure=False)
        for a in starts
    ]
    parts = client.gather(futures)
    columns: dict[str, Any] = {}
    for name in parts[0]:
        values = [p[name] for p in parts]
        if isinstance(values[0], list):
            columns[name] = [v for part in values for v in part]
        else:
            columns[name] = np.concatenate(values)
    summary = _ext._summarize(
        scenario,
        seed,
        [int(r) for r in columns["run"]],
        list(columns["status"]),
        list(map(float, columns["landing_north_m"])),
        list(map(float, columns["landing_east_m"])),
        list(map(float, columns["baseline_north_m"])) if baseline else None,
        list(map(float, columns["baseline_east_m"])) if baseline else None,
    )
    return MonteCarloResult(columns=columns, summary=summary)
