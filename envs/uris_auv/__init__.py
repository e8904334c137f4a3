"""URIS AUV target-following environments (El-Fakdi et al., Sec. 3-4) for Gymnasium.

Importing this package registers:

| id                                   | setup                                                  |
|--------------------------------------|--------------------------------------------------------|
| ``URIS/TargetFollowing-v0``          | protocol ``"random"`` (paper's training setup)         |
| ``URIS/TargetFollowingFixed-v0``     | protocol ``"fixed"`` (paper's plotting setup, Sec. 4)  |
| ``URIS/TargetFollowingChase-v0``     | protocol ``"chase"`` (Fig. 9)                          |
| ``URIS/TargetFollowingContinuous-v0``| ``continuous=True``, protocol ``"random"``             |

Each id also has a ``vector_entry_point``, :class:`uris_auv.vector.URISTargetFollowingVectorEnv`,
which simulates N vehicles with one vectorised RK4 step::

    envs = gym.make_vec("URIS/TargetFollowingFixed-v0", num_envs=8, vectorization_mode="vector_entry_point")

(``vectorization_mode="sync"`` still gives a ``SyncVectorEnv`` of scalar envs.)

Every id (scalar and vector) also takes the degraded-sensing kwargs of :mod:`uris_auv.sensing` (beyond the
paper, for the partial-observability comparison; off by default): ``observe_rates=False`` (observation
``(d, e)`` only), ``distance_noise`` and ``angle_noise`` (Gaussian standard deviations) and ``dropout`` (the
per-step probability that the target is not seen and the last observation is held)::

    env = gym.make("URIS/TargetFollowing-v0", observe_rates=False, angle_noise=0.1, dropout=0.2)

The package depends only on gymnasium and numpy (pygame lazily, for rendering).
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from .controllers import PursuitController, evaluate
from .dynamics import URISCoefficients
from .sensing import Sensing
from .target_following import URISTargetFollowingEnv
from .vector import URISTargetFollowingVectorEnv

__version__ = "0.1.0"

_ENTRY_POINT = "uris_auv.target_following:URISTargetFollowingEnv"
_VECTOR_ENTRY_POINT = "uris_auv.vector:URISTargetFollowingVectorEnv"

#: env id -> default kwargs
_ENV_KWARGS: dict[str, dict[str, object]] = {
    "URIS/TargetFollowing-v0": {"protocol": "random"},
    "URIS/TargetFollowingFixed-v0": {"protocol": "fixed"},
    "URIS/TargetFollowingChase-v0": {"protocol": "chase"},
    "URIS/TargetFollowingContinuous-v0": {"protocol": "random", "continuous": True},
}
ENV_IDS: tuple[str, ...] = tuple(_ENV_KWARGS)
#: start protocol -> the id of the discrete-action env that uses it
PROTOCOL_ENV_IDS: dict[str, str] = {
    str(kwargs["protocol"]): env_id for env_id, kwargs in _ENV_KWARGS.items() if not kwargs.get("continuous")
}


def _register_envs() -> None:
    """Register the four ids once (re-importing or reloading is a no-op)."""
    for env_id, kwargs in _ENV_KWARGS.items():
        if env_id in registry:
            continue
        # The env truncates itself after 500 steps (50 s), so no TimeLimit wrapper.
        register(
            id=env_id,
            entry_point=_ENTRY_POINT,
            vector_entry_point=_VECTOR_ENTRY_POINT,
            kwargs=dict(kwargs),
            max_episode_steps=None,
        )


_register_envs()

__all__ = [
    "ENV_IDS",
    "PROTOCOL_ENV_IDS",
    "PursuitController",
    "Sensing",
    "URISCoefficients",
    "URISTargetFollowingEnv",
    "URISTargetFollowingVectorEnv",
    "__version__",
    "evaluate",
]
