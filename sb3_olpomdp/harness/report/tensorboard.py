"""The comparison as TensorBoard data, under ``OUT/report/tb/``, so that ``tensorboard --logdir OUT`` alone
answers "which converges faster" beside the runs' own curves.

Runs written (TensorBoard names them by their path under the log dir):

* ``report/tb/mean/<algo>``: the mean evaluation return over seeds and its 95% bootstrap CI, as the tag family
  ``vs_env_steps/`` (``mean_return``, ``ci95_low``, ``ci95_high``; step = env steps) and the tag family
  ``vs_wallclock_ms/`` (the same; step = wall-clock milliseconds since the runs started, as a step must be an
  integer). TensorBoard's own time axes are set to match: each point's wall time is the report's start plus
  the run's elapsed seconds there, so the "Relative" axis reads wall-clock time too;
* ``report/tb/threshold``: the threshold as the tags ``vs_env_steps/threshold`` and ``vs_wallclock_ms/threshold``,
  and the custom-scalars layout: one chart of every algo's mean curve with the threshold per x axis (a regex of
  both tags), and the mean with its CI as margin charts (the three tags of the mean runs: TensorBoard shows
  "Missing Tags" for a run that has some of a margin chart's tags but not all, so the threshold has its own tag);
* ``report/tb/hparams`` (the HParams experiment: hyperparameters and metrics) and
  ``report/tb/hparams/<algo>/seed-<k>`` (one session per run: ``algo``, ``seed``, ``engine``, ``n_timesteps``
  and the run's hyperparameters, with the metrics ``final_return``, ``steps_to_threshold``,
  ``seconds_to_threshold`` and ``converged``; a run that never converged has no ``*_to_threshold`` value).

In a suite (the stored spec names its ``task``) every tag is prefixed with ``<task>/`` and the layout's categories
are the task's, so that ``tensorboard --logdir OUT`` of the whole suite shows each task's charts with its own runs
only; the runs' own curves are then one category of the cross-task report's layout.

Written with PyTorch's ``SummaryWriter`` (the writer SB3 logs with) and TensorBoard's own HParams summaries.
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sb3_olpomdp.harness.report.curves import time_grid

TB_DIR = "tb"
STEPS_FAMILY = "vs_env_steps"
SECONDS_FAMILY = "vs_wallclock_ms"
MEAN_TAG, LOW_TAG, HIGH_TAG = "mean_return", "ci95_low", "ci95_high"
THRESHOLD_TAG = "threshold"
METRICS = {
    "final_return": "the run's last evaluation return",
    "steps_to_threshold": "env steps at the run's first evaluation >= the threshold (empty: never)",
    "seconds_to_threshold": "wall-clock seconds at that evaluation (empty: never)",
    "converged": "1 if the run reached the threshold, else 0",
}


def tensorboard_writer(path: Path, replace: bool = False) -> Any:
    """PyTorch's ``SummaryWriter`` (the writer SB3 logs with) on ``path``: the one TensorBoard writer of the
    reports (``report``'s comparison data and the multi-run cells' curves of ``reproduce``).

    :param path: the log dir of one TensorBoard run
    :param replace: remove the event files already there first (a curve rewritten from saved data is never
        duplicated)
    """
    from torch.utils.tensorboard import SummaryWriter

    if replace and Path(path).is_dir():
        for f in Path(path).glob("events.out.tfevents.*"):
            f.unlink()
    return SummaryWriter(log_dir=str(path))


def _write_curve(writer: Any, curve: pd.DataFrame, family: str, to_step: Any, base: float) -> None:
    """One algo's mean and CI on ``family/``; ``to_step`` maps the curve's ``x`` to an integer step."""
    for row in curve.itertuples(index=False):
        elapsed = float(row.elapsed_seconds)
        step, walltime = int(to_step(row.x)), base + (elapsed if np.isfinite(elapsed) else 0.0)
        for tag, value in ((MEAN_TAG, row.mean), (LOW_TAG, row.ci_low), (HIGH_TAG, row.ci_high)):
            writer.add_scalar(f"{family}/{tag}", float(value), step, walltime=walltime)


def _ms(seconds: float) -> int:
    return int(round(1000.0 * seconds))


def tag_prefix(spec: dict[str, Any]) -> str:
    """``<task>/`` for a task of a suite (its stored spec names the task), else ``""``."""
    return f"{spec['task']}/" if spec.get("task") else ""


def _layout(name: str, prefix: str = "") -> dict[str, dict[str, list[Any]]]:
    """The custom-scalars layout: every algo's mean curve with the threshold on one chart per x axis, the mean
    with its CI (margin charts), and (outside a suite) every run's own evaluation curve."""
    means, margins = {}, {}
    for family, axis in ((f"{prefix}{STEPS_FAMILY}", "env steps"), (f"{prefix}{SECONDS_FAMILY}", "wall-clock ms")):
        means[f"mean evaluation return vs {axis}: every algo, and the threshold"] = [
            "Multiline",
            [rf"^{re.escape(family)}/({MEAN_TAG}|{THRESHOLD_TAG})$"],
        ]
        margins[f"mean and 95% CI vs {axis}"] = ["Margin", [f"{family}/{t}" for t in (MEAN_TAG, LOW_TAG, HIGH_TAG)]]
    layout = {f"comparison: {name}": {**means, **margins}}
    if not prefix:
        layout["runs"] = {"every run: eval/mean_reward vs env steps": ["Multiline", [r"^eval/mean_reward$"]]}
    return layout


