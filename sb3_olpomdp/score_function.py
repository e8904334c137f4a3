"""The score function of OLPOMDP: draw ``u_t ~ mu(theta, y_t)`` and compute ``grad mu_u / mu_u``.

Table 1, line 7 needs, for every environment ``i``, the ratio (eq. 1)
``grad_theta mu_{u_t}(theta, y_t) / mu_{u_t}(theta, y_t) = grad_theta log mu_{u_t}(theta, y_t)``.

Three implementations with one interface (``__call__(obs) -> (actions, env_actions)``, the per-env score
written into ``self.grad`` of shape ``(n_envs, n_params)``, laid out like the flat parameter vector; and
``step(obs, traces, beta, next_traces)``, which also writes Table 1's line 7, ``beta z + score``):

* :class:`CompiledScore` (the default where numba is installed) for the policies :class:`ClosedFormScore`
  covers: the same closed form as one compiled call per step for all envs (:mod:`sb3_olpomdp.kernels`), which
  writes line 7 without storing the score. ``SB3_OLPOMDP_KERNELS=numpy`` (:data:`KERNELS_ENV`) chooses
  :class:`ClosedFormScore` instead.
* :class:`ClosedFormScore` for :class:`~sb3_olpomdp.policies.OLPOMDPPolicy` on the CPU with a flattening
  features extractor (``MlpPolicy`` on ``Box``, ``Discrete``, ``MultiDiscrete`` or ``MultiBinary``
  observations, preprocessed as SB3 does) and a known activation: the error ``d log mu_u / d o`` at the
  linear output layer ``o`` -- the soft-max error of eq. (4), its Gaussian analogue, one soft-max error per
  ``MultiDiscrete`` entry, ``u - sigmoid(o)`` per ``MultiBinary`` entry -- back-propagated through the
  hidden layers with eq. (5)-(6), every weight's entry being ``delta_j * y`` (eq. 2). Plain NumPy on views
  of the torch parameters: no autograd graph per step.
* :class:`AutogradScore` for anything else (``CnnPolicy``, ``MultiInputPolicy``, custom features
  extractors or activations, a policy off the CPU): the same quantities from ``torch.autograd``, one
  backward pass per environment.

All draw the action with the same NumPy generator and the same rules (inverse CDF for soft-maxes, a
uniform below ``p`` for Bernoullis, ``mean + std * N(0, 1)`` for Gaussians), so for a given seed they
choose the same actions.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from types import ModuleType
from typing import TypeGuard, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import (
    BernoulliDistribution,
    CategoricalDistribution,
    DiagGaussianDistribution,
    Distribution,
    MultiCategoricalDistribution,
)
from stable_baselines3.common.preprocessing import is_image_space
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


def _inverse_cdf(probs: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The index whose CDF interval holds ``u`` (shape ``(n, 1)``), per row of ``probs``."""
    return np.minimum((np.cumsum(probs, axis=1) <= u).sum(axis=1), probs.shape[1] - 1)


