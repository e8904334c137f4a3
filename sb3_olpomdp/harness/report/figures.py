"""The report's learning-curve figures, readable at any budget.

One figure against env steps, one against wall-clock seconds: per algo the mean evaluation return over seeds
with its 95% bootstrap CI (the numbers of :mod:`sb3_olpomdp.harness.report.curves`, which the TensorBoard
scalars carry too), the threshold as a dashed line, and each algo's median time to threshold (over the seeds
that got there) marked on it with a dotted vertical line. When the algos' budgets on that axis differ by more
than :data:`LOG_RATIO` the x axis is logarithmic, so a 30k-step run and a 5M-step run both fill the plot.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from sb3_olpomdp.harness.report.tables import human_count, human_seconds

#: the x axis turns logarithmic when the largest budget exceeds the smallest by more than this factor
LOG_RATIO = 10.0


def use_log_axis(curves: pd.DataFrame) -> bool:
    """Whether the algos' last x values (their budgets) differ by more than :data:`LOG_RATIO`.

    :param curves: a frame of ``report_curves.CURVE_COLUMNS``.
    """
    budgets = curves.groupby("algo")["x"].max()
    budgets = budgets[budgets > 0]
    return len(budgets) > 1 and budgets.max() > LOG_RATIO * budgets.min()


def _plot_one(
    curves: pd.DataFrame,
    medians: dict[str, float],
    converged: dict[str, str],
    order: list[str],
    threshold: float,
    xlabel: str,
    fmt: Callable[[float], str],
    title: str,
    path: Path,
) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import seaborn as sns

    log = use_log_axis(curves)
    data = curves[curves["x"] > 0] if log else curves
    palette = dict(zip(order, sns.color_palette(n_colors=len(order))))
    fig, ax = plt.subplots(figsize=(10, 4.6))
    for algo in order:
        c = data[data["algo"] == algo]
        ax.plot(c["x"], c["mean"], color=palette[algo], lw=1.5)
        ax.fill_between(c["x"], c["ci_low"], c["ci_high"], color=palette[algo], alpha=0.2, lw=0)
        med = medians.get(algo, np.nan)
        reached = f"{converged[algo]} seeds" if np.isnan(med) else f"{converged[algo]}, median {fmt(med)}"
        label = f"{algo} ({reached})"
        ax.plot([], [], color=palette[algo], label=label)
        if not np.isnan(med):
            ax.axvline(med, color=palette[algo], ls=":", lw=1.4)
            ax.plot([med], [threshold], marker="D", color=palette[algo], ms=6, zorder=5)
    ax.axhline(threshold, color="k", ls="--", lw=1, label=f"threshold {threshold:g}")
    if log:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel + (" (log scale)" if log else ""))
    ax.set_ylabel("evaluation return (mean over episodes)")
    ax.set_title(f"{title}: mean over seeds, 95% CI; ◆ median time to threshold", fontsize=10)
    ax.legend(
        loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="algo (reached threshold)", title_fontsize=8
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_curves(
    steps_curve: pd.DataFrame,
    seconds_curve: pd.DataFrame,
    conv: pd.DataFrame,
    threshold: float,
    title: str,
    report_dir: Path,
    order: list[str],
) -> list[Path]:
    """Write ``learning_curves_steps.png`` and ``learning_curves_seconds.png``.

    :param steps_curve: :func:`~sb3_olpomdp.harness.report.curves.curve_vs_steps` of the report's table.
    :param seconds_curve: :func:`~sb3_olpomdp.harness.report.curves.curve_vs_seconds` of it.
    :param conv: the convergence table (``steps_median``, ``seconds_median`` per algo).
    :param threshold: the spec's threshold.
    :param title: the figure title (the comparison's name).
    :param report_dir: where to write.
    :param order: the algos in legend order (the report's ranking).
    :return: the two paths.
    """
    c = conv.set_index("algo")
    converged = {a: f"{int(r.n_converged)}/{int(r.n_seeds)}" for a, r in c.iterrows()}
    return [
        _plot_one(
            steps_curve,
            c["steps_median"].to_dict(),
            converged,
            order,
            threshold,
            "env steps",
            human_count,
            title,
            report_dir / "learning_curves_steps.png",
        ),
        _plot_one(
            seconds_curve,
            c["seconds_median"].to_dict(),
            converged,
            order,
            threshold,
            "wall-clock seconds",
            human_seconds,
            title,
            report_dir / "learning_curves_seconds.png",
        ),
    ]
