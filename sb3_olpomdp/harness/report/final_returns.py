"""The single-task report's rliable tables: per algo the IQM, mean and median of the final evaluation returns (one
task, so each run is a row of a ``(seeds, 1)`` score array) with 95% stratified-bootstrap intervals, and the
probability of improvement P(X > Y) of every ordered pair of algos with its interval.

These are rliable's estimates (``get_interval_estimates`` with ``aggregate_iqm``/``aggregate_mean``/
``aggregate_median``, then with ``probability_of_improvement``, ``N_BOOT`` replicates each), computed by the
vectorised bootstrap of :mod:`~sb3_olpomdp.harness.report.stratified` and
:mod:`~sb3_olpomdp.harness.report.improvement`: one ``RandomState(BOOT_SEED)`` draws the replicates in rliable's
order (every algo's, then every pair's), so the numbers are those rliable gives with NumPy's global generator
seeded ``BOOT_SEED`` -- in milliseconds instead of a Mann-Whitney test per replicate.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from sb3_olpomdp.harness.report.curves import BOOT_SEED, N_BOOT
from sb3_olpomdp.harness.report.improvement import improvement_intervals
from sb3_olpomdp.harness.report.stratified import AGGREGATES, aggregates, bootstrap, percentile_interval

POI_COLUMNS = ["algo_x", "algo_y", "p_x_better", "ci_low", "ci_high"]


def final_return_tables(per_seed: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """IQM/mean/median of final returns with stratified-bootstrap CIs, and P(X > Y) of every pair.

    :param per_seed: one row per run (``algo``, ``seed``, ``final_mean_reward``)
    :return: the aggregates (one row per algo) and the probabilities of improvement (one row per ordered pair)
    """
    scores = {
        algo: g.sort_values("seed")["final_mean_reward"].to_numpy(dtype=float)[:, None]
        for algo, g in per_seed.groupby("algo", sort=True)
    }
    rng = np.random.RandomState(BOOT_SEED)
    i_med, i_iqm, i_mean = (AGGREGATES.index(k) for k in ("median", "iqm", "mean"))
    rows = []
    for algo, s in scores.items():
        point = aggregates(s[None])[0]
        low, high = percentile_interval(bootstrap(s, aggregates, N_BOOT, rng))
        rows.append(
            {
                "algo": algo,
                "n_seeds": s.shape[0],
                "iqm": point[i_iqm],
                "iqm_ci_low": low[i_iqm],
                "iqm_ci_high": high[i_iqm],
                "mean": point[i_mean],
                "mean_ci_low": low[i_mean],
                "mean_ci_high": high[i_mean],
                "median": point[i_med],
            }
        )
    pairs = {(x, y): (scores[x], scores[y]) for x, y in itertools.permutations(scores, 2)}
    poi = [(x, y, *v) for (x, y), v in improvement_intervals(pairs, N_BOOT, rng).items()]
    return pd.DataFrame(rows), pd.DataFrame(poi, columns=POI_COLUMNS)