def _write_threshold(
    tb: Path,
    steps_curve: pd.DataFrame,
    seconds_curve: pd.DataFrame,
    threshold: float,
    name: str,
    base: float,
    prefix: str = "",
) -> None:
    """The run ``threshold``: the threshold on both tag families, over the x range of the curves, and the layout."""
    writer = tensorboard_writer(tb / "threshold")
    for family, curve, to_step in ((STEPS_FAMILY, steps_curve, int), (SECONDS_FAMILY, seconds_curve, _ms)):
        if curve.empty:
            continue
        x = curve["x"].to_numpy(dtype=float)
        positive = x[x > 0]
        grid = time_grid(float(x.max()), float(positive.min()) if len(positive) else 0.0)
        for step in sorted({to_step(xv) for xv in grid}):
            writer.add_scalar(f"{prefix}{family}/{THRESHOLD_TAG}", float(threshold), step, walltime=base)
    writer.add_custom_scalars(_layout(name, prefix))
    writer.close()


# ---------------------------------------------------------------------------------------------- hparams
def _hparam_value(v: Any) -> bool | float | str:
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, float, np.integer, np.floating)):
        return float(v)
    return str(v)


def run_hparams(algo: str, seed: int, entry: dict[str, Any] | None) -> dict[str, bool | float | str]:
    """One run's HParams row: ``algo`` (the spec's label), ``seed``, and from the spec's entry for the label the
    base algorithm, engine, budget and hyperparameters (rl-zoo3's own ``n_timesteps`` left out: the spec's
    budget is the one that ran).

    :param algo: the label.
    :param seed: the seed.
    :param entry: the label's entry of the stored spec's ``algos`` (``None`` if unknown).
    """
    entry = entry or {}
    hparams = {k: _hparam_value(v) for k, v in (entry.get("hyperparams") or {}).items() if k != "n_timesteps"}
    for key in ("engine", "n_timesteps"):
        if key in entry:
            hparams[key] = _hparam_value(entry[key])
    if "algo" in entry:
        hparams["base_algo"] = str(entry["algo"])
    hparams.update({"algo": algo, "seed": float(seed)})
    return hparams


def _experiment_pb(rows: list[dict[str, bool | float | str]], start: float) -> Any:
    from tensorboard.plugins.hparams import summary_v2 as hp

    names = ["algo", "seed"] + sorted({k for r in rows for k in r} - {"algo", "seed"})
    hparams = []
    for key in names:
        values = [r[key] for r in rows if key in r]
        kinds = {type(v) for v in values}
        domain = hp.Discrete(sorted(set(values))) if len(kinds) == 1 else None
        hparams.append(hp.HParam(key, domain))
    metrics = [hp.Metric(tag, display_name=tag, description=desc) for tag, desc in METRICS.items()]
    return hp.hparams_config_pb(hparams, metrics, time_created_secs=start)


