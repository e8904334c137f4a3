"""OLPOMDP: Baxter & Bartlett's online direct policy search with an eligibility trace, as an SB3 algorithm."""

from __future__ import annotations

import io
import math
import os
import pathlib
import sys
import time
import warnings
from collections.abc import Callable, Iterable, Mapping
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm, maybe_make_env
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import recursive_getattr, save_to_zip_file
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import get_device, safe_mean

from sb3_olpomdp import model_file
from sb3_olpomdp.optimizer_step import OptimizerStep, check_optimizer
from sb3_olpomdp.options import ALGORITHM_OPTIONS, BASELINES, OLPOMDPOptions, check_net_arch
from sb3_olpomdp.policies import ALLOWED_ACTION_SPACES, CnnPolicy, MlpPolicy, MultiInputPolicy, OLPOMDPPolicy
from sb3_olpomdp.score_function import CompiledScore, make_score_function
from sb3_olpomdp.step_rules import SGD, StepRule, make_step_rule

SelfOLPOMDP = TypeVar("SelfOLPOMDP", bound="OLPOMDP")

__all__ = ["BASELINES", "OLPOMDP", "ForeignPolicyError", "NonFiniteError", "ascent_direction_function"]
SUPPORTED_ACTION_SPACES = (spaces.Discrete, spaces.Box, spaces.MultiDiscrete, spaces.MultiBinary)
#: Observation spaces, as SB3's policies take them: these, or a (not nested) Dict of them
SUPPORTED_OBSERVATION_SPACES = (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)


class NonFiniteError(FloatingPointError, ValueError):
    """A reward or the policy parameters became NaN or infinite during learning.

    Also a ``ValueError``, as SB3's own NaN errors are (a torch distribution given NaN parameters raises one): so
    rl-zoo3's optuna objective prunes a trial whose sampled hyperparameters make OLPOMDP diverge, as it prunes
    PPO's, and the study goes on."""


class ForeignPolicyError(ValueError):
    """A policy class that is not an :class:`OLPOMDPPolicy` (e.g. loading a zip saved by PPO)."""

    def __init__(self, policy: type | str):
        self.policy_name = policy if isinstance(policy, str) else f"{policy.__module__}.{policy.__qualname__}"
        super().__init__(
            f"policy={self.policy_name} is not allowed: OLPOMDP takes 'MlpPolicy', 'CnnPolicy', 'MultiInputPolicy' "
            "or a subclass of sb3_olpomdp.OLPOMDPPolicy"
        )


def check_options(
    policy_kwargs: Mapping[str, Any] | None,
    *,
    step_rule: str | None,
    step_rule_kwargs: Any,
    closed_form: Any,
    warn: bool = False,
    **algorithm: Any,
) -> OLPOMDPOptions:
    """
    Every option of ``OLPOMDP(...)`` checked, as ``__init__`` and ``load`` check them; ``ValueError`` naming what
    is wrong.

    :param policy_kwargs: The policy's keyword arguments (``net_arch``, ``optimizer_class``, ...)
    :param step_rule: The built-in step rule, or None (``"sgd"``, or the torch optimizer if one is named)
    :param step_rule_kwargs: Its keyword arguments
    :param closed_form: The score switch (a bool)
    :param warn: Give the warnings of the options (a ``vf`` part of ``net_arch``): once, where they are first read
    :param algorithm: ``learning_rate``, ``beta``, ``baseline``, ``baseline_rate``, ``trace_reset``
    :return: The options (with ``step_rule="sgd"`` when a torch optimizer takes the steps)
    """
    if not isinstance(closed_form, (bool, np.bool_)):
        raise ValueError(f"closed_form={closed_form!r} is not allowed: use True or False")
    if policy_kwargs is not None and not isinstance(policy_kwargs, Mapping):
        raise ValueError(f"policy_kwargs={policy_kwargs!r} is not allowed: use None or a dict")
    policy_kwargs = dict(policy_kwargs or {})
    optimizer_class = policy_kwargs.get("optimizer_class")
    check_optimizer(optimizer_class, policy_kwargs.get("optimizer_kwargs"))
    if optimizer_class is not None and (step_rule is not None or step_rule_kwargs is not None):
        raise ValueError(
            f"step_rule={step_rule!r} (step_rule_kwargs={step_rule_kwargs!r}) and policy_kwargs "
            f"optimizer_class={getattr(optimizer_class, '__name__', optimizer_class)} are not allowed together: "
            "one of them takes the step -- the built-in rule (step_rule='sgd', 'adam' or 'rmsprop', with "
            "step_rule_kwargs) or the torch optimizer (optimizer_class, with optimizer_kwargs)"
        )
    if not warn and "net_arch" in policy_kwargs:
        policy_kwargs["net_arch"] = check_net_arch(policy_kwargs["net_arch"])  # the pi sizes: no warning again
    return OLPOMDPOptions.from_sb3_kwargs(
        policy_kwargs,
        step_rule="sgd" if step_rule is None else step_rule,
        step_rule_kwargs=step_rule_kwargs,
        **algorithm,
    )


