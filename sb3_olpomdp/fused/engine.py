"""The fused multi-run OLPOMDP engine: R independent learners of Table 1 on the URIS task, in one kernel.

Python side of :mod:`sb3_olpomdp.fused.kernel`: network layout, initial weights, per-run seeds, and
chunked training with an optional progress bar.  Example::

    from sb3_olpomdp.fused import FusedOLPOMDP

    engine = FusedOLPOMDP(n_runs=20, learning_rate=1e-5, beta=0.999, protocol="fixed", seed=0)
    returns = engine.learn_episodes(1000)        # (20, 1000) per-episode returns
    theta = engine.theta                          # (20, 31) float32 final weights

Each run ``r`` of seed ``S`` draws everything (initial weights, start states, actions) from
``numpy.random.SeedSequence(S).spawn(R)[r]``, which does not depend on ``R``: run 3 of seed 0 is the
same learner whether 5 or 100 runs are trained.

The variants of ``sb3_olpomdp.OLPOMDP`` are options here too, with its semantics and defaults (Table 1 as
printed): ``baseline="average"`` (OLGARB, + ``baseline_rate``), ``trace_reset=True`` and
``step_rule="adam" | "rmsprop"`` (+ ``step_rule_kwargs``); ``init="default"`` starts from PyTorch's
``nn.Linear`` initialisation instead of SB3's orthogonal one, ``init="uniform", init_scale=s`` every weight uniform
in [-s, s] (libpg's), and ``actions="combined"`` the env's other action set (each action applies both forces)::

    engine = FusedOLPOMDP(n_runs=20, learning_rate=1e-3, baseline="average", step_rule="adam", seed=0)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np
from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients
from uris_auv.target_following import make_coefficients

from sb3_olpomdp.fused import arguments
from sb3_olpomdp.fused.arguments import env_parameters, run_seeds
from sb3_olpomdp.fused.config import EngineConfig
from sb3_olpomdp.fused.network import (
    N_ACTIONS,
    N_INPUTS,
    NetLayout,
    action_probabilities,
    init_weights,
    linear_init_bounds,
    net_layout,
    obs_scale_array,
)
from sb3_olpomdp.fused.rollouts import evaluate, replay
from sb3_olpomdp.options import BASELINES, INITS, OLPOMDPOptions
from sb3_olpomdp.step_rules import STEP_RULES

__all__ = [
    "BASELINES",
    "INITS",
    "N_ACTIONS",
    "N_INPUTS",
    "STEP_RULES",
    "FusedOLPOMDP",
    "NetLayout",
    "action_probabilities",
    "env_parameters",
    "evaluate",
    "init_weights",
    "linear_init_bounds",
    "net_layout",
    "obs_scale_array",
    "replay",
    "run_seeds",
]

#: The state arrays each variant adds to :meth:`FusedOLPOMDP.state_dict`.
VARIANT_STATE = {"baseline_value": "baseline", "adam_m": "adam", "adam_v": "adam", "rmsprop_v": "rmsprop"}


class _Option:
    """A read-only attribute of :class:`FusedOLPOMDP`: the field of its ``options`` of the same name."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, engine: Any, owner: type | None = None) -> Any:
        return self if engine is None else getattr(engine.options, self.name)


