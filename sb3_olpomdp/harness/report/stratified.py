"""rliable's stratified bootstrap (Agarwal et al., 2021, "Deep RL at the edge of the statistical precipice"),
every replicate at once in NumPy.

A score array is ``(runs, tasks, ...)``. A replicate resamples the runs with replacement independently within
each task -- and, as rliable's ``StratifiedBootstrap`` does, independently for every further index (a checkpoint
of a sample-efficiency curve, say) -- so that task ``t``'s replicate holds ``scores[i, t]`` for ``runs`` indices
``i`` drawn uniformly. The indices are drawn as rliable draws them (``choice(runs, scores.shape)`` per replicate
from a legacy ``RandomState``, i.e. ``randint(0, runs, scores.shape)``), so the same seed gives the same
replicates as rliable with NumPy's global generator seeded alike; drawing ``reps`` replicates in one call gives
the same numbers as ``reps`` calls. The interval is the percentile bootstrap's, ``np.percentile`` of the
replicates at ``(1 - size) / 2`` and ``1 - (1 - size) / 2`` (arch's ``conf_int(method="percentile")``, which
rliable uses).

The statistics here take the replicates stacked on a leading axis: :func:`iqm` (scipy's ``trim_mean`` with 25%
cut over runs and tasks, rliable's ``aggregate_iqm``) and :func:`fraction_above` (rliable's score distribution:
the fraction of runs above each threshold).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

#: replicates resampled at once (bounds the memory of a bootstrap: chunk x the score array)
CHUNK = 256


def resample_indices(rng: np.random.RandomState, runs: int, shape: tuple[int, ...], reps: int) -> np.ndarray:
    """``reps`` replicates of run indices of a score array of ``shape`` (``(reps, *shape)``), drawn as rliable
    draws them.

    :param rng: a legacy ``RandomState`` (its stream is rliable's)
    :param runs: how many runs to draw from (``shape[0]``)
    :param shape: the score array's shape
    :param reps: replicates
    """
    return rng.randint(0, runs, size=(reps, *shape))


def replicates(scores: np.ndarray, reps: int, rng: np.random.RandomState, chunk: int = CHUNK) -> Iterator[np.ndarray]:
    """The stratified-bootstrap replicates of ``scores`` in chunks of at most ``chunk``: arrays
    ``(c, runs, tasks, ...)`` whose ``[r, i, t, ...]`` is ``scores[idx[r, i, t, ...], t, ...]``.

    :param scores: ``(runs, tasks, ...)``
    :param reps: replicates in all
    :param rng: a legacy ``RandomState``
    :param chunk: replicates per chunk
    """
    scores = np.asarray(scores, dtype=np.float64)
    done = 0
    while done < reps:
        c = min(chunk, reps - done)
        idx = resample_indices(rng, scores.shape[0], scores.shape, c)
        yield np.take_along_axis(np.broadcast_to(scores, (c, *scores.shape)), idx, axis=1)
        done += c


def bootstrap(
    scores: np.ndarray, statistic: Callable[[np.ndarray], np.ndarray], reps: int, rng: np.random.RandomState
) -> np.ndarray:
    """``statistic`` of every replicate, ``(reps, ...)``; ``statistic`` maps ``(c, runs, tasks, ...)`` to
    ``(c, ...)``."""
    return np.concatenate([statistic(x) for x in replicates(scores, reps, rng)], axis=0)


def percentile_interval(values: np.ndarray, size: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """The percentile bootstrap interval of replicates ``values`` (``(reps, ...)``): ``(low, high)``."""
    alpha = (1.0 - size) / 2
    low, high = np.percentile(values, [100 * alpha, 100 * (1.0 - alpha)], axis=0)
    return low, high


def iqm(x: np.ndarray) -> np.ndarray:
    """Interquartile mean over runs and tasks of stacked score arrays ``(c, runs, tasks, ...)`` -> ``(c, ...)``:
    the mean of the sorted values from index ``int(n / 4)`` up to ``n - int(n / 4)`` (scipy's ``trim_mean`` with
    ``proportiontocut=0.25``, rliable's ``aggregate_iqm``)."""
    c, runs, tasks = x.shape[:3]
    flat = np.sort(x.reshape(c, runs * tasks, *x.shape[3:]), axis=1)
    n = runs * tasks
    cut = int(0.25 * n)
    return flat[:, cut : n - cut].mean(axis=1)


def fraction_above(x: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """Fraction of the runs (over runs and tasks) whose score is above each threshold: stacked score arrays
    ``(c, runs, tasks)`` -> ``(c, len(taus))`` (rliable's ``score_distributions``: ``mean(scores > tau)``)."""
    c = x.shape[0]
    flat = np.sort(x.reshape(c, -1), axis=1)
    n = flat.shape[1]
    at_most = np.stack([np.searchsorted(row, taus, side="right") for row in flat])
    return (n - at_most) / n


#: the aggregate metrics of :func:`aggregates`, in order (rliable's ``aggregate_*`` functions)
AGGREGATES = ("median", "iqm", "mean", "optimality_gap")


def aggregates(x: np.ndarray, gamma: float = 1.0) -> np.ndarray:
    """rliable's four aggregates of stacked score arrays ``(c, runs, tasks)`` -> ``(c, 4)``: the median and the
    mean over tasks of the task means (``aggregate_median``, ``aggregate_mean``), the IQM over runs and tasks
    (``aggregate_iqm``) and the optimality gap ``gamma - mean(min(score, gamma))`` (``aggregate_optimality_gap``).

    :param x: stacked score arrays
    :param gamma: the optimality gap's target (1: the reference score of normalised scores)
    """
    task_means = x.mean(axis=1)
    gap = gamma - np.minimum(x, gamma).reshape(x.shape[0], -1).mean(axis=1)
    return np.stack([np.median(task_means, axis=1), iqm(x), task_means.mean(axis=1), gap], axis=1)
