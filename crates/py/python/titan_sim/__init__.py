"""titan-sim: guided parafoil descent and precision landing on Titan.

The engine is Rust; this package re-exports its private extension module ``titan_sim._ext``.
Units are SI (angles in radians) and positions are North-East-Down at the target.
"""

from titan_sim._ext import Scenario, __version__, env_profile

__all__ = ["Scenario", "__version__", "env_profile"]
