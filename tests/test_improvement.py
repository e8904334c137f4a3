"""The vectorised stratified bootstrap against rliable itself: the probability of improvement (point estimate
exactly, intervals on the same replicates), the four aggregates, performance profiles and sample-efficiency
curves. rliable draws its replicates from NumPy's global generator; ours from a RandomState with the same seed,
in rliable's order, so the intervals agree to the last bits (summation order only). Small data, ties included."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.stats

from sb3_olpomdp.harness.report.improvement import (
    bootstrap_improvement,
    improvement_intervals,
    probability_of_improvement,
)
from sb3_olpomdp.harness.report.stratified import aggregates, bootstrap, fraction_above, iqm, percentile_interval

REPS = 300
#: the score arrays' values are O(1): summation order changes a mean by a few ulps
ATOL = 1e-14


@pytest.fixture(scope="module")
def rliable():  # noqa: ANN201
    from sb3_olpomdp.harness.report import rliable_compat

    rliable_compat.patch()
    from rliable import library, metrics

    return library, metrics


def _scores(runs: int, tasks: int, seed: int, *extra: int) -> np.ndarray:
    """Scores rounded to one decimal, so that ties occur within and across algorithms."""
    return np.round(np.random.default_rng(seed).normal(size=(runs, tasks, *extra)), 1)


@pytest.mark.parametrize(("n", "m", "tasks"), [(5, 5, 3), (4, 6, 2), (10, 10, 10), (3, 3, 1)])
def test_probability_of_improvement_equals_rliables(rliable, n: int, m: int, tasks: int) -> None:
    library, metrics = rliable
    x, y = _scores(n, tasks, 1), _scores(m, tasks, 2)
    y[: min(n, m), 0] = x[: min(n, m), 0]  # shared values: ties across the two algorithms
    pairs = {"x > y": (x, y), "y > x": (y, x), "x > x": (x, x)}
    np.random.seed(7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point, ci = library.get_interval_estimates(pairs, metrics.probability_of_improvement, reps=REPS)
    ours = improvement_intervals(pairs, REPS, np.random.RandomState(7))
    for key in pairs:
        assert ours[key][0] == point[key]  # exactly: U is a sum of halves of integers
        np.testing.assert_allclose(ours[key][1:], np.squeeze(ci[key]), rtol=0, atol=ATOL)
    assert ours["x > x"][0] == 0.5


def test_improvement_is_the_mann_whitney_u_of_every_replicate() -> None:
    """Independently of rliable: each replicate's P(X > Y) is SciPy's U on the replicate's runs (drawn here)."""
    x, y = _scores(4, 3, 3), _scores(6, 3, 4)
    values = bootstrap_improvement(x, y, 20, np.random.RandomState(11), chunk=7)
    rng = np.random.RandomState(11)
    for r in range(20):
        ix, iy = rng.randint(0, 4, size=(4, 3)), rng.randint(0, 6, size=(6, 3))
        bx, by = np.take_along_axis(x, ix, 0), np.take_along_axis(y, iy, 0)
        u = [scipy.stats.mannwhitneyu(bx[:, t], by[:, t], alternative="greater").statistic / 24 for t in range(3)]
        assert values[r] == pytest.approx(np.mean(u), abs=ATOL)
    assert probability_of_improvement(x, y) == pytest.approx(
        np.mean(
            [
                np.mean(x[:, t][:, None] > y[:, t][None]) + 0.5 * np.mean(x[:, t][:, None] == y[:, t][None])
                for t in range(3)
            ]
        ),
        abs=ATOL,
    )


def test_aggregates_equal_rliables(rliable) -> None:
    library, metrics = rliable
    scores = {"a": _scores(5, 3, 5), "b": _scores(7, 4, 6) + 0.5}

    def four(s: np.ndarray) -> np.ndarray:
        return np.array(
            [
                metrics.aggregate_median(s),
                metrics.aggregate_iqm(s),
                metrics.aggregate_mean(s),
                metrics.aggregate_optimality_gap(s),
            ]
        )

    np.random.seed(3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point, ci = library.get_interval_estimates(scores, four, reps=REPS)
    rng = np.random.RandomState(3)
    for key, s in scores.items():
        np.testing.assert_allclose(aggregates(s[None])[0], point[key], rtol=0, atol=ATOL)
        low, high = percentile_interval(bootstrap(s, aggregates, REPS, rng))
        np.testing.assert_allclose(np.stack([low, high]), ci[key], rtol=0, atol=ATOL)


def test_performance_profiles_equal_rliables(rliable) -> None:
    library, _ = rliable
    scores = {"a": _scores(5, 3, 7), "b": _scores(6, 3, 8)}
    taus = np.linspace(-2, 2, 21)
    np.random.seed(4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        profiles, cis = library.create_performance_profile(scores, taus, reps=REPS)
    rng = np.random.RandomState(4)
    for key, s in scores.items():
        np.testing.assert_array_equal(fraction_above(s[None], taus)[0], profiles[key])
        low, high = percentile_interval(bootstrap(s, lambda x: fraction_above(x, taus), REPS, rng))
        np.testing.assert_allclose(np.stack([low, high]), cis[key], rtol=0, atol=ATOL)


def test_sample_efficiency_iqm_equals_rliables(rliable) -> None:
    """Scores (runs, tasks, checkpoints): rliable resamples every checkpoint independently, and so do we."""
    library, metrics = rliable
    curves = _scores(5, 3, 9, 4)

    def per_checkpoint(s: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(s[..., k]) for k in range(s.shape[-1])])

    np.random.seed(5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point, ci = library.get_interval_estimates({"c": curves}, per_checkpoint, reps=REPS)
    np.testing.assert_allclose(iqm(curves[None])[0], point["c"], rtol=0, atol=ATOL)
    low, high = percentile_interval(bootstrap(curves, iqm, REPS, np.random.RandomState(5)))
    np.testing.assert_allclose(np.stack([low, high]), ci["c"], rtol=0, atol=ATOL)
