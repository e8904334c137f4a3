"""sb3-olpomdp: Baxter & Bartlett's OLPOMDP for Stable-Baselines3."""

from sb3_olpomdp.olpomdp import OLPOMDP, NonFiniteError
from sb3_olpomdp.policies import MlpPolicy, OLPOMDPPolicy

__version__ = "0.1.0"

__all__ = ["OLPOMDP", "MlpPolicy", "NonFiniteError", "OLPOMDPPolicy", "__version__"]
