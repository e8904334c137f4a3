"""The URIS target-following task for N vehicles at once, as a native Gymnasium vector env.

The vehicles are advanced by the kernels of :mod:`uris_auv.dynamics`, the same code as the scalar env's:
either one call of :func:`~uris_auv.dynamics.rk4_step_array` for all of them (NumPy arrays), or the float
:func:`~uris_auv.dynamics.rk4_step` vehicle by vehicle, whichever is faster for the number of vehicles.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .dynamics import (
    EPISODE_STEPS,
    SAMPLE_TIME,
    URISCoefficients,
    observe,
    observe_array,
    reward,
    rk4_step,
    rk4_step_array,
)
from .protocols import check_protocol, sample_start
from .sensing import Sensing
from .target_following import (
    INFO_KEYS,
    TRAIL_LENGTH,
    check_action_set,
    check_max_episode_steps,
    make_coefficients,
    make_spaces,
)

#: The keys of ``info`` (each a float64 array with one entry per vehicle), as in the scalar env.
#: The reset options a vector env understands.
RESET_OPTIONS: tuple[str, ...] = ("reset_mask", "robot_pose", "target")
#: ``kernels=`` values: "array" (one NumPy RK4 step for all vehicles), "scalar" (the float kernels vehicle by
#: vehicle) and "auto" (array from ARRAY_KERNELS_FROM vehicles up, scalar below).
KERNELS: tuple[str, ...] = ("auto", "array", "scalar")
#: Where "auto" switches to the array kernels. An array RK4 step is ~140 NumPy calls of ~0.5 us each whatever
#: the number of vehicles, a float one ~2.5 us per vehicle: measured (numpy 2.4), the array step wins from ~20.
ARRAY_KERNELS_FROM: int = 20


def _observation(d: np.ndarray, e: np.ndarray, d_dot: np.ndarray, e_dot: np.ndarray) -> np.ndarray:
    """``(num_envs, 4)`` float32 observations (a fresh C-contiguous array; faster than ``np.stack``)."""
    return np.array((d, e, d_dot, e_dot), dtype=np.float32).T.copy()


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


class URISTargetFollowingVectorEnv(VectorEnv):
    """
    ## Description

    `num_envs` independent copies of the URIS target-following task
    (`uris_auv.URISTargetFollowingEnv`; El-Fakdi et al., Sec. 3-4), simulated together: every step
    advances all vehicles with one vectorised RK4 step of the surge/yaw model of eq. (10)-(11) and the
    planar kinematics. The equations are not copied: the env runs the very code of the scalar env's
    `uris_auv.dynamics.rk4_step` and `observe`, in one of two ways (`kernels=`):

    - `"array"`: `rk4_step_array` / `observe_array`, that code on NumPy arrays, one call for all vehicles.
      Its cost hardly depends on N (about 140 NumPy calls of ~0.5 us), so it wins for many vehicles.
    - `"scalar"`: the float kernels vehicle by vehicle (~2.5 us each), faster for a few vehicles.
    - `"auto"` (default): `"array"` from 20 vehicles up (`ARRAY_KERNELS_FROM`), else `"scalar"`.

    Either way there are no per-env Gymnasium envs, wrappers or info dicts. With the same seeds and
    actions it gives what N scalar envs in a `gymnasium.vector.SyncVectorEnv` give (exactly with
    `"scalar"`, to the rounding of `np.cos` vs `math.cos` with `"array"`).

    ```python
    >>> import gymnasium as gym
    >>> import uris_auv
    >>> envs = gym.make_vec("URIS/TargetFollowingFixed-v0", num_envs=8, vectorization_mode="vector_entry_point")
    >>> envs
    URISTargetFollowingVectorEnv(URIS/TargetFollowingFixed-v0, num_envs=8)
    >>> obs, info = envs.reset(seed=0)
    >>> obs.shape, obs.dtype, sorted(info)[:4]
    ((8, 4), dtype('float32'), ['_distance', '_psi', '_target_x', '_target_y'])
    >>> obs, rewards, terminations, truncations, info = envs.step(envs.action_space.sample())

    ```

    ## Action Space

    `MultiDiscrete([4] * num_envs)` (one `Discrete(4)` per vehicle, Sec. 3.1): 0 = +surge force,
    1 = -surge force, 2 = +yaw torque, 3 = -yaw torque (unit normalised thrust held one 0.1-s sample).
    With `continuous=True`, `Box(-1, 1, (num_envs, 2), float32)` thrusts `(tau_x, tau_psi)`, clipped to
    [-1, 1].

    ## Observation Space

    `Box((num_envs, 4), float32)`: per vehicle the paper's four inputs (Sec. 3.3), the distance `d` to
    the target, the heading error `e = wrap(atan2(dy, dx) - psi)` in [-pi, pi) and their analytic time
    derivatives `d_dot = -v_x cos e`, `e_dot = v_x sin e / d - v_psi`.

    Degraded sensing (`observe_rates`, `distance_noise`, `angle_noise`, `dropout`; `uris_auv.sensing`) is
    the scalar env's, per vehicle, drawn from the vehicle's own generator in the same order: vehicle `i`
    sees what `URISTargetFollowingEnv` with the same kwargs and seed `s + i` sees. Without the rates the
    observation space is `Box((num_envs, 2), float32)`. In a `reset_mask` reset the other vehicles keep
    their last observation.

    ## Rewards

    Per vehicle `r(i_{t+1}) = 0` if the distance after the step is < 1 (the target circle), else -1
    (Sec. 3.1). Rewards are a float64 array of shape `(num_envs,)`.

    ## Starting State

    As the scalar env, per vehicle, drawn from that vehicle's own generator by
    `uris_auv.protocols.sample_start`: `"random"` (robot and target uniform in [-20, 20]^2), `"fixed"`
    (target at the origin, robot at a corner (+-20, +-20)) or `"chase"` (the robot keeps its pose, the
    target jumps). Headings uniform in [-pi, pi), velocities 0.

    ## Episode End

    The task never terminates (`terminations` is always False). A vehicle's episode is truncated after
    `max_episode_steps` = 500 steps (50 s), the paper's reset period.

    ## Autoreset

    `metadata["autoreset_mode"]` says how finished vehicles restart (https://farama.org/Vector-Autoreset-Mode).
    The default is `AutoresetMode.SAME_STEP`, the mode SB3 uses: in the step where a vehicle's episode
    ends it is reset at once, so `obs[i]` and the plain `info` keys of that vehicle are already those of
    the new episode, and the last observation and info of the ended episode are in
    `info["final_obs"][i]` (an object array, `None` for the vehicles that did not end) and
    `info["final_info"]` (the same dict of arrays as `info`, zero for the vehicles that did not end),
    with the masks `info["_final_obs"]`, `info["_final_info"]` (which vehicles ended). This is exactly
    what `SyncVectorEnv(..., autoreset_mode=AutoresetMode.SAME_STEP)` returns. `autoreset_mode=` also
    takes `NEXT_STEP` (gymnasium's default: the step after the end resets the vehicle and returns its
    first observation with reward 0) and `DISABLED` (no automatic reset; call
    `reset(options={"reset_mask": mask})`).

    ## Information

    `info` is a dict of float64 arrays of shape `(num_envs,)`: `x`, `y`, `psi`, `v_x`, `v_psi`,
    `target_x`, `target_y` and `distance` (the scalar env's keys), each with its gymnasium mask
    (`info["_x"]`, ..., all True). The arrays are fresh every step and read-only (so they cannot
    corrupt the simulator). `gymnasium.wrappers.vector.DictInfoToList` turns them into one dict per
    vehicle.

    ## Seeding

    Every vehicle draws its starts from its own generator: `reset(seed=s)` seeds vehicle `i` with
    `s + i` (as `SyncVectorEnv` seeds its sub-envs), `reset(seed=[s_0, ..., s_{N-1}])` gives each its
    own seed (`None` keeps that generator), and unseeded resets continue the streams. The same seed gives
    the same episodes, and vehicle `i` gives what `URISTargetFollowingEnv` reset with seed `s + i` gives.

    ## Arguments

    ```python
    >>> envs = gym.make_vec("URIS/TargetFollowing-v0", num_envs=16, vectorization_mode="vector_entry_point")
    >>> envs = gym.make_vec("URIS/TargetFollowing-v0", 4, vectorization_mode="vector_entry_point", gamma_x=2.5)
    >>> envs = uris_auv.URISTargetFollowingVectorEnv(num_envs=4, protocol="chase", max_episode_steps=100)

    ```

    | Parameter                 | Type                     | Default     | Description                               |
    |---------------------------|--------------------------|-------------|-------------------------------------------|
    | `num_envs`                | int                      | `1`         | number of vehicles                        |
    | `protocol`                | str                      | `"random"`  | `"random"`, `"fixed"` or `"chase"`        |
    | `continuous`              | bool                     | `False`     | `Box([-1, 1]^2)` thrust per vehicle       |
    | `actions`                 | str                      | `"single"`  | `"single"` or `"combined"` (scalar env)   |
    | `coefficients`            | URISCoefficients or dict | `None`      | model coefficients (shared by all)        |
    | `max_episode_steps`       | int                      | `500`       | truncation horizon                        |
    | `render_mode`             | str or None              | `None`      | `"rgb_array"`: `render()` gives N frames  |
    | `autoreset_mode`          | AutoresetMode or str     | `SAME_STEP` | see Autoreset                             |
    | `kernels`                 | str                      | `"auto"`    | `"array"`, `"scalar"` (see Description)   |
    | `observe_rates`           | bool                     | `True`      | `False`: observation `(d, e)` only        |
    | `distance_noise`          | float >= 0               | `0.0`       | std of the Gaussian noise on d            |
    | `angle_noise`             | float >= 0               | `0.0`       | std (rad) of the Gaussian noise on e      |
    | `dropout`                 | float in [0, 1)          | `0.0`       | per-step probability of no sighting       |
    | `**coefficient_overrides` | float                    |             | e.g. `gamma_x=2.5`                        |

    Reset options (`reset(options=...)`): `reset_mask` (bool array `(num_envs,)`: reset only these
    vehicles; the others keep their state), `robot_pose` (`(x, y, psi)` for all, or `(num_envs, 3)`) and
    `target` (`(tx, ty)` for all, or `(num_envs, 2)`).

    ## Version History

    * v0: Initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        protocol: str = "random",
        continuous: bool = False,
        coefficients: URISCoefficients | Mapping[str, float] | None = None,
        max_episode_steps: int = EPISODE_STEPS,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
        kernels: str = "auto",
        actions: str = "single",
        observe_rates: bool = True,
        distance_noise: float = 0.0,
        angle_noise: float = 0.0,
        dropout: float = 0.0,
        **coefficient_overrides: float,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.protocol = check_protocol(protocol)
        self.continuous = bool(continuous)
        self.actions = actions
        #: the (tau_x, tau_psi) of each discrete action, and the same as two arrays (for the array kernels)
        self.thrusts = check_action_set(actions, self.continuous)
        self._tau_x = np.array([thrust[0] for thrust in self.thrusts], dtype=np.float64)
        self._tau_psi = np.array([thrust[1] for thrust in self.thrusts], dtype=np.float64)
        self.coefficients = make_coefficients(coefficients, **coefficient_overrides)
        self.max_episode_steps = check_max_episode_steps(max_episode_steps)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"Unknown render_mode {render_mode!r}; allowed are {self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"Unknown autoreset_mode {autoreset_mode!r}; allowed are {[m.value for m in AutoresetMode]} "
                "or an AutoresetMode"
            ) from None
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        if kernels not in KERNELS:
            raise ValueError(f"Unknown kernels {kernels!r}; allowed are {list(KERNELS)}")
        if kernels == "auto":
            kernels = "array" if self.num_envs >= ARRAY_KERNELS_FROM else "scalar"
        #: "array" or "scalar": how the vehicles are advanced (the same code either way, see the class doc)
        self.kernels = kernels
        self._array_kernels = kernels == "array"

        #: the sensor of every vehicle (``uris_auv.sensing``): exact by default
        self.sensing = Sensing(observe_rates, distance_noise, angle_noise, dropout)
        self._degraded = self.sensing.degraded
        self.single_observation_space, self.single_action_space = make_spaces(
            self.continuous, self.sensing.observe_rates
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

        n = self.num_envs
        # The sample time and the eight coefficients of eq. (10)-(11) as arrays of N: NumPy combines two
        # arrays faster than an array and a Python float, and the values are the same.
        self._dt = np.full(n, SAMPLE_TIME)
        self._coef = tuple(np.full(n, c) for c in self.coefficients.as_tuple())
        self._coef_floats = self.coefficients.as_tuple()
        # The state of every vehicle, one float64 array per variable (x, y, psi, v_x, v_psi), and the
        # targets. Replaced, never written in place, once handed out in an info.
        zeros = np.zeros(n)
        self._state: tuple[np.ndarray, ...] = (zeros,) * 5
        self._target: tuple[np.ndarray, np.ndarray] = (zeros, zeros)
        self._steps = np.zeros(n, dtype=np.int64)
        self._has_state = np.zeros(n, dtype=bool)
        self._needs_reset = np.zeros(n, dtype=bool)  # NEXT_STEP: ended in the previous step
        self._reset_once = False
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._seeds: list[int | None] = [None] * n
        self._all = _read_only(np.ones(n, dtype=bool))
        self._last_obs = np.zeros((n, self.sensing.obs_dim), dtype=np.float32)  # held in a drop-out step
        self._renderer = None
        self._trails: list[deque[tuple[float, float]]] = [deque(maxlen=TRAIL_LENGTH) for _ in range(n)]

    # -- randomness -----------------------------------------------------------------------------
    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """The vehicles' generators (one each, like the sub-envs of a ``SyncVectorEnv``)."""
        for i, rng in enumerate(self._rngs):
            if rng is None:
                self._rngs[i], self._seeds[i] = seeding.np_random()
        return tuple(self._rngs)  # type: ignore[arg-type]

    @property
    def np_random_seed(self) -> tuple[int | None, ...]:
        """The seed of each vehicle's generator (drawn at random for a generator made without one)."""
        self.np_random  # noqa: B018 -- creates the missing generators
        return tuple(self._seeds)

    # -- state access ----------------------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        """``(num_envs, 5)`` array of ``(x, y, psi, v_x, v_psi)`` (a copy)."""
        return np.stack(self._state, axis=1)

    @property
    def target(self) -> np.ndarray:
        """``(num_envs, 2)`` array of the targets ``(tx, ty)`` (a copy)."""
        return np.stack(self._target, axis=1)

    @property
    def steps(self) -> np.ndarray:
        """Steps taken in each vehicle's current episode (a copy)."""
        return self._steps.copy()

    # -- helpers ---------------------------------------------------------------------------------
    def _seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            return [int(seed) + i for i in range(n)]
        if isinstance(seed, (list, tuple, np.ndarray)) and len(seed) == n:
            out: list[int | None] = []
            for s in seed:
                if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer))):
                    break
                out.append(None if s is None else int(s))
            else:
                return out
        raise ValueError(
            f"seed must be None, an int (vehicle i gets seed + i) or a list of {n} ints or Nones, got {seed!r}"
        )

    def _per_env(self, options: Mapping[str, Any], key: str, width: int) -> np.ndarray | None:
        """``options[key]`` as a ``(num_envs, width)`` float64 array (one row broadcast to all), or None."""
        value = options.get(key)
        if value is None:
            return None
        array = np.asarray(value, dtype=np.float64)
        if array.shape == (width,):
            array = np.broadcast_to(array, (self.num_envs, width))
        if array.shape != (self.num_envs, width) or not np.all(np.isfinite(array)):
            names = "(x, y, psi)" if key == "robot_pose" else "(tx, ty)"
            raise ValueError(
                f"options[{key!r}] must be {names} for all vehicles or one row per vehicle, i.e. finite of "
                f"shape ({width},) or ({self.num_envs}, {width}), got {value!r}"
            )
        return array

    def _reset_mask(self, options: Mapping[str, Any]) -> np.ndarray:
        mask = options.get("reset_mask")
        if mask is None:
            return np.ones(self.num_envs, dtype=bool)
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
            raise ValueError(
                f"options['reset_mask'] must be a bool NumPy array of shape ({self.num_envs},), got {mask!r}"
            )
        if not mask.any():
            raise ValueError("options['reset_mask'] must select at least one vehicle, got all False")
        return mask

    def _restart(
        self,
        mask: np.ndarray,
        seeds: Sequence[int | None] | None = None,
        poses: np.ndarray | None = None,
        targets: np.ndarray | None = None,
    ) -> None:
        """Start a new episode for the vehicles in ``mask``, each from its own generator (as the scalar env)."""
        columns = [column.copy() for column in (*self._state, *self._target)]  # never write handed-out arrays
        for i in np.flatnonzero(mask).tolist():
            seed = None if seeds is None else seeds[i]
            if seed is not None:
                self._rngs[i], self._seeds[i] = seeding.np_random(seed)
            elif self._rngs[i] is None:
                self._rngs[i], self._seeds[i] = seeding.np_random()
            previous = None
            if self._has_state[i] and seed is None:  # chase keeps the pose; a new seed places afresh
                previous = np.array([column[i] for column in columns[:5]])
            state, target = sample_start(self.protocol, self._rngs[i], previous)
            if poses is not None:
                state = np.array([poses[i, 0], poses[i, 1], poses[i, 2], 0.0, 0.0])
            if targets is not None:
                target = targets[i]
            for column, value in zip(columns, (*state.tolist(), *np.asarray(target).tolist())):
                column[i] = value
            if self.render_mode is not None:
                self._trails[i].clear()
                self._trails[i].append((columns[0][i], columns[1][i]))
        self._state = tuple(columns[:5])
        self._target = (columns[5], columns[6])
        self._steps[mask] = 0
        self._has_state[mask] = True
        self._needs_reset[mask] = False

    def _move(self, actions: np.ndarray) -> list[tuple[float, ...]] | None:
        """One RK4 step of eq. (10)-(11) and the planar kinematics for every vehicle, thrust held over the sample.

        With the scalar kernels, returns the new states as float tuples (for :meth:`_inputs`).
        """
        if self._array_kernels:
            if self.continuous:
                tau_x, tau_psi = np.ascontiguousarray(actions[:, 0]), np.ascontiguousarray(actions[:, 1])
            else:
                tau_x, tau_psi = self._tau_x[actions], self._tau_psi[actions]
            self._state = rk4_step_array(*self._state, tau_x, tau_psi, self._dt, *self._coef)
            return None
        thrusts = actions.tolist() if self.continuous else [self.thrusts[a] for a in actions.tolist()]
        coef = self._coef_floats
        moved = [
            rk4_step(*state, tau_x, tau_psi, SAMPLE_TIME, *coef)
            for state, (tau_x, tau_psi) in zip(zip(*(column.tolist() for column in self._state)), thrusts)
        ]
        self._state = tuple(np.array(moved).T.copy())
        return moved

    def _inputs(
        self,
        states: list[tuple[float, ...]] | None = None,
        sensed: np.ndarray | None = None,
        resets: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The four network inputs of Sec. 3.3 for every vehicle (float32, ``(num_envs, 4)``), and ``d``.

        With degraded sensing, the sensor's observations instead (``(num_envs, obs_dim)``): the vehicles in
        ``sensed`` (all if None) are sensed anew, those of them in ``resets`` as at a reset (a sighting); the
        others keep their last observation.
        """
        if self._array_kernels:
            d, e, d_dot, e_dot = observe_array(*self._state, *self._target)
            if not self._degraded:
                return _observation(d, e, d_dot, e_dot), d
            inputs = np.array((d, e, d_dot, e_dot)).T
        else:
            if states is None:
                states = list(zip(*(column.tolist() for column in self._state)))
            targets = zip(self._target[0].tolist(), self._target[1].tolist())
            inputs = np.array([observe(*state, tx, ty) for state, (tx, ty) in zip(states, targets)])
            d = inputs[:, 0].copy()
            if not self._degraded:
                return inputs.astype(np.float32), d
        return self._sense(inputs, sensed, resets), d

    def _sense(self, inputs: np.ndarray, sensed: np.ndarray | None, resets: np.ndarray | None) -> np.ndarray:
        """The degraded observations (see :meth:`_inputs`), vehicle by vehicle from its own generator, in the
        order of the scalar env (``uris_auv.sensing.Sensing.sense``)."""
        obs = self._last_obs.copy()
        rows = inputs.tolist()
        for i in range(self.num_envs) if sensed is None else np.flatnonzero(sensed).tolist():
            last = None if resets is not None and resets[i] else self._last_obs[i]
            obs[i] = self.sensing.sense(tuple(rows[i]), last, self._rngs[i])
        self._last_obs = obs
        return obs.copy()

    def _observe(self, restarted: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Observations (Sec. 3.3) and info of the current state of all vehicles, the ``restarted`` ones (a mask)
        just reset."""
        obs, d = self._inputs(sensed=restarted, resets=restarted)
        return obs, self._info(d)

    def _info(self, distance: np.ndarray) -> dict[str, np.ndarray]:
        values = (*self._state, *self._target, distance)
        for array in values:  # read-only: they are the simulator's state
            array.setflags(write=False)
        info = dict(zip(INFO_KEYS, values, strict=True))
        return info | {f"_{key}": self._all for key in INFO_KEYS}

    @staticmethod
    def _masked(info: dict[str, np.ndarray], mask: np.ndarray) -> dict[str, np.ndarray]:
        """``info`` restricted to the vehicles in ``mask`` (zeros elsewhere), as SyncVectorEnv builds it."""
        out: dict[str, np.ndarray] = {}
        for key in INFO_KEYS:
            out[key] = np.where(mask, info[key], 0.0)
            out[f"_{key}"] = mask.copy()
        return out

    def _checked_actions(self, actions: Any) -> np.ndarray:
        """The actions as an array: ``(num_envs,)`` integers in 0..3, or ``(num_envs, 2)`` thrusts in [-1, 1]."""
        n = self.num_envs
        a = np.asarray(actions)
        if self.continuous:
            if a.shape != (n, 2) or a.dtype.kind not in "fiu" or not np.isfinite(a).all():
                raise ValueError(f"actions must be finite thrusts (tau_x, tau_psi) of shape ({n}, 2), got {actions!r}")
            return np.clip(a.astype(np.float64), -1.0, 1.0)
        if (
            a.shape != (n,)
            or a.dtype.kind not in "iu"
            or np.count_nonzero((a & -4) if a.dtype.kind == "i" else (a > 3))
        ):
            # for integers, a & -4 == 0 <=> 0 <= a < 4
            raise ValueError(
                f"actions must be {n} integers in 0..{len(self.thrusts) - 1} (one per vehicle), got {actions!r}"
            )
        return a

    def _extend_trails(self, skip: np.ndarray | None) -> None:
        """Add the vehicles' positions to their trails (only when rendering), but for those in ``skip``."""
        if self.render_mode is not None:
            moved = self._state[0].tolist(), self._state[1].tolist()
            for i, (trail, x, y) in enumerate(zip(self._trails, *moved)):
                if skip is None or not skip[i]:
                    trail.append((x, y))

    # -- Gymnasium API ---------------------------------------------------------------------------
    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Start new episodes (all vehicles, or those of ``options["reset_mask"]``); see the class doc."""
        seeds = self._seed_list(seed)
        options = dict(options or {})
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"Unknown reset option(s) {unknown}; allowed are {list(RESET_OPTIONS)}")
        mask = self._reset_mask(options)
        if not self._reset_once and not mask.all():
            raise ValueError("the first reset must reset every vehicle (options['reset_mask'] all True)")
        poses = self._per_env(options, "robot_pose", 3)
        targets = self._per_env(options, "target", 2)
        self._restart(mask, seeds, poses, targets)
        self._reset_once = True
        obs, info = self._observe(mask)
        return obs, (info if mask.all() else self._masked(info, mask))

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Advance every vehicle one sample (0.1 s) with its action; see the class doc for the autoreset."""
        if not self._reset_once:
            raise gym.error.ResetNeeded("Call reset() before step().")
        actions = self._checked_actions(actions)
        mode = self.autoreset_mode
        restarting = self._needs_reset.copy() if mode is AutoresetMode.NEXT_STEP else None
        restart = restarting is not None and bool(restarting.any())
        if restart:
            # NEXT_STEP: these vehicles ended in the previous step; this step starts their next episode instead
            self._restart(restarting)
            starts = self._state
        moved = self._move(actions)  # one RK4 step of eq. (10)-(11) and the kinematics, thrust held over the sample
        self._steps += 1
        if restart:
            self._state = tuple(np.where(restarting, s0, s1) for s0, s1 in zip(starts, self._state))
            self._steps[restarting] = 0
            moved = None
        obs, d = self._inputs(moved, resets=restarting if restart else None)  # Sec. 3.3: the inputs after the step
        rewards = reward(d)  # Sec. 3.1: r(i_{t+1}) = 0 inside the unit target circle, else -1
        terminations = np.zeros(self.num_envs, dtype=bool)  # the task never terminates
        truncations = self._steps >= self.max_episode_steps  # the paper's 50-s reset period
        info: dict[str, Any] = self._info(d)
        self._extend_trails(restarting)

        if mode is AutoresetMode.SAME_STEP:
            if truncations.any():
                ended = truncations.copy()
                final_obs = np.full(self.num_envs, None, dtype=object)
                for i in np.flatnonzero(ended).tolist():
                    final_obs[i] = obs[i].copy()
                final_info = self._masked(info, ended)
                self._restart(ended)
                obs, info = self._observe(ended)
                info.update(final_obs=final_obs, _final_obs=ended, final_info=final_info, _final_info=ended.copy())
        elif restarting is not None:
            if restart:
                rewards[restarting] = 0.0
            self._needs_reset = terminations | truncations
        return obs, rewards, terminations, truncations, info

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One ``(H, W, 3)`` uint8 frame per vehicle (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                'You can specify the render_mode at initialization, e.g. gym.make_vec("URIS/TargetFollowing-v0", '
                '4, vectorization_mode="vector_entry_point", render_mode="rgb_array")'
            )
            return None
        if self._renderer is None:
            from .rendering import ArenaRenderer

            self._renderer = ArenaRenderer(self.render_mode, self.metadata["render_fps"])
        states, targets = self.state, self.target
        return tuple(self._renderer.render(states[i], targets[i], self._trails[i]) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
