"""The report of multi-run cells (``reproduce``'s outputs, and ``report`` of a ``multirun`` sweep).

From saved cells ``(meta, binned, theta)`` it writes into one folder:

* ``curves.csv`` -- alpha, beta (as given, ``1e-05``), runs, episode (last of the bin), mean, std, sem, q25,
  q75 over runs (4 decimals); first a ``cell`` column (the cell's name) where alpha and beta do not name the
  cells (a grid over another option or an env kwarg, several seeds): :func:`named_by_alpha_beta`;
* ``summary.csv`` / ``summary.md`` -- converged return (mean of the last 1000 episodes: mean, std over
  runs, best and worst run), episodes until the mean curve first reaches -150 and -120 (Markdown by
  :func:`~sb3_olpomdp.harness.report.tables.markdown`, the one Markdown writer); the ``cell`` column as above;
* ``tb/<cell>/`` -- TensorBoard scalars ``reproduce/mean_return``, ``reproduce/std_return`` at step = episode
  (by :func:`~sb3_olpomdp.harness.report.tensorboard.tensorboard_writer`, rewritten, never duplicated);
* ``fig_alpha_<alpha>.png`` (Figs. 6-8: a curve per beta, or per cell where alpha and beta do not name them)
  and ``fig9_trajectory.png`` / ``.json`` (the best cell's best run on ``uris_auv``'s chase protocol).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sb3_olpomdp.harness.report.curves import first_reach_index
from sb3_olpomdp.harness.report.tables import markdown
from sb3_olpomdp.harness.report.tensorboard import tensorboard_writer
from sb3_olpomdp.harness.run.atomic import write_text_atomic

THRESHOLDS = (-150.0, -120.0)
CONVERGED_EPISODES = 1000
MEAN_TAG, STD_TAG = "reproduce/mean_return", "reproduce/std_return"
Cell = tuple[dict[str, Any], np.ndarray, np.ndarray]


def cell_label(meta: dict[str, Any]) -> str:
    """The paper's setting name ``a<alpha>_b<beta>`` of a cell.

    :param meta: the cell's meta
    """
    return f"a{meta['alpha']:g}_b{meta['beta']:g}"


def named_by_alpha_beta(cells: Sequence[Cell], labels: Sequence[str]) -> bool:
    """Whether every cell is named ``a<alpha>_b<beta>`` (:func:`cell_label`) and no two share alpha and beta: then
    the tables and figures name the cells by alpha and beta alone (the paper's 3 x 3 grid), else by name too.

    :param cells: the saved cells
    :param labels: their names
    """
    names = [cell_label(meta) for meta, _, _ in cells]
    return list(labels) == names and len(set(names)) == len(names)


def _points(meta: dict[str, Any]) -> int:
    """Training episodes per curve point."""
    return int(meta.get("eval_every") or meta["bin"])


def first_reach(episodes: np.ndarray, curve: np.ndarray, threshold: float) -> float:
    """Episode (bin end) at which ``curve`` first reaches ``threshold``; NaN if never.

    :param episodes: the x of the points
    :param curve: the y of the points
    :param threshold: the return to reach
    """
    first = first_reach_index(curve, threshold)
    return float("nan") if first is None else float(episodes[first])


def curves_table(cells: Sequence[Cell], labels: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per (cell, point): alpha, beta, runs, episode, mean, std, sem, q25, q75 over runs; with ``labels``
    first the cell's name (``cell``).

    :param cells: the saved cells
    :param labels: their names, or None for no ``cell`` column
    """
    frames = []
    for c, (meta, binned, _) in enumerate(cells):
        episodes = (np.arange(binned.shape[1]) + 1) * _points(meta)
        mean = binned.mean(axis=0)
        std = binned.std(axis=0, ddof=1) if binned.shape[0] > 1 else np.zeros_like(mean)
        q25, q75 = np.percentile(binned, [25, 75], axis=0)
        frames.append(
            pd.DataFrame(
                ({} if labels is None else {"cell": labels[c]})
                | {
                    "alpha": meta["alpha"],
                    "beta": meta["beta"],
                    "runs": binned.shape[0],
                    "episode": episodes,
                    "mean": mean,
                    "std": std,
                    "sem": std / np.sqrt(binned.shape[0]),
                    "q25": q25,
                    "q75": q75,
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def _converged(meta: dict[str, Any], binned: np.ndarray) -> np.ndarray:
    """(R,) each run's mean over the last 1000 episodes."""
    return binned[:, -max(1, CONVERGED_EPISODES // _points(meta)) :].mean(axis=1)


def summary_table(cells: Sequence[Cell], labels: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per cell, sorted by alpha, then beta descending, then name (see the module docstring).

    :param cells: the saved cells
    :param labels: their names, or None for no ``cell`` column
    """
    rows = []
    for c, (meta, binned, _) in enumerate(cells):
        episodes = (np.arange(binned.shape[1]) + 1) * _points(meta)
        mean, last = binned.mean(axis=0), _converged(meta, binned)
        rows.append(
            ({} if labels is None else {"cell": labels[c]})
            | dict(
                alpha=meta["alpha"],
                beta=meta["beta"],
                runs=binned.shape[0],
                episodes=meta["episodes"],
                converged_mean=float(last.mean()),
                converged_std=float(last.std(ddof=1)) if last.size > 1 else 0.0,
                converged_best=float(last.max()),
                converged_worst=float(last.min()),
                **{f"episodes_to_{int(-t)}": first_reach(episodes, mean, t) for t in THRESHOLDS},
                seconds=meta.get("seconds", float("nan")),
                command=meta.get("command", ""),
            )
        )
    order = ["alpha", "beta"] + ([] if labels is None else ["cell"])
    return pd.DataFrame(rows).sort_values(order, ascending=[True, False, True][: len(order)], kind="stable")


def summary_markdown(summary: pd.DataFrame) -> str:
    """The Markdown table of converged performance and episodes to -150 / -120.

    :param summary: :func:`summary_table`
    """

    def episodes(v: float) -> str:
        return "never" if not np.isfinite(v) else f"{int(v):,}"

    table = pd.DataFrame(
        ({"cell": list(summary["cell"])} if "cell" in summary else {})
        | {
            "alpha": [f"{v:g}" for v in summary["alpha"]],
            "beta": [f"{v:g}" for v in summary["beta"]],
            "runs": [str(v) for v in summary["runs"]],
            "converged return (last 1000 ep.), mean ± std over runs": [
                f"{m:.1f} ± {s:.1f}" for m, s in zip(summary["converged_mean"], summary["converged_std"], strict=True)
            ],
            "best / worst run": [
                f"{b:.1f} / {w:.1f}" for b, w in zip(summary["converged_best"], summary["converged_worst"], strict=True)
            ],
            **{f"episodes to {int(t)}": [episodes(v) for v in summary[f"episodes_to_{int(-t)}"]] for t in THRESHOLDS},
        }
    )
    return markdown(table, compact=True) + "\n"


def write_curve_scalars(log_dir: Path, curves: pd.DataFrame) -> None:
    """One cell's curve as TensorBoard scalars (replacing the event files there).

    :param log_dir: the TensorBoard run
    :param curves: the cell's rows of :func:`curves_table`
    """
    with tensorboard_writer(Path(log_dir), replace=True) as writer:
        for row in curves.itertuples():
            writer.add_scalar(MEAN_TAG, row.mean, global_step=int(row.episode))
            writer.add_scalar(STD_TAG, row.std, global_step=int(row.episode))


def _trajectory(out: Path, cells: Sequence[Cell], summary: pd.DataFrame) -> None:
    """Fig. 9: the best cell's best run driving ``uris_auv`` on the chase protocol."""
    from sb3_olpomdp.harness.report.paper_figures import plot_trajectory

    best = int(np.argmax([float(_converged(m, b).mean()) for m, b, _ in cells]))
    meta, binned, theta = cells[best]
    run = int(np.argmax(_converged(meta, binned)))
    returns = plot_trajectory(
        theta[run],
        meta["net_arch"],
        out / "fig9_trajectory.png",
        n_jumps=6,
        seed=0,
        obs_scale=meta.get("obs_scale"),
        env_kwargs={"actions": meta.get("actions", "single"), "coefficients": meta.get("coefficients")},
        title=f"Fig. 9: run {run} of alpha={meta['alpha']:g}, beta={meta['beta']:g}; target jumps every 50 s",
    )
    info = {"alpha": meta["alpha"], "beta": meta["beta"], "run": run, "returns": returns}
    write_text_atomic(out / "fig9_trajectory.json", json.dumps(info, indent=1))


def write_multirun_report(
    out: Path, cells: Sequence[Cell], figures: bool = True, labels: Sequence[str] | None = None
) -> None:
    """Write curves.csv, summary.csv/.md, TensorBoard scalars and the figures of ``cells`` into ``out``.

    :param out: the folder
    :param cells: the saved cells (nothing is written without any)
    :param figures: also the PNG figures
    :param labels: the cells' names (their TensorBoard runs ``tb/<label>``); default ``a<alpha>_b<beta>``
    """
    if not cells:
        return
    out = Path(out)
    labels = [cell_label(meta) for meta, _, _ in cells] if labels is None else list(labels)
    named = None if named_by_alpha_beta(cells, labels) else labels  # the cell column, where alpha, beta don't name
    curves = curves_table(cells, named)
    exact = curves.assign(alpha=curves["alpha"].map("{:g}".format), beta=curves["beta"].map("{:g}".format))
    write_text_atomic(out / "curves.csv", exact.to_csv(index=False, float_format="%.4f"))  # alpha 1e-05, not 0.0000
    summary = summary_table(cells, named)
    write_text_atomic(out / "summary.csv", summary.to_csv(index=False))
    write_text_atomic(out / "summary.md", summary_markdown(summary))
    for label, cell in zip(labels, cells, strict=True):
        write_curve_scalars(out / "tb" / label, curves_table([cell]))
    if figures:
        from sb3_olpomdp.harness.report.paper_figures import plot_learning_curves

        plot_learning_curves(curves, out)
        _trajectory(out, cells, summary)


#: what a saved cell's ``meta`` must hold for the report
CELL_META_KEYS = ("alpha", "beta", "runs", "episodes", "bin", "net_arch")


def _read_cell(load: Any, path: Path) -> tuple[Cell | None, str]:
    """``(cell, "")`` of a saved cell the report can use, else ``(None, why not)``: a cell's file is data, so a
    corrupt one is a cell left out, not a traceback."""
    from sb3_olpomdp.harness.run.multirun import CELL_FILE

    try:
        found = load(path)
    except Exception as err:  # noqa: BLE001 - any unreadable file leaves its cell out, named
        return None, f"{CELL_FILE} cannot be read ({type(err).__name__}: {str(err)[:200]})"
    if found is None:
        return None, f"no {CELL_FILE} (not finished)"
    meta, binned, theta = found
    if not isinstance(meta, dict) or any(key not in meta for key in CELL_META_KEYS):
        return None, f"{CELL_FILE} has no meta with {', '.join(CELL_META_KEYS)}"
    if binned.ndim != 2 or binned.dtype.kind != "f" or theta.dtype.kind != "f" or binned.shape[1] == 0:
        return None, f"{CELL_FILE} holds no (runs, bins) float array of returns"
    return found, ""


def load_sweep_cells(out: Path, spec: dict[str, Any]) -> tuple[list[Cell], list[str], list[str]]:
    """The saved cells of a ``multirun`` sweep (``OUT/<label>/seed-<k>/cell.npz``), their names and the
    problems of the cells that are missing.

    :param out: the ``--out`` folder of ``compare``
    :param spec: its stored spec
    """
    from sb3_olpomdp.harness.report.run_data import expected_runs
    from sb3_olpomdp.harness.run.multirun import CELL_FILE, load_cell

    runs = expected_runs(spec)
    several = len({seed for _, seed in runs}) > 1
    cells, labels, problems = [], [], []
    for label, seed in runs:
        found, why = _read_cell(load_cell, Path(out) / label / f"seed-{seed}" / CELL_FILE)
        if found is None:
            problems.append(f"{label}/seed-{seed}: {why}")
            continue
        cells.append(found)
        labels.append(f"{label}_seed{seed}" if several else label)
    return cells, labels, problems


def write_loaded_cells(
    report_dir: Path, cells: list[Cell], labels: list[str], problems: list[str], source: str, strict: bool = False
) -> Path:
    """:func:`write_multirun_report` of cells loaded by :func:`load_sweep_cells` into ``report_dir``; the cells that
    could not be read are printed as left out.

    :param source: what the cells were read from, for the error message
    :param strict: a cell that is not finished is an error (else it is named and left out)
    :raises UsageError: no cell (or, with ``strict``, not every cell) can be read
    """
    from sb3_olpomdp.errors import UsageError

    if problems and (strict or not cells):
        raise UsageError(f"{len(problems)} cell(s) of {source} cannot be read: {'; '.join(problems)}")
    write_multirun_report(report_dir, cells, labels=labels)
    for problem in problems:
        print(f"left out: {problem}")
    return report_dir


def write_sweep_report(out: Path, spec: dict[str, Any], strict: bool) -> Path:
    """``report OUT`` of a ``multirun`` sweep: :func:`write_multirun_report` of its cells into ``OUT/report``.

    :param out: the ``--out`` folder of ``compare``
    :param spec: its stored spec
    :param strict: a cell that is not finished is an error (else it is named and left out)
    :raises UsageError: no cell (or, with ``strict``, not every cell) can be read
    """
    cells, labels, problems = load_sweep_cells(out, spec)
    return write_loaded_cells(Path(out) / "report", cells, labels, problems, repr(str(out)), strict)
