"""Shared fixtures of the Python test suite."""

import os
import shutil
from pathlib import Path

import pytest

import titan_sim

ROOT = Path(__file__).resolve().parents[2]

# A 2.5 km descent: a guided run takes a fraction of a second.
SHORT_YAML = """name: short
mission:
  initial: {north_m: -1500, east_m: -1000, altitude_m: 2500, airspeed_m_s: 9, heading_deg: 30}
dispersions:
  deploy_position: {model: disk, radius_m: 300}
  wind_meridional_m_s: {model: normal, mean: 0, sigma: 0.5}
"""


@pytest.fixture
def short() -> titan_sim.Scenario:
    return titan_sim.Scenario.from_yaml(SHORT_YAML)


def cli_binary() -> str | None:
    """The CLI the tests compare with: $TITAN_SIM_CLI (set by scripts/test.sh), else a build."""
    if os.environ.get("TITAN_SIM_CLI"):
        return os.environ["TITAN_SIM_CLI"]
    for candidate in (ROOT / "target" / "debug" / "titan-sim", ROOT / "target" / "release" / "titan-sim"):
        if candidate.exists():
            return str(candidate)
    return shutil.which("titan-sim")
