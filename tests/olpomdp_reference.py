"""A plain re-implementation of Table 1 with autograd, and a callback that records what OLPOMDP saw.

Used by the tests to check OLPOMDP's closed-form, vectorised update against the paper's algorithm.
"""

from __future__ import annotations

import copy

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback


class RecordSteps(BaseCallback):
    """Records, for every env step, the observation the action was drawn from, the action and the reward."""

    def __init__(self) -> None:
        super().__init__()
        self.steps: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def _on_step(self) -> bool:
        loc = self.locals
        self.steps.append(
            (_copy(loc["obs"]), np.array(loc["actions"]), np.array(loc["rewards"]), np.array(loc["dones"]))
        )
        return True


def _keep_dtype(policy) -> None:
    """Make ``policy`` take Box observations in its own dtype (SB3's ``preprocess_obs`` casts them to float32)."""
    assert not isinstance(policy.observation_space, dict), "the float64 reference takes Box observations only"

    def extract_features(obs, features_extractor=None):
        features = (features_extractor or policy.features_extractor)(obs)
        return features if policy.obs_scale_factors is None else features * policy.obs_scale_factors

    policy.extract_features = extract_features


def _copy(obs):
    """A copy of an observation batch (an array, or a dict of arrays for Dict spaces)."""
    return {key: np.array(value) for key, value in obs.items()} if isinstance(obs, dict) else np.array(obs)


def _row(obs, i: int, dtype):
    """Env ``i``'s observation as a batch of one, as tensors of ``dtype``."""
    if isinstance(obs, dict):
        return {key: th.as_tensor(value[i : i + 1], dtype=dtype) for key, value in obs.items()}
    return th.as_tensor(obs[i : i + 1], dtype=dtype)


def table1(
    policy,
    steps,
    alpha: float,
    beta: float,
    trace_reset: bool = False,
    baseline: str | None = None,
    baseline_rate: float | None = None,
    optimizer: str | None = None,
    dtype=th.float32,
):
    """
    Baxter & Bartlett's OLPOMDP (Table 1) step by step, one trace per env, gradients by autograd.

    ``baseline="average"`` subtracts the running mean of the rewards seen before the step (OLGARB);
    ``optimizer`` ("adam" / "rmsprop") applies torch.optim's rule to the ascent direction instead of line 8.
    Returns the final parameters (list of tensors in ``policy.parameters()`` order) and the traces.
    """
    policy = copy.deepcopy(policy).to(dtype)
    if dtype != th.float32:
        _keep_dtype(policy)
    params = list(policy.parameters())
    opt = None
    if optimizer == "adam":
        opt = th.optim.Adam(params, lr=alpha)
    elif optimizer == "rmsprop":
        opt = th.optim.RMSprop(params, lr=alpha, alpha=0.99)
    b, seen = 0.0, 0
    n_envs = len(steps[0][1])
    z = [[th.zeros_like(p) for p in params] for _ in range(n_envs)]  # line 2
    for obs, actions, rewards, dones in steps:
        grads = []
        for i in range(n_envs):  # line 7's ratio grad mu_u / mu_u = grad log mu_u, at theta_t
            dist = policy.get_distribution(_row(obs, i, dtype))
            log_mu = dist.log_prob(th.as_tensor(actions[i : i + 1]).to(dtype if actions.dtype.kind == "f" else th.long))
            grads.append(th.autograd.grad(log_mu.sum(), params))
        for i in range(n_envs):
            z[i] = [beta * zk + gk for zk, gk in zip(z[i], grads[i])]  # line 7
        signal = [float(r) - b for r in rewards]
        if baseline == "average":
            seen += 1
            b += (baseline_rate or 1.0 / seen) * (float(np.mean(rewards)) - b)
        directions = [sum(signal[i] * z[i][k] for i in range(n_envs)) for k in range(len(params))]
        if opt is not None:
            for p, d in zip(params, directions):
                p.grad = -d  # torch minimises; OLPOMDP ascends
            opt.step()
        else:
            with th.no_grad():
                for p, d in zip(params, directions):  # line 8, summed over envs
                    p += alpha * d
        if trace_reset:
            for i in range(n_envs):
                if dones[i]:
                    z[i] = [th.zeros_like(zk) for zk in z[i]]
    flat_z = np.stack([th.cat([zk.reshape(-1) for zk in z[i]]).numpy() for i in range(n_envs)])
    return [p.detach() for p in params], flat_z
