from titan_sim._ext import Scenario as Scenario
from titan_sim._ext import __version__ as __version__
from titan_sim._ext import env_profile as env_profile

__all__ = ["Scenario", "__version__", "env_profile"]
