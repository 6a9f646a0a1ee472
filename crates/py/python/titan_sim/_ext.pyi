"""Typed interface of the titan-sim extension module."""

from typing import final

import numpy as np
import numpy.typing as npt

__all__ = ["Scenario", "env_profile", "__version__"]
__version__: str

@final
class Scenario:
    """A validated titan-sim scenario."""

    @staticmethod
    def default() -> Scenario:
        """The embedded default scenario (the paper's parafoil deployed at 40 km)."""

    @staticmethod
    def from_yaml(path_or_text: str) -> Scenario:
        """A scenario from a YAML file path or YAML text; ValueError naming the field if invalid."""

    def to_yaml(self) -> str:
        """The fully resolved scenario as YAML."""

    @property
    def name(self) -> str:
        """The scenario's name."""

def env_profile(
    scenario: Scenario, altitudes_m: list[float]
) -> dict[str, npt.NDArray[np.float64]]:
    """The environment at altitudes (m): float64 arrays keyed like ``titan-sim env --json``."""
