"""The URIS AUV target-following Gymnasium environment (paper Sec. 3-4)."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .dynamics import (
    EPISODE_STEPS,
    SAMPLE_TIME,
    URISCoefficients,
    action_thrusts,
    observe,
    reward,
    rk4_step,
)
from .protocols import check_protocol, sample_start
from .sensing import Sensing

#: The keys of ``info`` (reset and step), in this order: the state, the target, the distance.
INFO_KEYS: tuple[str, ...] = ("x", "y", "psi", "v_x", "v_psi", "target_x", "target_y", "distance")

#: Number of recent positions kept for the rendered trail.
TRAIL_LENGTH: int = 500


def make_coefficients(
    coefficients: URISCoefficients | Mapping[str, float] | None = None, **overrides: float
) -> URISCoefficients:
    """Build the model coefficients from a dataclass / dict plus per-field overrides.

    Unknown names raise ``TypeError`` naming them and listing the allowed ones.
    """
    allowed = URISCoefficients.field_names()
    if coefficients is None:
        base = URISCoefficients()
    elif isinstance(coefficients, URISCoefficients):
        base = coefficients
    elif isinstance(coefficients, Mapping):
        unknown = sorted(set(coefficients) - set(allowed))
        if unknown:
            raise TypeError(f"Unknown coefficient(s) {unknown}; allowed names are {list(allowed)}")
        base = URISCoefficients(**dict(coefficients))
    else:
        raise TypeError(f"coefficients must be a URISCoefficients, a dict or None, got {type(coefficients).__name__}")
    unknown = sorted(set(overrides) - set(allowed))
    if unknown:
        raise TypeError(
            f"URISTargetFollowingEnv got unexpected keyword argument(s) {unknown}; "
            f"coefficient overrides must be one of {list(allowed)}"
        )
    return base.replace(**overrides) if overrides else base


def make_spaces(continuous: bool, observe_rates: bool = True) -> tuple[spaces.Box, spaces.Discrete | spaces.Box]:
    """``(observation_space, action_space)`` of one vehicle (shared by the scalar and the vector env).

    Observation ``Box(4,)`` float32 ``(d, e, d_dot, e_dot)`` (Sec. 3.3), or ``Box(2,)`` ``(d, e)`` without
    ``observe_rates``; action ``Discrete(4)`` (Sec. 3.1), or ``Box(-1, 1, (2,))`` thrust ``(tau_x, tau_psi)`` if
    ``continuous``.
    """
    if continuous:
        action_space: spaces.Discrete | spaces.Box = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    else:
        action_space = spaces.Discrete(len(action_thrusts("single")))  # both action sets have 4 actions
    # e is wrapped to [-pi, pi); float32(pi) bounds stay inclusive-safe after rounding.
    low = np.array([0.0, -math.pi, -np.inf, -np.inf], dtype=np.float32)
    high = np.array([np.inf, math.pi, np.inf, np.inf], dtype=np.float32)
    n = 4 if observe_rates else 2
    return spaces.Box(low[:n], high[:n], dtype=np.float32), action_space


def check_action_set(actions: Any, continuous: bool) -> tuple[tuple[float, float], ...]:
    """The thrusts of the discrete action set ``actions`` (``dynamics.ACTION_SETS``); ``ValueError`` for an unknown
    set, or for ``"combined"`` with ``continuous=True`` (where the action is the thrust itself)."""
    if continuous and actions != "single":
        raise ValueError(
            f"actions={actions!r} is for the discrete action space; with continuous=True the action is the "
            "thrust (tau_x, tau_psi) itself, so actions must stay 'single'"
        )
    return action_thrusts(actions)


def check_max_episode_steps(max_episode_steps: Any) -> int:
    """``max_episode_steps`` as an int, or ``ValueError`` unless it is a positive whole number."""
    if (
        isinstance(max_episode_steps, bool)
        or not isinstance(max_episode_steps, (int, float, np.integer, np.floating))
        or int(max_episode_steps) != max_episode_steps
        or max_episode_steps < 1
    ):
        raise ValueError(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
    return int(max_episode_steps)


class URISTargetFollowingEnv(gym.Env[np.ndarray, Any]):
    """
    ## Description

    The target-following task of El-Fakdi, Carreras, Palomeras & Ridao, "Autonomous underwater
    vehicle control using reinforcement learning policy search methods" (OLPOMDP applied to a
    simulated model of the AUV URIS), Sec. 3-4.  The vehicle moves in an unbounded plane,
    controlled in surge (forward motion) and yaw (rotation about z), and must reach a target:
    the target counts as reached when the vehicle is inside a circle of radius 1 around it.
    The dynamics are the uncoupled, identified surge/yaw model of eq. (10)-(11),

        dv_x   = alpha_x   v_x   + beta_x   v_x |v_x|     + gamma_x   tau_x   + delta_x
        dv_psi = alpha_psi v_psi + beta_psi v_psi |v_psi| + gamma_psi tau_psi + delta_psi

    plus planar kinematics ``dx = v_x cos psi, dy = v_x sin psi, dpsi = v_psi``.  The thrust is held
    constant over a sample of 0.1 s and the 5-state ODE is advanced by one classical RK4 step per
    sample (`uris_auv.dynamics.rk4_step`).

    ## Action Space

    `Discrete(4)` (Sec. 3.1): a unit normalised thrust held for one sample.

    - 0: positive surge force (tau_x = +1)
    - 1: negative surge force (tau_x = -1)
    - 2: positive yaw torque (tau_psi = +1)
    - 3: negative yaw torque (tau_psi = -1)

    The paper's text also reads as four "thrust combinations" (Sec. 3.3), each applying both forces;
    `actions="combined"` gives that reading: 0 = (+1, +1), 1 = (+1, -1), 2 = (-1, +1), 3 = (-1, -1)
    as (tau_x, tau_psi).  `actions="single"` (above) is the default.

    With `continuous=True` (beyond the paper) the action is a `Box(-1, 1, (2,), float32)`
    ``(tau_x, tau_psi)`` applied together; values are clipped to [-1, 1].

    ## Observation Space

    The paper's four network inputs (Sec. 3.3), a `Box(4,)` float32 computed from the state after
    the step:

    | Num | Observation                                  | Min  | Max |
    |-----|----------------------------------------------|------|-----|
    | 0   | distance d to the target                     | 0    | Inf |
    | 1   | heading error e = wrap(atan2(dy, dx) - psi)  | -pi  | pi  |
    | 2   | d_dot = -v_x cos e                           | -Inf | Inf |
    | 3   | e_dot = v_x sin e / d - v_psi                | -Inf | Inf |

    The derivatives are analytic (exact for the stationary target), not finite differences.

    ### Degraded sensing

    Beyond the paper, for the partial-observability comparison (`uris_auv.sensing`; all off by default, and
    then the observation is the paper's, bit for bit):

    - `observe_rates=False`: the rates are hidden; the observation is `Box(2,)` `(d, e)`.
    - `distance_noise=sigma_d`, `angle_noise=sigma_e`: a sighting reads `max(d + sigma_d z_d, 0)` and
      `wrap(e + sigma_e z_e)` in [-pi, pi), `z_d, z_e` standard normal; the rates (if shown) stay exact.
    - `dropout=q`: in each step, with probability q, the target is not seen and the observation is the
      previous one again, rates included (the last sighting). The first observation of an episode is a
      sighting.

    The draws come from the env's `np_random` (seeded by `reset(seed=...)`), after the start's, in a fixed
    order: per step one uniform for the drop-out (if q > 0), then `z_d` (if sigma_d > 0) and `z_e` (if
    sigma_e > 0), drawn in a drop-out step too; per reset `z_d` and `z_e`. The same seed gives the same
    episode. The reward and `info` use the true state.

    ## Rewards

    r(i_{t+1}) = 0 if the distance after the step is < 1 (inside the target circle), else -1
    (Sec. 3.1).  A 500-step episode therefore scores in [-500, 0]; the paper reports about -100 per
    episode for its best learnt controller (Sec. 4).

    ## Starting State

    Depends on `protocol`:

    - `"random"` (Sec. 3.1, training): robot (x, y) and target uniform in [-20, 20]^2.
    - `"fixed"` (Sec. 4, plots): target at (0, 0), robot at one of (+-20, +-20), uniformly.
    - `"chase"` (Fig. 9): robot keeps its pose and velocities from the previous episode; only the
      target jumps to a uniform position (the first reset, or a reset with a seed, places the robot
      as in `"random"`).

    The heading is uniform in [-pi, pi) and the velocities start at 0 (except a chase continuation).
    `reset(options=...)` accepts `"robot_pose": (x, y, psi)` and/or `"target": (tx, ty)` to start
    from a given state (velocities 0).

    ## Episode End

    The task is continuing: the episode never terminates.  It is truncated after
    `max_episode_steps` = 500 steps (50 simulated seconds), the paper's reset period.  The env
    truncates by itself; it is registered without Gymnasium's `TimeLimit`.

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import uris_auv
    >>> env = gym.make("URIS/TargetFollowing-v0", render_mode="rgb_array")
    >>> env = gym.make("URIS/TargetFollowing-v0", protocol="fixed")   # same as TargetFollowingFixed-v0
    >>> env = gym.make("URIS/TargetFollowing-v0", gamma_x=2.5)        # override one coefficient
    >>> env = gym.make("URIS/TargetFollowing-v0", observe_rates=False, angle_noise=0.1, dropout=0.2)

    ```

    | Parameter              | Type                      | Default    | Description                                   |
    |------------------------|---------------------------|------------|-----------------------------------------------|
    | `protocol`             | str                       | `"random"` | `"random"`, `"fixed"` or `"chase"`            |
    | `continuous`           | bool                      | `False`    | `Box([-1, 1]^2)` thrust instead of 4 actions  |
    | `actions`              | str                       | `"single"` | the 4 actions' thrusts (see Action Space)     |
    | `coefficients`         | URISCoefficients or dict  | `None`     | model coefficients (defaults: see below)      |
    | `max_episode_steps`    | int                       | `500`      | truncation horizon (50 s at 0.1 s)            |
    | `observe_rates`        | bool                      | `True`     | `False`: observation `(d, e)` only            |
    | `distance_noise`       | float >= 0                | `0.0`      | std of the Gaussian noise on d                |
    | `angle_noise`          | float >= 0                | `0.0`      | std (rad) of the Gaussian noise on e          |
    | `dropout`              | float in [0, 1)           | `0.0`      | per-step probability the target is not seen   |
    | `render_mode`          | str or None               | `None`     | `"rgb_array"` or `"human"`                    |
    | `**coefficient_overrides` | float                  |            | e.g. `gamma_x=2.5`; names of URISCoefficients |

    `info` (reset and step) holds `x, y, psi, v_x, v_psi, target_x, target_y, distance` as floats,
    so trajectories (Fig. 9) can be plotted.

    ## Coefficients

    The identified coefficients of the paper's Table 2 are lost from the text and every source we
    could reach, so the defaults are **assumed** values:

    | DOF   | alpha | beta | gamma | delta |
    |-------|-------|------|-------|-------|
    | surge | -0.4  | -0.2 | 3.0   | 0.0   |
    | yaw   | -1.0  | -0.5 | 2.6   | 0.0   |

    They give a top surge speed of 3 units/s and were chosen so that a good controller scores about
    -100 per episode, as the paper reports: the reference `uris_auv.PursuitController` scores about
    -110 (fixed) and -82 (random), 200 episodes, seed 0.  Pass identified values with
    `gym.make("URIS/TargetFollowing-v0", coefficients=URISCoefficients(...))` or individual kwargs.

    ## Version History

    * v0: Initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        protocol: str = "random",
        continuous: bool = False,
        coefficients: URISCoefficients | Mapping[str, float] | None = None,
        max_episode_steps: int = EPISODE_STEPS,
        render_mode: str | None = None,
        actions: str = "single",
        observe_rates: bool = True,
        distance_noise: float = 0.0,
        angle_noise: float = 0.0,
        dropout: float = 0.0,
        **coefficient_overrides: float,
    ) -> None:
        self.protocol = check_protocol(protocol)
        self.continuous = bool(continuous)
        self.actions = actions
        self.thrusts = check_action_set(actions, self.continuous)
        self.coefficients = make_coefficients(coefficients, **coefficient_overrides)
        self._coef = self.coefficients.as_tuple()
        self.max_episode_steps = check_max_episode_steps(max_episode_steps)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"Unknown render_mode {render_mode!r}; allowed are {self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        #: the sensor (``uris_auv.sensing``): exact by default
        self.sensing = Sensing(observe_rates, distance_noise, angle_noise, dropout)
        self._degraded = self.sensing.degraded
        self._last_obs: np.ndarray | None = None  # the last observation, held in a drop-out step

        self.observation_space, self.action_space = make_spaces(self.continuous, self.sensing.observe_rates)

        self.state: np.ndarray = np.zeros(5, dtype=np.float64)
        self.target: np.ndarray = np.zeros(2, dtype=np.float64)
        self.steps: int = 0
        self._has_state = False
        self._renderer = None
        #: recent (x, y) positions, drawn as the trail by the renderer
        self._trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_LENGTH)

    # -- helpers ------------------------------------------------------------------------
    def _thrust(self, action: Any) -> tuple[float, float]:
        if self.continuous:
            a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), -1.0, 1.0)
            if a.shape != (2,) or not np.all(np.isfinite(a)):
                raise ValueError(f"continuous action must be 2 finite floats (tau_x, tau_psi), got {action!r}")
            return float(a[0]), float(a[1])
        try:
            index = int(action)
        except TypeError:
            index = int(np.asarray(action).reshape(()))
        if not 0 <= index < len(self.thrusts):
            raise ValueError(f"action must be in 0..{len(self.thrusts) - 1}, got {action!r}")
        return self.thrusts[index]

    def _observation(self, state: Sequence[float], reset: bool = False) -> tuple[np.ndarray, float]:
        x, y, psi, vx, vpsi = state
        tx, ty = self.target.tolist()
        d, e, d_dot, e_dot = observe(x, y, psi, vx, vpsi, tx, ty)
        if self._degraded:  # the sensor's reading of the exact inputs (a reset's is always a sighting)
            self._last_obs = self.sensing.sense((d, e, d_dot, e_dot), None if reset else self._last_obs, self.np_random)
            return self._last_obs.copy(), d
        obs = np.array((d, e, d_dot, e_dot), dtype=np.float32)
        return obs, d

    def _info(self, state: Sequence[float], distance: float) -> dict[str, float]:
        return dict(zip(INFO_KEYS, (*state, *self.target.tolist(), float(distance)), strict=True))

    # -- Gymnasium API ----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, float]]:
        super().reset(seed=seed)
        previous = self.state if (self._has_state and seed is None) else None
        state, target = sample_start(self.protocol, self.np_random, previous)
        options = options or {}
        unknown = sorted(set(options) - {"robot_pose", "target"})
        if unknown:
            raise ValueError(f"Unknown reset option(s) {unknown}; allowed are ['robot_pose', 'target']")
        if options.get("robot_pose") is not None:
            pose = np.asarray(options["robot_pose"], dtype=np.float64).reshape(-1)
            if pose.shape != (3,):
                raise ValueError(f"options['robot_pose'] must be (x, y, psi), got {options['robot_pose']!r}")
            state = np.array([pose[0], pose[1], pose[2], 0.0, 0.0], dtype=np.float64)
        if options.get("target") is not None:
            tgt = np.asarray(options["target"], dtype=np.float64).reshape(-1)
            if tgt.shape != (2,):
                raise ValueError(f"options['target'] must be (tx, ty), got {options['target']!r}")
            target = tgt.copy()
        self.state = state
        self.target = target
        self.steps = 0
        self._has_state = True

        obs, d = self._observation(self.state.tolist(), reset=True)
        self._trail.clear()
        self._trail.append((float(state[0]), float(state[1])))
        if self.render_mode == "human":
            self.render()
        return obs, self._info(self.state.tolist(), d)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, float]]:
        if not self._has_state:
            raise gym.error.ResetNeeded("Call reset() before step().")
        tau_x, tau_psi = self._thrust(action)
        x, y, psi, vx, vpsi = self.state.tolist()
        new_state = rk4_step(x, y, psi, vx, vpsi, tau_x, tau_psi, SAMPLE_TIME, *self._coef)
        self.state = np.array(new_state, dtype=np.float64)
        self.steps += 1
        obs, d = self._observation(new_state)
        r = reward(d)  # r(i_{t+1}): on the distance after the step (Sec. 3.1)
        truncated = self.steps >= self.max_episode_steps  # the paper's 50-s reset period
        self._trail.append((new_state[0], new_state[1]))
        if self.render_mode == "human":
            self.render()
        return obs, r, False, truncated, self._info(new_state, d)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            env_id = self.spec.id if self.spec is not None else "URIS/TargetFollowing-v0"
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                f'You can specify the render_mode at initialization, e.g. gym.make("{env_id}", '
                'render_mode="rgb_array")'
            )
            return None
        if self._renderer is None:
            from .rendering import ArenaRenderer

            self._renderer = ArenaRenderer(self.render_mode, self.metadata["render_fps"])
        return self._renderer.render(self.state, self.target, self._trail)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
