"""Any Gymnasium vector env (``gymnasium.vector.VectorEnv``) as a Stable-Baselines3 ``VecEnv``.

Gymnasium's vector envs (``gym.make_vec``, ``SyncVectorEnv``, ``AsyncVectorEnv`` and natively vectorised
envs registered with a ``vector_entry_point``) speak a different protocol from SB3's ``VecEnv``:
five-tuple steps, one dict of arrays as info, and several autoreset modes. The adapter translates, so
every SB3 algorithm (and SB3's ``VecMonitor``, ``VecNormalize``, callbacks) can learn from them::

    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecMonitor
    from sb3_olpomdp import OLPOMDP, GymnasiumVectorEnvAdapter

    venv = gym.make_vec("CartPole-v1", num_envs=8, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP})
    model = OLPOMDP("MlpPolicy", VecMonitor(GymnasiumVectorEnvAdapter(venv)))

Nothing here knows any particular env.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable, Sequence
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv, VectorEnv, VectorWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

#: The autoreset modes the adapter translates to SB3's semantics.
SUPPORTED_AUTORESET_MODES: tuple[AutoresetMode, ...] = (AutoresetMode.SAME_STEP, AutoresetMode.DISABLED)
#: Info keys a SAME_STEP vector env uses for the ended episodes; they become SB3's per-env infos.
_FINAL_KEYS = frozenset({"final_obs", "_final_obs", "final_info", "_final_info"})


def _autoreset_mode(venv: VectorEnv) -> AutoresetMode:
    mode = venv.metadata.get("autoreset_mode")
    if mode is None:
        raise ValueError(
            f"{venv} does not declare metadata['autoreset_mode']; GymnasiumVectorEnvAdapter needs to know how the "
            f"vector env restarts ended episodes, and supports {[m.value for m in SUPPORTED_AUTORESET_MODES]}"
        )
    try:
        mode = AutoresetMode(mode)
    except ValueError:
        raise ValueError(f"{venv} declares an unknown metadata['autoreset_mode'] {mode!r}") from None
    if mode not in SUPPORTED_AUTORESET_MODES:
        raise ValueError(
            f"GymnasiumVectorEnvAdapter does not support autoreset_mode={mode.value!r} (of {venv}): SB3 expects an "
            "ended env to be reset in the step its episode ends (SAME_STEP), and the adapter also handles "
            "DISABLED (it resets ended envs itself with options['reset_mask']). Make the vector env with "
            "autoreset_mode=AutoresetMode.SAME_STEP, e.g. gym.make_vec(id, n, vectorization_mode='sync', "
            "vector_kwargs={'autoreset_mode': gym.vector.AutoresetMode.SAME_STEP})"
        )
    return mode


def _column(value: Any, n: int) -> list[Any]:
    """One entry per env of an info value: Python scalars for 1-d arrays, rows for others, else repeated."""
    if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == n:
        if value.ndim == 1 and value.dtype.kind in "biuf":
            return value.tolist()
        return list(value)
    return [value] * n


@functools.lru_cache(maxsize=64)
def _row_builder(keys: tuple[str, ...]) -> Callable[..., list[dict[str, Any]]]:
    """``f(column_0, ..., column_k) -> [{keys[0]: column_0[i], ...} for each i]``, as one dict display.

    A dict display with literal keys builds a dict about twice as fast as ``dict(zip(keys, row))``; this
    compiles one for a key set (as ``collections.namedtuple`` does), keys written as ``repr`` literals.
    """
    columns = ", ".join(f"c{i}" for i in range(len(keys)))
    values = "".join(f"v{i}, " for i in range(len(keys)))
    display = ", ".join(f"{key!r}: v{i}" for i, key in enumerate(keys))
    return eval(f"lambda {columns}: [{{{display}}} for {values}in zip({columns})]", {})  # noqa: S307


@functools.lru_cache(maxsize=256)
def _layout(info_keys: tuple[Any, ...], skip: frozenset[str]) -> tuple[tuple[Any, Any], ...]:
    """``(key, mask key or None)`` for the data keys of an info with these keys (masks and ``skip`` left out)."""
    present = set(info_keys)
    return tuple(
        (key, f"_{key}" if f"_{key}" in present else None)
        for key in info_keys
        if key not in skip and not (type(key) is str and key[:1] == "_" and key[1:] in present)
    )


def split_info(
    info: dict[str, Any], n: int, skip: frozenset[str] = frozenset(), extra: dict[str, list[Any]] | None = None
) -> list[dict[str, Any]]:
    """Gymnasium's vector info (a dict of arrays, ``info["_k"]`` masking ``info["k"]``) as ``n`` per-env dicts.

    An env gets key ``k`` only where the mask ``_k`` (if any) is True; nested dicts are split the same
    way; 1-d numeric arrays give Python scalars. Keys in ``skip`` (and their masks) are left out;
    ``extra`` adds keys with one value per env. When every mask is all True (the common case) the dicts
    are built column-wise in one pass.
    """
    keys: list[Any] = []
    columns: list[list[Any]] = []
    masks: dict[int, Any] = {}
    for key, mask_key in _layout(tuple(info), skip):
        value = info[key]
        keys.append(key)
        if type(value) is np.ndarray and value.ndim == 1 and value.shape[0] == n and value.dtype.kind in "biuf":
            columns.append(value.tolist())
        elif isinstance(value, dict):
            columns.append(split_info(value, n))
        else:
            columns.append(_column(value, n))
        if mask_key is not None:
            mask = info[mask_key]
            masks[id(mask)] = mask
    if extra:
        keys.extend(extra)
        columns.extend(extra.values())
    if not keys:
        return [{} for _ in range(n)]
    if all(np.asarray(mask).all() for mask in masks.values()):
        if all(type(key) is str for key in keys):
            return _row_builder(tuple(keys))(*columns)
        return [dict(zip(keys, row)) for row in zip(*columns)]
    rows: list[dict[str, Any]] = [{} for _ in range(n)]
    layout = dict(_layout(tuple(info), skip))
    for key, column in zip(keys, columns):
        mask_key = layout.get(key)
        present = [True] * n if mask_key is None else np.asarray(info[mask_key], dtype=bool).tolist()
        for row, value, here in zip(rows, column, present):
            if here:
                row[key] = value
    return rows


def _merge(step_obs: Any, reset_obs: Any, mask: np.ndarray) -> Any:
    """``step_obs`` with the rows of ``mask`` taken from ``reset_obs`` (arrays, dicts and tuples of them)."""
    if isinstance(step_obs, dict):
        return {key: _merge(step_obs[key], reset_obs[key], mask) for key in step_obs}
    if isinstance(step_obs, tuple):
        return tuple(_merge(a, b, mask) for a, b in zip(step_obs, reset_obs))
    merged = np.array(step_obs, copy=True)
    merged[mask] = np.asarray(reset_obs)[mask]
    return merged


def _row(obs: Any, i: int) -> Any:
    """Env ``i``'s observation out of a batch (a copy)."""
    if isinstance(obs, dict):
        return {key: _row(value, i) for key, value in obs.items()}
    if isinstance(obs, tuple):
        return tuple(_row(value, i) for value in obs)
    return np.array(obs[i], copy=True)


