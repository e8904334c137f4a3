"""Rollouts of given weights on the fused kernels: :func:`evaluate` (no learning) and :func:`replay` (one learner
driven by given draws, for the equivalence tests against the SB3 path)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients

from sb3_olpomdp.fused.arguments import (
    NO_LEARNING,
    block_size,
    env_parameters,
    kernel_options,
    kernel_runs,
    kernel_task,
    protocol_code,
    rng_states,
    run_seeds,
)
from sb3_olpomdp.fused.network import net_layout, obs_scale_array
from sb3_olpomdp.options import OLPOMDPOptions


def evaluate(
    theta: np.ndarray,
    n_episodes: int,
    net_arch: Sequence[int] = (3,),
    protocol: str = "fixed",
    seed: int = 0,
    deterministic: bool = False,
    coefficients: URISCoefficients | None = None,
    episode_steps: int = dynamics.EPISODE_STEPS,
    obs_scale: Sequence[float] | None = None,
    actions: str = "single",
) -> np.ndarray:
    """Returns of ``n_episodes`` fresh episodes per row of ``theta`` (no learning), (R, n_episodes).

    :param theta: (K,) or (R, K) weights
    :param deterministic: greedy (most probable) actions instead of sampling from eq. (3)
    :param obs_scale: the input factors the weights were trained with (see :class:`FusedOLPOMDP`)
    :param actions: the env's action set (see :class:`FusedOLPOMDP`)
    """
    from sb3_olpomdp.fused.kernel import LANE_MULTIPLE, nothing_given, run_blocks

    net = net_layout(net_arch)
    th = np.array(np.atleast_2d(theta), dtype=np.float32, order="C")  # a copy: the kernel writes it back
    if th.shape[1] != net.n_params:
        raise ValueError(f"theta has {th.shape[1]} parameters, net_arch={list(net_arch)} needs {net.n_params}")
    out = np.zeros((th.shape[0], int(n_episodes)), dtype=np.float64)
    runs = kernel_runs(th, out, rng=rng_states(run_seeds(seed, th.shape[0]), 1))
    coef, scale = env_parameters(coefficients, actions), obs_scale_array(obs_scale)
    task = kernel_task(net, coef, scale, protocol_code(protocol), episode_steps)
    n_steps = int(n_episodes) * int(episode_steps)
    block = block_size(th.shape[0], 64)
    fixed = kernel_options(NO_LEARNING)  # not read: no learning
    run_blocks(runs, task, fixed, n_steps, 0, block, LANE_MULTIPLE, False, bool(deterministic), nothing_given())
    return out


def replay(
    theta: np.ndarray,
    uniforms: np.ndarray,
    starts: np.ndarray,
    learning_rate: float,
    beta: float,
    net_arch: Sequence[int] = (3,),
    coefficients: URISCoefficients | None = None,
    episode_steps: int = dynamics.EPISODE_STEPS,
    baseline: str | None = None,
    baseline_rate: float | None = None,
    trace_reset: bool = False,
    step_rule: str = "sgd",
    step_rule_kwargs: dict | None = None,
    obs_scale: Sequence[float] | None = None,
    actions: str = "single",
) -> dict[str, np.ndarray]:
    """One learner driven by given draws: the kernel math of :class:`FusedOLPOMDP`, for equivalence tests.

    :param theta: (K,) initial weights
    :param uniforms: (k,) float32 action uniforms (one per step, used as in ``sample_categorical``)
    :param starts: (n_episodes, 7) start states ``(x, y, psi, v_x, v_psi, tx, ty)``, one per episode
    :param baseline, baseline_rate, trace_reset, step_rule, step_rule_kwargs: the variant (see
        :class:`FusedOLPOMDP`), from a fresh learner (``b = 0``, zero moments, update count 0)
    :param obs_scale: the input factors (see :class:`FusedOLPOMDP`)
    :param actions: the env's action set (see :class:`FusedOLPOMDP`)
    :return: dict with ``theta`` and ``z`` after k steps, ``states`` (k, 5) after each step,
        ``actions`` (k,), ``rewards`` (k,), and the variant's state: ``baseline_value`` (float64 ``b``),
        ``adam_m`` / ``adam_v`` or ``rmsprop_v`` ((K,) moments)
    """
    options = OLPOMDPOptions(
        learning_rate=learning_rate,
        beta=beta,
        baseline=baseline,
        baseline_rate=baseline_rate,
        trace_reset=trace_reset,
        step_rule=step_rule,
        step_rule_kwargs=step_rule_kwargs,
    )
    from sb3_olpomdp.fused.kernel import Given, run_blocks

    net = net_layout(net_arch)
    th = np.array(theta, dtype=np.float32).reshape(-1).copy()
    if th.shape[0] != net.n_params:
        raise ValueError(f"theta has {th.shape[0]} parameters, net_arch={list(net_arch)} needs {net.n_params}")
    u = np.ascontiguousarray(uniforms, dtype=np.float32).reshape(-1)
    st = np.ascontiguousarray(starts, dtype=np.float64).reshape(-1, 7)
    k = u.shape[0]
    if st.shape[0] * episode_steps < k:
        raise ValueError(f"{k} steps need {-(-k // episode_steps)} start states, got {st.shape[0]}")
    states = np.zeros((k, 5))
    taken = np.zeros(k, dtype=np.int64)
    rewards = np.zeros(k)
    n_params = th.shape[0]
    runs = kernel_runs(
        th.reshape(1, -1),
        np.zeros((1, 0)),
        z=np.zeros((1, n_params), dtype=np.float32),
        m1=np.zeros((1, n_params if step_rule == "adam" else 0), dtype=np.float32),
        m2=np.zeros((1, n_params if step_rule != "sgd" else 0), dtype=np.float32),
    )
    task = kernel_task(net, env_parameters(coefficients, actions), obs_scale_array(obs_scale), 0, episode_steps)
    given = Given(st, u, states, taken, rewards)
    run_blocks(runs, task, kernel_options(options), k, 0, 1, 1, True, False, given)
    th, z, m1, m2 = runs.theta[0], runs.z[0], runs.m1[0], runs.m2[0]
    out = {"theta": th, "z": z, "states": states, "actions": taken, "rewards": rewards}
    if baseline is not None:
        out["baseline_value"] = runs.baseline[0]
    if step_rule == "adam":
        out |= {"adam_m": m1, "adam_v": m2}
    elif step_rule == "rmsprop":
        out["rmsprop_v"] = m2
    return out
