"""The score function of OLPOMDP: draw ``u_t ~ mu(theta, y_t)`` and compute ``grad mu_u / mu_u``.

Table 1, line 7 needs, for every environment ``i``, the ratio (eq. 1)
``grad_theta mu_{u_t}(theta, y_t) / mu_{u_t}(theta, y_t) = grad_theta log mu_{u_t}(theta, y_t)``.

Two implementations with one interface (``__call__(obs) -> (actions, env_actions)``, the per-env score
written into ``self.grad`` of shape ``(n_envs, n_params)``, laid out like the flat parameter vector):

* :class:`ClosedFormScore` for :class:`~sb3_olpomdp.policies.OLPOMDPPolicy` with a flattening features
  extractor and a known activation: the soft-max error of eq. (4) (or the Gaussian one) at the linear
  output layer, back-propagated through the hidden layers with eq. (5)-(6), every weight's entry being
  ``delta_j * y`` (eq. 2). Plain NumPy on views of the torch parameters: no autograd graph per step.
* :class:`AutogradScore` for anything else (custom features extractors, other activations): the same
  quantities from ``torch.autograd``, one backward pass per environment.

Both draw the action with the same NumPy generator and the same inverse-CDF rule, so for a given seed
they choose the same actions.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import FlattenExtractor
from torch import nn

from sb3_olpomdp.policies import OLPOMDPPolicy

# (activation(pre), derivative(pre, post)) for the hidden layers; the derivative enters eq. (6) as phi'.
_Activation = tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray, np.ndarray], np.ndarray]]


def _sigmoid(a: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-a))


def numpy_activation(module: nn.Module) -> _Activation | None:
    """The NumPy form of a torch activation module and its derivative, or None if it has no closed form here."""
    if isinstance(module, nn.Tanh):  # eq. (12); tanh' = 1 - tanh^2
        return np.tanh, lambda a, h: 1.0 - h * h
    if isinstance(module, nn.ReLU):
        return (lambda a: np.maximum(a, 0.0)), (lambda a, h: (a > 0).astype(a.dtype))
    if isinstance(module, nn.LeakyReLU):
        s = module.negative_slope
        return (lambda a: np.where(a > 0, a, s * a)), (lambda a, h: np.where(a > 0, 1.0, s).astype(a.dtype))
    if isinstance(module, nn.ELU):
        al = module.alpha
        return (lambda a: np.where(a > 0, a, al * np.expm1(a))), (
            lambda a, h: np.where(a > 0, 1.0, h + al).astype(a.dtype)
        )
    if isinstance(module, nn.Sigmoid):
        return _sigmoid, lambda a, h: h * (1.0 - h)
    if isinstance(module, nn.SiLU):

        def silu_grad(a: np.ndarray, h: np.ndarray) -> np.ndarray:
            s = _sigmoid(a)
            return s * (1.0 + a * (1.0 - s))

        return (lambda a: a * _sigmoid(a)), silu_grad
    if isinstance(module, nn.Identity):
        return (lambda a: a), (lambda a, h: np.ones_like(a))
    return None


def sample_categorical(probs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Draw one action per row of ``probs`` by inverting the CDF with a uniform draw (Table 1, line 5)."""
    u = rng.random((probs.shape[0], 1), dtype=probs.dtype)
    actions = (np.cumsum(probs, axis=1) <= u).sum(axis=1)
    return np.minimum(actions, probs.shape[1] - 1)


def _offsets(policy: nn.Module) -> dict[int, tuple[int, int]]:
    """Map ``id(parameter)`` to ``(offset, numel)`` in the flat vector (``parameters()`` order)."""
    out, offset = {}, 0
    for p in policy.parameters():
        out[id(p)] = (offset, p.numel())
        offset += p.numel()
    return out


def _view(flat: np.ndarray, offset: int, numel: int, shape: tuple[int, ...]) -> np.ndarray:
    """A view (never a copy) of ``flat[..., offset:offset+numel]`` with the given trailing shape."""
    view = flat[..., offset : offset + numel].reshape(flat.shape[:-1] + shape)
    assert np.shares_memory(view, flat)
    return view


