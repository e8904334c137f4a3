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
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients

#: Observation size (Sec. 3.3: d, e, d_dot, e_dot) and number of actions (Sec. 3.1) of the URIS task.
N_INPUTS = 4
N_ACTIONS = len(dynamics.DISCRETE_THRUSTS)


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


def init_weights(net: NetLayout, rng: np.random.Generator) -> np.ndarray:
    """Initial ``theta_0`` (Table 1, line 1) as ``OLPOMDPPolicy(ortho_init=True)`` draws it.

    Orthogonal weights with gain sqrt(2) on the hidden layers and 0.01 on the output layer, zero biases
    (SB3's scheme, so the initial policy is nearly uniform); the numbers come from ``rng``, not torch.
    """
    theta = np.zeros(net.n_params, dtype=np.float32)
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        gain = 0.01 if k == last else float(np.sqrt(2.0))
        theta[w_off:b_off] = _orthogonal(rng, int(n_out), int(n_in), gain).reshape(-1)
    return theta


def run_seeds(seed: int, n_runs: int) -> list[np.random.SeedSequence]:
    """One independent ``SeedSequence`` per run (``SeedSequence(seed).spawn(n_runs)``)."""
    return np.random.SeedSequence(int(seed)).spawn(int(n_runs))


def _rng_states(seqs: Sequence[np.random.SeedSequence], stream: int) -> np.ndarray:
    """SplitMix64 states, one per run, for stream 0 (training) or 1 (evaluation)."""
    return np.array([s.generate_state(2, np.uint64)[stream] for s in seqs], dtype=np.uint64)


