"""sb3-olpomdp: Baxter & Bartlett's OLPOMDP for Stable-Baselines3."""

from sb3_olpomdp.olpomdp import OLPOMDP, NonFiniteError
from sb3_olpomdp.options import OLPOMDPOptions
from sb3_olpomdp.policies import CnnPolicy, MlpPolicy, MultiInputPolicy, OLPOMDPPolicy
from sb3_olpomdp.vec_env import GymnasiumVectorEnvAdapter

__version__ = "0.1.0"

__all__ = [
    "OLPOMDP",
    "CnnPolicy",
    "GymnasiumVectorEnvAdapter",
    "MlpPolicy",
    "MultiInputPolicy",
    "NonFiniteError",
    "OLPOMDPOptions",
    "OLPOMDPPolicy",
    "__version__",
]
