"""sb3-olpomdp: Baxter & Bartlett's OLPOMDP for Stable-Baselines3.

The names below are imported on first use (PEP 562), so ``import sb3_olpomdp.fused`` -- the numba engine, which
needs no PyTorch -- does not pay for importing torch and SB3.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    "OLPOMDP": "sb3_olpomdp.olpomdp",
    "NonFiniteError": "sb3_olpomdp.olpomdp",
    "OLPOMDPOptions": "sb3_olpomdp.options",
    "CnnPolicy": "sb3_olpomdp.policies",
    "MlpPolicy": "sb3_olpomdp.policies",
    "MultiInputPolicy": "sb3_olpomdp.policies",
    "OLPOMDPPolicy": "sb3_olpomdp.policies",
    "GymnasiumVectorEnvAdapter": "sb3_olpomdp.vec_env",
}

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

if TYPE_CHECKING:
    from sb3_olpomdp.olpomdp import OLPOMDP, NonFiniteError
    from sb3_olpomdp.options import OLPOMDPOptions
    from sb3_olpomdp.policies import CnnPolicy, MlpPolicy, MultiInputPolicy, OLPOMDPPolicy
    from sb3_olpomdp.vec_env import GymnasiumVectorEnvAdapter


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sb3_olpomdp' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
