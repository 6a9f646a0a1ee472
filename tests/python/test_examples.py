"""The examples run on a few runs and write non-trivial PNG files."""

import subprocess
import sys

import pytest

from conftest import ROOT, SHORT_YAML

pytest.importorskip("matplotlib")


def test_paper_figures_write_their_pngs(tmp_path):
    scen = tmp_path / "short.yaml"
    scen.write_text(SHORT_YAML)
    out = tmp_path / "paper"
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "paper_figures.py"), "--entries", "3",
         "--scenario", str(scen), "--out", str(out)],
        check=True, capture_output=True, text=True,
    )
    assert "entry study, line of sight" in r.stdout
    for name in ["fig06_apparent_masses", "fig09_wind_east", "fig10_wind_north", "fig11_density",
                 "fig13_planned_path", "fig14_entry_trajectories", "fig15_entry_touchdown",
                 "fig16_six_dof", "fig17_planned_vs_flown"]:
        data = (out / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name


@pytest.mark.parametrize(
    "script, extra",
    [
        ("dispersion_plot.py", []),
        ("deploy_altitude_sweep.py", ["--altitudes-m", "1500,2500"]),
        ("guided_vs_unguided.py", []),
    ],
)
def test_example_writes_a_png(tmp_path, script, extra):
    scen = tmp_path / "short.yaml"
    scen.write_text(SHORT_YAML)
    out = tmp_path / "out.png"
    subprocess.run(
        [sys.executable, str(ROOT / "examples" / script), "--runs", "4", "--scenario", str(scen),
         "--out", str(out), *extra],
        check=True, capture_output=True, text=True,
    )
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 10_000
