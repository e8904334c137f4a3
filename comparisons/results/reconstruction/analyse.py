"""Summary table and heat maps of the reconstruction study (``study.py``; the measures are defined there).

Writes beside this file ``summary.csv`` / ``summary.md`` (one row per cell, its longest run: 20,000 or 100,000
episodes), ``probe.md`` (the no-learning probe, from ``probe.csv``) and ``fig_*.png`` heat maps.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
from study import BIN, CELLS, CHUNK, COLLAPSE_PROB, HERE, IMPROVE_RETURN, curve_of, reproduce_command


def first_episode(mask: np.ndarray, step: int) -> np.ndarray:
    """(R,) training episodes until each row of ``mask`` (R, points) is first True (point k ends at (k+1) step);
    NaN where never."""
    hit = mask.any(axis=1)
    return np.where(hit, (mask.argmax(axis=1) + 1) * step, np.nan)


def cell_row(path: Path) -> dict:
    with np.load(path) as d:
        meta = json.loads(str(d["meta"]))
        curve = curve_of(meta, d).astype(np.float64)
        maxprob, first_hit, seconds = d["maxprob"], d["first_hit"], float(d["seconds"])
    step = CHUNK if "->" in meta["protocol"] else BIN
    mean = curve.mean(axis=0)
    reach = first_episode(curve >= -150, step)
    improve = first_episode(curve >= IMPROVE_RETURN, step)
    collapse = np.where((maxprob >= COLLAPSE_PROB).any(1), (maxprob >= COLLAPSE_PROB).argmax(1) * CHUNK, np.nan)
    collapsed_first = np.where(
        np.isnan(collapse), False, np.isnan(improve) | (collapse < np.nan_to_num(improve, nan=np.inf))
    )
    hit_mean = np.flatnonzero(mean >= -150)
    init = meta["init"] if meta["init_scale"] is None else f"uniform{meta['init_scale']:g}"
    return {
        "coefs": meta["coefs"],
        "actions": meta["actions"],
        "init": init,
        "obs_scale": "scaled" if meta["obs_scale"] else "raw",
        "protocol": meta["protocol"],
        "alpha": meta["alpha"],
        "runs": curve.shape[0],
        "episodes": meta["episodes"],
        "frac_initial_hit": float(first_hit.mean()),
        "frac_reach_150": float((~np.isnan(reach)).mean()),
        "median_final": float(np.median(curve[:, -1])),
        "episodes_to_150": float((hit_mean[0] + 1) * step) if hit_mean.size else np.nan,
        "median_run_episodes_to_150": float(np.median(reach)) if np.mean(~np.isnan(reach)) >= 0.5 else np.nan,
        "mean_final": float(curve[:, -1].mean()),
        "best_bin": float(curve.max()),
        "frac_improved": float((~np.isnan(improve)).mean()),
        "median_episodes_to_improve": float(np.nanmedian(improve)) if (~np.isnan(improve)).any() else np.nan,
        "frac_collapsed": float((~np.isnan(collapse)).mean()),
        "median_episodes_to_collapse": float(np.nanmedian(collapse)) if (~np.isnan(collapse)).any() else np.nan,
        "frac_collapsed_before_improving": float(collapsed_first.mean()),
        "final_max_prob": float(maxprob[:, -1].mean()),
        "seconds": round(seconds, 1),
        "command": reproduce_command(meta, meta["episodes"]),
    }


def load_summary() -> pd.DataFrame:
    longest: dict[str, Path] = {}
    for path in sorted(CELLS.glob("*.npz")):
        if ".partial" in path.name or ".tmp" in path.name:
            continue
        name = path.name.split(".npz")[0].split(".e")[0]
        if name not in longest or ".e" in path.name:
            longest[name] = path
    return pd.DataFrame([cell_row(p) for p in longest.values()])


def heatmaps(df: pd.DataFrame, value: str, title: str, fname: str, fmt: str = ".2f") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import seaborn as sns

    g1 = df[df["coefs"] == "default"]
    panels = [(p, o) for p in ("fixed", "random->fixed") for o in ("raw", "scaled")]
    fig, axes = plt.subplots(1, 4, figsize=(18, 5.5), sharey=True)
    for ax, (protocol, obs) in zip(axes, panels):
        sub = g1[(g1["protocol"] == protocol) & (g1["obs_scale"] == obs)]
        table = sub.pivot_table(index=["actions", "init"], columns="alpha", values=value)
        sns.heatmap(
            table,
            annot=True,
            fmt=fmt,
            cmap="viridis",
            ax=ax,
            cbar=ax is axes[-1],
            vmin=df[value].min(),
            vmax=df[value].max(),
        )
        ax.set_title(f"{protocol}, inputs {obs}", fontsize=10)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(HERE / fname, dpi=100)
    plt.close(fig)
    g2 = df[df["coefs"] != "default"]
    if len(g2):
        fig, ax = plt.subplots(figsize=(9, 6))
        table = g2.pivot_table(index=["coefs", "actions"], columns=["init", "alpha"], values=value)
        sns.heatmap(table, annot=True, fmt=fmt, cmap="viridis", ax=ax)
        ax.set_title(f"{title}: coefficient sets (fixed protocol, raw inputs)", fontsize=10)
        fig.tight_layout()
        fig.savefig(HERE / fname.replace(".png", "_coefficients.png"), dpi=100)
        plt.close(fig)


def race_figure(df: pd.DataFrame) -> None:
    """Median episodes to collapse (max prob >= 0.99) against alpha, per init: the race the signal must win."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g1 = df[df["coefs"] == "default"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for ax, protocol in zip(axes, ("fixed", "random->fixed")):
        for (actions, init, obs), g in g1[g1["protocol"] == protocol].groupby(["actions", "init", "obs_scale"]):
            g = g.sort_values("alpha")
            ax.plot(
                g["alpha"],
                g["median_episodes_to_collapse"],
                marker="o",
                lw=1,
                ls="-" if actions == "single" else "--",
                label=f"{actions}, {init}, {obs}",
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("alpha")
        ax.set_title(f"{protocol}: median episodes until the policy collapses", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("episodes (NaN: fewer than one run collapsed)")
    axes[1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(HERE / "fig_race.png", dpi=100)
    plt.close(fig)


def analyse() -> pd.DataFrame:
    df = load_summary().sort_values(["coefs", "protocol", "obs_scale", "actions", "init", "alpha"])
    df.to_csv(HERE / "summary.csv", index=False, float_format="%.4g")
    cols = [
        "coefs",
        "actions",
        "init",
        "obs_scale",
        "protocol",
        "alpha",
        "runs",
        "episodes",
        "frac_initial_hit",
        "frac_reach_150",
        "median_final",
        "episodes_to_150",
        "frac_improved",
        "frac_collapsed",
        "median_episodes_to_collapse",
        "frac_collapsed_before_improving",
    ]
    (HERE / "summary.md").write_text(df[cols].to_markdown(index=False, floatfmt=".3g") + "\n")
    heatmaps(
        df,
        "frac_initial_hit",
        "fraction of initial policies reaching the target in their first 50 episodes",
        "fig_initial_hit.png",
    )
    heatmaps(df, "frac_reach_150", "fraction of runs whose 50-episode bin reaches -150", "fig_reach_150.png")
    heatmaps(df, "median_final", "median final bin (return per episode)", "fig_median_final.png", ".0f")
    heatmaps(
        df,
        "frac_collapsed_before_improving",
        "fraction of runs collapsing (max prob >= 0.99) before improving",
        "fig_collapse_first.png",
    )
    race_figure(df)
    probe = HERE / "probe.csv"
    if probe.exists():
        (HERE / "probe.md").write_text(pd.read_csv(probe).to_markdown(index=False, floatfmt=".3g") + "\n")
    print(df[cols].to_string(index=False))
    return df


if __name__ == "__main__":
    analyse()
