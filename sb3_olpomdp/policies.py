"""Stochastic policies for OLPOMDP: ``MlpPolicy``, ``CnnPolicy`` and ``MultiInputPolicy``, as SB3's A2C/PPO have.

The paper's controller (Sec. 3.3, Fig. 1) is a feed-forward network whose hidden layers use ``tanh``
(eq. 12), whose output layer is linear, and whose outputs are exponentiated and normalised into action
probabilities (soft-max, eq. 3). :class:`OLPOMDPPolicy` is that network for any ``Discrete`` action
space; the same MLP with a state-independent log standard deviation (a diagonal Gaussian) for a
``Box`` action space; one soft-max per entry for ``MultiDiscrete`` and one Bernoulli (logit outputs) per
entry for ``MultiBinary`` -- SB3's distributions for each space. :class:`CnnPolicy` and
:class:`MultiInputPolicy` put SB3's ``NatureCNN`` / ``CombinedExtractor`` in front.

The layers are kept as explicit ``nn.Linear`` modules (``mlp_extractor`` for the hidden layers,
``action_net`` for the output layer) so that the closed-form score function of
:mod:`sb3_olpomdp.score_function` can back-propagate through them exactly as eq. (4)-(6) describe.
"""

from __future__ import annotations

from functools import partial
from typing import Any, cast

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
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
    NatureCNN,
)
from stable_baselines3.common.type_aliases import PyTorchObs
from torch import nn

from sb3_olpomdp.optimizer_step import check_optimizer
from sb3_olpomdp.options import INITS, check_init, check_net_arch, check_obs_scale

__all__ = ["INITS", "CnnPolicy", "MlpPolicy", "MultiInputPolicy", "OLPOMDPPolicy", "check_init", "check_obs_scale"]

#: The action spaces and the distribution each gets (SB3's ``make_proba_distribution``), for error messages
ALLOWED_ACTION_SPACES = (
    "Discrete (soft-max policy), Box with finite bounds (diagonal Gaussian), "
    "MultiDiscrete with a 1-D nvec (independent soft-maxes) and MultiBinary with an int n (independent Bernoullis)"
)


