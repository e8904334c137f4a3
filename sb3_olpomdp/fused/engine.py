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

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients
from uris_auv.target_following import make_coefficients

#: Observation size (Sec. 3.3: d, e, d_dot, e_dot) and number of actions (Sec. 3.1) of the URIS task.
N_INPUTS = 4
N_ACTIONS = len(dynamics.DISCRETE_THRUSTS)
#: The options of the variants (as ``sb3_olpomdp.OLPOMDP``'s) and of the initial weights.
BASELINES = (None, "average")
STEP_RULES = ("sgd", "adam", "rmsprop")
INITS = ("ortho", "default", "uniform")
#: The state arrays each variant adds to :meth:`FusedOLPOMDP.state_dict`.
VARIANT_STATE = {"baseline_value": "baseline", "adam_m": "adam", "adam_v": "adam", "rmsprop_v": "rmsprop"}


@dataclass(frozen=True)
class NetLayout:
    """Flat-parameter layout of a softmax MLP (Fig. 1), in ``OLPOMDPPolicy.parameters()`` order.

    :param layout: (L, 4) int64 rows ``(w_offset, b_offset, n_in, n_out)``, input layer first
    :param n_params: total number of parameters ``K`` (31 for the paper's 4-3-4 network)
    :param width: widest layer (scratch size of the kernel)
    """

    layout: np.ndarray
    n_params: int
    width: int


def net_layout(net_arch: Sequence[int], n_inputs: int = N_INPUTS, n_actions: int = N_ACTIONS) -> NetLayout:
    """Layout of the network ``n_inputs - net_arch... - n_actions`` (tanh hidden, linear outputs).

    :param net_arch: hidden-layer sizes, e.g. ``[3]`` for the paper's controller (Sec. 3.3)
    """
    arch = list(net_arch)
    if not all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n > 0 for n in arch):
        raise ValueError(f"net_arch={net_arch!r} is not allowed: it must be a list of positive hidden sizes, e.g. [3]")
    sizes = [n_inputs, *[int(n) for n in arch], n_actions]
    rows, offset = [], 0
    for n_in, n_out in itertools.pairwise(sizes):
        rows.append((offset, offset + n_in * n_out, n_in, n_out))
        offset += n_in * n_out + n_out
    return NetLayout(np.array(rows, dtype=np.int64), offset, max(sizes))


def _orthogonal(rng: np.random.Generator, n_out: int, n_in: int, gain: float) -> np.ndarray:
    """``torch.nn.init.orthogonal_`` in NumPy: a (semi-)orthogonal (n_out, n_in) matrix times ``gain``."""
    a = rng.standard_normal((n_out, n_in))
    if n_out < n_in:
        a = a.T
    q, r = np.linalg.qr(a)
    q = q * np.sign(np.diag(r))
    if n_out < n_in:
        q = q.T
    return gain * q


def linear_init_bounds(n_in: int) -> tuple[float, float]:
    """Bounds ``(weights, biases)`` of PyTorch's default ``nn.Linear`` initialisation for ``n_in`` inputs.

    ``nn.Linear.reset_parameters``: ``kaiming_uniform_(w, a=sqrt(5))``, i.e. ``U(-b, b)`` with
    ``b = sqrt(3) gain / sqrt(fan_in)``, ``gain = sqrt(2 / (1 + a^2))`` (``= 1 / sqrt(fan_in)``), and biases
    ``U(-1/sqrt(fan_in), 1/sqrt(fan_in))``; computed as torch computes them.
    """
    gain = math.sqrt(2.0 / (1 + math.sqrt(5.0) ** 2))
    return math.sqrt(3.0) * (gain / math.sqrt(n_in)), 1.0 / math.sqrt(n_in)


