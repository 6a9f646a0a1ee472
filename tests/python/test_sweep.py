"""titan_sim.sweep: a grid of campaigns as a DataFrame, the same numbers as `titan-sim sweep`."""

import csv
import math
import subprocess

import pytest

import titan_sim
from conftest import SHORT_YAML, cli_binary

PARAMS = {"vehicle.payload.mass_kg": [180, 220], "mission.initial.heading_deg": "0:90:90"}


def test_sweep_rows_follow_the_grid(short):
    df = titan_sim.sweep(short, PARAMS, runs=3, seed=5)
    assert list(df["point"]) == [0, 1, 2, 3]
    assert list(df["vehicle.payload.mass_kg"]) == [180, 180, 220, 220]
    assert list(df["mission.initial.heading_deg"]) == [0, 90, 0, 90]
    assert (df["runs"] == 3).all()
    assert (df["landed"] + df["failed"] <= 3).all()
    # A 2.5 km guided descent lands within a few hundred metres.
    assert (df["cep50_m"] < 500).all()
    # No baseline asked: its columns are NaN.
    assert df["unguided_cep50_m"].isna().all()
    # 95% bounds beside the value (NaN on a side three runs cannot bound); Wilson never open.
    lo, hi = df["cep50_m_lo"], df["cep50_m_hi"]
    assert (lo.isna() | (lo <= df["cep50_m"])).all() and (hi.isna() | (hi >= df["cep50_m"])).all()
    assert (df["unreachable_fraction_lo"] <= df["unreachable_fraction"]).all()
    assert (df["unreachable_fraction"] <= df["unreachable_fraction_hi"]).all()


def test_a_point_does_not_depend_on_the_grid_around_it(short):
    whole = titan_sim.sweep(short, PARAMS, runs=3, seed=5)
    part = titan_sim.sweep(short, PARAMS, runs=3, seed=5, points_range=(2, 4))
    for col in ["seed", "cep50_m", "r99_m", "mean_flight_time_s"]:
        assert list(part[col]) == list(whole[col][2:4])


@pytest.mark.skipif(cli_binary() is None, reason="titan-sim binary not built")
def test_python_and_cli_sweeps_agree_bit_for_bit(short, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(SHORT_YAML)
    cmd = [cli_binary(), "sweep", str(path), "--runs", "3", "--seed", "5", "--quiet"]
    for p, v in [("vehicle.payload.mass_kg", "180,220"), ("mission.initial.heading_deg", "0:90:90")]:
        cmd += ["--param", f"{p}={v}"]
    subprocess.run(cmd + ["--out", str(tmp_path / "o")], check=True)
    rows = list(csv.DictReader(open(tmp_path / "o" / "sweep.csv")))
    df = titan_sim.sweep(short, PARAMS, runs=3, seed=5)
    for i, row in enumerate(rows):
        assert int(row["seed"]) == df["seed"][i]
        for col in ["cep50_m", "r90_m", "ellipse99_major_m", "p99_touchdown_vertical_m_s"]:
            py = df[col][i]
            assert (math.isnan(py) and row[col] == "") or float(row[col]) == py, (col, i)


def test_the_screening_form_is_the_cli_screen_bit_for_bit(short, tmp_path):
    screened = short.screening()
    assert screened["vehicle.model"] == "point_mass"
    assert screened["gnc.rate_hz"] == 1.0
    assert screened["integration.step_s"] == 1.0
    assert short["vehicle.model"] == "rigid_6dof", "the original scenario is unchanged"
    path = tmp_path / "s.yaml"
    path.write_text(SHORT_YAML)
    cmd = [cli_binary(), "sweep", str(path), "--screen", "--runs", "3", "--seed", "5", "--quiet"]
    subprocess.run(cmd + ["--param", "vehicle.payload.mass_kg=180,220", "--out", str(tmp_path / "o")], check=True)
    rows = list(csv.DictReader(open(tmp_path / "o" / "sweep.csv")))
    df = titan_sim.sweep(screened, {"vehicle.payload.mass_kg": [180, 220]}, runs=3, seed=5)
    assert len(rows) == 2
    for i, row in enumerate(rows):
        for col in ["cep50_m", "mean_flight_time_s"]:
            assert float(row[col]) == df[col][i], (col, i)
    # A 2.5 km descent guided at 1 Hz still lands within a few hundred metres.
    assert (df["cep50_m"] < 500).all()


@pytest.mark.parametrize(
    "params, needle",
    [
        ({"vehicle.payload.mass_kgg": [1, 2]}, "mass_kgg"),
        ({"vehicle.payload.mass_kg": "1:0:1"}, "STOP"),
        ({"vehicle.payload.mass_kg": 5}, "list of values"),
        ({}, "at least one"),
    ],
)
def test_bad_sweeps_name_what_is_wrong(short, params, needle):
    with pytest.raises(ValueError, match=needle):
        titan_sim.sweep(short, params, runs=2)
