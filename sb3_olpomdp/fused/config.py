"""The engine's configuration as one typed value: the learning rule and the URIS task, validated once.

:class:`EngineConfig` is what the harness builds from a spec's env id, env kwargs and hyperparameters and what
:meth:`sb3_olpomdp.fused.FusedOLPOMDP.from_config` takes; :class:`URISTask` is the task part, which
:func:`sb3_olpomdp.fused.evaluate` takes as keyword arguments (:meth:`URISTask.as_kwargs`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients

from sb3_olpomdp.options import OLPOMDPOptions

#: The start protocols the kernels simulate (``uris_auv``'s ``protocol=``).
PROTOCOLS = ("fixed", "random", "chase")


@dataclass(frozen=True)
class URISTask:
    """The URIS target-following task of the engine's runs (Sec. 3.1, 4).

    :param protocol: start protocol: ``"fixed"`` (the corners, Sec. 4), ``"random"`` (training) or ``"chase"``
    :param episode_steps: steps per episode (the paper's reset period: 500)
    :param actions: the action set, ``"single"`` or ``"combined"`` (``uris_auv.dynamics.ACTION_SETS``)
    :param coefficients: the model coefficients of eq. (10)-(11)
    """

    protocol: str = "fixed"
    episode_steps: int = dynamics.EPISODE_STEPS
    actions: str = "single"
    coefficients: URISCoefficients = field(default_factory=URISCoefficients)

    def __post_init__(self) -> None:
        if self.protocol not in PROTOCOLS:
            raise ValueError(f"protocol={self.protocol!r} is not allowed; allowed are {list(PROTOCOLS)}")
        if isinstance(self.episode_steps, bool) or not isinstance(self.episode_steps, int) or self.episode_steps < 1:
            raise ValueError(f"episode_steps={self.episode_steps!r} is not allowed: it must be an integer >= 1")
        dynamics.action_thrusts(self.actions)  # ValueError naming a bad action set
        if not isinstance(self.coefficients, URISCoefficients):
            raise TypeError(f"coefficients={self.coefficients!r} must be a uris_auv.URISCoefficients")

    def as_kwargs(self) -> dict[str, Any]:
        """The task as the keyword arguments of :class:`~sb3_olpomdp.fused.FusedOLPOMDP` and ``evaluate``."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class EngineConfig:
    """One learning rule on one task: everything an engine's runs share.

    :param options: OLPOMDP's learning rule and network (``net_arch`` None is the paper's ``[3]``)
    :param task: the URIS task
    """

    options: OLPOMDPOptions
    task: URISTask = field(default_factory=URISTask)

    def __post_init__(self) -> None:
        if callable(self.options.learning_rate):
            raise ValueError(
                f"learning_rate={self.options.learning_rate!r} is not allowed: the fused engine needs a constant alpha"
            )
