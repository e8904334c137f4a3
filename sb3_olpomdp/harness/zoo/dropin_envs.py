"""Two small envs with image and ``Dict`` observations, SB3's own test envs, for the drop-in comparison.

Registered by :func:`register_dropin_envs` (the harness calls it, so ``compare`` and rl-zoo3's ``train`` /
``enjoy`` know the ids):

* ``DropIn/IdentityImage-v0``: SB3's ``IdentityEnv`` (the observation is the action to take, reward 1 when
  taken, 100-step episodes, SB3's threshold 90) with the state drawn as a ``(36, 36, 1)`` uint8 image, cell
  ``k`` of a grid lit for state ``k`` -- channel-last, so SB3 transposes it for ``CnnPolicy``; 36 pixels is the
  smallest image SB3's ``NatureCNN`` takes.
* ``DropIn/BitFlipping-v0``: SB3's goal env ``BitFlippingEnv(n_bits=8)``, a ``Dict`` observation
  (``observation``, ``achieved_goal``, ``desired_goal``, each ``MultiBinary(8)``): from random bits, flip one
  bit per step (``Discrete(8)``) until all are 1; reward -1 per step, 0 on the step that succeeds, at most 8
  steps. Flipping each 0 once is optimal: about -3 per episode (the mean number of 0s is 4).

SB3 is imported only when an env is made: registering them costs nothing.
"""

from __future__ import annotations

from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

IDENTITY_IMAGE_ID = "DropIn/IdentityImage-v0"
BIT_FLIPPING_ID = "DropIn/BitFlipping-v0"


class IdentityImage(gym.ObservationWrapper):
    """
    Draws the ``Discrete(n)`` state of an identity env as an image: cell ``k`` of a ``ceil(sqrt(n))`` grid is 255.

    :param env: An env with a ``Discrete`` observation space (SB3's ``IdentityEnv``)
    :param size: Height and width of the image in pixels
    """

    def __init__(self, env: gym.Env, size: int = 36):
        super().__init__(env)
        n = int(cast(spaces.Discrete, env.observation_space).n)
        side = int(np.ceil(np.sqrt(n)))
        cell = size // side
        self.images = np.zeros((n, size, size, 1), dtype=np.uint8)
        for k in range(n):
            row, col = divmod(k, side)
            self.images[k, row * cell : (row + 1) * cell, col * cell : (col + 1) * cell] = 255
        self.observation_space = spaces.Box(0, 255, (size, size, 1), dtype=np.uint8)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        if seed is not None:  # SB3's IdentityEnv draws its states from its action space
            self.env.action_space.seed(seed)
        return super().reset(seed=seed, options=options)

    def observation(self, observation: int) -> np.ndarray:
        return self.images[int(observation)]


def make_identity_image(dim: int = 4, size: int = 36, ep_length: int = 100) -> gym.Env:
    """SB3's ``IdentityEnv(dim)`` seen as images (:class:`IdentityImage`)."""
    from stable_baselines3.common.envs import IdentityEnv

    return IdentityImage(IdentityEnv(dim=dim, ep_length=ep_length), size=size)


def register_dropin_envs() -> None:
    """Register :data:`IDENTITY_IMAGE_ID` and :data:`BIT_FLIPPING_ID` with Gymnasium (idempotent)."""
    for env_id, entry_point, kwargs in (
        (IDENTITY_IMAGE_ID, f"{__name__}:make_identity_image", {}),
        (BIT_FLIPPING_ID, "stable_baselines3.common.envs:BitFlippingEnv", {"n_bits": 4}),
    ):
        if env_id not in gym.envs.registry:
            gym.register(env_id, entry_point=entry_point, kwargs=kwargs, disable_env_checker=True)