class GymnasiumVectorEnvAdapter(VecEnv):
    """
    A Gymnasium vector env as an SB3 ``VecEnv``, with SB3's semantics.

    - ``step`` returns ``(obs, rewards, dones, infos)``: ``dones = terminated | truncated``, rewards as float32,
      ``infos`` one dict per env, built from the vector env's dict of arrays (see :func:`split_info`: masks
      honoured, 1-d arrays give Python scalars), each with ``"TimeLimit.truncated"`` (truncated and not
      terminated). An env whose episode ended is already reset: ``obs[i]`` is the first observation of its
      next episode, ``infos[i]`` is the *last* step's info with ``infos[i]["terminal_observation"]``, and
      the new episode's reset info is in ``reset_infos[i]`` -- exactly what SB3's ``DummyVecEnv`` does.
    - Autoreset: ``metadata["autoreset_mode"]`` must be ``SAME_STEP`` (the vector env resets in the ending step
      and reports ``info["final_obs"]`` / ``info["final_info"]``) or ``DISABLED`` (the adapter resets the ended
      envs with ``reset(options={"reset_mask": dones})``). ``NEXT_STEP`` -- gymnasium's default -- would
      return a fake transition after every episode end, so it is refused with a ``ValueError``.
    - Seeding: ``seed(s)`` (SB3's, called by the algorithms' ``seed=``) seeds env ``i`` with ``s + i`` at the
      next ``reset()``, passed to the vector env as ``reset(seed=s)`` (gymnasium's convention is the same);
      ``set_options(dict)`` passes the options to the next ``reset()`` (one dict for all envs).
    - ``get_attr`` / ``set_attr`` / ``env_method``: on a vector env of sub-envs (``SyncVectorEnv``,
      ``AsyncVectorEnv``) they reach the sub-envs; a natively vectorised env has no sub-envs, so
      ``get_attr`` gives its attribute once per index, and ``set_attr`` / ``env_method`` act on the whole
      vector env (all indices only).
    - Observations are passed through as the vector env returns them (no copy): use vector envs that return
      fresh arrays (``SyncVectorEnv`` does by default, with ``copy=True``).

    Episode statistics: wrap it in SB3's ``VecMonitor``.

    :param venv: the Gymnasium vector env (``gym.make_vec(...)``, possibly with vector wrappers)
    """

    def __init__(self, venv: VectorEnv):
        if not isinstance(venv, VectorEnv):
            raise ValueError(
                f"GymnasiumVectorEnvAdapter wraps a gymnasium.vector.VectorEnv (e.g. from gym.make_vec), "
                f"got {type(venv).__name__}; for single gymnasium envs use SB3's DummyVecEnv / make_vec_env"
            )
        self.autoreset_mode = _autoreset_mode(venv)
        self.venv = venv
        self._sub_envs = isinstance(venv.unwrapped, (SyncVectorEnv, AsyncVectorEnv))
        self._actions: np.ndarray | None = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self.metadata = {**venv.metadata, **self.metadata}

    @property
    def spec(self) -> Any:
        """The vector env's ``EnvSpec`` (``VecMonitor`` records its id), or None."""
        return getattr(self.venv, "spec", None)

    # -- the SB3 VecEnv protocol -----------------------------------------------------------------
    def reset(self) -> VecEnvObs:
        seed = self._seed_argument()
        options = self._options_argument()
        # a list of seeds: Sync/AsyncVectorEnv take one, the VectorEnv base's signature types the seed as an int
        obs, info = self.venv.reset(seed=seed, options=options)  # type: ignore[arg-type]
        self.reset_infos = split_info(info, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminations, truncations, info = self.venv.step(self._actions)
        n = self.num_envs
        dones = np.logical_or(terminations, truncations)
        timeouts = np.logical_and(truncations, np.logical_not(terminations)).tolist()
        infos = split_info(info, n, _FINAL_KEYS, {"TimeLimit.truncated": timeouts})
        if dones.any():
            ended = np.flatnonzero(dones).tolist()
            if self.autoreset_mode is AutoresetMode.SAME_STEP:
                self._same_step_ends(info, infos, ended, timeouts)  # obs[i] already starts the next episode
            else:
                obs = self._reset_ended(obs, infos, dones, ended)
        return obs, np.asarray(rewards, dtype=np.float32), dones, infos

    def _same_step_ends(
        self, info: dict[str, Any], infos: list[dict[str, Any]], ended: list[int], timeouts: list[bool]
    ) -> None:
        """SAME_STEP: the vector env has reset the ended envs; their last step is in final_obs / final_info."""
        if "final_obs" not in info:
            raise ValueError(
                f"{self.venv} ended episodes {ended} in SAME_STEP autoreset mode without reporting "
                "info['final_obs'] (the last observation of each ended episode)"
            )
        final_obs = info["final_obs"]
        final_infos = split_info(info.get("final_info", {}), self.num_envs)
        for i in ended:
            reset_info = infos[i]
            del reset_info["TimeLimit.truncated"]
            self.reset_infos[i] = reset_info
            infos[i] = final_infos[i]
            infos[i]["TimeLimit.truncated"] = timeouts[i]
            infos[i]["terminal_observation"] = final_obs[i]

    def _reset_ended(self, obs: Any, infos: list[dict[str, Any]], dones: np.ndarray, ended: list[int]) -> Any:
        """DISABLED: reset the ended envs here, as DummyVecEnv does."""
        for i in ended:
            infos[i]["terminal_observation"] = _row(obs, i)
        reset_obs, reset_info = self.venv.reset(options={"reset_mask": dones.copy()})
        reset_infos = split_info(reset_info, self.num_envs)
        for i in ended:
            self.reset_infos[i] = reset_infos[i]
        return _merge(obs, reset_obs, dones)

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            warnings.warn(
                f"The render mode is {self.render_mode}, but this method assumes it is `rgb_array` to obtain images."
            )
            return [None for _ in range(self.num_envs)]
        frames = self.venv.render()
        if frames is None:
            return [None for _ in range(self.num_envs)]
        return list(cast("tuple[np.ndarray, ...]", frames))  # rgb_array frames (gymnasium types any mode's frame)

    # -- attributes and methods --------------------------------------------------------------------
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The attribute of each indexed sub-env; for a native vector env, its own attribute per index."""
        indices = list(self._get_indices(indices))
        if self._sub_envs:
            values = self._sub_env_vector().get_attr(attr_name)
            return [values[i] for i in indices]
        value = getattr(self._owner(attr_name), attr_name)
        return [value for _ in indices]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set the attribute of the indexed sub-envs; a native vector env takes one value for all (indices=None)."""
        indices = list(self._get_indices(indices))
        if self._sub_envs:
            values = list(self._sub_env_vector().get_attr(attr_name)) if len(indices) < self.num_envs else []
            values = values or [None] * self.num_envs
            for i in indices:
                values[i] = value
            self._sub_env_vector().set_attr(attr_name, values)
            return
        self._require_all(indices, "set_attr", attr_name)
        try:
            owner = self._owner(attr_name)
        except AttributeError:
            owner = self.venv.unwrapped
        setattr(owner, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        """Call a method of the indexed sub-envs; a native vector env's method is called once (all indices)."""
        indices = list(self._get_indices(indices))
        unwrapped = self.venv.unwrapped
        if isinstance(unwrapped, SyncVectorEnv):
            return [unwrapped.envs[i].get_wrapper_attr(method_name)(*method_args, **method_kwargs) for i in indices]
        self._require_all(indices, "env_method", method_name)
        if isinstance(unwrapped, AsyncVectorEnv):
            return list(unwrapped.call(method_name, *method_args, **method_kwargs))
        result = getattr(self._owner(method_name), method_name)(*method_args, **method_kwargs)
        return [result for _ in indices]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        """For a ``SyncVectorEnv``, whether each sub-env is wrapped; a native vector env wraps no gym.Env."""
        indices = list(self._get_indices(indices))
        unwrapped = self.venv.unwrapped
        if isinstance(unwrapped, SyncVectorEnv):
            from stable_baselines3.common.env_util import is_wrapped

            return [is_wrapped(unwrapped.envs[i], wrapper_class) for i in indices]
        return [False for _ in indices]

    # -- helpers -------------------------------------------------------------------------------------
    def _sub_env_vector(self) -> SyncVectorEnv | AsyncVectorEnv:
        """The unwrapped vector env of sub-envs (when ``_sub_envs``), whose ``get_attr``/``set_attr`` reach them."""
        return cast("SyncVectorEnv | AsyncVectorEnv", self.venv.unwrapped)

    def _owner(self, name: str) -> Any:
        """The outermost of the vector wrappers and the vector env that has attribute ``name``."""
        env: Any = self.venv
        while True:
            if hasattr(env, name):
                return env
            if not isinstance(env, VectorWrapper):
                raise AttributeError(f"{self.venv} has no attribute {name!r}")
            env = env.env

    def _require_all(self, indices: list[int], what: str, name: str) -> None:
        if sorted(indices) != list(range(self.num_envs)):
            raise ValueError(
                f"{what}({name!r}, indices={indices}): {self.venv} is one vectorised env without sub-envs, so "
                "it can only act on all of them (indices=None)"
            )

    def _seed_argument(self) -> int | list[int | None] | None:
        seeds = self._seeds
        if all(s is None for s in seeds):
            return None
        first = seeds[0]
        if first is not None and seeds == [first + i for i in range(self.num_envs)]:
            return int(first)  # env i gets first + i, gymnasium's convention for an int seed
        return list(seeds)

    def _options_argument(self) -> dict[str, Any] | None:
        options = self._options
        if any(o != options[0] for o in options[1:]):
            raise ValueError(
                "a gymnasium vector env takes one options dict for all its envs at reset, but set_options gave "
                f"different options per env: {options}"
            )
        return dict(options[0]) or None