def init_weights(
    net: NetLayout, rng: np.random.Generator, init: str = "ortho", init_scale: float | None = None
) -> np.ndarray:
    """Initial ``theta_0`` (Table 1, line 1) as ``OLPOMDPPolicy`` draws it; the numbers come from ``rng``, not torch.

    :param init: ``"ortho"`` (``ortho_init=True``, SB3's scheme): orthogonal weights with gain sqrt(2) on the
        hidden layers and 0.01 on the output layer, zero biases, so the initial policy is nearly uniform.
        ``"default"`` (``ortho_init=False``): PyTorch's default ``nn.Linear`` initialisation, every weight and
        bias of a layer with ``n_in`` inputs uniform in about ``+-1/sqrt(n_in)`` (:func:`linear_init_bounds`),
        per layer the weights (row-major) then the biases.  ``"uniform"`` (``OLPOMDPPolicy(init="uniform")``, as
        libpg draws them): every entry of ``theta`` uniform in ``[-init_scale, init_scale]``.
    """
    from sb3_olpomdp.policies import check_init

    init, init_scale = check_init(init, init_scale)
    if init == "uniform":
        return rng.uniform(-init_scale, init_scale, net.n_params).astype(np.float32)
    theta = np.zeros(net.n_params, dtype=np.float32)
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        if init == "default":
            w_bound, b_bound = linear_init_bounds(int(n_in))
            theta[w_off:b_off] = rng.uniform(-w_bound, w_bound, int(n_out) * int(n_in))
            theta[b_off : b_off + n_out] = rng.uniform(-b_bound, b_bound, int(n_out))
        else:
            gain = 0.01 if k == last else float(np.sqrt(2.0))
            theta[w_off:b_off] = _orthogonal(rng, int(n_out), int(n_in), gain).reshape(-1)
    return theta


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def check_variant(
    baseline: str | None = None,
    baseline_rate: float | None = None,
    trace_reset: bool = False,
    step_rule: str = "sgd",
    step_rule_kwargs: dict | None = None,
) -> dict[str, float]:
    """Validate the variant options (as ``sb3_olpomdp.OLPOMDP`` does) and return the step rule's full kwargs.

    :return: ``step_rule_kwargs`` with the defaults of ``sb3_olpomdp.step_rules`` filled in
        (``{}`` for SGD; ``beta1, beta2, eps`` for Adam; ``rho, eps`` for RMSprop)
    :raises ValueError: naming the argument and the allowed values
    """
    from sb3_olpomdp.step_rules import make_step_rule

    if baseline not in BASELINES:
        raise ValueError(f"baseline={baseline!r} is not allowed: choose one of {list(BASELINES)}")
    if baseline_rate is not None and not (_is_number(baseline_rate) and 0.0 < baseline_rate <= 1.0):
        raise ValueError(
            f"baseline_rate={baseline_rate!r} is not allowed: use None (running mean) or a number in (0, 1]"
        )
    if not isinstance(trace_reset, (bool, np.bool_)):
        raise ValueError(f"trace_reset={trace_reset!r} is not allowed: use True or False")
    if step_rule not in STEP_RULES:
        raise ValueError(f"step_rule={step_rule!r} is not allowed: choose one of {list(STEP_RULES)}")
    if step_rule_kwargs is not None and not isinstance(step_rule_kwargs, dict):
        raise ValueError(f"step_rule_kwargs={step_rule_kwargs!r} is not allowed: use None or a dict")
    rule = make_step_rule(step_rule, 1, step_rule_kwargs)  # unknown keys -> ValueError naming step_rule_kwargs
    names = {"sgd": (), "adam": ("beta1", "beta2", "eps"), "rmsprop": ("rho", "eps")}[step_rule]
    resolved = {name: getattr(rule, name) for name in names}
    for name, value in resolved.items():
        ok = _is_number(value) and (0.0 < value < math.inf if name == "eps" else 0.0 <= value < 1.0)
        if not ok:
            allowed = "a number > 0" if name == "eps" else "a number in [0, 1)"
            raise ValueError(
                f"step_rule_kwargs={step_rule_kwargs!r} is not allowed for step_rule={step_rule!r}: "
                f"{name} must be {allowed}"
            )
    return {name: float(value) for name, value in resolved.items()}


def _kernel_options(learning_rate, beta, baseline, baseline_rate, trace_reset, step_rule, rule_kwargs):
    """The kernel's :class:`sb3_olpomdp.fused.update.Options` (exact Python types: one compiled specialisation)."""
    from sb3_olpomdp.fused.kernel import STEP_RULE_CODES, Options

    return Options(
        alpha=float(learning_rate),
        beta=float(beta),
        step_rule=int(STEP_RULE_CODES[step_rule]),
        baseline=baseline is not None,
        baseline_rate=float(baseline_rate) if baseline_rate is not None else 0.0,
        trace_reset=bool(trace_reset),
        beta1=float(rule_kwargs.get("beta1", 0.9)),
        beta2=float(rule_kwargs.get("beta2", rule_kwargs.get("rho", 0.999))),
        eps=float(rule_kwargs.get("eps", 1e-8)),
    )


