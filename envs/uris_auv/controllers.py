"""A hand-written reference controller for the target-following task, and an evaluation helper.

:class:`PursuitController` works only from the paper's four observations (Sec. 3.3)
``(d, e, d_dot, e_dot)``: it turns toward the target (a PD law on the heading error e, the
e_dot term avoiding overshoot), surges when roughly aligned, brakes with a negative surge force
when the predicted stopping distance reaches the remaining distance, and holds its position
inside the target circle (braking drift, otherwise only yawing, which does not translate).
It gives a yardstick for learnt policies: with the shipped (assumed) coefficients it scores about
-110 per episode on the fixed protocol and about -82 on the random one
(200 episodes of 500 steps, seed 0).  ``actions="combined"`` is the same law for the env's combined action
set (every action applies a surge and a yaw force): the surge sign the single-force law would choose (or
toward the target when it would only turn) with the yaw sign of its heading PD law.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from .dynamics import DISCRETE_THRUSTS, TARGET_RADIUS, action_thrusts

#: Discrete action indices (see ``dynamics.DISCRETE_THRUSTS``).
SURGE_FORWARD, SURGE_BACKWARD, YAW_POSITIVE, YAW_NEGATIVE = range(len(DISCRETE_THRUSTS))


class PursuitController:
    """Turn-then-surge pursuit with braking, from the observation ``(d, e, d_dot, e_dot)`` only.

    It needs the rates: with the env's degraded sensing it runs on noisy or held observations as they come,
    but it refuses an env with hidden rates (``observe_rates=False``, observation ``(d, e)``).

    Args:
        continuous: return ``(tau_x, tau_psi)`` in ``[-1, 1]^2`` (for the continuous env) instead
            of a discrete action index.
        align_angle: |e| (rad) above which the (discrete) controller turns instead of surging.
        yaw_damping: weight of e_dot in the heading PD law ``u = e + yaw_damping * e_dot``.
        brake_decel: deceleration (units/s^2) assumed when predicting the stopping distance
            ``v^2 / (2 * brake_decel)`` from the closing speed ``-d_dot``.
        hold_radius: inside this distance the controller only holds position.
        actions: the env's discrete action set, ``"single"`` (one force per action) or ``"combined"``
            (both forces per action; see ``uris_auv.dynamics.ACTION_SETS``).
    """

    def __init__(
        self,
        continuous: bool = False,
        align_angle: float = 0.15,
        yaw_damping: float = 0.6,
        brake_decel: float = 3.5,
        hold_radius: float = 0.6 * TARGET_RADIUS,
        actions: str = "single",
    ) -> None:
        self.continuous = bool(continuous)
        self.actions = actions
        self._thrusts = action_thrusts(actions)
        self.align_angle = float(align_angle)
        self.yaw_damping = float(yaw_damping)
        self.brake_decel = float(brake_decel)
        self.hold_radius = float(hold_radius)

    # -- one observation ----------------------------------------------------------------
    def _stopping_distance(self, closing_speed: float) -> float:
        if closing_speed <= 0.0:
            return 0.0
        return closing_speed * closing_speed / (2.0 * self.brake_decel)

    def act_discrete(self, d: float, e: float, d_dot: float, e_dot: float) -> int:
        """The discrete action (0..3) for one observation."""
        closing = -d_dot  # > 0 while approaching
        turn = e + self.yaw_damping * e_dot  # PD on the heading error; e_dot damps overshoot
        if d < self.hold_radius:
            # Hold position: kill any drift with the surge thruster, else yaw only (no translation).
            if abs(closing) > 0.3 and abs(math.cos(e)) > 0.3:
                # d_dot = -v_x cos e: push against v_x
                v_x = closing / math.cos(e)
                return SURGE_BACKWARD if v_x > 0.0 else SURGE_FORWARD
            return YAW_POSITIVE if turn > 0.0 else YAW_NEGATIVE
        remaining = d - 0.5 * TARGET_RADIUS
        if self._stopping_distance(closing) >= remaining:
            return SURGE_BACKWARD if math.cos(e) > 0.0 else SURGE_FORWARD
        if abs(turn) > self.align_angle:
            return YAW_POSITIVE if turn > 0.0 else YAW_NEGATIVE
        return SURGE_FORWARD

    def act_combined(self, d: float, e: float, d_dot: float, e_dot: float) -> int:
        """The action (0..3) of the combined action set for one observation: the single-force law's surge sign
        (toward the target while it would only turn) and its heading PD law's yaw sign, applied together."""
        turn = e + self.yaw_damping * e_dot
        single = self.act_discrete(d, e, d_dot, e_dot)
        if single == SURGE_FORWARD or single == SURGE_BACKWARD:
            tau_x = 1.0 if single == SURGE_FORWARD else -1.0
        else:
            tau_x = 1.0 if math.cos(e) > 0.0 else -1.0
        tau_psi = 1.0 if turn > 0.0 else -1.0
        return self._thrusts.index((tau_x, tau_psi))

    def act_continuous(self, d: float, e: float, d_dot: float, e_dot: float) -> tuple[float, float]:
        """The continuous thrust ``(tau_x, tau_psi)`` for one observation."""
        closing = -d_dot
        turn = e + self.yaw_damping * e_dot
        tau_psi = max(-1.0, min(1.0, 4.0 * turn))
        if d < self.hold_radius:
            c = math.cos(e)
            v_x = closing / c if abs(c) > 0.3 else 0.0
            return max(-1.0, min(1.0, -2.0 * v_x)), tau_psi
        remaining = d - 0.5 * TARGET_RADIUS
        if self._stopping_distance(closing) >= remaining:
            tau_x = -1.0 if math.cos(e) > 0.0 else 1.0
        else:
            # surge proportionally to the alignment; no forward thrust while facing away
            tau_x = max(0.0, math.cos(e)) ** 4
        return tau_x, tau_psi

    # -- SB3-like interface -----------------------------------------------------------------
    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """Actions for one observation ``(4,)`` or a batch ``(n, 4)``, like SB3's ``predict``."""
        obs = _check_observation(observation)
        batch = np.atleast_2d(obs)
        if self.continuous:
            actions = np.array([self.act_continuous(*row) for row in batch], dtype=np.float32)
        else:
            act = self.act_combined if self.actions == "combined" else self.act_discrete
            actions = np.array([act(*row) for row in batch], dtype=np.int64)
        return (actions if obs.ndim == 2 else actions[0]), None

    def __call__(self, observation: np.ndarray) -> Any:
        """The action for a single observation (an ``int`` for the discrete controller)."""
        d, e, d_dot, e_dot = (float(v) for v in _check_observation(np.reshape(observation, -1)))
        if self.continuous:
            return np.array(self.act_continuous(d, e, d_dot, e_dot), dtype=np.float32)
        if self.actions == "combined":
            return self.act_combined(d, e, d_dot, e_dot)
        return self.act_discrete(d, e, d_dot, e_dot)


