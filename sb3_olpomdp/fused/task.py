"""The URIS target-following task (Sec. 3.1, 3.3, 4) on the lanes of a block: starts, inputs, motion, reward.

The dynamics are *not* copied: ``uris_auv.dynamics.rk4_step`` and ``observe`` -- the very code objects the
Gymnasium env runs -- are compiled here with ``numba.njit``, the global name ``math`` bound to
:mod:`sb3_olpomdp.fused.lanemath` (``uris_auv.dynamics.rebound``): fdlibm's ``sin``, ``cos`` and ``atan2``
written branch-free, within 1 ulp of libm, which LLVM can vectorise where libm calls cannot be.  So the
engine's states equal the env's up to those last bits of ``sin``, ``cos`` and ``atan2``
(``tests/test_fused_equivalence.py`` pins 1e-12).
``reward`` is compiled as it is.

A block's vehicle states are lane-major, ``state`` (5, B) ``(x, y, psi, v_x, v_psi)`` and ``target`` (2, B),
so that every loop over lanes reads them contiguously.  The env's parameters travel as data, :class:`Task`'s
``coef``: the eight coefficients of eq. (10)-(11), then the thrusts of the env's action set (:data:`THRUSTS`).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from uris_auv import dynamics

from sb3_olpomdp.fused import lanemath
from sb3_olpomdp.fused.rng import next_u64, uniform_f64
from sb3_olpomdp.fused.state import Lanes, Scratch

#: Compiled inline into the loops over a block's lanes (so that they vectorise) and into the step.
_inline_dynamics = numba.njit(cache=True, error_model="numpy", inline="always")
#: eq. (10)-(11) + kinematics, one RK4 step (the env's code, ``math`` -> :mod:`.lanemath`).
rk4_step = _inline_dynamics(dynamics.rebound(dynamics.rk4_step, "lanemath", math=lanemath))
#: The four network inputs of Sec. 3.3 from the state (the env's code, ``math`` -> :mod:`.lanemath`).
observe = _inline_dynamics(dynamics.rebound(dynamics.observe, "lanemath", math=lanemath))
#: r(i_{t+1}) of Sec. 3.1 from the distance after the step.
reward = numba.njit(cache=True)(dynamics.reward)

#: Protocol codes of :class:`Task` (see ``uris_auv.protocols``).
PROTOCOL_CODES: dict[str, int] = {"random": 0, "fixed": 1, "chase": 2}
#: ``coef[:THRUSTS]`` are ``URISCoefficients.as_tuple()``; from index ``THRUSTS`` the ``(tau_x, tau_psi)`` of each
#: discrete action of the env's action set (``uris_auv.dynamics.ACTION_SETS``): action ``a`` applies
#: ``coef[THRUSTS + 2a]`` and ``coef[THRUSTS + 2a + 1]``.
THRUSTS = 8

_DT = dynamics.SAMPLE_TIME
_HALF = dynamics.ARENA_HALF_WIDTH
_PI = np.pi


class Task(NamedTuple):
    """What every run of a kernel call shares, read-only: the network's layout and the env.

    Build it with exactly these Python types (numba compiles one specialisation per field type).

    :param layout: (L, 4) int64 ``(w_offset, b_offset, n_in, n_out)`` per layer (``engine.net_layout``)
    :param width: the widest layer
    :param coef: float64 env parameters (see :data:`THRUSTS`)
    :param obs_scale: (4,) float32 factors of the inputs (``OLPOMDPPolicy``'s ``obs_scale``; ones: unscaled)
    :param protocol: :data:`PROTOCOL_CODES` code
    :param episode_steps: reset period (500 steps = 50 s, Sec. 3.1)
    """

    layout: np.ndarray
    width: int
    coef: np.ndarray
    obs_scale: np.ndarray
    protocol: int
    episode_steps: int


@numba.njit(cache=True, error_model="numpy")
def _uniform_in_arena(rng: np.ndarray, b: int) -> float:
    """A coordinate uniform in [-20, 20] (the arena, Sec. 3.1)."""
    return -_HALF + 2.0 * _HALF * uniform_f64(rng, b)


@numba.njit(cache=True, error_model="numpy")
def draw_start(protocol: int, rng: np.ndarray, b: int, state: np.ndarray, target: np.ndarray, first: bool) -> None:
    """Start of lane ``b``'s episode (``uris_auv.protocols``): random (Sec. 3.1), fixed (Sec. 4), chase (Fig. 9).

    Writes ``state[:, b]`` (x, y, psi, 0, 0) and ``target[:, b]``; a chase continuation keeps ``state[:, b]``.
    """
    if protocol == 2 and not first:  # chase: the robot keeps its pose and velocities
        target[0, b] = _uniform_in_arena(rng, b)
        target[1, b] = _uniform_in_arena(rng, b)
        return
    if protocol == 1:  # fixed: target (0, 0), robot at a corner (+-20, +-20), corner order of protocols.py
        c = int(next_u64(rng, b) >> np.uint64(62))
        state[0, b] = _HALF if (c == 0 or c == 3) else -_HALF
        state[1, b] = _HALF if c < 2 else -_HALF
        target[0, b] = 0.0
        target[1, b] = 0.0
    else:  # random (and the first chase episode): robot and target uniform in [-20, 20]^2
        state[0, b] = _uniform_in_arena(rng, b)
        state[1, b] = _uniform_in_arena(rng, b)
        target[0, b] = _uniform_in_arena(rng, b)
        target[1, b] = _uniform_in_arena(rng, b)
    state[2, b] = -_PI + 2.0 * _PI * uniform_f64(rng, b)  # heading uniform in [-pi, pi)
    state[3, b] = 0.0
    state[4, b] = 0.0


@_inline_dynamics
def observe_lanes(lanes: Lanes, obs_scale: np.ndarray, work: Scratch, n_b: int) -> None:
    """Table 1 line 4: ``y_t = float32(observe(state_t)) * obs_scale`` (Sec. 3.3: d, e, d_dot, e_dot) into
    ``work.acts[0, :4]`` (float32 product, as ``OLPOMDPPolicy.extract_features``)."""
    state, target, acts = lanes.state, lanes.target, work.acts
    for b in range(n_b):
        x, y, psi, vx, vpsi = state[0, b], state[1, b], state[2, b], state[3, b], state[4, b]
        d, e, d_dot, e_dot = observe(x, y, psi, vx, vpsi, target[0, b], target[1, b])
        acts[0, 0, b] = np.float32(d) * obs_scale[0]
        acts[0, 1, b] = np.float32(e) * obs_scale[1]
        acts[0, 2, b] = np.float32(d_dot) * obs_scale[2]
        acts[0, 3, b] = np.float32(e_dot) * obs_scale[3]


@_inline_dynamics
def move_lanes(lanes: Lanes, coef: np.ndarray, work: Scratch, n_b: int) -> None:
    """Table 1 line 6: apply each lane's action ``work.action`` for one sample (one RK4 step of eq. 10-11), write
    ``work.reward[b] = r(i_{t+1})`` (Sec. 3.1) from the distance after it and add it to the episode's return."""
    state, target, action, tau, r = lanes.state, lanes.target, work.action, work.tau, work.reward
    ax, bx, gx, dx, ap, bp, gp, dp = coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7]
    for b in range(n_b):  # the chosen thrusts (tau_x, tau_psi), a gather from the action set (unsigned index:
        a = np.uint64(THRUSTS + 2 * action[b])  # numba wraps a signed one first)
        tau[0, b] = coef[a]
        tau[1, b] = coef[a + np.uint64(1)]
    for b in range(n_b):
        x, y, psi, vx, vpsi = state[0, b], state[1, b], state[2, b], state[3, b], state[4, b]
        x, y, psi, vx, vpsi = rk4_step(x, y, psi, vx, vpsi, tau[0, b], tau[1, b], _DT, ax, bx, gx, dx, ap, bp, gp, dp)
        state[0, b] = x
        state[1, b] = y
        state[2, b] = psi
        state[3, b] = vx
        state[4, b] = vpsi
        ddx = target[0, b] - x
        ddy = target[1, b] - y
        r[b] = reward(np.sqrt(ddx * ddx + ddy * ddy))
        lanes.ep_return[b] += r[b]