class OLPOMDPPolicy(BasePolicy):
    """
    Stochastic MLP policy: soft-max over actions (paper eq. 3), a diagonal Gaussian, independent soft-maxes
    or independent Bernoullis.

    :param observation_space: Observation space
    :param action_space: Action space: ``Discrete`` (soft-max policy), ``Box`` (Gaussian policy),
        ``MultiDiscrete`` (one soft-max per entry) or ``MultiBinary`` (one Bernoulli per entry)
    :param net_arch: Sizes of the hidden layers; the paper's controller is ``[3]`` (Sec. 3.3).
        Defaults to ``[64, 64]`` like SB3's ``MlpPolicy`` (``[]`` after a ``NatureCNN``, like SB3's ``CnnPolicy``).
        A2C/PPO's ``dict(pi=[...], vf=[...])`` and ``dict(pi=[...])`` are taken too: ``pi`` is this network, and
        ``vf`` builds nothing (there is no value function; ``OLPOMDP`` warns once that it is ignored).
    :param activation_fn: Activation of the hidden layers (the paper uses ``nn.Tanh``, eq. 12)
    :param ortho_init: Orthogonal initialisation as in SB3's actor-critic policies
        (gain sqrt(2) for hidden layers, 0.01 for the output layer, so the initial policy is nearly uniform).
        With ``False`` PyTorch's default ``nn.Linear`` initialisation is kept.  Ignored when ``init`` is given.
    :param init: Initial weights, one of :data:`INITS`: ``"ortho"`` (``ortho_init=True``), ``"default"``
        (``ortho_init=False``) or ``"uniform"``: every weight and bias of the network uniform in
        ``[-init_scale, init_scale]``, as libpg (Baxter & Aberdeen's OLPOMDP library) draws them.  None (the
        default) follows ``ortho_init``.  The fused engine draws the same law into the same flat layout.
    :param init_scale: The half-width ``s`` of ``init="uniform"`` (e.g. 1.0); only with ``"uniform"``
    :param log_std_init: Initial log standard deviation of the Gaussian policy (``Box`` actions only)
    :param obs_scale: Fixed per-input factors the (flattened) observation is multiplied by before the first
        layer, e.g. ``[1/20, 1/pi, 1/3, 1/3]`` for URIS (the inputs' typical magnitudes), so that tanh units
        are not saturated by a distance of 28.  ``None`` (the default, the paper) leaves the inputs as they
        are.  A known, constant normalisation: it needs no statistics, so it also works on the fused engine
        (``VecNormalize`` is the adaptive alternative on the SB3 path).
    :param features_extractor_class: Features extractor to use (None: the class's
        :attr:`default_features_extractor_class`, ``FlattenExtractor`` here)
    :param features_extractor_kwargs: Keyword arguments to pass to the features extractor
    :param normalize_images: Whether to divide image observations by 255
    :param optimizer_class: A ``torch.optim`` optimizer class to take OLPOMDP's steps (SB3's ``optimizer_class``):
        it is handed minus the ascent direction ``g_t`` of Table 1 line 8 as the gradient (it minimises) and
        ``learning_rate`` as its ``lr``. None (the default, unlike SB3's policies, whose default is ``th.optim.Adam``)
        keeps OLPOMDP's built-in step rule (``OLPOMDP(step_rule=...)``, Table 1's plain step by default).
        :meth:`make_optimizer` builds it as :attr:`optimizer`, as SB3's policies do in ``_build``.
    :param optimizer_kwargs: Keyword arguments of the optimizer, except ``lr``; as in SB3's ``ActorCriticPolicy``,
        None gives ``th.optim.Adam`` ``eps=1e-5``. Only with ``optimizer_class``.
    """

    #: The features extractor when none is given (SB3's for each policy alias)
    default_features_extractor_class: type[BaseFeaturesExtractor] = FlattenExtractor
    #: The fixed input scale of ``obs_scale`` (a buffer registered in ``__init__``), or None
    obs_scale_factors: th.Tensor | None

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.Tanh,
        ortho_init: bool = True,
        log_std_init: float = 0.0,
        obs_scale: list[float] | None = None,
        init: str | None = None,
        init_scale: float | None = None,
        features_extractor_class: type[BaseFeaturesExtractor] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] | None = None,
        optimizer_kwargs: dict[str, Any] | None = None,
    ):
        features_extractor_class = features_extractor_class or self.default_features_extractor_class
        optimizer_kwargs = check_optimizer(optimizer_class, optimizer_kwargs)
        super().__init__(
            observation_space,
            action_space,
            features_extractor_class=features_extractor_class,
            features_extractor_kwargs=features_extractor_kwargs,
            normalize_images=normalize_images,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
        )
        #: The ``torch.optim`` optimizer taking the steps (:meth:`make_optimizer`), or None for the built-in rule
        self.optimizer: th.optim.Optimizer | None = None  # type: ignore[assignment]
        if net_arch is None:  # SB3's defaults: the action head right on NatureCNN's 512 features, else [64, 64]
            net_arch = [] if features_extractor_class is NatureCNN else [64, 64]
        self.net_arch = check_net_arch(net_arch)  # A2C/PPO's dict forms: the pi part
        self.activation_fn = activation_fn
        self.ortho_init = ortho_init
        if init is None:
            init = "ortho" if ortho_init else "default"
        self.init, self.init_scale = check_init(init, init_scale)
        self.log_std_init = log_std_init

        self.features_extractor = self.make_features_extractor()
        self.features_dim = self.features_extractor.features_dim
        self.obs_scale = check_obs_scale(obs_scale, self.features_dim)
        # a buffer, not a parameter: saved with the policy, never updated
        self.register_buffer(
            "obs_scale_factors",
            None if self.obs_scale is None else th.tensor(self.obs_scale, dtype=th.float32),
        )

        layers: list[nn.Module] = []
        last = self.features_dim
        for size in self.net_arch:
            layers += [nn.Linear(last, size), activation_fn()]
            last = size
        # Hidden layers of Fig. 1; the output layer is linear (Sec. 3.3)
        self.mlp_extractor = nn.Sequential(*layers)

        self.action_dist: Distribution
        if isinstance(action_space, spaces.Discrete):
            self.action_dist = CategoricalDistribution(int(action_space.n))
            self.action_net = nn.Linear(last, int(action_space.n))
        elif isinstance(action_space, spaces.Box):
            self.action_dist = DiagGaussianDistribution(get_action_dim(action_space))
            self.action_net = nn.Linear(last, get_action_dim(action_space))
            self.log_std = nn.Parameter(th.full((get_action_dim(action_space),), float(log_std_init)))
        elif isinstance(action_space, spaces.MultiDiscrete) and action_space.nvec.ndim == 1:
            self.action_dist = MultiCategoricalDistribution([int(n) for n in action_space.nvec])
            self.action_net = nn.Linear(last, int(action_space.nvec.sum()))
        elif isinstance(action_space, spaces.MultiBinary) and isinstance(action_space.n, (int, np.integer)):
            self.action_dist = BernoulliDistribution(int(action_space.n))
            self.action_net = nn.Linear(last, int(action_space.n))
        else:
            raise ValueError(
                f"OLPOMDPPolicy does not support the action space {action_space}: allowed are {ALLOWED_ACTION_SPACES}"
            )

        self._init_network()

    def _init_network(self) -> None:
        """Draw theta_0 (Table 1, line 1) as :attr:`init` says (``"default"``: ``nn.Linear``'s own draw, kept)."""
        if self.init == "ortho":
            for module in self.mlp_extractor:
                if isinstance(module, nn.Linear):
                    self.init_weights(module, gain=float(np.sqrt(2)))
            self.init_weights(self.action_net, gain=0.01)
        elif self.init == "uniform":
            scale = cast(float, self.init_scale)  # a number with "uniform" (check_init)
            for module in (*self.mlp_extractor, self.action_net):
                if isinstance(module, nn.Linear):
                    nn.init.uniform_(module.weight, -scale, scale)
                    nn.init.uniform_(module.bias, -scale, scale)

    def make_features_extractor(self) -> BaseFeaturesExtractor:
        """
        SB3's features extractor; with ``ortho_init`` its layers get SB3's orthogonal initialisation with gain
        sqrt(2), as in SB3's ``ActorCriticPolicy`` (``FlattenExtractor`` has no parameters: nothing changes).
        """
        extractor = super().make_features_extractor()
        if self.ortho_init:
            extractor.apply(partial(self.init_weights, gain=float(np.sqrt(2))))
        return extractor

    @property
    def is_gaussian(self) -> bool:
        """Whether this is the Gaussian (``Box`` action) variant."""
        return isinstance(self.action_dist, DiagGaussianDistribution)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            dict(
                net_arch=self.net_arch,
                activation_fn=self.activation_fn,
                ortho_init=self.ortho_init,
                init=self.init,
                init_scale=self.init_scale,
                log_std_init=self.log_std_init,
                obs_scale=self.obs_scale,
            )
        )
        data.update(
            features_extractor_class=self.features_extractor_class,
            features_extractor_kwargs=self.features_extractor_kwargs,
        )
        if self.optimizer_class is not None:
            data.update(optimizer_class=self.optimizer_class, optimizer_kwargs=self.optimizer_kwargs)
        return data

    def make_optimizer(self, learning_rate: float) -> th.optim.Optimizer | None:
        """
        Build :attr:`optimizer` over ``parameters()`` (in their order, the flat layout of ``theta``), as SB3's
        policies build theirs in ``_build``; None (and nothing built) without ``optimizer_class``.

        :param learning_rate: The initial ``lr`` (OLPOMDP sets it to ``learning_rate`` at every step)
        :return: The optimizer, or None
        """
        if self.optimizer_class is None:
            self.optimizer = None
        else:
            # (torch's stubs type the class as the Optimizer base, whose signature has no lr; its optimizers have one)
            self.optimizer = self.optimizer_class(  # type: ignore[call-arg]
                self.parameters(), lr=learning_rate, **self.optimizer_kwargs
            )
        return self.optimizer

    def extract_features(self, obs: PyTorchObs, features_extractor: BaseFeaturesExtractor | None = None) -> th.Tensor:
        """The features extractor's output times ``obs_scale`` (if set): the input ``y`` of Fig. 1."""
        features = super().extract_features(obs, features_extractor or self.features_extractor)
        if self.obs_scale_factors is not None:
            features = features * self.obs_scale_factors
        return features

    def action_logits(self, obs: PyTorchObs) -> th.Tensor:
        """Network outputs ``o`` of Fig. 1: soft-max logits, or the Gaussian mean."""
        features = self.extract_features(obs, self.features_extractor)
        return self.action_net(self.mlp_extractor(features))

    def get_distribution(self, obs: PyTorchObs) -> Distribution:
        """
        The action distribution ``mu(theta, y)`` at the given observations.

        :param obs: Observations (already a tensor, as in SB3's policies)
        :return: SB3's distribution for the action space: ``CategoricalDistribution`` (eq. 3),
            ``DiagGaussianDistribution``, ``MultiCategoricalDistribution`` or ``BernoulliDistribution``
        """
        out = self.action_logits(obs)
        if self.is_gaussian:
            return self.action_dist.proba_distribution(out, self.log_std)
        return self.action_dist.proba_distribution(action_logits=out)

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self.get_distribution(observation).get_actions(deterministic=deterministic)

    def flatten_parameters(self) -> th.Tensor:
        """
        Store every parameter as a view into one flat tensor ``theta`` (in ``parameters()`` order) and return it.

        OLPOMDP updates ``theta`` and the traces ``z`` as whole vectors (Table 1, lines 7-8), so keeping the
        parameters contiguous turns each update into one vector operation.
        Each call copies the current values into a fresh flat tensor and re-points the parameters at it.
        """
        params = list(self.parameters())
        numel = [p.numel() for p in params]
        flat = th.cat([p.data.reshape(-1) for p in params])
        offset = 0
        for p, n in zip(params, numel):
            p.data = flat[offset : offset + n].view_as(p.data)
            offset += n
        return flat


