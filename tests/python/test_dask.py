"""The Dask scale-out path gives exactly the local result."""

import numpy as np
import pytest

import titan_sim

distributed = pytest.importorskip("dask.distributed")


def test_dask_campaign_identical_to_local(short):
    import titan_sim.dask as tsd

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = tsd.monte_carlo(client, short, runs=7, seed=3, chunk=3)
    local = titan_sim.monte_carlo(short, runs=7, seed=3)
    assert set(remote.columns) == set(local.columns)
    for name, values in local.columns.items():
        if isinstance(values, list):
            assert remote.columns[name] == values, name
        else:
            assert np.array_equal(remote.columns[name], values, equal_nan=True), name
    strip = lambda s: {k: v for k, v in s.items() if k != "timing"}
    assert strip(remote.summary) == strip(local.summary)
