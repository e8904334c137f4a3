"""Optuna search space for OLPOMDP, registered with rl-zoo3.

With it, ``sb3-olpomdp train --algo olpomdp -optimize`` works.

rl-zoo3 looks samplers and converters up by algorithm name in ``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER``
and ``HYPERPARAMS_CONVERTER``; :func:`register` adds ``"olpomdp"`` to both (rl-zoo3 has no plug-in hook).
The space is the two constants of the paper's update (Table 1) -- the step size alpha and the trace discount
beta -- and the hidden-layer width. Which update is tuned is the hyperparameter section's: rl-zoo3 lays the sampled
values over the section (``zoo_configs/olpomdp.yml``: the paper's update, plain gradient steps with no baseline and
no trace reset; ``zoo_configs/olpomdp_variant.yml``: the convergence variant, its average-reward baseline, Adam and
trace reset), so the same budget tunes either without turning one into the other.
"""

from __future__ import annotations

from typing import Any

import optuna

NET_ARCHS: dict[str, list[int]] = {"paper": [3], "tiny": [16], "small": [64, 64]}


def convert_olpomdp_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """Turn Optuna's flat parameters into OLPOMDP keyword arguments (also used by rl-zoo3's ``--best`` loading)."""
    params = dict(sampled_params)
    params["beta"] = 1.0 - params.pop("one_minus_beta")
    params["policy_kwargs"] = {"net_arch": NET_ARCHS[params.pop("net_arch")]}
    return params


def sample_olpomdp_params(
    trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """
    Sample OLPOMDP hyperparameters (rl-zoo3's sampler signature).

    :param trial: The Optuna trial
    :param n_actions: Number of actions (unused: the policy handles any)
    :param n_envs: Number of environments (unused)
    :param additional_args: rl-zoo3's extra arguments (unused)
    :return: Keyword arguments for :class:`sb3_olpomdp.OLPOMDP`
    """
    sampled = {
        "learning_rate": trial.suggest_float("learning_rate", 1e-6, 1e-1, log=True),
        "one_minus_beta": trial.suggest_float("one_minus_beta", 1e-4, 0.5, log=True),
        "net_arch": trial.suggest_categorical("net_arch", list(NET_ARCHS)),
    }
    return convert_olpomdp_params(sampled)


def register() -> None:
    """Add OLPOMDP's sampler and converter to rl-zoo3's tables (idempotent)."""
    from rl_zoo3 import hyperparams_opt

    hyperparams_opt.HYPERPARAMS_SAMPLER["olpomdp"] = sample_olpomdp_params
    hyperparams_opt.HYPERPARAMS_CONVERTER["olpomdp"] = convert_olpomdp_params
