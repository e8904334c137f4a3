"""Figures of the reproduction: Figs. 6-8 (learning curves per alpha, one curve per beta) and Fig. 9 (trajectory)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from uris_auv.dynamics import TARGET_RADIUS


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_learning_curves(curves: pd.DataFrame, out_dir: Path) -> list[Path]:
    """One PNG per alpha, in the style of Figs. 6-8: binned return vs episode, a curve per beta (per cell, where
    ``curves`` has a ``cell`` column: cells that alpha and beta do not name).

    :param curves: rows ``[cell,] alpha, beta, runs, episode, mean, std`` (``episode`` = last episode of the bin)
    :param out_dir: where ``fig_alpha_<alpha>.png`` are written
    :return: the written paths
    """
    plt = _pyplot()
    import seaborn as sns  # the harness's figures are seaborn's too

    paths = []
    for alpha, group in curves.groupby("alpha"):
        fig, ax = plt.subplots(figsize=(7, 4.2))
        if "cell" in group:
            lines = [(f"{name}", g) for name, g in group.groupby("cell", sort=False)]
        else:
            lines = [(f"beta = {beta:g}", g) for beta, g in sorted(group.groupby("beta"), key=lambda kv: -kv[0])]
        for (name, g), color in zip(lines, sns.color_palette(n_colors=len(lines)), strict=True):
            runs = int(g["runs"].iloc[0])
            sns.lineplot(
                x=g["episode"].to_numpy(),
                y=g["mean"].to_numpy(),
                ax=ax,
                lw=1.2,
                color=color,
                label=f"{name} ({runs} runs)",
            )
            ax.fill_between(g["episode"], g["mean"] - g["std"], g["mean"] + g["std"], color=color, alpha=0.15)
        ax.set_xlabel("episode")
        ax.set_ylabel("return per episode (bins of 50, mean over runs)")
        ax.set_title(f"OLPOMDP on URIS (assumed dynamics), alpha = {alpha:g}")
        ax.set_ylim(-510, 0)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right")
        fig.tight_layout()
        path = Path(out_dir) / f"fig_alpha_{alpha:g}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def chase_trajectory(
    theta: np.ndarray,
    net_arch: Sequence[int],
    n_jumps: int = 6,
    seed: int = 0,
    deterministic: bool = False,
    obs_scale: Sequence[float] | None = None,
    env_kwargs: dict | None = None,
) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """Roll the trained controller on the real ``uris_auv`` env, chase protocol (Fig. 9: only the target jumps).

    :param obs_scale: the input factors the controller was trained with (None: unscaled, the paper)
    :param env_kwargs: the env it was trained on, e.g. ``{"actions": "combined", "coefficients": {...}}``

    :return: ``(path, targets, returns)``: (n_jumps * 500 + n_jumps, 2) positions, (n_jumps, 2) targets,
        per-episode returns
    """
    from uris_auv.target_following import URISTargetFollowingEnv

    from sb3_olpomdp.fused.engine import action_probabilities

    env = URISTargetFollowingEnv(protocol="chase", **(env_kwargs or {}))
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    path, targets, returns = [], [], []
    for jump in range(n_jumps):
        if jump:
            obs, info = env.reset()
        targets.append((info["target_x"], info["target_y"]))
        path.append((info["x"], info["y"]))
        total, truncated = 0.0, False
        while not truncated:
            p = action_probabilities(theta, net_arch, obs, obs_scale)
            a = int(np.argmax(p)) if deterministic else int(min((np.cumsum(p) <= rng.random()).sum(), len(p) - 1))
            obs, r, _, truncated, info = env.step(a)
            total += r
            path.append((info["x"], info["y"]))
        returns.append(total)
    return np.array(path), np.array(targets), returns


def plot_trajectory(
    theta: np.ndarray,
    net_arch: Sequence[int],
    path: Path,
    n_jumps: int = 6,
    seed: int = 0,
    title: str = "",
    obs_scale: Sequence[float] | None = None,
    env_kwargs: dict | None = None,
) -> list[float]:
    """Fig. 9-style plot: the vehicle's path while the target jumps ``n_jumps`` times; returns the returns."""
    plt = _pyplot()
    xy, targets, returns = chase_trajectory(theta, net_arch, n_jumps, seed, obs_scale=obs_scale, env_kwargs=env_kwargs)
    fig, ax = plt.subplots(figsize=(6, 6))
    steps = len(xy) // n_jumps
    for k in range(n_jumps):
        seg = xy[k * steps : (k + 1) * steps + 1]
        ax.plot(seg[:, 0], seg[:, 1], lw=1.2, color=f"C{k % 10}")
        circ = plt.Circle(targets[k], TARGET_RADIUS, fill=False, color=f"C{k % 10}", lw=1.5)
        ax.add_patch(circ)
        ax.annotate(f"T{k + 1}", targets[k], textcoords="offset points", xytext=(5, 5), fontsize=9)
    ax.plot(*xy[0], "ko", ms=5, label="start")
    ax.set_aspect("equal")
    # the arena, widened to the whole path (a poor controller may drive far away)
    pts = np.vstack([xy, targets])
    half = max(25.0, float(np.abs(pts).max()) + 2.0)
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.grid(alpha=0.3)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title or "Trained controller, target jumps every 50 s (chase)", fontsize=9)
    ax.legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return returns