def _session_end_pb() -> Any:
    """The HParams summary that ends a session as a success (PyTorch's ``hparams`` summaries)."""
    from torch.utils.tensorboard.summary import hparams

    return hparams({"algo": ""}, {})[2]


def _write_hparams(tb: Path, per_seed: pd.DataFrame, entries: dict[str, dict[str, Any]], base: float) -> None:
    from tensorboard.plugins.hparams import summary_v2 as hp

    rows = [run_hparams(r.algo, int(r.seed), entries.get(r.algo)) for r in per_seed.itertuples(index=False)]
    writer = tensorboard_writer(tb / "hparams")
    writer.file_writer.add_summary(_experiment_pb(rows, base), walltime=base)
    writer.close()
    for row, r in zip(rows, per_seed.itertuples(index=False)):
        writer = tensorboard_writer(tb / "hparams" / str(r.algo) / f"seed-{int(r.seed)}")  # the session's run
        trial = f"{r.algo}/seed-{int(r.seed)}"
        writer.file_writer.add_summary(hp.hparams_pb(row, trial_id=trial, start_time_secs=base))
        metrics = {"final_return": r.final_mean_reward, "converged": float(r.converged)}
        if r.converged:
            metrics.update(steps_to_threshold=r.steps_to_threshold, seconds_to_threshold=r.seconds_to_threshold)
        for tag, value in metrics.items():
            writer.add_scalar(tag, float(value), int(r.final_step), walltime=base)
        writer.file_writer.add_summary(_session_end_pb(), walltime=base)
        writer.close()


def algo_entries(spec: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The stored spec's ``algos`` (a list of resolved entries, as ``compare`` writes it) by label."""
    algos = spec.get("algos") or []
    if isinstance(algos, dict):
        return {str(k): dict(v or {}) for k, v in algos.items()}
    return {str(e["label"]): e for e in algos if isinstance(e, dict) and "label" in e}


def write_tensorboard(
    report_dir: Path,
    steps_curve: pd.DataFrame,
    seconds_curve: pd.DataFrame,
    per_seed: pd.DataFrame,
    spec: dict[str, Any],
    threshold: float,
) -> Path:
    """Write ``report_dir/tb/`` afresh (a previous one is removed) and return its path.

    :param report_dir: the report folder.
    :param steps_curve: :func:`~sb3_olpomdp.harness.report.curves.curve_vs_steps` of the report's table.
    :param seconds_curve: :func:`~sb3_olpomdp.harness.report.curves.curve_vs_seconds` of it.
    :param per_seed: the report's per-run table (algo, seed, converged, steps/seconds_to_threshold, final_step,
        final_mean_reward).
    :param spec: the stored spec (its ``algos`` give the hyperparameters, its ``name`` the layout's title).
    :param threshold: the threshold.
    """
    tb = Path(report_dir) / TB_DIR
    shutil.rmtree(tb, ignore_errors=True)
    base = time.time()
    prefix = tag_prefix(spec)
    for algo in sorted(steps_curve["algo"].unique()):
        writer = tensorboard_writer(tb / "mean" / str(algo))
        _write_curve(writer, steps_curve[steps_curve["algo"] == algo], f"{prefix}{STEPS_FAMILY}", int, base)
        seconds = seconds_curve[seconds_curve["algo"] == algo].assign(elapsed_seconds=lambda d: d["x"])
        _write_curve(writer, seconds, f"{prefix}{SECONDS_FAMILY}", _ms, base)
        writer.close()
    _write_threshold(tb, steps_curve, seconds_curve, threshold, str(spec.get("name", "")), base, prefix)
    _write_hparams(tb, per_seed, algo_entries(spec), base)
    return tb