def _coef_array(coefficients: URISCoefficients | None) -> np.ndarray:
    return np.array((coefficients or URISCoefficients()).as_tuple(), dtype=np.float64)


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
    :param initial_theta: optional start weights, (K,) for all runs or (R, K); default: SB3-style init
    :param coefficients: model coefficients of eq. (10)-(11) (the assumed defaults if None)
    :param episode_steps: reset period in steps (500 = 50 s, Sec. 3.1)
    :param block: runs advanced in lock-step by one thread (structure of arrays, so the compiler vectorises
        the network across them; 1 = one scalar loop per run).  The results do not depend on it.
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
        coefficients: URISCoefficients | None = None,
        episode_steps: int = dynamics.EPISODE_STEPS,
        block: int = 16,
    ) -> None:
        if not (isinstance(n_runs, (int, np.integer)) and n_runs >= 1):
            raise ValueError(f"n_runs={n_runs!r} is not allowed: it must be an integer >= 1")
        if not (np.isfinite(learning_rate) and learning_rate > 0):
            raise ValueError(f"learning_rate={learning_rate!r} is not allowed: it must be a number > 0")
        if not 0.0 <= beta < 1.0:
            raise ValueError(f"beta={beta!r} is not allowed: the trace discount must be in [0, 1)")
        if not (isinstance(block, (int, np.integer)) and block >= 1):
            raise ValueError(f"block={block!r} is not allowed: it must be an integer >= 1")
        self.block = int(block)
        self.n_runs = int(n_runs)
        self.learning_rate = float(learning_rate)
        self.beta = float(beta)
        self.net_arch = [int(n) for n in net_arch]
        self.net = net_layout(self.net_arch)
        self.protocol = protocol
        self._protocol = _protocol_code(protocol)
        self.seed = int(seed)
        self.coef = _coef_array(coefficients)
        self.episode_steps = int(episode_steps)
        seqs = run_seeds(self.seed, self.n_runs)
        k = self.net.n_params
        if initial_theta is None:
            self.theta = np.stack([init_weights(self.net, np.random.default_rng(s)) for s in seqs])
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

    #: The arrays that, with ``num_timesteps``, make up a learner's whole state (see :meth:`state_dict`).
    STATE_ARRAYS = ("theta", "z", "state", "target", "ep_step", "ep_return", "started", "rng")

    def state_dict(self) -> dict[str, np.ndarray]:
        """Copies of everything that evolves during training: weights, traces, env states, generators.

        Loading it into an engine built with the same arguments (:meth:`load_state_dict`) continues
        exactly where this one is, so a checkpointed run gives bit-identical results to an uninterrupted one.
        """
        out = {name: getattr(self, name).copy() for name in self.STATE_ARRAYS}
        out["num_timesteps"] = np.array(self.num_timesteps, dtype=np.int64)
        return out

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict` output; shapes and dtypes must match this engine's."""
        for name in self.STATE_ARRAYS:
            mine = getattr(self, name)
            value = np.asarray(state[name])
            if value.shape != mine.shape or value.dtype != mine.dtype:
                raise ValueError(
                    f"state[{name!r}] has shape {value.shape} and dtype {value.dtype}; this engine needs "
                    f"{mine.shape} {mine.dtype} (n_runs={self.n_runs}, net_arch={self.net_arch})"
                )
            setattr(self, name, np.ascontiguousarray(value).copy())
        self.num_timesteps = int(state["num_timesteps"])

    def _balanced_block(self) -> int:
        """At most ``block`` runs per block, with the number of blocks a multiple of the numba threads."""
        import numba

        threads = numba.get_num_threads()
        n_blocks = -(-self.n_runs // self.block)
        n_blocks = -(-n_blocks // threads) * threads
        return max(1, -(-self.n_runs // n_blocks))

    def learn_steps(self, n_steps: int, max_episodes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance every run by ``n_steps`` env steps.

        :return: ``(returns, n_finished)``: (R, cap) float32 returns of the episodes finished in this call
            (``cap = max_episodes`` or ``n_steps // episode_steps + 1``) and (R,) how many finished
        """
        from sb3_olpomdp.fused.kernel import train_blocks, train_runs

        cap = int(max_episodes if max_episodes is not None else n_steps // self.episode_steps + 1)
        out = np.zeros((self.n_runs, cap), dtype=np.float32)
        n_done = np.zeros(self.n_runs, dtype=np.int64)
        args = (
            self.theta, self.z, self.state, self.target, self.ep_step, self.ep_return, self.started,
            self.rng, self.net.layout, self.net.width, self.coef, self.learning_rate, self.beta,
            self._protocol, self.episode_steps, int(n_steps), out, n_done,
        )  # fmt: skip
        if self.block > 1 and np.all(self.ep_step == self.ep_step[0]):
            train_blocks(*args, self._balanced_block())  # lock-step blocks (bit-identical to train_runs)
        else:
            train_runs(*args)
        self.num_timesteps += int(n_steps)
        if not np.isfinite(self.theta).all():
            bad = np.flatnonzero(~np.isfinite(self.theta).all(axis=1)).tolist()
            raise FloatingPointError(
                f"fused OLPOMDP: the parameters of run(s) {bad} became non-finite by step {self.num_timesteps} "
                f"(learning_rate={self.learning_rate:g}, beta={self.beta:g}); lower the learning rate"
            )
        return out, n_done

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
) -> np.ndarray:
    """Returns of ``n_episodes`` fresh episodes per row of ``theta`` (no learning), (R, n_episodes).

    :param theta: (K,) or (R, K) weights
    :param deterministic: greedy (most probable) actions instead of sampling from eq. (3)
    """
    from sb3_olpomdp.fused.kernel import evaluate_runs

    net = net_layout(net_arch)
    th = np.atleast_2d(np.asarray(theta, dtype=np.float32))
    if th.shape[1] != net.n_params:
        raise ValueError(f"theta has {th.shape[1]} parameters, net_arch={list(net_arch)} needs {net.n_params}")
    rng = _rng_states(run_seeds(seed, th.shape[0]), 1)
    out = np.zeros((th.shape[0], int(n_episodes)), dtype=np.float64)
    evaluate_runs(
        np.ascontiguousarray(th), rng, net.layout, net.width, _coef_array(coefficients), _protocol_code(protocol),
        int(episode_steps), bool(deterministic), out,
    )  # fmt: skip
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
) -> dict[str, np.ndarray]:
    """One learner driven by given draws: the kernel math of :class:`FusedOLPOMDP`, for equivalence tests.

    :param theta: (K,) initial weights
    :param uniforms: (k,) float32 action uniforms (one per step, used as in ``sample_categorical``)
    :param starts: (n_episodes, 7) start states ``(x, y, psi, v_x, v_psi, tx, ty)``, one per episode
    :return: dict with ``theta`` and ``z`` after k steps, ``states`` (k, 5) after each step,
        ``actions`` (k,), ``rewards`` (k,)
    """
    from sb3_olpomdp.fused.kernel import replay as replay_kernel

    net = net_layout(net_arch)
    th = np.array(theta, dtype=np.float32).reshape(-1).copy()
    if th.shape[0] != net.n_params:
        raise ValueError(f"theta has {th.shape[0]} parameters, net_arch={list(net_arch)} needs {net.n_params}")
    u = np.ascontiguousarray(uniforms, dtype=np.float32).reshape(-1)
    st = np.ascontiguousarray(starts, dtype=np.float64).reshape(-1, 7)
    k = u.shape[0]
    if st.shape[0] * episode_steps < k:
        raise ValueError(f"{k} steps need {-(-k // episode_steps)} start states, got {st.shape[0]}")
    z = np.zeros_like(th)
    states = np.zeros((k, 5))
    actions = np.zeros(k, dtype=np.int64)
    rewards = np.zeros(k)
    replay_kernel(
        th, z, net.layout, net.width, _coef_array(coefficients), float(learning_rate), float(beta), st, u,
        int(episode_steps), states, actions, rewards,
    )  # fmt: skip
    return {"theta": th, "z": z, "states": states, "actions": actions, "rewards": rewards}


def action_probabilities(theta: np.ndarray, net_arch: Sequence[int], obs: np.ndarray) -> np.ndarray:
    """The soft-max policy mu(theta, y) of eq. (3) in NumPy float32 (for rollouts on the Gymnasium env).

    :param theta: (K,) flat weights in the engine's (= ``OLPOMDPPolicy``'s) layout
    :param obs: (4,) observation
    """
    net = net_layout(net_arch)
    th = np.asarray(theta, dtype=np.float32).reshape(-1)
    h = np.asarray(obs, dtype=np.float32).reshape(-1)
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        o = th[w_off:b_off].reshape(n_out, n_in) @ h + th[b_off : b_off + n_out]
        h = np.tanh(o) if k < last else o
    e = np.exp(h - h.max())
    return e / e.sum()