def sample_categorical(probs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Draw one action per row of ``probs`` by inverting the CDF with a uniform draw (Table 1, line 5)."""
    return _inverse_cdf(probs, rng.random((probs.shape[0], 1), dtype=probs.dtype))


def sample_multi_categorical(probs: list[np.ndarray], rng: np.random.Generator) -> np.ndarray:
    """One independent categorical draw per entry (``probs[j]``: ``(n, nvec[j])``), one uniform each: ``(n, k)``."""
    u = rng.random((probs[0].shape[0], len(probs)), dtype=probs[0].dtype)
    return np.stack([_inverse_cdf(p, u[:, j : j + 1]) for j, p in enumerate(probs)], axis=1)


def sample_bernoulli(probs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Independent Bernoulli draws, ``1.0`` where a uniform falls below ``probs`` (float32, as SB3's)."""
    return (rng.random(probs.shape, dtype=probs.dtype) < probs).astype(np.float32)


def sample_gaussian(mean: np.ndarray, std: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``mean + std * N(0, 1)`` in float32."""
    return (mean + std * rng.standard_normal(mean.shape, dtype=np.float32)).astype(np.float32, copy=False)


def sample_distribution(dist: Distribution, rng: np.random.Generator) -> np.ndarray:
    """Draw ``u ~ mu`` from an SB3 distribution with OLPOMDP's generator and the rules above (one row per env)."""
    if isinstance(dist, DiagGaussianDistribution):
        mean, std = dist.distribution.mean, dist.distribution.stddev
        return sample_gaussian(mean.detach().cpu().numpy(), std.detach().cpu().numpy(), rng)
    if isinstance(dist, CategoricalDistribution):
        return sample_categorical(dist.distribution.probs.detach().cpu().numpy(), rng)
    if isinstance(dist, MultiCategoricalDistribution):
        return sample_multi_categorical([d.probs.detach().cpu().numpy() for d in dist.distribution], rng)
    if isinstance(dist, BernoulliDistribution):
        return sample_bernoulli(dist.distribution.probs.detach().cpu().numpy(), rng)
    raise ValueError(
        f"OLPOMDP cannot draw from {type(dist).__name__}: allowed are the Categorical, DiagGaussian, "
        "MultiCategorical and Bernoulli distributions"
    )


def _softmax(o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Soft-max probabilities (eq. 3) and log-probabilities of the rows of ``o``."""
    z = o - o.max(axis=1, keepdims=True)
    e = np.exp(z)
    total = e.sum(axis=1, keepdims=True)
    return e / total, z - np.log(total)


def _one_hot_features(space: spaces.Space | None) -> Callable[[np.ndarray], np.ndarray] | None:
    """SB3's ``preprocess_obs`` for a non-Box space in NumPy (one-hots, or floats for MultiBinary); None if not
    covered here (a Box, or a space with a non-zero ``start``, which the autograd path handles as SB3 does)."""
    if isinstance(space, spaces.Discrete) and space.start == 0:
        return lambda obs: np.eye(int(space.n), dtype=np.float32)[np.asarray(obs).reshape(-1)]
    if isinstance(space, spaces.MultiDiscrete) and space.nvec.ndim == 1 and not space.start.any():
        offsets = np.concatenate([[0], np.cumsum(space.nvec)[:-1]])
        width = int(space.nvec.sum())

        def one_hots(obs: np.ndarray) -> np.ndarray:
            obs = np.asarray(obs).reshape(-1, len(offsets))
            out = np.zeros((obs.shape[0], width), dtype=np.float32)
            np.put_along_axis(out, obs + offsets, 1.0, axis=1)
            return out

        return one_hots
    if isinstance(space, spaces.MultiBinary):
        return lambda obs: np.asarray(obs, dtype=np.float32).reshape(np.shape(obs)[0], -1)
    return None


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

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def step(
        self, obs: np.ndarray, traces: np.ndarray, beta: np.float32, next_traces: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """
        Table 1 lines 5 and 7: draw ``u_t ~ mu(theta, y_t)`` and write ``z_{t+1} = beta z_t + grad mu_u / mu_u``.

        :param obs: The observations ``y_t``, one per env
        :param traces: The traces ``z_t``, one row per env (left as they are)
        :param beta: The trace discount
        :param next_traces: Out: ``z_{t+1}``
        :return: The actions and the actions as sent to the env
        """
        actions, env_actions = self(obs)
        np.multiply(traces, beta, out=next_traces)
        next_traces += self.grad
        return actions, env_actions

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
        space = policy.observation_space
        #: SB3's preprocessing in NumPy for non-Box observations (None: a Box, used as it is)
        self.features = _one_hot_features(space)
        self.image_scale = np.float32(255.0) if policy.normalize_images and is_image_space(space) else None
        dist = policy.action_dist
        if isinstance(dist, MultiCategoricalDistribution):
            bounds = np.cumsum([0, *dist.action_dims])
            self.blocks = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
        self.output_score = {
            CategoricalDistribution: self._categorical,
            DiagGaussianDistribution: self._gaussian,
            MultiCategoricalDistribution: self._multi_categorical,
            BernoulliDistribution: self._bernoulli,
        }[type(dist)]

    @staticmethod
    def supports(policy: nn.Module) -> TypeGuard[OLPOMDPPolicy]:
        """Whether ``policy`` is an MLP on the CPU this class can differentiate in closed form."""
        space = getattr(policy, "observation_space", None)
        return (
            isinstance(policy, OLPOMDPPolicy)
            and type(policy.features_extractor) is FlattenExtractor
            and (isinstance(space, spaces.Box) or _one_hot_features(space) is not None)
            and type(policy.action_dist) in CLOSED_FORM_DISTRIBUTIONS
            and policy.device.type == "cpu"
            and all(isinstance(m, nn.Linear) or numpy_activation(m) is not None for m in policy.mlp_extractor)
        )

    def inputs(self, obs: np.ndarray) -> np.ndarray:
        """The observations as SB3's ``preprocess_obs`` and ``FlattenExtractor`` make them: one float32 row per env
        (before the policy's ``obs_scale``)."""
        if self.features is not None:
            return self.features(obs)
        h = np.asarray(obs, dtype=np.float32).reshape(self.n_envs, -1)
        if self.image_scale is not None:
            h = h / self.image_scale  # SB3's normalize_images
        return h

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = self.inputs(obs)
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
        actions, delta = self.output_score(o)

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

    def _categorical(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Draw from the soft-max (eq. 3); the soft-max error e_j = d_j - Pr_j of eq. (4), d the chosen one-hot."""
        probs, log_probs = _softmax(o)
        actions = sample_categorical(probs, self.rng)
        delta = -probs
        delta[self.rows, actions] += 1.0
        self.entropy_sum -= float(np.vdot(probs, log_probs)) / self.n_envs
        return actions, delta

    def _gaussian(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Draw u ~ N(o, std); d log N(u; o, std) / d o = (u - o) / std^2, and / d log std = (u - o)^2 / std^2 - 1."""
        std = np.exp(self.log_std)
        actions = sample_gaussian(o, std, self.rng)
        standardized = (actions - o) / std
        np.multiply(standardized, standardized, out=self.grad_log_std)
        self.grad_log_std -= 1.0
        self.entropy_sum += float(np.sum(self.log_std) + 0.5 * o.shape[1] * (1.0 + np.log(2 * np.pi)))
        return actions, standardized / std

    def _multi_categorical(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One soft-max per MultiDiscrete entry; their log-probabilities add, so eq. (4) applies per block."""
        parts = [_softmax(o[:, block]) for block in self.blocks]
        actions = sample_multi_categorical([probs for probs, _ in parts], self.rng)
        delta = -np.concatenate([probs for probs, _ in parts], axis=1)
        for j, block in enumerate(self.blocks):
            delta[self.rows, block.start + actions[:, j]] += 1.0
            self.entropy_sum -= float(np.vdot(*parts[j])) / self.n_envs
        return actions, delta

    def _bernoulli(self, o: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One Bernoulli per MultiBinary entry, p = sigmoid(o): d log mu_u / d o = u - p."""
        probs = _sigmoid(o)
        actions = sample_bernoulli(probs, self.rng)
        # entropy of Bernoulli(logit o): softplus(o) - o p
        self.entropy_sum += float(np.sum(np.logaddexp(0.0, o) - o * probs)) / self.n_envs
        return actions, actions - probs


#: The SB3 distributions :class:`ClosedFormScore` has an output-layer score for
CLOSED_FORM_DISTRIBUTIONS = (
    CategoricalDistribution,
    DiagGaussianDistribution,
    MultiCategoricalDistribution,
    BernoulliDistribution,
)


#: Environment variable choosing the closed form's implementation: ``numba`` (the default, when numba imports)
#: or ``numpy`` (:class:`ClosedFormScore` and NumPy updates, e.g. to compare the two)
KERNELS_ENV = "SB3_OLPOMDP_KERNELS"


def compiled_kernels() -> ModuleType | None:
    """:mod:`sb3_olpomdp.kernels`, or None when numba is not installed or ``SB3_OLPOMDP_KERNELS=numpy``."""
    choice = os.environ.get(KERNELS_ENV, "numba")
    if choice not in ("numba", "numpy"):
        raise ValueError(f"{KERNELS_ENV}={choice!r} is not allowed: use 'numba' (compiled, the default) or 'numpy'")
    if choice == "numpy":
        return None
    try:
        from sb3_olpomdp import kernels
    except ImportError:  # numba is not installed: the NumPy closed form
        return None
    return kernels


class CompiledScore(ClosedFormScore):
    """
    :class:`ClosedFormScore`'s draw and score (eq. 2-6) as one compiled call per step for all envs
    (:mod:`sb3_olpomdp.kernels`), with the same generator calls, so the same seed draws the same actions.

    :param policy: The policy; its parameters must already be views into ``theta``
    :param theta: NumPy view of the flat parameter vector
    :param n_envs: Number of environments (one score row each)
    :param rng: Generator for the action draws
    :param kernels: The module :func:`compiled_kernels` returns
    """

    def __init__(
        self, policy: OLPOMDPPolicy, theta: np.ndarray, n_envs: int, rng: np.random.Generator, kernels: ModuleType
    ):
        super().__init__(policy, theta, n_envs, rng)
        self.kernels = kernels
        self.theta = theta
        offsets = _offsets(policy)
        linears = [m for m in policy.mlp_extractor if isinstance(m, nn.Linear)] + [policy.action_net]
        codes = [kernels.activation_code(m) for m in policy.mlp_extractor if not isinstance(m, nn.Linear)]
        codes.append((kernels.IDENTITY, 0.0))  # the linear output layer (Sec. 3.3)
        rows, in_offset = [], 0
        for lin, (code, _) in zip(linears, codes):
            w_off, b_off = offsets[id(lin.weight)][0], offsets[id(lin.bias)][0]
            rows.append((w_off, b_off, lin.in_features, lin.out_features, in_offset, code))
            in_offset += lin.in_features
        #: The layer table of :mod:`sb3_olpomdp.kernels` (``LAYER_COLUMNS``) and each layer's activation parameter
        self.table = np.array(rows, dtype=np.int64)
        self.activation_params = np.array([param for _, param in codes], dtype=np.float32)
        self.work = np.zeros((3, n_envs, in_offset + linears[-1].out_features), dtype=np.float32)
        n_inputs = linears[0].in_features
        self.scale = np.ones(n_inputs, np.float32) if self.obs_scale is None else self.obs_scale.reshape(n_inputs)
        dist = policy.action_dist
        self.n_outputs = linears[-1].out_features
        self.softmax = isinstance(dist, (CategoricalDistribution, MultiCategoricalDistribution))
        self.discrete = isinstance(dist, CategoricalDistribution)
        dims = dist.action_dims if isinstance(dist, MultiCategoricalDistribution) else [self.n_outputs]
        self.block_bounds = np.cumsum([0, *dims]).astype(np.int64)
        self.log_std_offset = offsets[id(policy.log_std)][0] if self.gaussian else 0
        self._no_traces: np.ndarray | None = None
        #: The observations are the network's inputs as they are (a Box, no image scaling); what step draws
        self._flat_box = self.features is None and self.image_scale is None
        self._draw_shape = self._draw(lambda shape, dtype: np.zeros(shape, dtype)).shape
        self._generator_draw = self.rng.standard_normal if self.gaussian else self.rng.random
        # compile the kernel, or load it from the cache, now (the draws are zeros: the generator is not used)
        self._call_kernel(
            np.zeros((n_envs, n_inputs), np.float32), self._draw(np.zeros), self.grad, np.float32(0.0), self.grad
        )

    @staticmethod
    def supports(policy: nn.Module, kernels: ModuleType) -> bool:  # type: ignore[override]
        """Whether ``policy`` is covered by :class:`ClosedFormScore` with activations the kernels know."""
        return ClosedFormScore.supports(policy) and all(
            isinstance(m, nn.Linear) or kernels.activation_code(m) is not None for m in policy.mlp_extractor
        )

    def _draw(self, draw: Callable[..., np.ndarray] | None = None) -> np.ndarray:
        """This step's draws from the generator, as the NumPy path makes them (``draw``: instead of the generator)."""
        if self.softmax:  # one uniform per soft-max, inverted through its CDF
            return (draw or self.rng.random)((self.n_envs, len(self.block_bounds) - 1), dtype=np.float32)
        if self.gaussian:
            return (draw or self.rng.standard_normal)((self.n_envs, self.n_outputs), dtype=np.float32)
        return (draw or self.rng.random)((self.n_envs, self.n_outputs), dtype=np.float32)  # Bernoullis

    def _call_kernel(
        self, x: np.ndarray, draws: np.ndarray, traces: np.ndarray, beta: np.float32, out: np.ndarray
    ) -> tuple[np.ndarray, float]:
        """The actions and the mean entropy over envs; ``beta traces + score`` into ``out``."""
        k = self.kernels
        if self.softmax:
            actions = np.empty(draws.shape, dtype=np.int64)
            entropy = k.softmax_score(
                self.theta,
                self.table,
                self.activation_params,
                x,
                self.scale,
                draws,
                self.block_bounds,
                traces,
                beta,
                out,
                self.work,
                actions,
            )
            return (actions.reshape(self.n_envs) if self.discrete else actions), entropy
        actions = np.empty(draws.shape, dtype=np.float32)
        entropy = k.float_score(
            self.theta,
            self.table,
            self.activation_params,
            x,
            self.scale,
            draws,
            self.gaussian,
            self.log_std_offset,
            traces,
            beta,
            out,
            self.work,
            actions,
        )
        return actions, entropy

    def step(
        self, obs: np.ndarray, traces: np.ndarray, beta: np.float32, next_traces: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Table 1 lines 5 and 7 in one compiled call: the score goes into ``next_traces`` only (not :attr:`grad`)."""
        if self._flat_box:  # a Box of floats: the observations are the inputs (no copy if already float32 rows)
            x = np.ascontiguousarray(obs, dtype=np.float32)
            if x.ndim != 2:
                x = x.reshape(self.n_envs, -1)
        else:
            x = np.ascontiguousarray(self.inputs(obs), dtype=np.float32)
        actions, entropy = self._call_kernel(
            x, self._generator_draw(self._draw_shape, dtype=np.float32), traces, beta, next_traces
        )
        self.entropy_sum += entropy
        return actions, (actions if self._low is None else self.env_actions(actions))

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The draw and the score alone (into :attr:`grad`): :meth:`step` from zero traces."""
        if self._no_traces is None:
            self._no_traces = np.zeros_like(self.grad)
        return self.step(obs, self._no_traces, np.float32(0.0), self.grad)


#: Batch norm in train mode over one value per channel (PyTorch refuses it: the variance of one sample)
_ONE_SAMPLE_BATCH_NORM = (
    "OLPOMDP learns in train mode, as A2C/PPO do, and its batch is one step of every env: with n_envs={n_envs} a "
    "batch-norm layer sees one value per channel, which has no batch variance ({err}). Learn on n_envs >= 2 "
    "(e.g. make_vec_env(env_id, n_envs=2)); A2C/PPO normalise over a rollout's minibatch, which OLPOMDP has not"
)


class AutogradScore(_Score):
    """
    ``grad log mu_u(theta, y)`` from ``torch.autograd``, for policies :class:`ClosedFormScore` does not cover.

    :param policy: Any policy exposing ``get_distribution(obs)`` with one of SB3's categorical, diagonal
        Gaussian, multi-categorical or Bernoulli distributions, on any device
    :param n_envs: Number of environments
    :param rng: Generator for the action draws
    """

    def __init__(self, policy: OLPOMDPPolicy, n_envs: int, rng: np.random.Generator):
        super().__init__(policy, n_envs, rng)
        self.params = list(policy.parameters())

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        obs_tensor, _ = self.policy.obs_to_tensor(obs)
        try:
            dist = self.policy.get_distribution(obs_tensor)
        except ValueError as err:
            if "more than 1 value per channel" not in str(err):
                raise
            raise ValueError(_ONE_SAMPLE_BATCH_NORM.format(n_envs=self.n_envs, err=err)) from None
        actions = sample_distribution(dist, self.rng)
        log_prob = dist.log_prob(th.as_tensor(actions, device=self.policy.device))
        for i in range(self.n_envs):
            grads = th.autograd.grad(log_prob[i], self.params, retain_graph=i < self.n_envs - 1, allow_unused=True)
            self.grad[i] = np.concatenate(
                [
                    (g if g is not None else th.zeros_like(p)).detach().cpu().numpy().reshape(-1)
                    for g, p in zip(grads, self.params)
                ]
            )
        entropy = cast(th.Tensor, dist.entropy())  # None only for distributions OLPOMDP does not make
        self.entropy_sum += float(entropy.mean().detach())
        return actions, self.env_actions(actions)


def make_score_function(
    policy: OLPOMDPPolicy, theta: np.ndarray, n_envs: int, rng: np.random.Generator, closed_form: bool = True
) -> ClosedFormScore | AutogradScore:
    """The closed-form score where the policy allows it (and ``closed_form``), compiled when numba is there (see
    :data:`KERNELS_ENV`); else the autograd one."""
    if closed_form and ClosedFormScore.supports(policy):
        kernels = compiled_kernels()
        if kernels is not None and CompiledScore.supports(policy, kernels):
            return CompiledScore(policy, theta, n_envs, rng, kernels)
        return ClosedFormScore(policy, theta, n_envs, rng)
    return AutogradScore(policy, n_envs, rng)
