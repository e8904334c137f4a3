"""The kernels' arguments, built from Python values: learning rule, task, learner state, block size, seeds.

Each builder gives the kernels exact Python types (``float``, ``int``, ``bool``), so numba compiles one
specialisation per entry point, whatever the caller passed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from uris_auv import dynamics
from uris_auv.dynamics import URISCoefficients
from uris_auv.target_following import make_coefficients

from sb3_olpomdp.fused.network import NetLayout
from sb3_olpomdp.options import OLPOMDPOptions

if TYPE_CHECKING:  # the kernels' module imports numba (the 'fused' extra): imported where they are built
    from sb3_olpomdp.fused.kernel import Options, Runs, Task

#: Options of an engine that does not learn (evaluation): the kernels read none of them.
NO_LEARNING = OLPOMDPOptions(learning_rate=1.0, beta=0.0)


def kernel_options(options: OLPOMDPOptions) -> Options:
    """The kernel's :class:`sb3_olpomdp.fused.update.Options` for a learning rule (Table 1 line 8 and variants)."""
    from sb3_olpomdp.fused.kernel import STEP_RULE_CODES, Options

    rule_kwargs = options.rule_kwargs
    return Options(
        alpha=options.alpha,
        beta=float(options.beta),
        step_rule=int(STEP_RULE_CODES[options.step_rule]),
        baseline=options.baseline is not None,
        baseline_rate=float(options.baseline_rate) if options.baseline_rate is not None else 0.0,
        trace_reset=bool(options.trace_reset),
        beta1=float(rule_kwargs.get("beta1", 0.9)),
        beta2=float(rule_kwargs.get("beta2", rule_kwargs.get("rho", 0.999))),
        eps=float(rule_kwargs.get("eps", 1e-8)),
    )


def kernel_task(net: NetLayout, coef: np.ndarray, obs_scale: np.ndarray, protocol: int, episode_steps: int) -> Task:
    """The kernel's :class:`sb3_olpomdp.fused.task.Task`: the network's layout and the env."""
    from sb3_olpomdp.fused.kernel import Task

    return Task(net.layout, int(net.width), coef, obs_scale, int(protocol), int(episode_steps))


def kernel_runs(theta: np.ndarray, returns: np.ndarray, **arrays: np.ndarray) -> Runs:
    """The kernel's :class:`sb3_olpomdp.fused.state.Runs` of ``theta`` (R, K): ``arrays`` by name, the others fresh
    (zero traces and moments of width 0, zero states, generators and counters: what evaluation and replay start
    from)."""
    from sb3_olpomdp.fused.kernel import Runs

    n = theta.shape[0]
    fresh: dict[str, np.ndarray] = {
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


def block_size(n_runs: int, block: int, aligned: bool = True) -> int:
    """Runs per lock-step block: at most ``block``, with the number of blocks a multiple of the numba threads;
    1 (every run its own single-run block) where the blocks would hold fewer than ``MIN_BLOCK_RUNS`` runs (1-3: the
    single-run specialisation of the step is faster there) or the runs are not ``aligned`` at the same step of their
    episodes.
    """
    import numba

    from sb3_olpomdp.fused.drivers import MIN_BLOCK_RUNS

    threads = numba.get_num_threads()
    n_blocks = -(-n_runs // block)
    n_blocks = -(-n_blocks // threads) * threads
    size = max(1, -(-n_runs // n_blocks))
    return size if aligned and size >= MIN_BLOCK_RUNS else 1


def run_seeds(seed: int, n_runs: int) -> list[np.random.SeedSequence]:
    """One independent ``SeedSequence`` per run (``SeedSequence(seed).spawn(n_runs)``)."""
    return np.random.SeedSequence(int(seed)).spawn(int(n_runs))


def rng_states(seqs: Sequence[np.random.SeedSequence], stream: int) -> np.ndarray:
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


def protocol_code(protocol: str) -> int:
    """The kernels' code of a start protocol (``"fixed"``, ``"random"``, ``"chase"``)."""
    from sb3_olpomdp.fused.kernel import PROTOCOL_CODES

    if protocol not in PROTOCOL_CODES:
        raise ValueError(f"protocol={protocol!r} is not allowed; allowed are {list(PROTOCOL_CODES)}")
    return PROTOCOL_CODES[protocol]