class CnnPolicy(OLPOMDPPolicy):
    """
    :class:`OLPOMDPPolicy` on images: SB3's ``NatureCNN`` features extractor, then the hidden layers and the
    action head. As in SB3's ``CnnPolicy``, images are divided by 255 (``normalize_images``), must be
    channel-first (``OLPOMDP`` wraps an env with channel-last images in ``VecTransposeImage``, as every SB3
    algorithm does), and the default ``net_arch`` is ``[]`` (the action head sits on the CNN's 512 features).

    :param observation_space: Observation space (an image ``Box``)
    :param action_space: Action space
    :param features_extractor_class: Features extractor to use (``NatureCNN`` by default)
    :param kwargs: Every other argument of :class:`OLPOMDPPolicy`
    """

    default_features_extractor_class = NatureCNN


class MultiInputPolicy(OLPOMDPPolicy):
    """
    :class:`OLPOMDPPolicy` on ``Dict`` observations: SB3's ``CombinedExtractor`` (a ``NatureCNN`` for each image
    entry, a flatten for the others, concatenated), then the hidden layers (default ``[64, 64]``) and the action
    head, as SB3's ``MultiInputPolicy``.

    :param observation_space: Observation space (a ``Dict``)
    :param action_space: Action space
    :param features_extractor_class: Features extractor to use (``CombinedExtractor`` by default)
    :param kwargs: Every other argument of :class:`OLPOMDPPolicy`
    """

    default_features_extractor_class = CombinedExtractor


MlpPolicy = OLPOMDPPolicy