def _check_observation(observation: np.ndarray) -> np.ndarray:
    """The observation as float64, or ``ValueError`` unless it is ``(4,)`` or ``(n, 4)`` (saying so for an env
    whose rates are hidden)."""
    obs = np.asarray(observation, dtype=np.float64)
    if obs.ndim in (1, 2) and obs.shape[-1] == 2:
        raise ValueError(
            f"PursuitController needs the rates d_dot and e_dot, i.e. observations (d, e, d_dot, e_dot) of shape "
            f"(4,) or (n, 4); got shape {obs.shape}: an env with observe_rates=False hides them"
        )
    if obs.shape[-1:] != (4,) or obs.ndim not in (1, 2):
        raise ValueError(f"observation must have shape (4,) or (n, 4), got {obs.shape}")
    return obs


def evaluate(
    env_or_id: gym.Env | str,
    controller: Any,
    n_episodes: int = 200,
    seed: int | None = 0,
    **make_kwargs: Any,
) -> np.ndarray:
    """Undiscounted return of each of ``n_episodes`` episodes of ``controller`` on an env.

    ``env_or_id`` is an env instance or a registered id (made with ``make_kwargs``, closed after).
    ``controller`` is anything with SB3's ``predict(obs, deterministic=True)`` or a callable
    ``obs -> action``.  The env is seeded once with ``seed`` at the first reset.
    """
    own = isinstance(env_or_id, str)
    env = gym.make(env_or_id, **make_kwargs) if own else env_or_id
    act = (lambda o: controller.predict(o, deterministic=True)[0]) if hasattr(controller, "predict") else controller
    returns = np.zeros(int(n_episodes), dtype=np.float64)
    try:
        for i in range(int(n_episodes)):
            obs, _ = env.reset(seed=seed if i == 0 else None)
            total, done = 0.0, False
            while not done:
                obs, r, terminated, truncated, _ = env.step(act(obs))
                total += float(r)
                done = terminated or truncated
            returns[i] = total
    finally:
        if own:
            env.close()
    return returns