class _Score:
    """Shared state: the policy, the generator, the per-env score buffer and the entropy accumulator."""

    def __init__(self, policy: OLPOMDPPolicy, n_envs: int, rng: np.random.Generator):
        self.policy = policy
        self.n_envs = n_envs
        self.rng = rng
        self.n_params = sum(p.numel() for p in policy.parameters())
        self.grad = np.zeros((n_envs, self.n_params), dtype=np.float32)
        #: Sum over calls of the mean policy entropy over envs (for the ``train/entropy`` log key)
        self.entropy_sum = 0.0
        action_space = policy.action_space
        self._low = self._high = None
        if isinstance(action_space, spaces.Box):
            self._low, self._high = action_space.low, action_space.high

    def env_actions(self, actions: np.ndarray) -> np.ndarray:
        """Actions as sent to the env: Gaussian samples are clipped to the Box bounds (like SB3's PPO)."""
        if self._low is None:
            return actions
        return np.clip(actions, self._low, self._high)


class ClosedFormScore(_Score):
    """
    Closed-form ``grad log mu_u(theta, y)`` of an MLP policy (paper eq. 2-6), on NumPy views of ``theta``.

    :param policy: The policy; its parameters must already be views into ``theta`` (see
        :meth:`OLPOMDPPolicy.flatten_parameters`)
    :param theta: NumPy view of the flat parameter vector
    :param n_envs: Number of environments (one score row each)
    :param rng: Generator for the action draws
    """

    def __init__(self, policy: OLPOMDPPolicy, theta: np.ndarray, n_envs: int, rng: np.random.Generator):
        super().__init__(policy, n_envs, rng)
        offsets = _offsets(policy)
        linears = [m for m in policy.mlp_extractor if isinstance(m, nn.Linear)] + [policy.action_net]
        acts = [numpy_activation(m) for m in policy.mlp_extractor if not isinstance(m, nn.Linear)]
        assert all(a is not None for a in acts)
        self.activations: list[_Activation] = acts  # type: ignore[assignment]
        # (W, b, score of W, score of b) for each layer, input to output
        self.layers = []
        for lin in linears:
            w_off, w_n = offsets[id(lin.weight)]
            b_off, b_n = offsets[id(lin.bias)]
            shape = tuple(lin.weight.shape)
            self.layers.append(
                (
                    _view(theta, w_off, w_n, shape),
                    _view(theta, b_off, b_n, (b_n,)),
                    _view(self.grad, w_off, w_n, shape),
                    _view(self.grad, b_off, b_n, (b_n,)),
                )
            )
        self.gaussian = policy.is_gaussian
        self.obs_scale = None if policy.obs_scale is None else np.asarray(policy.obs_scale, dtype=np.float32)
        if self.gaussian:
            ls_off, ls_n = offsets[id(policy.log_std)]
            self.log_std = _view(theta, ls_off, ls_n, (ls_n,))
            self.grad_log_std = _view(self.grad, ls_off, ls_n, (ls_n,))
        self.rows = np.arange(n_envs)

    @staticmethod
    def supports(policy: nn.Module) -> bool:
        """Whether ``policy`` is an MLP this class can differentiate in closed form."""
        return (
            isinstance(policy, OLPOMDPPolicy)
            and type(policy.features_extractor) is FlattenExtractor
            and isinstance(policy.observation_space, spaces.Box)
            and policy.device.type == "cpu"
            and all(isinstance(m, nn.Linear) or numpy_activation(m) is not None for m in policy.mlp_extractor)
        )

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = np.asarray(obs, dtype=np.float32).reshape(self.n_envs, -1)
        if self.obs_scale is not None:
            h = h * self.obs_scale  # the policy's fixed input scale (float32, as extract_features)
        # Forward pass of Fig. 1, keeping each layer's input y, pre-activation and output
        inputs, pre, post = [], [], []
        for (w, b, _, _), (act, _) in zip(self.layers[:-1], self.activations):
            inputs.append(h)
            a = h @ w.T + b
            h = act(a)
            pre.append(a)
            post.append(h)
        w_out, b_out, _, _ = self.layers[-1]
        inputs.append(h)
        o = h @ w_out.T + b_out  # linear output layer (Sec. 3.3)

        if self.gaussian:
            std = np.exp(self.log_std)
            noise = self.rng.standard_normal(o.shape, dtype=np.float32)
            actions = o + std * noise
            # d log N(u; o, std) / d o = (u - o) / std^2, and / d log std = (u - o)^2 / std^2 - 1,
            # evaluated at the action actually taken
            standardized = (actions - o) / std
            delta = standardized / std
            np.multiply(standardized, standardized, out=self.grad_log_std)
            self.grad_log_std -= 1.0
            self.entropy_sum += float(np.sum(self.log_std) + 0.5 * o.shape[1] * (1.0 + np.log(2 * np.pi)))
        else:
            # Soft-max, eq. (3)
            z = o - o.max(axis=1, keepdims=True)
            e = np.exp(z)
            total = e.sum(axis=1, keepdims=True)
            probs = e / total
            actions = sample_categorical(probs, self.rng)
            # Soft-max error, eq. (4): e_j = d_j - Pr_j with d the one-hot of the chosen action
            delta = -probs
            delta[self.rows, actions] += 1.0
            self.entropy_sum -= float(np.vdot(probs, z - np.log(total))) / self.n_envs

        # Back-propagation of the local gradients, eq. (5)-(6); each weight's score is delta_j * y (eq. 2).
        # The output layer is linear, so phi' = 1 there.
        for k in range(len(self.layers) - 1, -1, -1):
            w, _, grad_w, grad_b = self.layers[k]
            np.multiply(delta[:, :, None], inputs[k][:, None, :], out=grad_w)
            grad_b[...] = delta
            if k > 0:
                derivative = self.activations[k - 1][1]
                delta = derivative(pre[k - 1], post[k - 1]) * (delta @ w)
        return actions, self.env_actions(actions)


