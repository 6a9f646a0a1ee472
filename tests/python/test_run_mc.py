"""Runs and Monte Carlo campaigns from Python: shapes, dtypes, CLI agreement, determinism, GIL."""

import csv
import subprocess
import threading
import time

import numpy as np
import pytest

import titan_sim
from conftest import SHORT_YAML, cli_binary


def test_run_trajectory_shapes_and_summary(short):
    tr = titan_sim.run(short, seed=3)
    n = len(tr.time_s)
    assert n > 100
    assert tr.position_ned_m.shape == (n, 3) and tr.position_ned_m.dtype == np.float64
    assert tr.euler_rad.shape == (n, 3) and tr.command.shape == (n, 2)
    assert len(tr.phase) == n
    assert np.all(np.diff(tr.time_s) > 0)
    for key in ("status", "landing_north_m", "landing_east_m", "miss_m", "flight_time_s",
                "touchdown_vertical_m_s", "touchdown_horizontal_m_s"):
        assert key in tr.summary
    # The last sample is the touchdown: it matches the summary's landing point.
    assert tr.position_ned_m[-1, 0] == pytest.approx(tr.summary["landing_north_m"], abs=1e-9)
    assert tr.altitude_m[-1] == 0.0


def test_run_has_raw_measurements_and_plans(short):
    tr = titan_sim.run(short, seed=3)
    n = len(tr.time_s)
    assert tr.wind_sample_ned_m_s.shape == (n, 3) and tr.carrot_m.shape == (n, 3)
    locked = np.isfinite(tr.altimeter_meas_m)
    # The default altimeter locks from 34 km down to 150 m (Huygens); the short case starts at 2.5 km.
    assert locked.sum() > 0.9 * n
    assert np.all(~locked[tr.altitude_m < 140.0])
    # The unfiltered density is the onboard model (corrected eq. 2) at the raw altitude.
    h = tr.altimeter_meas_m[locked]
    expected = 5.43 * np.exp(-h * 0.0512 / 1000.0)
    np.testing.assert_allclose(tr.density_meas_kg_m3[locked], expected, rtol=1e-9)
    # One plan at deployment and one per replan event, each a (k, 4) array of waypoints.
    replans = [e for e in tr.summary["events"] if e["kind"] == "replan"]
    assert len(tr.plans) == len(replans) >= 1
    for (t, w), e in zip(tr.plans, replans):
        assert t == pytest.approx(e["time_s"], abs=1e-9)
        assert w.ndim == 2 and w.shape[1] == 4 and len(w) >= 1
        assert np.all(np.diff(w[:, 3]) >= 0)  # planned times increase along the plan


def test_run_is_deterministic(short):
    a = titan_sim.run(short, seed=5)
    b = titan_sim.run(short, seed=5)
    assert np.array_equal(a.position_ned_m, b.position_ned_m)
    assert a.summary == b.summary


def test_monte_carlo_columns_and_summary(short):
    mc = titan_sim.monte_carlo(short, runs=6, seed=2, threads=2)
    assert len(mc) == 6
    assert mc["run"].dtype == np.int64 and list(mc["run"]) == list(range(6))
    assert mc["miss_m"].dtype == np.float64 and mc["miss_m"].shape == (6,)
    assert set(mc["status"]) <= {"landed", "unreachable", "diverged", "timeout", "error"}
    for key in ("runs", "ok", "cep50_target_m", "ellipse_99", "p95_miss_m", "p99_miss_m",
                "within_100m_fraction", "within_1km_fraction", "unreachable_fraction",
                "cep50_reachable_m", "r90_reachable_m"):
        assert key in mc.summary
    assert mc.summary["runs"] == 6
    # The GNC's own verdict per run: 0/1, and its predicted miss only where it judged the
    # target out of reach.
    verdict = mc["gnc_unreachable"]
    assert set(verdict) <= {0.0, 1.0}
    assert all(np.isnan(m) == (v == 0.0) for v, m in zip(verdict, mc["gnc_predicted_miss_m"]))
    # The default campaign disperses the aerodynamics and the mass.
    for column in ("lift_scale", "drag_scale", "payload_mass_scale"):
        assert mc[column].std() > 0.0


def test_threads_and_slices_do_not_change_results(short):
    one = titan_sim.monte_carlo(short, runs=6, seed=9, threads=1)
    two = titan_sim.monte_carlo(short, runs=6, seed=9, threads=2)
    part = titan_sim.monte_carlo(short, runs=6, seed=9, run_range=(3, 6))
    assert np.array_equal(one["landing_east_m"], two["landing_east_m"])
    assert np.array_equal(one["landing_east_m"][3:], part["landing_east_m"])


def test_designed_sampling_is_deterministic_and_checked(short):
    lhs = titan_sim.monte_carlo(short, runs=6, seed=9, threads=1, sampling="lhs")
    part = titan_sim.monte_carlo(short, runs=6, seed=9, run_range=(3, 6), sampling="lhs")
    rnd = titan_sim.monte_carlo(short, runs=6, seed=9, threads=1)
    assert np.array_equal(lhs["landing_east_m"][3:], part["landing_east_m"])
    assert not np.array_equal(lhs["deploy_offset_north_m"], rnd["deploy_offset_north_m"])
    assert lhs.summary["sampling"] == "lhs" and rnd.summary["sampling"] == "random"
    with pytest.raises(ValueError, match="sampling"):
        titan_sim.monte_carlo(short, runs=2, sampling="halton")


@pytest.mark.skipif(cli_binary() is None, reason="titan-sim binary not built")
def test_python_and_cli_monte_carlo_agree_bit_for_bit(short, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(SHORT_YAML)
    subprocess.run(
        [cli_binary(), "mc", str(path), "--runs", "5", "--seed", "4", "--quiet", "--out", str(tmp_path / "o")],
        check=True, capture_output=True,
    )
    with open(tmp_path / "o" / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    mc = titan_sim.monte_carlo(short, runs=5, seed=4)
    for col in ("landing_north_m", "landing_east_m", "miss_m", "flight_time_s", "deploy_offset_north_m"):
        assert [float(r[col]) for r in rows] == list(mc[col]), col
    assert [r["status"] for r in rows] == mc["status"]


def test_gil_is_released_during_monte_carlo(short):
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    # Enough runs to last well beyond the ticker's period (8 runs took 0.04 s by late 2026).
    titan_sim.monte_carlo(short, runs=64, seed=1, threads=1)
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # With the GIL held the other thread could not run at all while the campaign ran.
    assert end - start > 0.05
    assert len(during) >= 10, f"{len(during)} ticks in {end - start:.2f} s"


def test_to_pandas(short):
    pd = pytest.importorskip("pandas")
    df = titan_sim.monte_carlo(short, runs=3, seed=1).to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 3 and "miss_m" in df


@pytest.mark.parametrize(
    "kwargs, needle",
    [({"runs": 0}, "runs"), ({"runs": 3, "threads": 0}, "threads"), ({"runs": 3, "run_range": (2, 2)}, "run_range")],
)
def test_bad_monte_carlo_arguments(short, kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        titan_sim.monte_carlo(short, **kwargs)
