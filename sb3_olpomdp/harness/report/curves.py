"""Learning curves aggregated over seeds: the mean evaluation return and its 95% bootstrap CI per algo, against
env steps and against wall-clock seconds. The report's figures and its TensorBoard scalars draw the same numbers.

Against env steps, the seeds of one algo are averaged at each evaluation step. Against wall-clock seconds each
run is a step function of its elapsed time (the last evaluation so far), sampled on one grid per algo that is
both linear and geometric in time, so the curve reads on a linear and on a log axis; a run's last value is not
carried past its end, so late points average the seeds still running.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd
from scipy import stats

N_BOOT = 2000
BOOT_SEED = 0
#: points of each algo's wall-clock grid (half linear, half geometric in time)
N_TIME_POINTS = 120
CURVE_COLUMNS = ["algo", "x", "mean", "ci_low", "ci_high", "n_runs", "elapsed_seconds"]


def first_reach_index(curve: np.ndarray, threshold: float) -> int | None:
    """Index of the first point of ``curve`` at or above ``threshold`` (None if none): convergence, as the
    report and the paper's Figs. 6-8 measure it."""
    hit = np.flatnonzero(np.asarray(curve) >= threshold)
    return int(hit[0]) if hit.size else None


def bootstrap_ci(
    values: np.ndarray, statistic: Callable[..., np.ndarray] = np.mean, n_boot: int = N_BOOT, seed: int = BOOT_SEED
) -> tuple[float, float]:
    """95% percentile-bootstrap CI of ``statistic`` of ``values`` (SciPy's ``bootstrap``, seeded, so reports are
    reproducible).

    :param values: one value per seed (NaNs are dropped).
    :param statistic: a NumPy reduction taking ``axis`` (``np.mean``, ``np.median``).
    :param n_boot: bootstrap resamples.
    :param seed: seed of the resampling generator.
    :return: ``(low, high)``; ``(v, v)`` for a single value, NaNs for none.
    """
    values = np.asarray(values, dtype=float)
    values = values[~np.isnan(values)]
    if len(values) == 0:
        return np.nan, np.nan
    if len(values) == 1:
        return float(values[0]), float(values[0])
    result = stats.bootstrap(
        (values,), statistic, n_resamples=n_boot, method="percentile", vectorized=True, rng=np.random.default_rng(seed)
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


#: curve points bootstrapped at once (bounds the memory: chunk x N_BOOT x runs)
CHUNK = 64


def bootstrap_cis(groups: list[np.ndarray], n_boot: int = N_BOOT, seed: int = BOOT_SEED) -> np.ndarray:
    """:func:`bootstrap_ci` of every array of ``groups`` at once, ``(len(groups), 2)``: the same numbers, since every
    call draws the same indices for the same number of values (its generator is seeded alike), so points with as
    many values share one draw.

    :param groups: the values of each point (NaNs are dropped)
    :param n_boot: bootstrap resamples
    :param seed: seed of the resampling generator
    """
    out = np.full((len(groups), 2), np.nan)
    clean = [np.asarray(g, dtype=float)[~np.isnan(np.asarray(g, dtype=float))] for g in groups]
    by_size: dict[int, list[int]] = {}
    for i, values in enumerate(clean):
        by_size.setdefault(len(values), []).append(i)
    for n, members in by_size.items():
        if n == 0:
            continue
        if n == 1:
            out[members] = np.array([clean[i][0] for i in members])[:, None]
            continue
        idx = np.random.default_rng(seed).integers(0, n, size=(n_boot, n))
        for start in range(0, len(members), CHUNK):
            chunk = members[start : start + CHUNK]
            means = np.stack([clean[i] for i in chunk])[:, idx].mean(axis=2)
            out[chunk] = np.percentile(means, [2.5, 97.5], axis=1).T
    return out


def _aggregate(samples: pd.DataFrame, x: str) -> pd.DataFrame:
    """``samples`` (algo, seed, ``x``, mean_reward, elapsed_seconds) -> a row of :data:`CURVE_COLUMNS` per (algo, x)."""
    if samples.empty:
        return pd.DataFrame(columns=CURVE_COLUMNS)
    grouped = samples.groupby(["algo", x], sort=True)
    stats = grouped.agg(
        mean=("mean_reward", "mean"), n_runs=("seed", "nunique"), elapsed_seconds=("elapsed_seconds", "mean")
    ).reset_index()
    cis = bootstrap_cis([g.to_numpy() for _, g in grouped["mean_reward"]])
    out = pd.DataFrame(
        {
            "algo": stats["algo"],
            "x": stats[x].astype(float),
            "mean": stats["mean"].astype(float),
            "ci_low": cis[:, 0],
            "ci_high": cis[:, 1],
            "n_runs": stats["n_runs"].astype(int),
            "elapsed_seconds": stats["elapsed_seconds"].astype(float),
        }
    )
    return out[CURVE_COLUMNS]


def curve_vs_steps(table: pd.DataFrame) -> pd.DataFrame:
    """Per algo and evaluation step: mean over seeds, 95% CI, number of runs, mean elapsed seconds.

    :param table: the report's tidy evaluation table (algo, seed, step, elapsed_seconds, mean_reward).
    :return: a frame of :data:`CURVE_COLUMNS`, ``x`` = env steps.
    """
    return _aggregate(table, "step")


def time_grid(t_max: float, t_min_positive: float, n_points: int = N_TIME_POINTS) -> np.ndarray:
    """0, then ``n_points`` times linear and geometric in ``[t_min_positive, t_max]`` (sorted, unique).

    :param t_max: the last time of the grid.
    :param t_min_positive: the first positive time of the geometric half.
    :param n_points: points of each half.
    """
    if t_max <= 0:
        return np.array([0.0])
    t_min_positive = min(max(t_min_positive, t_max * 1e-4), t_max)
    linear = np.linspace(0.0, t_max, n_points)
    geometric = np.geomspace(t_min_positive, t_max, n_points)
    return np.unique(np.concatenate([linear, geometric]))


def on_time_grid(table: pd.DataFrame, n_points: int = N_TIME_POINTS) -> pd.DataFrame:
    """Each run's curve as a step function of its elapsed seconds, sampled on its algo's :func:`time_grid`.

    :param table: the report's tidy evaluation table.
    :param n_points: points of each half of the grid.
    :return: rows (algo, seed, elapsed_seconds, mean_reward); no row past a run's last evaluation (and none for
        evaluations without ``elapsed_seconds``).
    """
    frames = []
    for algo, runs in table.dropna(subset=["elapsed_seconds"]).groupby("algo", sort=True):
        t = runs["elapsed_seconds"].to_numpy(dtype=float)
        positive = t[t > 0]
        grid = time_grid(float(np.nanmax(t)), float(positive.min()) if len(positive) else 0.0, n_points)
        for seed, run in runs.groupby("seed"):
            run = run.sort_values("elapsed_seconds")
            times = run["elapsed_seconds"].to_numpy(dtype=float)
            values = run["mean_reward"].to_numpy(dtype=float)
            idx = np.searchsorted(times, grid, side="right") - 1
            keep = (idx >= 0) & (grid <= times[-1])
            sampled = {"elapsed_seconds": grid[keep], "mean_reward": values[idx[keep]]}
            frames.append(pd.DataFrame({"algo": algo, "seed": seed, **sampled}))
    if not frames:
        return pd.DataFrame(columns=["algo", "seed", "elapsed_seconds", "mean_reward"])
    return pd.concat(frames, ignore_index=True)


def curve_vs_seconds(table: pd.DataFrame) -> pd.DataFrame:
    """Per algo and point of its wall-clock grid: mean over the seeds still running, 95% CI, number of runs.

    :param table: the report's tidy evaluation table.
    :return: a frame of :data:`CURVE_COLUMNS`, ``x`` = wall-clock seconds.
    """
    samples = on_time_grid(table)
    samples["t"] = samples["elapsed_seconds"]
    return _aggregate(samples, "t")