class AutogradScore(_Score):
    """
    ``grad log mu_u(theta, y)`` from ``torch.autograd``, for policies :class:`ClosedFormScore` does not cover.

    :param policy: Any policy exposing ``get_distribution(obs)`` with a categorical or diagonal Gaussian
    :param n_envs: Number of environments
    :param rng: Generator for the action draws
    """

    def __init__(self, policy: OLPOMDPPolicy, n_envs: int, rng: np.random.Generator):
        super().__init__(policy, n_envs, rng)
        self.params = list(policy.parameters())

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        obs_tensor, _ = self.policy.obs_to_tensor(obs)
        dist = self.policy.get_distribution(obs_tensor)
        if self.policy.is_gaussian:
            mean = dist.distribution.mean
            std = dist.distribution.stddev
            noise = self.rng.standard_normal(tuple(mean.shape), dtype=np.float32)
            actions = (mean.detach().cpu().numpy() + std.detach().cpu().numpy() * noise).astype(np.float32)
        else:
            probs = dist.distribution.probs.detach().cpu().numpy()
            actions = sample_categorical(probs, self.rng)
        log_prob = dist.log_prob(th.as_tensor(actions, device=self.policy.device))
        for i in range(self.n_envs):
            grads = th.autograd.grad(log_prob[i], self.params, retain_graph=i < self.n_envs - 1, allow_unused=True)
            self.grad[i] = np.concatenate(
                [
                    (g if g is not None else th.zeros_like(p)).detach().cpu().numpy().reshape(-1)
                    for g, p in zip(grads, self.params)
                ]
            )
        self.entropy_sum += float(dist.entropy().mean().detach())
        return actions, self.env_actions(actions)


def make_score_function(
    policy: OLPOMDPPolicy, theta: np.ndarray, n_envs: int, rng: np.random.Generator, closed_form: bool = True
) -> ClosedFormScore | AutogradScore:
    """The closed-form score where the policy allows it (and ``closed_form``), else the autograd one."""
    if closed_form and ClosedFormScore.supports(policy):
        return ClosedFormScore(policy, theta, n_envs, rng)
    return AutogradScore(policy, n_envs, rng)
