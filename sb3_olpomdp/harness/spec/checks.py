"""Checks of a spec's names against what they name: the algorithms' (or the fused engine's) hyperparameters and
the env's kwargs. Every failure is a :class:`~sb3_olpomdp.errors.UsageError` naming the key and what is allowed."""

from __future__ import annotations

import inspect
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.zoo.hyperparams import RUN_KEYS


def check_hyperparameter_names(label: str, algo: str, engine: str, env_id: str, policy: str, kwargs: dict) -> None:
    """:class:`UsageError` before any run starts if the algorithm (or the fused engine) does not take a key."""
    if engine == "fused":
        from sb3_olpomdp.harness.run.fused import engine_config

        try:
            engine_config(env_id, {}, {"policy": policy, **kwargs})
        except ValueError as err:
            raise UsageError(f"algos.{label}: {err}") from None
        return
    from sb3_olpomdp.harness.zoo.commands import algo_class

    params = inspect.signature(algo_class(algo).__init__).parameters
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    allowed = sorted(set(params) - {"self", "policy", "env"})
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise UsageError(
            f"algos.{label}: {algo} does not take the hyperparameter(s) {', '.join(unknown)}; "
            f"allowed: {', '.join(allowed)} (and rl-zoo3's {', '.join(RUN_KEYS)}, normalize)"
        )


def fused_available() -> bool:
    """Whether the fused engine's comparison entry point ``train_fused`` is importable."""
    try:
        from sb3_olpomdp.harness.run.fused import train_fused  # noqa: F401
    except ImportError:
        return False
    return True


def check_env_kwargs(key: str, env_id: str, kwargs: dict[str, Any]) -> None:
    """:class:`UsageError` naming ``key`` unless ``gym.make(env_id, **kwargs)`` works.

    :param key: the spec key the kwargs come from (``env_kwargs``, ``grid.env_kwargs.x`` ...)
    :param env_id: the Gymnasium id
    :param kwargs: the env kwargs
    """
    import gymnasium as gym

    try:  # bad kwargs are a spec error now, not a failed run later
        gym.make(env_id, **kwargs).close()
    except Exception as err:  # noqa: BLE001 - any constructor error is the user's kwargs
        raise UsageError(f"spec key {key!r}: {env_id} cannot be made with {kwargs}: {err}") from None
