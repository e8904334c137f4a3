"""Start-state protocols of the target-following task (paper Sec. 3.1 and Sec. 4).

* ``"random"`` -- the paper's training setup (Sec. 3.1): every 50 s the robot (x, y) and the
  target are reset to uniform positions in ``[-20, 20]^2``.
* ``"fixed"``  -- the paper's plotting setup (Sec. 4): target at (0, 0), robot at one of the four
  corners ``(+-20, +-20)``, chosen uniformly.
* ``"chase"``  -- Fig. 9: the robot keeps its pose and velocities from the end of the previous
  episode and only the target jumps to a uniform position.  On the first reset (or a reset with a
  new seed) the robot is placed as in ``"random"``.

In all protocols the heading is uniform in ``[-pi, pi)`` and the velocities start at 0 (except a
chase continuation).  Each function returns ``(state, target)`` with
``state = [x, y, psi, v_x, v_psi]`` (float64) and ``target = [tx, ty]``.
"""

from __future__ import annotations

import math

import numpy as np

from .dynamics import ARENA_HALF_WIDTH

PROTOCOLS: tuple[str, ...] = ("random", "fixed", "chase")

_CORNERS = np.array(
    [
        [ARENA_HALF_WIDTH, ARENA_HALF_WIDTH],
        [-ARENA_HALF_WIDTH, ARENA_HALF_WIDTH],
        [-ARENA_HALF_WIDTH, -ARENA_HALF_WIDTH],
        [ARENA_HALF_WIDTH, -ARENA_HALF_WIDTH],
    ]
)


def check_protocol(protocol: str) -> str:
    """Return ``protocol`` if known, else raise ``ValueError`` naming it and the allowed ones."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"Unknown protocol {protocol!r}; allowed protocols are {list(PROTOCOLS)}")
    return protocol


def uniform_heading(rng: np.random.Generator) -> float:
    """A heading uniform in ``[-pi, pi)``."""
    return float(rng.uniform(-math.pi, math.pi))


def uniform_position(rng: np.random.Generator) -> np.ndarray:
    """A position uniform in ``[-ARENA_HALF_WIDTH, ARENA_HALF_WIDTH]^2``."""
    return rng.uniform(-ARENA_HALF_WIDTH, ARENA_HALF_WIDTH, size=2)


def _at_rest(position: np.ndarray, psi: float) -> np.ndarray:
    return np.array([position[0], position[1], psi, 0.0, 0.0], dtype=np.float64)


def random_start(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Sec. 3.1: robot and target uniform in ``[-20, 20]^2``, heading uniform, at rest."""
    position = uniform_position(rng)
    psi = uniform_heading(rng)
    target = uniform_position(rng)
    return _at_rest(position, psi), target


def fixed_start(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Sec. 4: target at (0, 0), robot at a uniformly chosen corner ``(+-20, +-20)``, at rest."""
    corner = _CORNERS[int(rng.integers(len(_CORNERS)))]
    psi = uniform_heading(rng)
    return _at_rest(corner, psi), np.zeros(2, dtype=np.float64)


def chase_start(rng: np.random.Generator, previous_state: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Fig. 9: keep the robot's pose and velocities; only the target jumps.

    ``previous_state`` is the state at the end of the previous episode, or ``None`` on the first
    reset (then the robot is placed as in :func:`random_start`).
    """
    if previous_state is None:
        return random_start(rng)
    return np.array(previous_state, dtype=np.float64).copy(), uniform_position(rng)


def sample_start(
    protocol: str, rng: np.random.Generator, previous_state: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Dispatch to the start function of ``protocol``."""
    check_protocol(protocol)
    if protocol == "random":
        return random_start(rng)
    if protocol == "fixed":
        return fixed_start(rng)
    return chase_start(rng, previous_state)