def _kernel_task(net: NetLayout, coef: np.ndarray, obs_scale: np.ndarray, protocol: int, episode_steps: int):
    """The kernel's :class:`sb3_olpomdp.fused.task.Task` (exact Python types: one compiled specialisation)."""
    from sb3_olpomdp.fused.kernel import Task

    return Task(net.layout, int(net.width), coef, obs_scale, int(protocol), int(episode_steps))


def _kernel_runs(theta: np.ndarray, returns: np.ndarray, **arrays: np.ndarray):
    """The kernel's :class:`sb3_olpomdp.fused.state.Runs` of ``theta`` (R, K): ``arrays`` by name, the others fresh
    (zero traces and moments of width 0, zero states, generators and counters: what evaluation and replay start
    from)."""
    from sb3_olpomdp.fused.kernel import Runs

    n = theta.shape[0]
    fresh = {
        "z": np.zeros((n, 0), dtype=np.float32),
        "m1": np.zeros((n, 0), dtype=np.float32),
        "m2": np.zeros((n, 0), dtype=np.float32),
        "baseline": np.zeros(n),
        "state": np.zeros((n, 5)),
        "target": np.zeros((n, 2)),
        "rng": np.zeros(n, dtype=np.uint64),
        "started": np.zeros(n, dtype=np.bool_),
        "ep_step": np.zeros(n, dtype=np.int64),
        "ep_return": np.zeros(n),
        "n_done": np.zeros(n, dtype=np.int64),
    }
    return Runs(theta=theta, returns=returns, **(fresh | arrays))


