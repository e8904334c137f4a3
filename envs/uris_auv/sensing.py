"""Degraded sensing of the target-following task (beyond the paper): hidden rates, sensor noise, drop-outs.

The paper's controller sees the exact ``(d, e, d_dot, e_dot)`` (Sec. 3.3). For the partial-observability
comparison the envs can instead give a degraded observation, computed from those exact values by
:meth:`Sensing.sense`:

* ``observe_rates=False``: the observation is ``(d, e)`` only, a ``Box(2,)``; the rates are hidden.
* ``distance_noise=sigma_d``, ``angle_noise=sigma_e``: a sighting reads ``d + sigma_d z_d`` (clipped at 0, a
  range cannot be negative) and ``wrap(e + sigma_e z_e)`` in ``[-pi, pi)``, with ``z_d, z_e`` standard
  normal. The rates, when shown, stay exact.
* ``dropout=q``: in each step, with probability ``q``, the target is not seen and the observation is the last
  one again (the last sighting, rates included). The observation of a reset is always a sighting.

The draws come from the env's own generator (per vehicle in the vector env), after the start state's, in a
fixed order: in a step, one uniform for the drop-out (if ``q > 0``), then one normal for ``z_d`` (if
``sigma_d > 0``) and one for ``z_e`` (if ``sigma_e > 0``) -- drawn in a drop-out step too, so each step draws
the same number; in a reset, ``z_d`` and ``z_e`` only. With every option at its default nothing is drawn and
the observation is the paper's, bit for bit. The reward and ``info`` always use the true state.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .dynamics import wrap_angle


def _check_std(name: str, value: Any) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float, np.integer, np.floating))
        or not (math.isfinite(value) and value >= 0.0)
    ):
        raise ValueError(f"{name} must be a finite standard deviation >= 0 (0 turns the noise off), got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Sensing:
    """What the vehicle's sensor gives (see the module doc); the defaults are the paper's exact observation.

    :param observe_rates: show ``d_dot`` and ``e_dot`` (a ``Box(4,)``), or hide them (``Box(2,)``: d, e)
    :param distance_noise: standard deviation of the Gaussian noise on the distance d of a sighting
    :param angle_noise: standard deviation (rad) of the Gaussian noise on the heading error e of a sighting
    :param dropout: probability, per step, that the target is not seen (the last observation is held)
    :raises ValueError: naming the kwarg, the value and what is allowed
    """

    observe_rates: bool = True
    distance_noise: float = 0.0
    angle_noise: float = 0.0
    dropout: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.observe_rates, (bool, np.bool_)):
            raise ValueError(f"observe_rates must be True or False, got {self.observe_rates!r}")
        object.__setattr__(self, "observe_rates", bool(self.observe_rates))
        object.__setattr__(self, "distance_noise", _check_std("distance_noise", self.distance_noise))
        object.__setattr__(self, "angle_noise", _check_std("angle_noise", self.angle_noise))
        q = self.dropout
        if isinstance(q, bool) or not isinstance(q, (int, float, np.integer, np.floating)) or not 0.0 <= q < 1.0:
            raise ValueError(f"dropout must be a probability in [0, 1) (0 turns drop-outs off), got {q!r}")
        object.__setattr__(self, "dropout", float(q))

    @property
    def degraded(self) -> bool:
        """Whether the observation differs from the paper's (some option is not at its default)."""
        return self != Sensing()

    @property
    def obs_dim(self) -> int:
        """4 with the rates shown, 2 without."""
        return 4 if self.observe_rates else 2

    def sense(
        self, true: tuple[float, float, float, float], last: np.ndarray | None, rng: np.random.Generator
    ) -> np.ndarray:
        """The observation of one vehicle (float32, ``(obs_dim,)``), drawing from ``rng`` in the documented order.

        :param true: the exact ``(d, e, d_dot, e_dot)`` (``uris_auv.dynamics.observe``)
        :param last: the vehicle's previous observation in this episode, or ``None`` at a reset (always a
            sighting)
        :param rng: the env's (the vehicle's) generator
        """
        seen = True
        if last is not None and self.dropout > 0.0:
            seen = rng.random() >= self.dropout
        d, e, d_dot, e_dot = true
        if self.distance_noise > 0.0:
            d = max(d + self.distance_noise * rng.standard_normal(), 0.0)
        if self.angle_noise > 0.0:
            e = wrap_angle(e + self.angle_noise * rng.standard_normal())
        if not seen:
            return last.copy()
        values = (d, e, d_dot, e_dot) if self.observe_rates else (d, e)
        return np.array(values, dtype=np.float32)


#: The sensing kwargs of the URIS envs and their defaults (the paper's exact, full observation).
SENSING_DEFAULTS: dict[str, Any] = {f.name: f.default for f in fields(Sensing)}


def sensing_kwargs(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The sensing kwargs (:data:`SENSING_DEFAULTS`' names) that ``env_kwargs`` sets, at their defaults or not: what
    an engine that simulates only the paper's exact observation must refuse."""
    return {k: env_kwargs[k] for k in SENSING_DEFAULTS if k in env_kwargs}
