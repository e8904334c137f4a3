"""Aliased-state tasks for Gymnasium: small partially observable envs whose best memoryless policy is stochastic.

They test the claim behind direct policy search under partial observability, that stochastic policy-only
methods can do better than deterministic value-function methods in a POMDP (Singh, Jaakkola & Jordan, 1994;
El-Fakdi et al., Sec. 1). Importing this package registers:

| id                           | task                                              | limit | optimum p*, J*            |
|------------------------------|---------------------------------------------------|-------|---------------------------|
| ``Aliased/ShortCorridor-v0`` | short corridor, switched actions (S&B, Ex. 13.1)  | 500   | 2 - sqrt 2, -(6+4 sqrt 2) |
| ``Aliased/Gridworld-v0``     | aliased gridworld (policy-gradient lectures)      | 100   | 1/2, -19/5                |

Every deterministic memoryless policy does worse: -500 (never reaches the goal) and -5.4 at best. The optima
are in :mod:`aliased_tasks.optimum` (``short_corridor_optimum()``, ``gridworld_optimum()``), with the exact
expected return of any memoryless policy (``memoryless_return``). The package depends only on gymnasium and
numpy.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from . import gridworld, short_corridor
from .gridworld import AliasedGridworldEnv
from .optimum import gridworld_optimum, memoryless_return, short_corridor_optimum
from .short_corridor import ShortCorridorEnv

__version__ = "0.1.0"

#: env id -> (entry point, time limit)
_ENVS: dict[str, tuple[str, int]] = {
    "Aliased/ShortCorridor-v0": ("aliased_tasks.short_corridor:ShortCorridorEnv", short_corridor.MAX_EPISODE_STEPS),
    "Aliased/Gridworld-v0": ("aliased_tasks.gridworld:AliasedGridworldEnv", gridworld.MAX_EPISODE_STEPS),
}
ENV_IDS: tuple[str, ...] = tuple(_ENVS)


def _register_envs() -> None:
    """Register the ids once (re-importing or reloading is a no-op)."""
    for env_id, (entry_point, max_episode_steps) in _ENVS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=max_episode_steps)


_register_envs()

__all__ = [
    "ENV_IDS",
    "AliasedGridworldEnv",
    "ShortCorridorEnv",
    "__version__",
    "gridworld_optimum",
    "memoryless_return",
    "short_corridor_optimum",
]
