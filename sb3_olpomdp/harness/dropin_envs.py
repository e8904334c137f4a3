"""Two small envs with image and ``Dict`` observations, built on SB3's own test envs, for the drop-in checks.

Registered by :func:`register_dropin_envs` (the harness calls it, so ``compare`` and rl-zoo3's ``train`` /
``enjoy`` know the ids):

* ``DropIn/IdentityImage-v0``: SB3's ``IdentityEnv`` (the observation is the action to take, reward 1 when
  taken, 100-step episodes, SB3's threshold 90) with the state drawn as a ``(36, 36, 1)`` uint8 image, cell
  ``k`` of a grid lit for state ``k`` -- channel-last, so SB3 transposes it for ``CnnPolicy``; 36 pixels is the
  smallest image SB3's ``NatureCNN`` takes.
* ``DropIn/SimpleMultiObs-v0``: SB3's ``SimpleMultiObsEnv`` (a 4x4 grid world with a ``Dict`` observation: a
  random vector per column, a random 64x64 image per row; -0.1 per step, +1 at the goal), with two changes so
  that it is a reproducible task: the vectors and images are drawn from ``mapping_seed`` (SB3 draws them from
  NumPy's global generator, so a training env and its evaluation env would see different observations), and
  episodes start uniformly in the 11 open cells other than the goal (SB3 also starts in the 4 walled cells,
  from which no action moves, which only adds -10.1-return episodes). The best policy scores 0.773 on average.

SB3 is imported only when an env is made: registering them costs nothing.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

IDENTITY_IMAGE_ID = "DropIn/IdentityImage-v0"
SIMPLE_MULTI_OBS_ID = "DropIn/SimpleMultiObs-v0"
#: The cells of ``SimpleMultiObsEnv``'s 4x4 grid an episode may start in: not the goal (15), not the walls
OPEN_STARTS = (0, 1, 2, 3, 4, 7, 8, 11, 12, 13, 14)


class IdentityImage(gym.ObservationWrapper):
    """
    Draws the ``Discrete(n)`` state of an identity env as an image: cell ``k`` of a ``ceil(sqrt(n))`` grid is 255.

    :param env: An env with a ``Discrete`` observation space (SB3's ``IdentityEnv``)
    :param size: Height and width of the image in pixels
    """

    def __init__(self, env: gym.Env, size: int = 36):
        super().__init__(env)
        n = int(env.observation_space.n)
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


class SeededMultiObs(gym.Wrapper):
    """
    SB3's ``SimpleMultiObsEnv`` with its observations drawn from ``mapping_seed`` and starts in :data:`OPEN_STARTS`.

    :param env: A ``SimpleMultiObsEnv`` (4x4, channel-last images)
    :param mapping_seed: Seed of the column vectors and row images
    """

    def __init__(self, env: gym.Env, mapping_seed: int = 0):
        super().__init__(env)
        base = env.unwrapped
        rng = np.random.default_rng(mapping_seed)
        col_vecs = rng.random((base.num_col, base.vector_size))
        row_imgs = rng.integers(0, 255, (4, 64, 64), dtype=np.uint8)
        base.state_mapping = [
            {"vec": col_vecs[i], "img": row_imgs[j].reshape(base.img_size)} for i in range(base.num_col) for j in range(4)
        ]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed, options=options)
        base = self.env.unwrapped
        base.state = int(self.np_random.choice(OPEN_STARTS))
        return base.get_state_mapping(), {}

    def render(self) -> None:
        return None


def make_identity_image(dim: int = 4, size: int = 36, ep_length: int = 100) -> gym.Env:
    """SB3's ``IdentityEnv(dim)`` seen as images (:class:`IdentityImage`)."""
    from stable_baselines3.common.envs import IdentityEnv

    return IdentityImage(IdentityEnv(dim=dim, ep_length=ep_length), size=size)


def make_simple_multi_obs(mapping_seed: int = 0) -> gym.Env:
    """SB3's ``SimpleMultiObsEnv`` as a reproducible task (:class:`SeededMultiObs`)."""
    from stable_baselines3.common.envs import SimpleMultiObsEnv

    return SeededMultiObs(SimpleMultiObsEnv(random_start=True), mapping_seed=mapping_seed)


def register_dropin_envs() -> None:
    """Register :data:`IDENTITY_IMAGE_ID` and :data:`SIMPLE_MULTI_OBS_ID` with Gymnasium (idempotent)."""
    for env_id, entry_point in (
        (IDENTITY_IMAGE_ID, f"{__name__}:make_identity_image"),
        (SIMPLE_MULTI_OBS_ID, f"{__name__}:make_simple_multi_obs"),
    ):
        if env_id not in gym.envs.registry:
            gym.register(env_id, entry_point=entry_point, disable_env_checker=True)
