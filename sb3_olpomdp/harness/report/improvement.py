"""Probability of improvement (Agarwal et al., 2021, Sec. 4.3): the chance that a run of algorithm X scores above a
run of Y on a task, averaged over the tasks, with a stratified-bootstrap interval -- rliable's
``probability_of_improvement`` and its ``StratifiedIndependentBootstrap``, every replicate at once.

On task ``t`` with scores ``x_1..x_n`` and ``y_1..y_m``,

    P_t(X > Y) = U_t / (n m),   U_t = sum_ij [x_i > y_j] + 1/2 [x_i = y_j],

the Mann-Whitney U statistic of X (equal to ``R_x - n (n + 1) / 2`` with ``R_x`` the sum of X's mid-ranks in the
pooled sample, which is how SciPy's ``mannwhitneyu`` computes it); P(X > Y) is the mean of P_t over the tasks.
``U_t`` is a sum of halves of small integers, so it is exact in floating point and equals SciPy's bit for bit.

A replicate resamples the runs of X and of Y independently within each task (rliable: for each replicate
``choice(n, (n, tasks))`` for X, then ``choice(m, (m, tasks))`` for Y, from NumPy's global generator). With the
table ``C_t[i, j] = [x_i > y_j] + 1/2 [x_i = y_j]`` a replicate that takes run ``i`` of X ``a_i`` times and run
``j`` of Y ``b_j`` times has ``U_t = a^T C_t b``: one ``einsum`` over all replicates, instead of a Mann-Whitney
test per replicate and task. Drawn from a ``RandomState`` the replicates are rliable's with the global generator
seeded the same (:mod:`~sb3_olpomdp.harness.report.stratified`).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import TypeVar

import numpy as np

from sb3_olpomdp.harness.report.stratified import percentile_interval

#: a pair's key (an algorithm name, or an ``(x, y)`` pair of names)
_Key = TypeVar("_Key", bound=Hashable)
#: replicates counted at once
CHUNK = 512


def comparison_table(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``C[t, i, j] = [x_it > y_jt] + 1/2 [x_it = y_jt]`` for score arrays ``x`` (n, tasks) and ``y`` (m, tasks)."""
    xt, yt = np.asarray(x, dtype=np.float64).T[:, :, None], np.asarray(y, dtype=np.float64).T[:, None, :]
    return (xt > yt) + 0.5 * (xt == yt)


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y): the mean over tasks of ``U_t / (n m)`` (rliable's ``probability_of_improvement``).

    :param x: X's scores, (runs of X, tasks)
    :param y: Y's scores, (runs of Y, tasks)
    """
    n, m = np.shape(x)[0], np.shape(y)[0]
    return float(np.mean(comparison_table(x, y).sum(axis=(1, 2)) / (n * m)))


def _counts(idx: np.ndarray, runs: int) -> np.ndarray:
    """How often each run is drawn: ``idx`` (c, runs, tasks) -> (c, tasks, runs)."""
    c, _, tasks = idx.shape
    flat = idx.transpose(0, 2, 1).reshape(c * tasks, -1) + runs * np.arange(c * tasks)[:, None]
    return np.bincount(flat.ravel(), minlength=c * tasks * runs).reshape(c, tasks, runs).astype(np.float64)


def bootstrap_improvement(
    x: np.ndarray, y: np.ndarray, reps: int, rng: np.random.RandomState, chunk: int = CHUNK
) -> np.ndarray:
    """P(X > Y) of ``reps`` stratified-bootstrap replicates (rliable's resampling, in its order).

    :param x: X's scores, (n, tasks)
    :param y: Y's scores, (m, tasks)
    :param reps: replicates
    :param rng: a legacy ``RandomState``
    :param chunk: replicates counted at once
    """
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    (n, tasks), m = x.shape, y.shape[0]
    table = comparison_table(x, y)
    out = []
    for start in range(0, reps, chunk):
        c = min(chunk, reps - start)
        if n == m:  # per replicate X's then Y's draw, same bound: one call draws them in rliable's order
            both = rng.randint(0, n, size=(c, 2, n, tasks))
            ix, iy = both[:, 0], both[:, 1]
        else:
            pairs = [(rng.randint(0, n, size=(n, tasks)), rng.randint(0, m, size=(m, tasks))) for _ in range(c)]
            ix, iy = np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs])
        u = np.einsum("cti,tij,ctj->ct", _counts(ix, n), table, _counts(iy, m))
        out.append((u / (n * m)).mean(axis=1))
    return np.concatenate(out)


def improvement_intervals(
    pairs: Mapping[_Key, tuple[np.ndarray, np.ndarray]], reps: int, rng: np.random.RandomState, size: float = 0.95
) -> dict[_Key, tuple[float, float, float]]:
    """``{pair: (P(X > Y), low, high)}`` for every pair, bootstrapped in the mapping's order (as rliable's
    ``get_interval_estimates(pairs, probability_of_improvement)`` does).

    :param pairs: name -> (X's scores, Y's scores), each (runs, tasks) on the same tasks
    :param reps: replicates per pair
    :param rng: a legacy ``RandomState``
    :param size: the interval's coverage
    """
    out: dict[_Key, tuple[float, float, float]] = {}
    for key, (x, y) in pairs.items():
        low, high = percentile_interval(bootstrap_improvement(x, y, reps, rng), size)
        out[key] = (probability_of_improvement(x, y), float(low), float(high))
    return out
