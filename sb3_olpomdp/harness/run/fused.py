"""``engine: fused`` for the comparison harness: one OLPOMDP learner on URIS trained by the fused engine.

The harness calls :func:`train_fused` instead of SB3's ``OLPOMDP.learn`` and reads the same TensorBoard
tags back, so wall-clock comparisons include the compiled engine.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from uris_auv import PROTOCOL_ENV_IDS
from uris_auv.dynamics import EPISODE_STEPS
from uris_auv.sensing import SENSING_DEFAULTS, sensing_kwargs
from uris_auv.target_following import make_coefficients

from sb3_olpomdp.fused import EngineConfig, FusedOLPOMDP, URISTask, evaluate
from sb3_olpomdp.fused.network import N_INPUTS
from sb3_olpomdp.options import OLPOMDPOptions

#: Gymnasium id -> start protocol of the engine (``uris_auv``'s discrete-action registrations).
ENV_PROTOCOLS: dict[str, str] = {env_id: protocol for protocol, env_id in PROTOCOL_ENV_IDS.items()}
_HYPERPARAMS = {
    "learning_rate",
    "beta",
    "policy_kwargs",
    "policy",
    "n_timesteps",
    "trace_reset",
    "closed_form",
    "baseline",
    "baseline_rate",
    "step_rule",
    "step_rule_kwargs",
}
#: The ``policy_kwargs`` the fused engine's soft-max MLP takes (tanh hidden layers, linear outputs).
_POLICY_KWARGS = {"net_arch", "ortho_init", "activation_fn", "obs_scale", "init", "init_scale"}


def engine_config(env_id: str, env_kwargs: dict, hyperparams: dict) -> EngineConfig:
    """The engine's configuration for ``env_id`` + ``env_kwargs`` and OLPOMDP's ``hyperparams`` (``ValueError``
    naming what the engine cannot run): the learning rule (net_arch default ``[64, 64]``, as ``OLPOMDPPolicy``'s)
    and the task (the id's protocol unless ``env_kwargs`` set one, ``max_episode_steps``, ``actions``,
    ``coefficients`` and coefficient overrides)."""
    if env_id not in ENV_PROTOCOLS:
        raise ValueError(f"engine 'fused' runs only the URIS discrete envs {list(ENV_PROTOCOLS)}, got env {env_id!r}")
    kwargs = dict(env_kwargs or {})
    if sensing := sensing_kwargs(kwargs):  # the engine simulates the paper's exact observation only
        raise ValueError(
            f"engine 'fused' takes no sensing env_kwargs {list(SENSING_DEFAULTS)}, got {sensing}; use engine 'sb3'"
        )
    protocol = kwargs.pop("protocol", ENV_PROTOCOLS[env_id])
    if kwargs.pop("continuous", False):
        raise ValueError("engine 'fused' supports Discrete(4) actions only, got env_kwargs continuous=True")
    episode_steps = int(kwargs.pop("max_episode_steps", EPISODE_STEPS))
    actions = kwargs.pop("actions", "single")
    coefficients = make_coefficients(kwargs.pop("coefficients", None), **kwargs)  # the rest: coefficient overrides
    task = URISTask(protocol=protocol, episode_steps=episode_steps, actions=actions, coefficients=coefficients)
    return EngineConfig(options=_options(hyperparams), task=task)


def _options(hyperparams: dict) -> OLPOMDPOptions:
    """OLPOMDP's learning rule from the hyperparameters the engine takes (``ValueError`` naming any other)."""
    hp = dict(hyperparams or {})
    unknown = sorted(set(hp) - _HYPERPARAMS)
    if unknown:
        raise ValueError(
            f"engine 'fused' does not know the hyperparameter(s) {unknown}; allowed: {sorted(_HYPERPARAMS)}"
        )
    if hp.pop("policy", "MlpPolicy") != "MlpPolicy":
        raise ValueError(f"engine 'fused' trains the softmax MlpPolicy only, got policy={hyperparams['policy']!r}")
    policy_kwargs = dict(hp.pop("policy_kwargs", None) or {})
    if set(policy_kwargs) - _POLICY_KWARGS or not isinstance(policy_kwargs.get("ortho_init", True), bool):
        raise ValueError(
            "engine 'fused' supports policy_kwargs net_arch, ortho_init (True or False), init, init_scale and "
            f"obs_scale only, with tanh hidden layers; got {hyperparams['policy_kwargs']!r}"
        )
    if not isinstance(hp.get("learning_rate", 1e-4), (int, float)):
        raise ValueError(  # noqa: TRY004 (a bad config value, like the others)
            f"engine 'fused' needs a constant learning_rate, got {hp['learning_rate']!r}"
        )
    hp.pop("n_timesteps", None), hp.pop("closed_form", None)  # the harness's budget; the SB3 path's score switch
    options = OLPOMDPOptions.from_sb3_kwargs(policy_kwargs, **hp)
    if options.net_arch is None:
        options = options.replace(net_arch=(64, 64))  # OLPOMDPPolicy's default
    options.obs_scale_for(N_INPUTS)  # ValueError naming a bad obs_scale
    return options


def train_fused(
    env_id: str,
    env_kwargs: dict,
    hyperparams: dict,
    seed: int,
    n_timesteps: int,
    eval_freq: int,
    n_eval_episodes: int,
    deterministic: bool,
    log_dir: str,
    eval_env_kwargs: dict | None = None,
) -> dict:
    """Train one OLPOMDP learner (Table 1) with the fused engine, evaluating every ``eval_freq`` env steps.

    Every ``eval_freq`` steps the current weights play ``n_eval_episodes`` fresh episodes (their own
    generator, no learning) and TensorBoard gets, at step = env steps so far, ``eval/mean_reward``,
    ``eval/std_reward`` and ``eval/elapsed_seconds`` (wall clock since learning started, training and evaluations
    included; the kernels are compiled before the clock starts, see :func:`_warm_up`),
    plus ``rollout/ep_rew_mean`` (training episodes finished since the last evaluation).

    :param env_id: a URIS discrete env id (its protocol); ``env_kwargs`` may set ``protocol``,
        ``max_episode_steps``, ``actions``, ``coefficients`` and coefficient overrides
    :param hyperparams: ``learning_rate`` (float), ``beta``, ``policy_kwargs.net_arch`` (default [64, 64],
        like ``OLPOMDPPolicy``), ``policy_kwargs.ortho_init`` (``False``: PyTorch's default init) and
        ``policy_kwargs.obs_scale``, and
        OLPOMDP's variants ``baseline``, ``baseline_rate``, ``trace_reset``, ``step_rule``, ``step_rule_kwargs``
        (the same meaning and defaults as ``sb3_olpomdp.OLPOMDP``'s); other options raise ``ValueError``
    :param seed: seed of the learner (run 0 of ``SeedSequence(seed)``)
    :param n_timesteps: env steps to train
    :param eval_freq: env steps between evaluations
    :param n_eval_episodes: episodes per evaluation
    :param deterministic: greedy actions in the evaluation
    :param log_dir: TensorBoard directory (also gets ``fused_theta.npy`` and ``fused_run.json``)
    :param eval_env_kwargs: overrides of ``env_kwargs`` for the evaluation episodes (e.g. ``{"protocol":
        "fixed"}`` to train on random starts and evaluate from the fixed corners); None: the training env's
    :return: ``{"final_mean_reward": mean of the last evaluation, "elapsed_seconds": wall clock of learning,
        "startup_seconds": parsing, engine construction and the kernels' compilation (outside the clock),
        "last_eval_step": env steps at the last evaluation}``
    """
    from torch.utils.tensorboard import SummaryWriter

    t_call = time.perf_counter()
    config = engine_config(env_id, env_kwargs, hyperparams)
    eval_task = engine_config(env_id, {**(env_kwargs or {}), **(eval_env_kwargs or {})}, hyperparams).task
    if int(n_timesteps) < 1 or int(eval_freq) < 1 or int(n_eval_episodes) < 1:
        raise ValueError(
            f"n_timesteps={n_timesteps}, eval_freq={eval_freq}, n_eval_episodes={n_eval_episodes} must all be >= 1"
        )
    engine = FusedOLPOMDP.from_config(config, 1, seed)
    _warm_up(config, eval_task, deterministic)
    start = time.perf_counter()  # the clock starts when learning starts: compilation and warm-up are outside it
    out = Path(log_dir)
    out.mkdir(parents=True, exist_ok=True)
    with SummaryWriter(str(out)) as writer:
        final_mean = _learn_logging(
            engine, writer, eval_task, seed, n_timesteps, eval_freq, n_eval_episodes, deterministic, start
        )
    elapsed = time.perf_counter() - start
    np.save(out / "fused_theta.npy", engine.theta[0])
    options = {f: getattr(engine.options, f) for f in OLPOMDPOptions.__dataclass_fields__}
    record = config.task.as_kwargs() | options
    record |= {"coefficients": config.task.coefficients.as_tuple(), "step_rule_kwargs": engine.step_rule_kwargs}
    record["eval_protocol"] = eval_task.protocol
    (out / "fused_run.json").write_text(
        json.dumps(
            dict(
                env_id=env_id,
                seed=int(seed),
                n_timesteps=int(n_timesteps),
                **record,
                final_mean_reward=final_mean,
                elapsed_seconds=elapsed,
            ),
            indent=1,
        )
    )
    last_eval_step = int(n_timesteps) // int(eval_freq) * int(eval_freq)
    return {
        "final_mean_reward": final_mean,
        "elapsed_seconds": elapsed,
        "startup_seconds": start - t_call,
        "last_eval_step": last_eval_step,
    }


def _learn_logging(
    engine: FusedOLPOMDP,
    writer: Any,
    eval_task: URISTask,
    seed: int,
    n_timesteps: int,
    eval_freq: int,
    n_eval_episodes: int,
    deterministic: bool,
    start: float,
) -> float:
    """Train ``engine`` for ``n_timesteps``, evaluating and logging every ``eval_freq``; the last mean return."""
    final_mean, n_evals, steps = float("nan"), 0, 0
    while steps < n_timesteps:
        n = min(int(eval_freq) - steps % int(eval_freq), int(n_timesteps) - steps)
        returns, n_done = engine.learn_steps(n)
        steps += n
        if n_done[0]:
            writer.add_scalar("rollout/ep_rew_mean", float(returns[0, : n_done[0]].mean()), steps)
        if steps % int(eval_freq) == 0:
            ev = evaluate(
                engine.theta[0],
                n_eval_episodes,
                engine.net_arch,
                seed=int(seed) * 1_000_003 + n_evals,
                deterministic=deterministic,
                obs_scale=engine.options.obs_scale,
                **eval_task.as_kwargs(),
            )[0]
            n_evals += 1
            final_mean = float(ev.mean())
            writer.add_scalar("eval/mean_reward", final_mean, steps)
            writer.add_scalar("eval/std_reward", float(ev.std()), steps)
            writer.add_scalar("eval/elapsed_seconds", time.perf_counter() - start, steps)
    return final_mean


def _warm_up(config: EngineConfig, eval_task: URISTask, deterministic: bool) -> None:
    """Compile (or load from numba's cache) the kernels a run of ``config`` calls, on a throwaway engine, so that
    no run's clock includes compilation: one training step and one 1-step evaluation episode."""
    twin = FusedOLPOMDP.from_config(config, 1, 0)
    twin.learn_steps(1)
    one_step = dataclasses.replace(eval_task, episode_steps=1)
    evaluate(
        twin.theta[0],
        1,
        twin.net_arch,
        seed=0,
        deterministic=deterministic,
        obs_scale=twin.options.obs_scale,
        **one_step.as_kwargs(),
    )
