"""Typed interface of the titan-sim extension module (private: use ``titan_sim``)."""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = ["Scenario", "env_profile", "vehicle_profile", "_run", "_monte_carlo", "_summarize", "_sweep", "__version__"]
__version__: str

@final
class Scenario:
    """A validated titan-sim scenario; values by dotted path: ``sc["a.b"] = v``."""

    @staticmethod
    def default() -> Scenario: ...
    @staticmethod
    def embedded(name: str) -> Scenario: ...
    @staticmethod
    def from_yaml(path_or_text: str) -> Scenario: ...
    def to_yaml(self) -> str: ...
    def with_value(self, path: str, value: Any) -> Scenario: ...
    def screening(self) -> Scenario: ...
    def __getitem__(self, path: str, /) -> Any: ...
    def __setitem__(self, path: str, value: Any, /) -> None: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    @property
    def name(self) -> str: ...

def env_profile(
    scenario: Scenario, altitudes_m: list[float]
) -> dict[str, npt.NDArray[np.float64]]: ...
def vehicle_profile(
    scenario: Scenario, altitudes_m: list[float]
) -> dict[str, npt.NDArray[np.float64]]: ...
def _run(
    scenario: Scenario, seed: int = 0
) -> tuple[
    dict[str, Any], dict[str, Any], list[tuple[float, npt.NDArray[np.float64]]]
]: ...
def _monte_carlo(
    scenario: Scenario,
    runs: int,
    seed: int = 0,
    threads: int | None = None,
    run_range: tuple[int, int] | None = None,
    baseline: bool = False,
    sampling: str = "random",
) -> tuple[dict[str, Any], dict[str, Any]]: ...
def _summarize(
    scenario: Scenario,
    seed: int,
    run: list[int],
    status: list[str],
    landing_north_m: list[float],
    landing_east_m: list[float],
    baseline_north_m: list[float] | None = None,
    baseline_east_m: list[float] | None = None,
) -> dict[str, Any]: ...
def _sweep(
    scenario: Scenario,
    params: list[tuple[str, Any]],
    runs: int,
    seed: int = 0,
    threads: int | None = None,
    points_range: tuple[int, int] | None = None,
    baseline: bool = False,
) -> dict[str, Any]: ...