def _block_size(n_runs: int, block: int, aligned: bool = True) -> int:
    """Runs per lock-step block: at most ``block``, with the number of blocks a multiple of the numba threads;
    1 (every run its own single-run block) where the blocks would not fill a vector (1-3 runs: the single-run
    specialisation of the step is faster there) or the runs are not ``aligned`` at the same step of their episodes.
    """
    import numba

    from sb3_olpomdp.fused.kernel import LANE_MULTIPLE, padded_width

    threads = numba.get_num_threads()
    n_blocks = -(-n_runs // block)
    n_blocks = -(-n_blocks // threads) * threads
    size = max(1, -(-n_runs // n_blocks))
    return size if aligned and padded_width(size, LANE_MULTIPLE) >= LANE_MULTIPLE else 1


def run_seeds(seed: int, n_runs: int) -> list[np.random.SeedSequence]:
    """One independent ``SeedSequence`` per run (``SeedSequence(seed).spawn(n_runs)``)."""
    return np.random.SeedSequence(int(seed)).spawn(int(n_runs))


def _rng_states(seqs: Sequence[np.random.SeedSequence], stream: int) -> np.ndarray:
    """SplitMix64 states, one per run, for stream 0 (training) or 1 (evaluation)."""
    return np.array([s.generate_state(2, np.uint64)[stream] for s in seqs], dtype=np.uint64)


def env_parameters(
    coefficients: URISCoefficients | Mapping[str, float] | None = None, actions: str = "single"
) -> np.ndarray:
    """The kernels' ``coef``: the eight coefficients of eq. (10)-(11), then the action set's ``(tau_x, tau_psi)``
    per action (``uris_auv.dynamics.ACTION_SETS``; see :data:`sb3_olpomdp.fused.kernel.THRUSTS`).

    :raises ValueError: for an unknown action set
    """
    thrusts = dynamics.action_thrusts(actions)
    return np.array(make_coefficients(coefficients).as_tuple() + sum(thrusts, ()), dtype=np.float64)


def obs_scale_array(obs_scale: Sequence[float] | None) -> np.ndarray:
    """(4,) float32 input factors of the kernels (ones for None); ``ValueError`` as ``OLPOMDPPolicy`` raises it."""
    from sb3_olpomdp.policies import check_obs_scale

    values = check_obs_scale(obs_scale, N_INPUTS)
    return np.ones(N_INPUTS, dtype=np.float32) if values is None else np.array(values, dtype=np.float32)


def _protocol_code(protocol: str) -> int:
    from sb3_olpomdp.fused.kernel import PROTOCOL_CODES

    if protocol not in PROTOCOL_CODES:
        raise ValueError(f"protocol={protocol!r} is not allowed; allowed are {list(PROTOCOL_CODES)}")
    return PROTOCOL_CODES[protocol]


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
        if not (isinstance(n_runs, (int, np.integer)) and n_runs >= 1):
            raise ValueError(f"n_runs={n_runs!r} is not allowed: it must be an integer >= 1")
        if not (np.isfinite(learning_rate) and learning_rate > 0):
            raise ValueError(f"learning_rate={learning_rate!r} is not allowed: it must be a number > 0")
        if not 0.0 <= beta < 1.0:
            raise ValueError(f"beta={beta!r} is not allowed: the trace discount must be in [0, 1)")
        if not (isinstance(block, (int, np.integer)) and block >= 1):
            raise ValueError(f"block={block!r} is not allowed: it must be an integer >= 1")
        from sb3_olpomdp.policies import check_init

        init, init_scale = check_init(init, init_scale)
        self.step_rule_kwargs = check_variant(baseline, baseline_rate, trace_reset, step_rule, step_rule_kwargs)
        self.baseline = baseline
        self.baseline_rate = None if baseline_rate is None else float(baseline_rate)
        self.trace_reset = bool(trace_reset)
        self.step_rule = step_rule
        self.init = init
        self.init_scale = init_scale
        self.obs_scale = obs_scale_array(obs_scale)
        self.block = int(block)
        self.n_runs = int(n_runs)
        self.learning_rate = float(learning_rate)
        self.beta = float(beta)
        self.net_arch = [int(n) for n in net_arch]
        self.net = net_layout(self.net_arch)
        self.protocol = protocol
        self._protocol = _protocol_code(protocol)
        self.seed = int(seed)
        self.actions = actions
        self.coefficients = make_coefficients(coefficients)
        self.coef = env_parameters(self.coefficients, actions)
        self.episode_steps = int(episode_steps)
        seqs = run_seeds(self.seed, self.n_runs)
        k = self.net.n_params
        if initial_theta is None:
            self.theta = np.stack([init_weights(self.net, np.random.default_rng(s), init, init_scale) for s in seqs])
        else:
            init = np.asarray(initial_theta, dtype=np.float32)
            if init.shape not in ((k,), (self.n_runs, k)):
                raise ValueError(
                    f"initial_theta has shape {init.shape}; expected ({k},) or ({self.n_runs}, {k}) "
                    f"for net_arch={self.net_arch}"
                )
            self.theta = np.ascontiguousarray(np.broadcast_to(init, (self.n_runs, k)), dtype=np.float32).copy()
        self.z = np.zeros((self.n_runs, k), dtype=np.float32)  # Table 1, line 2: z_0 = 0
        self.state = np.zeros((self.n_runs, 5), dtype=np.float64)
        self.target = np.zeros((self.n_runs, 2), dtype=np.float64)
        self.ep_step = np.zeros(self.n_runs, dtype=np.int64)
        self.ep_return = np.zeros(self.n_runs, dtype=np.float64)
        self.started = np.zeros(self.n_runs, dtype=np.bool_)
        self.rng = _rng_states(seqs, 0)
        self.num_timesteps = 0  # per run
        # the variants' state: OLGARB's b, Adam's moments (m, v), RMSprop's v; (R, 0) when not used
        self.baseline_value = np.zeros(self.n_runs, dtype=np.float64)
        used = {"adam": ("adam_m", "adam_v"), "rmsprop": ("rmsprop_v",)}.get(step_rule, ())
        for name in ("adam_m", "adam_v", "rmsprop_v"):
            setattr(self, name, np.zeros((self.n_runs, k if name in used else 0), dtype=np.float32))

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

    def _options(self):
        """The kernel's :class:`~sb3_olpomdp.fused.update.Options` for this engine's learning rule."""
        return _kernel_options(self.learning_rate, self.beta, self.baseline, self.baseline_rate, self.trace_reset,
                               self.step_rule, self.step_rule_kwargs)  # fmt: skip

    def learn_steps(self, n_steps: int, max_episodes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance every run by ``n_steps`` env steps.

        :return: ``(returns, n_finished)``: (R, cap) float32 returns of the episodes finished in this call
            (``cap = max_episodes`` or ``n_steps // episode_steps + 1``) and (R,) how many finished
        """
        from sb3_olpomdp.fused.kernel import LANE_MULTIPLE, nothing_given, run_blocks

        cap = int(max_episodes if max_episodes is not None else n_steps // self.episode_steps + 1)
        out = np.zeros((self.n_runs, cap))
        runs = _kernel_runs(
            self.theta, out, z=self.z, m1=self.adam_m, m2=self.adam_v if self.step_rule == "adam" else self.rmsprop_v,
            baseline=self.baseline_value, state=self.state, target=self.target, rng=self.rng, started=self.started,
            ep_step=self.ep_step, ep_return=self.ep_return,
        )  # fmt: skip
        block = _block_size(self.n_runs, self.block, bool(np.all(self.ep_step == self.ep_step[0])))
        task = _kernel_task(self.net, self.coef, self.obs_scale, self._protocol, self.episode_steps)
        t0 = int(self.num_timesteps)
        run_blocks(runs, task, self._options(), int(n_steps), t0, block, LANE_MULTIPLE, True, False, nothing_given())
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
    runs = _kernel_runs(th, out, rng=_rng_states(run_seeds(seed, th.shape[0]), 1))
    coef, scale = env_parameters(coefficients, actions), obs_scale_array(obs_scale)
    task = _kernel_task(net, coef, scale, _protocol_code(protocol), episode_steps)
    fixed = _kernel_options(1.0, 0.0, None, None, False, "sgd", {})  # not used: no learning
    n_steps = int(n_episodes) * int(episode_steps)
    block = _block_size(th.shape[0], 64)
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
    rule_kwargs = check_variant(baseline, baseline_rate, trace_reset, step_rule, step_rule_kwargs)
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
    runs = _kernel_runs(
        th.reshape(1, -1), np.zeros((1, 0)), z=np.zeros((1, n_params), dtype=np.float32),
        m1=np.zeros((1, n_params if step_rule == "adam" else 0), dtype=np.float32),
        m2=np.zeros((1, n_params if step_rule != "sgd" else 0), dtype=np.float32),
    )  # fmt: skip
    task = _kernel_task(net, env_parameters(coefficients, actions), obs_scale_array(obs_scale), 0, episode_steps)
    options = _kernel_options(learning_rate, beta, baseline, baseline_rate, trace_reset, step_rule, rule_kwargs)
    given = Given(st, u, states, taken, rewards)
    run_blocks(runs, task, options, k, 0, 1, 1, True, False, given)
    th, z, m1, m2 = runs.theta[0], runs.z[0], runs.m1[0], runs.m2[0]
    out = {"theta": th, "z": z, "states": states, "actions": taken, "rewards": rewards}
    if baseline is not None:
        out["baseline_value"] = runs.baseline[0]
    if step_rule == "adam":
        out |= {"adam_m": m1, "adam_v": m2}
    elif step_rule == "rmsprop":
        out["rmsprop_v"] = m2
    return out


def action_probabilities(
    theta: np.ndarray, net_arch: Sequence[int], obs: np.ndarray, obs_scale: Sequence[float] | None = None
) -> np.ndarray:
    """The soft-max policy mu(theta, y) of eq. (3) in NumPy float32 (for rollouts on the Gymnasium env).

    :param theta: (K,) flat weights in the engine's (= ``OLPOMDPPolicy``'s) layout
    :param obs: (4,) observation
    :param obs_scale: the input factors the weights were trained with (see :class:`FusedOLPOMDP`)
    """
    net = net_layout(net_arch)
    th = np.asarray(theta, dtype=np.float32).reshape(-1)
    h = np.asarray(obs, dtype=np.float32).reshape(-1) * obs_scale_array(obs_scale)
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        o = th[w_off:b_off].reshape(n_out, n_in) @ h + th[b_off : b_off + n_out]
        h = np.tanh(o) if k < last else o
    e = np.exp(h - h.max())
    return e / e.sum()
