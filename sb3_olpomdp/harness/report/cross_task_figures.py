"""The cross-task report's figures, readable at their own size (rliable's plots, drawn from the report's tables):

* ``aggregates.png`` -- median, IQM, mean and optimality gap of normalised scores per algo with 95% CIs (one panel
  each; higher is better but for the optimality gap);
* ``performance_profiles.png`` -- the fraction of runs above each normalised score, with 95% CI bands;
* ``probability_of_improvement.png`` -- P(row > column) for every pair, each cell with its CI;
* ``sample_efficiency.png`` -- the normalised IQM with 95% CI bands against env steps and against wall-clock
  seconds (log x axes).

Every algo has one colour in every figure, in the report's order.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from sb3_olpomdp.harness.report.stratified import AGGREGATES

TITLES = {"median": "Median", "iqm": "IQM", "mean": "Mean", "optimality_gap": "Optimality gap"}


def _plt():  # noqa: ANN202
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _palette(algos: list[str]) -> dict[str, tuple]:
    import seaborn as sns

    return dict(zip(algos, sns.color_palette("colorblind", n_colors=max(len(algos), 1))))


def plot_aggregates(agg: pd.DataFrame, algos: list[str], title: str, path: Path) -> Path:
    """The four aggregates over all tasks as interval plots."""
    plt = _plt()
    g = agg[agg["group"] == agg["group"].iloc[0]].set_index("algo")
    order = [a for a in algos if a in g.index]
    colors = _palette(algos)
    fig, axes = plt.subplots(1, 4, figsize=(13, 0.45 * len(order) + 1.6), sharey=True)
    for ax, metric in zip(axes, AGGREGATES):
        for i, algo in enumerate(order):
            r = g.loc[algo]
            ax.plot(
                [r[f"{metric}_ci_low"], r[f"{metric}_ci_high"]],
                [i, i],
                color=colors[algo],
                lw=6,
                alpha=0.6,
                solid_capstyle="butt",
            )
            ax.plot([r[metric]], [i], "|", color="k", ms=14, mew=2)
        ax.set_title(TITLES[metric], fontsize=11)
        ax.grid(axis="x", alpha=0.3)
        ax.tick_params(labelsize=9)
    axes[0].set_yticks(range(len(order)), order, fontsize=10)
    axes[0].invert_yaxis()
    fig.supxlabel("normalised score (0: random policy, 1: reference)", fontsize=10)
    fig.suptitle(f"{title}: aggregates over tasks, 95% stratified-bootstrap CIs", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_profiles(profiles: pd.DataFrame, algos: list[str], title: str, path: Path) -> Path:
    """Performance profiles with CI bands."""
    plt = _plt()
    colors = _palette(algos)
    fig, ax = plt.subplots(figsize=(8, 4.6))
    for algo in algos:
        p = profiles[profiles["algo"] == algo]
        if p.empty:
            continue
        ax.plot(p["tau"], p["fraction"], color=colors[algo], label=algo, lw=2)
        ax.fill_between(p["tau"], p["ci_low"], p["ci_high"], color=colors[algo], alpha=0.2, lw=0)
    ax.set_xlabel("normalised score τ", fontsize=10)
    ax.set_ylabel("fraction of runs with score > τ", fontsize=10)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9, loc="upper right")
    ax.set_title(f"{title}: performance profiles, 95% CIs", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_improvement(poi: pd.DataFrame, algos: list[str], title: str, path: Path) -> Path:
    """P(row > column) as a matrix, each cell with its CI."""
    plt = _plt()
    g = poi[poi["group"] == poi["group"].iloc[0]] if not poi.empty else poi
    order = [a for a in algos if a in set(g["algo_x"]) | set(g["algo_y"])]
    k = len(order)
    matrix = np.full((k, k), np.nan)
    fig, ax = plt.subplots(figsize=(1.25 * k + 2.5, 0.9 * k + 1.6))
    for r in g.itertuples():
        i, j = order.index(r.algo_x), order.index(r.algo_y)
        matrix[i, j] = r.p_x_better
        color = "white" if abs(r.p_x_better - 0.5) > 0.3 else "black"  # readable on the dark ends of the map
        ax.text(
            j,
            i,
            f"{r.p_x_better:.2f}\n[{r.ci_low:.2f}, {r.ci_high:.2f}]",
            ha="center",
            va="center",
            fontsize=8,
            color=color,
        )
    image = ax.imshow(matrix, cmap="RdBu", vmin=0, vmax=1)
    ax.set_xticks(range(k), order, rotation=30, ha="right", fontsize=9)
    ax.set_yticks(range(k), order, fontsize=9)
    ax.set_xlabel("Y (column)", fontsize=10)
    ax.set_ylabel("X (row)", fontsize=10)
    fig.colorbar(image, ax=ax, label="P(X > Y)")
    ax.set_title(f"{title}: probability of improvement, 95% CIs", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_efficiency(steps: pd.DataFrame, seconds: pd.DataFrame, algos: list[str], title: str, path: Path) -> Path:
    """Normalised IQM with CI bands against env steps and against wall-clock seconds, log x."""
    plt = _plt()
    colors = _palette(algos)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6), sharey=True)
    for ax, curves, xlabel in ((axes[0], steps, "env steps"), (axes[1], seconds, "wall-clock seconds")):
        for algo in algos:
            c = curves[(curves["algo"] == algo) & (curves["x"] > 0)]
            if c.empty:
                continue
            ax.plot(c["x"], c["iqm"], color=colors[algo], label=algo, lw=2)
            ax.fill_between(c["x"], c["ci_low"], c["ci_high"], color=colors[algo], alpha=0.2, lw=0)
        ax.set_xscale("log")
        ax.set_xlabel(f"{xlabel} (log scale)", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("normalised IQM", fontsize=10)
    axes[1].legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"{title}: sample efficiency, IQM over runs and tasks, 95% CIs", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_suite(
    report_dir: Path,
    title: str,
    agg: pd.DataFrame,
    poi: pd.DataFrame,
    profiles: pd.DataFrame,
    steps: pd.DataFrame,
    seconds: pd.DataFrame,
    algos: list[str],
) -> dict[str, str]:
    """Write the four figures into ``report_dir``; return ``{title: file name}`` for the report page."""
    figures = {
        "aggregates of normalised scores": plot_aggregates(agg, algos, title, report_dir / "aggregates.png"),
        "performance profiles": plot_profiles(profiles, algos, title, report_dir / "performance_profiles.png"),
        "sample efficiency": plot_efficiency(steps, seconds, algos, title, report_dir / "sample_efficiency.png"),
    }
    if not poi.empty:
        figures["probability of improvement"] = plot_improvement(
            poi, algos, title, report_dir / "probability_of_improvement.png"
        )
    return {k: Path(v).name for k, v in figures.items()}