def _optimizer_class(policy_kwargs: Mapping[str, Any] | None) -> type[th.optim.Optimizer] | None:
    return (policy_kwargs or {}).get("optimizer_class")


def _check_memory(n_envs: int, n_params: int) -> None:
    """Refuse traces that cannot fit: ``n_envs x n_params`` float32, three copies (``z``, the next ``z``, the
    score), against the machine's physical memory."""
    needed = 3 * 4 * int(n_envs) * int(n_params)
    try:
        available = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):  # no sysconf (Windows): NumPy's MemoryError decides
        return
    if needed > available:
        raise ValueError(
            f"n_envs={n_envs} is not allowed with {n_params} parameters: the traces would need "
            f"{needed / 2**30:.3g} GiB, more than this machine's {available / 2**30:.3g} GiB of memory"
        )


class OLPOMDP(BaseAlgorithm):
    """
    OLPOMDP: online direct policy-gradient search with an eligibility trace.

    Baxter & Bartlett, "Direct gradient-based reinforcement learning" (1999/2000); as used by
    El-Fakdi, Carreras & Ridao, "Direct gradient-based reinforcement learning for robot behavior learning"
    (Table 1, eq. 2-7). At every environment step, for each environment ``i``::

        u_t ~ mu(theta, y_t)                                   (Table 1, line 5)
        z_i <- beta * z_i + grad mu_u(theta, y_t) / mu_u(theta, y_t)   (line 7, eq. 2)
        theta <- theta + alpha_t * sum_i r_i(t+1) * z_i        (line 8, eq. 7)

    With one environment this is exactly Table 1. There is no value function and no rollout buffer: ``theta`` is
    updated in place after every step, by a built-in step rule (``step_rule``) or, given SB3's
    ``policy_kwargs=dict(optimizer_class=..., optimizer_kwargs=...)``, by any ``torch.optim`` optimizer, handed
    ``-g_t`` as its gradient. For MLP policies the score ``grad log mu`` is computed in closed form (eq. 4-6);
    other policies (features extractors with batch norm or dropout among them) fall back to autograd. As in
    A2C/PPO the policy is in train mode while it learns (batch-norm statistics updated, dropout active for the
    sampled actions and their score) and in eval mode in ``predict``.

    :param policy: The policy model to use: ``"MlpPolicy"``, ``"CnnPolicy"`` (SB3's ``NatureCNN`` in front),
        ``"MultiInputPolicy"`` (``Dict`` observations, SB3's ``CombinedExtractor``) or a subclass of
        :class:`OLPOMDPPolicy`. The paper's controller is ``"MlpPolicy"`` with ``policy_kwargs=dict(net_arch=[3])``
        (4 inputs, 3 tanh hidden units, 4 soft-max outputs).
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: The step size ``alpha`` of Table 1 line 8 (``gamma`` in eq. 7), a positive float or an
        SB3 schedule (a function of the progress remaining, from 1 to 0). The paper's best is ``1e-5``.
    :param beta: The trace discount ``beta`` in [0, 1) of Table 1 line 7; it sets the bias/variance
        trade-off of the gradient estimate. The paper's best is ``0.999``.
    :param trace_reset: Zero an environment's trace when its episode ends. Off by default: the paper's task
        is continuing and the trace runs across resets.
    :param baseline: ``None`` (Table 1 as printed) or ``"average"``: OLGARB (Weaver & Tao, "The optimal reward
        baseline for gradient-based reinforcement learning", 2001), which uses ``r - b`` in line 8 with ``b`` a
        running average of the rewards seen so far. The expected update is unchanged; its variance drops.
    :param baseline_rate: How ``b`` is averaged: ``None`` for the plain running mean of all rewards
        (``b <- b + (r - b) / t``), or a rate ``kappa`` in (0, 1] for an exponential average
        (``b <- b + kappa (r - b)``)
    :param step_rule: How the ascent direction ``g_t = sum_i (r_i - b) z_i`` becomes a step: ``"sgd"``
        (Table 1 line 8: ``alpha g_t``), or the adaptive per-parameter ``"adam"`` or ``"rmsprop"``. None (the
        default) is ``"sgd"``, unless ``policy_kwargs`` has an ``optimizer_class``, which then takes the step
        (SB3's policies default to Adam; OLPOMDP's default is the paper's plain step, and an optimizer is used
        only when named). ``step_rule`` and ``optimizer_class`` together are a ``ValueError``.
    :param step_rule_kwargs: Keyword arguments of the step rule (``beta1``, ``beta2``, ``eps`` for Adam;
        ``rho``, ``eps`` for RMSprop); a torch optimizer takes ``policy_kwargs``' ``optimizer_kwargs`` instead
    :param closed_form: Compute the score ``grad log mu`` of MLP policies in closed form (eq. 4-6), which is
        several times faster than autograd; ``False`` forces the autograd path (the same numbers, for checking).
        Policies the closed form does not cover always use autograd. The closed form is compiled with numba
        (:mod:`sb3_olpomdp.kernels`, at the start of ``learn``, cached on disk); ``SB3_OLPOMDP_KERNELS=numpy`` in
        the environment, or numba missing, gives the same numbers from NumPy, more slowly.
    :param policy_kwargs: Additional arguments to be passed to the policy on creation, as for A2C/PPO:
        ``net_arch`` (a list, or ``dict(pi=..., vf=...)``, whose ``pi`` is the policy network: a ``vf`` part warns
        once that OLPOMDP has no value function), ``activation_fn``, ``ortho_init``, ``features_extractor_class``,
        ``optimizer_class`` / ``optimizer_kwargs`` (a ``torch.optim`` optimizer whose ``lr`` is ``learning_rate``), ...
    :param stats_window_size: Window size for the rollout logging, specifying the number of episodes to average
        the reported success rate, mean episode length, and mean reward over
    :param tensorboard_log: The log location for TensorBoard (if None, no logging)
    :param seed: Seed for the pseudo random generators (network initialisation and action draws)
    :param verbose: Verbosity level: 0 no output, 1 info, 2 debug
    :param device: Device for the policy (``"auto"``, ``"cpu"``, ``"cuda"``, a ``th.device``), resolved with SB3's
        ``get_device`` (``"auto"`` and ``"cuda"`` fall back to the CPU when CUDA is unavailable). The closed-form
        score needs the policy on the CPU: elsewhere the score comes from autograd on that device and theta is
        copied to it after every update, which is slower for an MLP (a warning says so, as SB3's PPO does).
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": MlpPolicy,
        "CnnPolicy": CnnPolicy,
        "MultiInputPolicy": MultiInputPolicy,
    }
    policy: OLPOMDPPolicy
    policy_class: type[OLPOMDPPolicy]

    def __init__(
        self,
        policy: str | type[OLPOMDPPolicy],
        env: GymEnv | str | None,
        learning_rate: float | Schedule = 1e-4,
        beta: float = 0.99,
        trace_reset: bool = False,
        baseline: str | None = None,
        baseline_rate: float | None = None,
        step_rule: str | None = None,
        step_rule_kwargs: dict[str, Any] | None = None,
        closed_form: bool = True,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        seed: int | None = None,
        verbose: int = 0,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        if isinstance(policy, type) and not issubclass(policy, OLPOMDPPolicy):
            raise ForeignPolicyError(policy)
        # every option checked once (OLPOMDPOptions), before the env and the policy are built
        options = check_options(
            policy_kwargs,
            learning_rate=learning_rate,
            beta=beta,
            baseline=baseline,
            baseline_rate=baseline_rate,
            trace_reset=trace_reset,
            step_rule=step_rule,
            step_rule_kwargs=step_rule_kwargs,
            closed_form=closed_form,
            warn=True,
        )
        if _optimizer_class(policy_kwargs) is None:
            step_rule = options.step_rule  # None is Table 1's plain step
        _check_device(device)
        if env is not None:
            env = maybe_make_env(env, verbose)
            _check_spaces(env.observation_space, env.action_space)
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            support_multi_env=True,
            seed=seed,
        )
        self._maybe_recommend_cpu()
        self.beta, self.trace_reset, self.baseline = options.beta, options.trace_reset, options.baseline
        self.baseline_rate, self.step_rule, self.step_rule_kwargs = baseline_rate, step_rule, step_rule_kwargs
        self.closed_form = closed_form
        #: The reward baseline b (OLGARB) and the number of steps averaged into it
        self.baseline_value = 0.0
        self._baseline_count = 0
        self._step_rule: StepRule | None = None
        #: Eligibility traces ``z``, one row per env, laid out like the flat parameter vector
        self.traces: np.ndarray | None = None
        self._rng: np.random.Generator | None = None
        self._n_episodes_at_dump = 0
        if _init_setup_model:
            self._setup_model()

    @property
    def options(self) -> OLPOMDPOptions:
        """This model's learning rule and policy options as one :class:`~sb3_olpomdp.options.OLPOMDPOptions`
        (what ``FusedOLPOMDP.from_options`` takes); a ``ValueError`` when a torch optimizer takes the steps."""
        optimizer_class = _optimizer_class(self.policy_kwargs)
        if optimizer_class is not None:
            raise ValueError(
                f"this model's steps are taken by {optimizer_class.__name__} (policy_kwargs "
                "optimizer_class), which OLPOMDPOptions has no step rule for: it has 'sgd', 'adam' and 'rmsprop'"
            )
        algorithm = {name: getattr(self, name) for name in ALGORITHM_OPTIONS}
        return check_options(self.policy_kwargs, closed_form=self.closed_form, **algorithm)

    def _check_state(self) -> None:
        """Check what this model holds -- on ``load`` what the file gave -- as ``__init__`` checks its arguments.

        One exception: ``learning_rate`` 0, with which rl-zoo3's ``enjoy`` loads a model to predict only."""
        algorithm = {name: getattr(self, name) for name in ALGORITHM_OPTIONS}
        rate = self.learning_rate(1.0) if callable(self.learning_rate) else self.learning_rate
        if isinstance(rate, (int, float)) and not isinstance(rate, bool) and rate == 0:
            algorithm["learning_rate"] = 1.0  # a zero step size moves nothing: the other options are checked
        check_options(self.policy_kwargs, closed_form=self.closed_form, **algorithm)
        _check_spaces(self.observation_space, self.action_space)
        n_envs = self.n_envs
        if not isinstance(n_envs, (int, np.integer)) or isinstance(n_envs, bool) or n_envs < 1:
            raise ValueError(f"n_envs={n_envs!r} is not allowed: it must be a whole number >= 1")
        traces = self.traces
        if traces is not None and not (
            isinstance(traces, np.ndarray) and traces.dtype == np.float32 and traces.ndim == 2
        ):
            raise ValueError(f"traces={type(traces).__name__} is not allowed: they must be a 2-D float32 array")

    def _setup_model(self) -> None:
        self._check_state()
        self._setup_lr_schedule()
        loaded_rng = self._rng
        self.set_random_seed(self.seed)
        if loaded_rng is not None:  # keep the generator state restored by ``load``
            self._rng = loaded_rng
        elif self._rng is None:
            self._rng = np.random.default_rng(self.seed)
        self.policy = self.policy_class(self.observation_space, self.action_space, **self.policy_kwargs)
        self.policy = self.policy.to(self.device)
        n_params = sum(p.numel() for p in self.policy.parameters())
        shape = (self.n_envs, n_params)
        if self.traces is None or self.traces.shape != shape:
            _check_memory(self.n_envs, n_params)  # before the traces are asked for
        if self.traces is not None and self.traces.shape != shape:
            warnings.warn(
                f"OLPOMDP: the stored traces have shape {self.traces.shape} but this model needs {shape} "
                f"(n_envs={self.n_envs}); the traces are reset to zero"
            )
            self.traces = None
        if self.traces is None:
            self.traces = np.zeros(shape, dtype=np.float32)  # Table 1, line 2: z_0 = 0
        if self.policy.make_optimizer(float(self.lr_schedule(1.0))) is not None:
            self._step_rule = None  # policy_kwargs optimizer_class takes the steps
        elif self._step_rule is None or self._step_rule.n_params != n_params or self._step_rule.name != self.step_rule:
            # a name without optimizer_class (__init__ takes check_options's)
            self._step_rule = make_step_rule(cast(str, self.step_rule), n_params, self.step_rule_kwargs)

    def _maybe_recommend_cpu(self) -> None:
        """Warn, as SB3's A2C/PPO do, when an MLP policy is put off the CPU: it loses the closed-form score."""
        if self.device.type != "cpu" and self.policy_class is MlpPolicy:
            warnings.warn(
                f"You are trying to run OLPOMDP with MlpPolicy on {self.device}. The closed-form score (eq. 4-6) "
                f"needs the policy on the CPU, so on {self.device} every step's score comes from autograd and the "
                "parameters are copied to the device after every update: about 10x slower than on the CPU. "
                "Pass device='cpu' (or export CUDA_VISIBLE_DEVICES=) to use the CPU.",
                UserWarning,
            )

    def save(
        self,
        path: str | pathlib.Path | io.BufferedIOBase,
        exclude: Iterable[str] | None = None,
        include: Iterable[str] | None = None,
    ) -> None:
        """
        SB3's ``save``, with OLPOMDP's own values written as JSON, not pickled (:mod:`sb3_olpomdp.model_file`):
        a model whose ``learning_rate`` is a number or one of SB3's schedule classes, with OLPOMDP's policies,
        torch activations, SB3's features extractors and any ``torch.optim`` optimizer, saves without a pickle,
        so :meth:`load` needs no trust in it. Anything else (a schedule that is a function, a custom class) SB3
        pickles as before.

        :param path: Path to the file where the model should be saved
        :param exclude: Names of attributes to exclude in addition to the default ones
        :param include: Names of attributes that might be excluded but should be included anyway
        """
        data = self.__dict__.copy()
        excluded = set(exclude or []).union(self._excluded_save_params())
        excluded = excluded.difference(include or [])
        state_dicts_names, torch_variable_names = self._get_torch_save_params()
        excluded.update(name.split(".")[0] for name in state_dicts_names + torch_variable_names)
        for name in excluded:
            data.pop(name, None)
        pytorch_variables = {name: recursive_getattr(self, name) for name in torch_variable_names}
        save_to_zip_file(
            path, data=model_file.encode_data(data), params=self.get_parameters(), pytorch_variables=pytorch_variables
        )

    @classmethod
    def load(
        cls: type[SelfOLPOMDP],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        trust_pickled: bool = False,
        **kwargs: Any,
    ) -> SelfOLPOMDP:
        """
        SB3's ``load``, which refuses to unpickle what it does not trust and checks what it loads.

        OLPOMDP's :meth:`save` writes no pickle for its own values. A zip whose ``data`` holds pickled
        (``:serialized:``) entries -- one saved by SB3's algorithms, or a model with a schedule function or a custom
        class -- could run any code when unpickled, so it is refused, before anything is unpickled, unless
        ``trust_pickled=True`` or ``custom_objects`` replaces every such entry (as SB3's ``custom_objects`` does).
        The hyperparameters read (``beta``, ``step_rule``, ``n_envs``, ``policy_kwargs``, ...) are then checked as
        ``__init__`` checks its arguments, before the policy and the traces are built. Every refusal is a one-line
        ``ValueError`` naming the file; a zip saved by another algorithm (e.g. ``PPO``) says so.

        :param path: Path to the file (or a file-like) to load the model from
        :param env: The new environment to run the loaded model on (None: use the saved spaces)
        :param device: Device on which the policy should be loaded (resolved as in the constructor)
        :param custom_objects: Objects to replace on load, as in SB3 (an entry given here is not unpickled)
        :param print_system_info: Print the system info of the saved model and the current one
        :param force_reset: Force a call to ``reset()`` before training
        :param trust_pickled: Unpickle the zip's pickled entries (only for a file you trust: a pickle runs code)
        :param kwargs: Attributes to change in the loaded model
        :return: The loaded model
        """
        where = f"OLPOMDP.load({str(path)!r})"
        try:
            raw, content = model_file.read_data(path)
            foreign = model_file.foreign_policy(raw)
            pickled = model_file.pickled_entries(raw, custom_objects)
            if foreign is not None and not trust_pickled:
                raise ForeignPolicyError(foreign)
            if pickled and not trust_pickled:
                given = ", ".join(f"{name!r}: ..." for name in pickled)
                raise ValueError(
                    f"the zip holds pickled entries {pickled}, and unpickling runs whatever code the file's author "
                    "put in them; nothing was unpickled. If you trust the file, load it with trust_pickled=True, "
                    f"or give these entries yourself with custom_objects={{{given}}}"
                )
            decoded = model_file.decode_data(raw, skip=custom_objects)
            return super().load(
                content, env, device, {**decoded, **(custom_objects or {})}, print_system_info, force_reset, **kwargs
            )
        except ForeignPolicyError as err:
            raise ValueError(
                f"{where}: this zip was saved by another algorithm (its policy is "
                f"{err.policy_name}, not an OLPOMDPPolicy); load it with the class that saved it, e.g. PPO.load"
            ) from None
        except ValueError as err:
            raise ValueError(f"{where}: {err}") from None

    def set_random_seed(self, seed: int | None = None) -> None:
        """Seed Python, NumPy, PyTorch, the action space, and the generator OLPOMDP draws its actions from."""
        super().set_random_seed(seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)

    def _excluded_save_params(self) -> list[str]:
        # lr_schedule is rebuilt from learning_rate by _setup_model
        return [*super()._excluded_save_params(), "_score", "_theta", "lr_schedule"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        state_dicts, variables = super()._get_torch_save_params()
        if getattr(self.policy, "optimizer", None) is not None:  # as SB3's A2C/PPO save theirs
            state_dicts = [*state_dicts, "policy.optimizer"]
        return state_dicts, variables

    def learn(
        self: SelfOLPOMDP,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int | None = 4,
        tb_log_name: str = "OLPOMDP",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfOLPOMDP:
        """
        Run Table 1 for ``total_timesteps`` environment steps (summed over envs).

        :param total_timesteps: The number of env steps to train on; a multiple of ``n_envs``
            (every env takes ``total_timesteps / n_envs`` steps, and learning stops exactly there)
        :param callback: Callback(s) called after every env step; returning False stops learning
        :param log_interval: Dump the logs every ``log_interval`` finished episodes (None: only at the end)
        :param tb_log_name: The name of the run for TensorBoard logging
        :param reset_num_timesteps: Whether to reset the current timestep number (used in logging)
        :param progress_bar: Display a progress bar using tqdm and rich
        :return: The trained model
        """
        if isinstance(total_timesteps, bool) or int(total_timesteps) != total_timesteps or total_timesteps < 0:
            raise ValueError(f"total_timesteps={total_timesteps!r} is not allowed: it must be a whole number >= 0")
        total_timesteps = int(total_timesteps)
        if total_timesteps % self.n_envs != 0:
            raise ValueError(
                f"total_timesteps={total_timesteps} is not allowed with n_envs={self.n_envs}: "
                f"it must be a multiple of n_envs, e.g. {total_timesteps - total_timesteps % self.n_envs}"
            )
        if log_interval is not None and log_interval <= 0:
            log_interval = None
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        self._n_episodes_at_dump = self._episode_num
        self._setup_step()
        self._start_stats()
        callback.on_training_start(locals(), globals())
        if self.num_timesteps < total_timesteps:
            self._run(total_timesteps, callback, log_interval)
        self.dump_logs()
        callback.on_training_end()
        return self

    def _setup_step(self) -> None:
        """Point the parameters at one flat vector ``theta`` and build this ``learn``'s score function (Table 1 lines
        5 and 7). Compiled kernels are compiled, or loaded from their cache, here: before the callbacks' clock."""
        assert self._rng is not None and self.traces is not None
        self._theta = self.policy.flatten_parameters()
        theta = self._theta.cpu().numpy() if self._theta.device.type != "cpu" else self._theta.numpy()
        self._score = make_score_function(self.policy, theta, self.n_envs, self._rng, self.closed_form)
        if isinstance(self._score, CompiledScore) and type(self._step_rule) is SGD:
            no_signal, zeros = np.zeros(self.n_envs, np.float32), np.zeros_like(self.traces)
            self._score.kernels.sgd_step(theta.copy(), zeros, no_signal, 0.0, np.empty_like(theta))

    def _run(self, total_timesteps: int, callback: BaseCallback, log_interval: int | None) -> None:
        """The loop of Table 1 (lines 3-9), one iteration per vectorised env step."""
        assert self.env is not None and self.traces is not None and self._rng is not None
        # on the CPU theta is a NumPy view of the parameters; elsewhere a host copy, copied to them after each update
        on_device = self._theta.device.type != "cpu"
        theta = self._theta.cpu().numpy() if on_device else self._theta.numpy()
        traces = self.traces
        next_traces = np.empty_like(traces)  # line 7 is computed here, adopted once the step proves finite
        score = self._score
        env, beta, n_envs = self.env, np.float32(self.beta), self.n_envs
        constant_lr = isinstance(self.learning_rate, (int, float))
        alpha = float(self.lr_schedule(self._current_progress_remaining))
        step_rule = self._step_rule
        optimizer, params = self.policy.optimizer, list(self.policy.parameters())
        optimizer_step = None if optimizer is None else OptimizerStep(optimizer, params, self._theta)
        assert (step_rule is None) != (optimizer_step is None)
        built_in = cast(StepRule, step_rule)  # the rule of the steps no optimizer takes (the last branch below)
        # line 8 as printed (SGD) with the compiled score: compiled too (sb3_olpomdp.kernels.sgd_step)
        compiled_sgd = score.kernels.sgd_step if isinstance(score, CompiledScore) and type(step_rule) is SGD else None
        direction = np.empty_like(theta)
        ascent_direction = ascent_direction_function(*traces.shape)
        use_baseline = self.baseline is not None
        self.policy.set_training_mode(True)  # as A2C/PPO learn: batch-norm statistics updated, dropout on
        callback.on_rollout_start()
        while self.num_timesteps < total_timesteps:
            if not constant_lr:
                self._update_current_progress_remaining(self.num_timesteps, total_timesteps)
                alpha = float(self.lr_schedule(self._current_progress_remaining))
            self._last_alpha = alpha
            # set by _setup_learn; a dict (MultiInputPolicy) only AutogradScore gets, which hands it to obs_to_tensor
            obs = cast(np.ndarray, self._last_obs)
            _check_finite_obs(obs, self.num_timesteps)
            # Lines 4-5: observe y_t and draw u_t ~ mu(theta, y_t); line 7, which needs no reward:
            # z_{t+1} = beta z_t + grad mu_u / mu_u at theta_t (eq. 2), into next_traces
            actions, env_actions = score.step(obs, traces, beta, next_traces)
            # Line 6: observe r(i_{t+1})
            new_obs, rewards, dones, infos = env.step(env_actions)
            self.num_timesteps += n_envs
            # Line 8: theta_{t+1} = theta_t + alpha r(i_{t+1}) z_{t+1}, summed over envs  (eq. 7)
            signal = np.ascontiguousarray(rewards, dtype=np.float32)
            if use_baseline:  # OLGARB: r - b (b takes in this step's rewards once the step proves finite)
                signal = signal - np.float32(self.baseline_value)
            if compiled_sgd is not None:  # the step, its finite test and theta's move in one call
                if not compiled_sgd(theta, next_traces, signal, alpha, direction):  # theta left as it was
                    self._raise_non_finite(rewards, alpha)
                step_delta = None
            elif optimizer_step is not None:  # policy_kwargs optimizer_class: a torch optimizer takes the step
                ascent_direction(signal, next_traces, direction)
                if not optimizer_step(direction, alpha):  # it left theta and its state as they were
                    self._raise_non_finite(rewards, alpha, optimizer_step.cause)
                step_delta = None
            else:
                ascent_direction(signal, next_traces, direction)
                step_delta = built_in.delta(direction, alpha)
                if not built_in.finite(step_delta):  # checked before any state changes: all stays usable
                    self._raise_non_finite(rewards, alpha, built_in.overflow())
            # the step is finite: adopt the new traces, baseline and step-rule statistics, then move theta
            traces, next_traces = next_traces, traces
            self.traces = traces
            if use_baseline:
                self._update_baseline(rewards)
            if step_delta is not None:
                built_in.commit()
                theta += step_delta
                if on_device:
                    self._theta.copy_(th.from_numpy(theta))
            self._n_steps_since_dump += 1
            n_done = np.count_nonzero(dones)  # (a third of dones.any()'s cost)
            if n_done:
                if self.trace_reset:
                    traces[dones] = 0.0
                self._update_info_buffer(infos, dones)
                self._episode_num += n_done
            self._last_obs = cast("np.ndarray | dict[str, np.ndarray]", new_obs)  # no Tuple spaces (_check_spaces)
            self._last_episode_starts = dones
            callback.update_locals(
                {
                    "self": self,
                    "obs": obs,
                    "actions": actions,
                    "new_obs": new_obs,
                    "rewards": rewards,
                    "dones": dones,
                    "infos": infos,
                    "n_envs": n_envs,
                    "callback": callback,
                }
            )
            if not callback.on_step():
                break
            if not self.policy.training:  # a callback predicted (EvalCallback): predict leaves eval mode on
                self.policy.set_training_mode(True)
            if log_interval is not None and self._episode_num - self._n_episodes_at_dump >= log_interval:
                self.dump_logs()
        callback.on_rollout_end()  # learn() dumps the logs next, which counts the remaining updates

    def _update_baseline(self, rewards: np.ndarray) -> None:
        """b <- b + w (mean reward - b), with w = 1/t (running mean) or the exponential rate."""
        self._baseline_count += 1
        rate = self.baseline_rate if self.baseline_rate is not None else 1.0 / self._baseline_count
        self.baseline_value += rate * (float(rewards.mean()) - self.baseline_value)

    def _raise_non_finite(self, rewards: np.ndarray, alpha: float, overflow: str = "") -> None:
        """Name what broke: a non-finite reward, a step rule's statistics overflowing, or the update itself."""
        if not np.all(np.isfinite(rewards)):
            raise NonFiniteError(
                f"OLPOMDP: non-finite reward {rewards.tolist()} at step {self.num_timesteps}; "
                "check the environment (VecCheckNan finds where it comes from); the learner state (parameters, "
                "traces, baseline, step-rule statistics) was left at its last finite values"
            )
        if overflow and overflow != "the parameters":
            raise NonFiniteError(
                f"OLPOMDP: at step {self.num_timesteps} {overflow} would overflow float32 (max 3.4e38) "
                f"with rewards {rewards.tolist()} (largest |r| {float(np.max(np.abs(rewards))):.3g}); the learner "
                "state (parameters, traces, baseline, step-rule statistics) was left as before the step. "
                "Scale the rewards, e.g. VecNormalize(env, norm_obs=False, norm_reward=True)"
            )
        raise NonFiniteError(
            f"OLPOMDP: the update at step {self.num_timesteps} would make the policy parameters non-finite "
            f"(learning_rate={alpha:g}, beta={self.beta:g}); they and the rest of the learner state were left at "
            "their last finite values. "
            "Lower the learning rate or scale the rewards"
        )

    def _start_stats(self) -> None:
        self._n_steps_since_dump = 0
        self._last_alpha = float(self.lr_schedule(self._current_progress_remaining))
        if getattr(self, "_score", None) is not None:
            self._score.entropy_sum = 0.0

    def dump_logs(self) -> None:
        """Write the SB3 standard keys and OLPOMDP's own (trace norm, entropy, parameter norm) to the logger."""
        time_elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / time_elapsed)
        if self.ep_info_buffer is not None and len(self.ep_info_buffer) > 0:
            self.logger.record("rollout/ep_rew_mean", safe_mean([ep_info["r"] for ep_info in self.ep_info_buffer]))
            self.logger.record("rollout/ep_len_mean", safe_mean([ep_info["l"] for ep_info in self.ep_info_buffer]))
        self.logger.record("time/fps", fps)
        self.logger.record("time/episodes", self._episode_num, exclude="tensorboard")
        self.logger.record("time/time_elapsed", int(time_elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.record("train/learning_rate", self._last_alpha)
        self.logger.record("train/beta", self.beta)
        if self.baseline is not None:
            self.logger.record("train/reward_baseline", self.baseline_value)
        assert self.traces is not None
        self.logger.record("train/trace_norm", float(np.sqrt(np.einsum("ij,ij->i", self.traces, self.traces)).mean()))
        # the flat vector the parameters are views of, while they are (concatenating them walks the modules)
        params = getattr(self, "_theta", None)
        if params is None or next(self.policy.parameters()).data_ptr() != params.data_ptr():
            params = th.cat([p.detach().reshape(-1) for p in self.policy.parameters()])
        self.logger.record("train/param_norm", float(th.linalg.vector_norm(params)))
        score = getattr(self, "_score", None)
        if score is not None and self._n_steps_since_dump > 0:
            self.logger.record("train/entropy", score.entropy_sum / self._n_steps_since_dump)
        self.logger.record("train/n_updates", self._n_updates + self._n_steps_since_dump, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)
        self._n_updates += self._n_steps_since_dump
        self._n_episodes_at_dump = self._episode_num
        self._start_stats()


def ascent_direction_function(n_envs: int, n_params: int) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """
    ``f(signal, traces, out)`` writing ``sum_i signal_i z_i`` (Table 1, line 8, over envs) into ``out`` (and
    returning it).

    BLAS (``np.dot``) is fastest on normal floats, but the traces of weights that rarely get a gradient (e.g. a
    CNN's on blank image regions) decay into subnormal floats, on which it is 30-500x slower than NumPy's own
    loops: one env takes a scaled copy, large networks ``einsum``, small ones (the MLPs) ``np.dot``.

    :param n_envs: The number of envs (rows of the traces ``z``)
    :param n_params: The number of parameters (columns of ``z``)
    :return: The function
    """
    if n_envs == 1:
        return lambda signal, traces, out: np.multiply(traces[0], signal[0], out=out)
    if n_params > 4096:
        return lambda signal, traces, out: np.einsum("i,ij->j", signal, traces, out=out)
    return lambda signal, traces, out: np.dot(signal, traces, out=out)


def _check_finite_obs(obs: Any, step: int) -> None:
    """Raise :class:`NonFiniteError` naming the observation if a float observation holds NaN or inf."""
    for value in obs.values() if isinstance(obs, dict) else (obs,):
        if isinstance(value, np.ndarray) and value.dtype.kind == "f" and not math.isfinite(float(value.sum())):
            raise NonFiniteError(
                f"OLPOMDP: non-finite observation {np.array2string(value, threshold=16)} at step {step}; check the env "
                "(VecCheckNan finds where it comes from); the learner state was left at its last finite values"
            )


def _check_device(device: Any) -> None:
    try:
        get_device(device)
    except (RuntimeError, TypeError):
        raise ValueError(
            f"device={device!r} is not allowed: use 'auto', 'cpu', 'cuda' (or 'cuda:N') or a torch.device"
        ) from None


def _check_spaces(observation_space: spaces.Space, action_space: spaces.Space) -> None:
    if not isinstance(action_space, SUPPORTED_ACTION_SPACES) or (
        (isinstance(action_space, spaces.MultiDiscrete) and action_space.nvec.ndim != 1)
        or (isinstance(action_space, spaces.MultiBinary) and not isinstance(action_space.n, (int, np.integer)))
    ):
        raise ValueError(
            f"OLPOMDP does not support the action space {action_space}: allowed are {ALLOWED_ACTION_SPACES}"
        )
    if isinstance(action_space, spaces.Box) and not np.all(np.isfinite([action_space.low, action_space.high])):
        raise ValueError(
            f"OLPOMDP does not support the action space {action_space}: a Box action space needs finite bounds"
        )
    entries = observation_space.spaces.values() if isinstance(observation_space, spaces.Dict) else [observation_space]
    if not all(isinstance(entry, SUPPORTED_OBSERVATION_SPACES) for entry in entries):
        raise ValueError(
            f"OLPOMDP does not support the observation space {observation_space}: allowed are Box, Discrete, "
            "MultiDiscrete and MultiBinary, or a Dict of them (not nested; with MultiInputPolicy)"
        )
