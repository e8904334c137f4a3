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

    check_policy_kwargs(label, algo, policy, kwargs.get("policy_kwargs"))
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


#: arguments every algorithm passes to its policy itself
POLICY_POSITIONAL = ("self", "observation_space", "action_space", "lr_schedule")


def check_policy_kwargs(label: str, algo: str, policy: Any, policy_kwargs: Any) -> None:
    """:class:`UsageError` before any run starts unless ``policy`` is one of the algorithm's policies and it takes
    every key of ``policy_kwargs`` (checked against the policy class' ``__init__``).

    :param label: the algo entry (for the message)
    :param algo: the rl-zoo3 algorithm name
    :param policy: the policy alias (``MlpPolicy``) or class
    :param policy_kwargs: the entry's ``policy_kwargs`` (parsed; None: not set)
    """
    from sb3_olpomdp.harness.zoo.commands import algo_class

    aliases = getattr(algo_class(algo), "policy_aliases", {})
    policy_class: type[object] | None = aliases.get(policy) if isinstance(policy, str) else policy
    if not isinstance(policy_class, type):
        raise UsageError(f"algos.{label}: {algo} has no policy {policy!r}; allowed: {', '.join(aliases)}")
    if policy_kwargs is None:
        return
    if not isinstance(policy_kwargs, dict):
        raise UsageError(f"algos.{label}: policy_kwargs must be a mapping, got {type(policy_kwargs).__name__}")
    params = inspect.signature(policy_class.__init__).parameters
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    allowed = [name for name in params if name not in POLICY_POSITIONAL]
    unknown = sorted(str(k) for k in policy_kwargs if k not in allowed)
    if unknown:
        raise UsageError(
            f"algos.{label}: the policy {policy_class.__name__} ({algo} {policy}) does not take the policy_kwargs "
            f"key(s) {', '.join(unknown)}; allowed: {', '.join(allowed)}"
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