class FusedOLPOMDP:
    """
    R independent OLPOMDP learners (Table 1) on the URIS target-following task, advanced by one kernel.

    :param n_runs: number of independent runs R
    :param learning_rate: alpha of Table 1 line 8 (gamma of eq. 7), > 0
    :param beta: trace discount of Table 1 line 7, in [0, 1)
    :param net_arch: hidden-layer sizes of the softmax MLP; the paper's is ``[3]``
    :param protocol: ``"fixed"`` (Sec. 4 plots), ``"random"`` (Sec. 3.1 training) or ``"chase"`` (Fig. 9)
    :param seed: master seed; run r uses ``SeedSequence(seed).spawn(n_runs)[r]``
    :param initial_theta: optional start weights, (K,) for all runs or (R, K); default: drawn as ``init`` says
    :param coefficients: model coefficients of eq. (10)-(11): a ``URISCoefficients``, or a dict of overrides of
        the assumed defaults (as the env's kwargs), or None for the defaults
    :param actions: the env's action set: ``"single"`` (one force per action, the default) or ``"combined"``
        (each action applies a surge and a yaw force; ``uris_auv.dynamics.ACTION_SETS``)
    :param episode_steps: reset period in steps (500 = 50 s, Sec. 3.1)
    :param block: at most this many runs are advanced in lock-step by one thread (structure of arrays, so the
        compiler vectorises the whole step across them; 1 = one scalar loop per run).  The runs are shared
        evenly among blocks, a multiple of the numba threads; a block of 4-15 runs is padded to 16 lanes,
        and blocks of 1-3 runs take the scalar loops, which are faster there.  The results do not depend
        on it.
    :param baseline: ``None`` (Table 1 as printed) or ``"average"``: OLGARB (Weaver & Tao 2001), line 8 with
        ``r - b``, ``b`` the running average of the run's rewards, updated after its use in each step
    :param baseline_rate: ``None``: ``b`` is the plain running mean (``b <- b + (r - b) / t``); a number in
        (0, 1]: the exponential average ``b <- b + baseline_rate (r - b)``
    :param trace_reset: zero a run's trace ``z`` at the end of each episode (after that step's update); the
        paper's task is continuing and keeps it (the default)
    :param step_rule: ``"sgd"`` (Table 1 line 8: ``alpha g``, ``g = (r - b) z``), ``"adam"`` (Kingma & Ba 2015)
        or ``"rmsprop"``, per parameter and per run, as ``sb3_olpomdp.step_rules`` defines them
    :param step_rule_kwargs: ``beta1``, ``beta2``, ``eps`` for Adam; ``rho``, ``eps`` for RMSprop (defaults as
        in ``sb3_olpomdp.step_rules``)
    :param init: initial weights when ``initial_theta`` is None: ``"ortho"`` (``OLPOMDPPolicy(ortho_init=True)``,
        SB3's orthogonal scheme) or ``"default"`` (``ortho_init=False``: PyTorch's ``nn.Linear`` default,
        uniform in about ``+-1/sqrt(fan_in)``) or ``"uniform"`` (every weight and bias in
        ``[-init_scale, init_scale]``, libpg's), drawn from the run's generator (see :func:`init_weights`)
    :param init_scale: the half-width of ``init="uniform"``
    :param obs_scale: fixed factors of the four inputs (``OLPOMDPPolicy``'s ``obs_scale``), e.g.
        ``[1/20, 1/pi, 1/3, 1/3]``; None (the paper) leaves them unscaled

    With every option at its default the engine is the paper's algorithm and gives the numbers it always gave;
    the options cost nothing when off.  Adam's step count and the running mean's ``t`` are
    :attr:`num_timesteps` (every run takes every step).

    The learning rule and network options (``learning_rate`` ... ``obs_scale``, ``net_arch``) are validated by
    :class:`sb3_olpomdp.options.OLPOMDPOptions`, with the messages ``OLPOMDP`` gives, and kept as :attr:`options`
    (read-only attributes of the same names read it); :meth:`from_options` builds an engine from one, e.g. from
    ``OLPOMDP(...).options``.
    """

    def __init__(
        self,
        n_runs: int = 1,
        learning_rate: float = 1e-5,
        beta: float = 0.999,
        net_arch: Sequence[int] = (3,),
        protocol: str = "fixed",
        seed: int = 0,
        initial_theta: np.ndarray | None = None,
        coefficients: URISCoefficients | Mapping[str, float] | None = None,
        episode_steps: int = dynamics.EPISODE_STEPS,
        block: int = 64,
        baseline: str | None = None,
        baseline_rate: float | None = None,
        trace_reset: bool = False,
        step_rule: str = "sgd",
        step_rule_kwargs: dict | None = None,
        init: str = "ortho",
        obs_scale: Sequence[float] | None = None,
        actions: str = "single",
        init_scale: float | None = None,
    ) -> None:
        # OLPOMDPOptions validates the sequences and keeps them as tuples (its fields' types)
        scale, arch = cast("tuple[float, ...] | None", obs_scale), cast("tuple[int, ...]", net_arch)
        options = OLPOMDPOptions(
            learning_rate=learning_rate,
            beta=beta,
            baseline=baseline,
            baseline_rate=baseline_rate,
            trace_reset=trace_reset,
            step_rule=step_rule,
            step_rule_kwargs=step_rule_kwargs,
            init=init,
            init_scale=init_scale,
            obs_scale=scale,
            net_arch=arch,
        )
        if callable(options.learning_rate):
            raise ValueError(f"learning_rate={learning_rate!r} is not allowed: the fused engine needs a constant alpha")
        if not (isinstance(n_runs, (int, np.integer)) and n_runs >= 1):
            raise ValueError(f"n_runs={n_runs!r} is not allowed: it must be an integer >= 1")
        if not (isinstance(block, (int, np.integer)) and block >= 1):
            raise ValueError(f"block={block!r} is not allowed: it must be an integer >= 1")
        self.options = options
        self.obs_scale = obs_scale_array(options.obs_scale)
        self.block = int(block)
        self.n_runs = int(n_runs)
        self.net = net_layout(cast("tuple[int, ...]", options.net_arch))  # net_arch None: refused there
        self.protocol = protocol
        self._protocol = arguments.protocol_code(protocol)
        self.seed = int(seed)
        self.actions = actions
        self.coefficients = make_coefficients(coefficients)
        self.coef = env_parameters(self.coefficients, actions)
        self.episode_steps = int(episode_steps)
        seqs = run_seeds(self.seed, self.n_runs)
        k = self.net.n_params
        if initial_theta is None:
            draw = [np.random.default_rng(s) for s in seqs]
            self.theta = np.stack([init_weights(self.net, rng, options.init, options.init_scale) for rng in draw])
        else:
            given = np.asarray(initial_theta, dtype=np.float32)
            if given.shape not in ((k,), (self.n_runs, k)):
                raise ValueError(
                    f"initial_theta has shape {given.shape}; expected ({k},) or ({self.n_runs}, {k}) "
                    f"for net_arch={self.net_arch}"
                )
            self.theta = np.ascontiguousarray(np.broadcast_to(given, (self.n_runs, k)), dtype=np.float32).copy()
        self.z = np.zeros((self.n_runs, k), dtype=np.float32)  # Table 1, line 2: z_0 = 0
        self.state = np.zeros((self.n_runs, 5), dtype=np.float64)
        self.target = np.zeros((self.n_runs, 2), dtype=np.float64)
        self.ep_step = np.zeros(self.n_runs, dtype=np.int64)
        self.ep_return = np.zeros(self.n_runs, dtype=np.float64)
        self.started = np.zeros(self.n_runs, dtype=np.bool_)
        self.rng = arguments.rng_states(seqs, 0)
        self.num_timesteps = 0  # per run
        # the variants' state: OLGARB's b, Adam's moments (m, v), RMSprop's v; (R, 0) when not used
        self.baseline_value = np.zeros(self.n_runs, dtype=np.float64)
        used = {"adam": ("adam_m", "adam_v"), "rmsprop": ("rmsprop_v",)}.get(options.step_rule, ())
        for name in ("adam_m", "adam_v", "rmsprop_v"):
            setattr(self, name, np.zeros((self.n_runs, k if name in used else 0), dtype=np.float32))

    #: The variants' state (set in ``__init__``; (R, 0) when not used): Adam's moments ``m`` and ``v``, RMSprop's ``v``.
    adam_m: np.ndarray
    adam_v: np.ndarray
    rmsprop_v: np.ndarray

    #: The options, read from :attr:`options` (the engine's learning rule is fixed at construction).
    beta = _Option()
    baseline = _Option()
    baseline_rate = _Option()
    trace_reset = _Option()
    step_rule = _Option()
    init = _Option()
    init_scale = _Option()

    @property
    def learning_rate(self) -> float:
        """alpha of Table 1 line 8."""
        return self.options.alpha

    @property
    def step_rule_kwargs(self) -> dict[str, float]:
        """The step rule's keyword arguments, its defaults filled in (``{}`` for SGD)."""
        return self.options.rule_kwargs

    @property
    def net_arch(self) -> list[int]:
        """The hidden-layer sizes."""
        return list(cast("tuple[int, ...]", self.options.net_arch))  # not None: __init__ refuses it

    @classmethod
    def from_options(cls, options: OLPOMDPOptions, **engine_kwargs: Any) -> FusedOLPOMDP:
        """An engine with the learning rule ``options`` (e.g. ``OLPOMDP(...).options``); ``engine_kwargs`` are the
        others (``n_runs``, ``protocol``, ``seed``, ``coefficients``, ``actions``, ...).  ``options.net_arch`` None
        is the paper's ``[3]``."""
        fields = {f.name: getattr(options, f.name) for f in dataclasses.fields(options)}
        if fields["net_arch"] is None:
            fields["net_arch"] = (3,)
        return cls(**fields, **engine_kwargs)

    @classmethod
    def from_config(cls, config: EngineConfig, n_runs: int = 1, seed: int = 0, **engine_kwargs: Any) -> FusedOLPOMDP:
        """``n_runs`` learners of ``config`` (its learning rule on its task) seeded by ``seed``; ``engine_kwargs``
        are the others (``block``, ``initial_theta``)."""
        return cls.from_options(config.options, n_runs=n_runs, seed=seed, **config.task.as_kwargs(), **engine_kwargs)

    #: The arrays that, with ``num_timesteps``, make up a learner's whole state (see :meth:`state_dict`);
    #: the variants add theirs (:attr:`state_names`).
    STATE_ARRAYS = ("theta", "z", "state", "target", "ep_step", "ep_return", "started", "rng")

    @property
    def state_names(self) -> tuple[str, ...]:
        """:data:`STATE_ARRAYS` and the state of the variants switched on (keys of :data:`VARIANT_STATE`)."""
        on = {"baseline": self.baseline is not None, "adam": self.step_rule == "adam"}
        on["rmsprop"] = self.step_rule == "rmsprop"
        return self.STATE_ARRAYS + tuple(name for name, variant in VARIANT_STATE.items() if on[variant])

    def state_dict(self) -> dict[str, np.ndarray]:
        """Copies of everything that evolves during training: weights, traces, env states, generators, and
        the variants' state (OLGARB's baseline, the step rule's moments; only for the variants switched on,
        so a default engine's state dict is what it always was).

        Loading it into an engine built with the same arguments (:meth:`load_state_dict`) continues
        exactly where this one is, so a checkpointed run gives bit-identical results to an uninterrupted one.
        """
        out = {name: getattr(self, name).copy() for name in self.state_names}
        out["num_timesteps"] = np.array(self.num_timesteps, dtype=np.int64)
        return out

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict` output; the keys, shapes and dtypes must match this engine's."""
        names = self.state_names
        foreign = sorted(set(state) & set(VARIANT_STATE) - set(names))
        missing = sorted(set(names) - set(state))
        if foreign or missing:
            raise ValueError(
                f"the state has {foreign or 'no'} variant arrays this engine does not use and misses "
                f"{missing or 'none'}; it needs {list(names)} "
                f"(baseline={self.baseline!r}, step_rule={self.step_rule!r})"
            )
        for name in names:
            mine = getattr(self, name)
            value = np.asarray(state[name])
            if value.shape != mine.shape or value.dtype != mine.dtype:
                raise ValueError(
                    f"state[{name!r}] has shape {value.shape} and dtype {value.dtype}; this engine needs "
                    f"{mine.shape} {mine.dtype} (n_runs={self.n_runs}, net_arch={self.net_arch})"
                )
            setattr(self, name, np.ascontiguousarray(value).copy())
        self.num_timesteps = int(state["num_timesteps"])

    def learn_steps(self, n_steps: int, max_episodes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance every run by ``n_steps`` env steps.

        :return: ``(returns, n_finished)``: (R, cap) float32 returns of the episodes finished in this call
            (``cap = max_episodes`` or ``n_steps // episode_steps + 1``) and (R,) how many finished
        """
        from sb3_olpomdp.fused.kernel import LANE_MULTIPLE, nothing_given, run_blocks

        cap = int(max_episodes if max_episodes is not None else n_steps // self.episode_steps + 1)
        out = np.zeros((self.n_runs, cap))
        runs = arguments.kernel_runs(
            self.theta,
            out,
            z=self.z,
            m1=self.adam_m,
            m2=self.adam_v if self.step_rule == "adam" else self.rmsprop_v,
            baseline=self.baseline_value,
            state=self.state,
            target=self.target,
            rng=self.rng,
            started=self.started,
            ep_step=self.ep_step,
            ep_return=self.ep_return,
        )
        block = arguments.block_size(self.n_runs, self.block, bool(np.all(self.ep_step == self.ep_step[0])))
        task = arguments.kernel_task(self.net, self.coef, self.obs_scale, self._protocol, self.episode_steps)
        t0 = int(self.num_timesteps)
        options = arguments.kernel_options(self.options)
        run_blocks(runs, task, options, int(n_steps), t0, block, LANE_MULTIPLE, True, False, nothing_given())
        self.num_timesteps += int(n_steps)
        if not np.isfinite(self.theta).all():
            bad = np.flatnonzero(~np.isfinite(self.theta).all(axis=1)).tolist()
            raise FloatingPointError(
                f"fused OLPOMDP: the parameters of run(s) {bad} became non-finite by step {self.num_timesteps} "
                f"(learning_rate={self.learning_rate:g}, beta={self.beta:g}); lower the learning rate"
            )
        return out.astype(np.float32), runs.n_done

    def learn_episodes(self, n_episodes: int, chunk_episodes: int = 1000, progress_bar: bool = False) -> np.ndarray:
        """Train every run for ``n_episodes`` whole episodes, in chunks (for the progress bar).

        Must start at an episode boundary (it does unless :meth:`learn_steps` stopped mid-episode).

        :return: (R, n_episodes) float32 per-episode returns
        """
        if np.any(self.ep_step != 0):
            raise RuntimeError("learn_episodes must start at an episode boundary")
        returns = np.zeros((self.n_runs, int(n_episodes)), dtype=np.float32)
        bar = None
        if progress_bar:
            from tqdm.auto import tqdm

            bar = tqdm(total=int(n_episodes), unit="ep", desc=f"a={self.learning_rate:g} b={self.beta:g}")
        done = 0
        while done < n_episodes:
            n = min(int(chunk_episodes), int(n_episodes) - done)
            out, _ = self.learn_steps(n * self.episode_steps, max_episodes=n)
            returns[:, done : done + n] = out
            done += n
            if bar is not None:
                bar.update(n)
        if bar is not None:
            bar.close()
        return returns
