"""The cross-task report as TensorBoard data, under ``OUT/report/tb/``, beside every task's own (``OUT/<task>/report/
tb/``) and the runs, so that ``tensorboard --logdir OUT`` shows the whole suite.

Runs written:

* ``report/tb/suite/<algo>``: the algo's normalised IQM with its 95% CI against env steps
  (``suite/vs_env_steps/normalized_iqm``, ``.../ci95_low``, ``.../ci95_high``; step = env steps) and against
  wall-clock milliseconds (``suite/vs_wallclock_ms/...``); its performance profile (``suite/profile/fraction_above``
  with its CI; step = 1000 tau, i.e. the normalised score in thousandths); its aggregates at step 0
  (``suite/final/<metric>`` with ``..._ci95_low``/``..._ci95_high`` for median, iqm, mean, optimality_gap; a
  group's as ``suite/final/<group>/<metric>``); and P(algo > Y) for every other algo Y at step 0
  (``suite/improvement/over_<Y>`` with its CI);
* ``report/tb/suite_tables``: the aggregates, the probability-of-improvement matrix and the per-task tables as
  Markdown text (TensorBoard's Text tab), and the custom-scalars layout ``suite: <name>`` -- a multiline chart of
  every algo's curve and a margin chart (value and CI) per curve, profile, aggregate and improvement -- plus the
  ``runs`` category (every run's ``eval/mean_reward``).

Every series of a margin chart is written whole by every run that writes any of it, on the same steps, so every
chart resolves its tags (no "Missing Tags").
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path
from typing import Any

import pandas as pd

from sb3_olpomdp.harness.report.stratified import AGGREGATES
from sb3_olpomdp.harness.report.tensorboard import tensorboard_writer

TB_DIR = "tb"
ROOT = "suite"
CURVE_TAG, LOW, HIGH = "normalized_iqm", "ci95_low", "ci95_high"
FAMILIES = {"step": f"{ROOT}/vs_env_steps", "seconds": f"{ROOT}/vs_wallclock_ms"}
PROFILE = f"{ROOT}/profile"


def _slug(name: str) -> str:
    """A tag-safe name: letters, digits, ``_``, ``-`` and ``.``."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "group"


def _final_prefix(group: str, all_tasks: str) -> str:
    return f"{ROOT}/final" if group == all_tasks else f"{ROOT}/final/{_slug(group)}"


def _triple(writer: Any, prefix: str, name: str, value: float, low: float, high: float, step: int, wall: float) -> None:
    """``prefix/name``, ``prefix/name_ci95_low``, ``prefix/name_ci95_high`` at ``step``."""
    for tag, v in ((name, value), (f"{name}_{LOW}", low), (f"{name}_{HIGH}", high)):
        writer.add_scalar(f"{prefix}/{tag}", float(v), step, walltime=wall)


def _write_algo(
    writer: Any,
    algo: str,
    agg: pd.DataFrame,
    poi: pd.DataFrame,
    profiles: pd.DataFrame,
    curves: dict[str, pd.DataFrame],
    all_tasks: str,
    base: float,
) -> None:
    for key, curve in curves.items():
        to_step = (lambda x: int(round(x))) if key == "step" else (lambda x: int(round(1000.0 * x)))
        for r in curve[curve["algo"] == algo].itertuples():
            step = to_step(r.x)
            for tag, v in ((CURVE_TAG, r.iqm), (LOW, r.ci_low), (HIGH, r.ci_high)):
                writer.add_scalar(f"{FAMILIES[key]}/{tag}", float(v), step, walltime=base)
    for r in profiles[profiles["algo"] == algo].itertuples():
        step = int(round(1000.0 * r.tau))
        for tag, v in (("fraction_above", r.fraction), (LOW, r.ci_low), (HIGH, r.ci_high)):
            writer.add_scalar(f"{PROFILE}/{tag}", float(v), step, walltime=base)
    for r in agg[agg["algo"] == algo].to_dict("records"):
        for metric in AGGREGATES:
            _triple(
                writer,
                _final_prefix(r["group"], all_tasks),
                metric,
                r[metric],
                r[f"{metric}_ci_low"],
                r[f"{metric}_ci_high"],
                0,
                base,
            )
    for r in poi[(poi["algo_x"] == algo) & (poi["group"] == all_tasks)].itertuples():
        _triple(writer, f"{ROOT}/improvement", f"over_{_slug(r.algo_y)}", r.p_x_better, r.ci_low, r.ci_high, 0, base)


def layout_summary(layout: dict[str, dict[str, list[Any]]]) -> Any:
    """The custom-scalars layout as TensorBoard's summary: ``{category: {chart: ["Multiline", [regex, ...]] or
    ["Margin", [value, lower, upper, value, lower, upper, ...]]}}`` (a margin chart may have several series, which
    PyTorch's ``add_custom_scalars`` does not write)."""
    from tensorboard.compat.proto.summary_pb2 import Summary, SummaryMetadata
    from tensorboard.compat.proto.tensor_pb2 import TensorProto
    from tensorboard.compat.proto.tensor_shape_pb2 import TensorShapeProto
    from tensorboard.plugins.custom_scalar import layout_pb2, metadata

    categories = []
    for title, charts in layout.items():
        built = []
        for chart, (kind, tags) in charts.items():
            if kind == "Multiline":
                built.append(layout_pb2.Chart(title=chart, multiline=layout_pb2.MultilineChartContent(tag=tags)))
                continue
            series = [
                layout_pb2.MarginChartContent.Series(value=tags[i], lower=tags[i + 1], upper=tags[i + 2])
                for i in range(0, len(tags), 3)
            ]
            built.append(layout_pb2.Chart(title=chart, margin=layout_pb2.MarginChartContent(series=series)))
        categories.append(layout_pb2.Category(title=title, chart=built))
    proto = layout_pb2.Layout(category=categories).SerializeToString()
    tensor = TensorProto(dtype="DT_STRING", string_val=[proto], tensor_shape=TensorShapeProto())
    plugin = SummaryMetadata(plugin_data=SummaryMetadata.PluginData(plugin_name=metadata.PLUGIN_NAME))
    return Summary(value=[Summary.Value(tag=metadata.CONFIG_SUMMARY_TAG, tensor=tensor, metadata=plugin)])


def suite_layout(name: str, agg: pd.DataFrame, poi: pd.DataFrame, algos: list[str], all_tasks: str) -> dict:
    """The custom-scalars layout of the cross-task data (see the module docstring)."""
    charts: dict[str, list[Any]] = {}
    for family, axis in ((FAMILIES["step"], "env steps"), (FAMILIES["seconds"], "wall-clock ms")):
        charts[f"normalised IQM vs {axis}: every algo"] = ["Multiline", [rf"^{re.escape(family)}/{CURVE_TAG}$"]]
        charts[f"normalised IQM and 95% CI vs {axis}"] = ["Margin", [f"{family}/{t}" for t in (CURVE_TAG, LOW, HIGH)]]
    charts["performance profiles (x: normalised score x 1000)"] = ["Multiline", [rf"^{PROFILE}/fraction_above$"]]
    charts["performance profiles and 95% CI"] = ["Margin", [f"{PROFILE}/{t}" for t in ("fraction_above", LOW, HIGH)]]
    for group in agg["group"].unique():
        prefix = _final_prefix(group, all_tasks)
        for metric in AGGREGATES:
            tags = [f"{prefix}/{metric}", f"{prefix}/{metric}_{LOW}", f"{prefix}/{metric}_{HIGH}"]
            charts[f"{group}: {metric} of normalised scores and 95% CI (step 0)"] = ["Margin", tags]
    ys = sorted(set(poi.loc[poi["group"] == all_tasks, "algo_y"]), key=algos.index)
    if ys:
        series = []
        for y in ys:
            tag = f"{ROOT}/improvement/over_{_slug(y)}"
            series += [tag, f"{tag}_{LOW}", f"{tag}_{HIGH}"]
        charts["P(algo > Y) and 95% CI, every Y (step 0)"] = ["Margin", series]
    return {
        f"suite: {name}": charts,
        "runs": {"every run: eval/mean_reward vs env steps": ["Multiline", [r"^eval/mean_reward$"]]},
    }


def write_suite_tensorboard(
    report_dir: Path,
    spec: dict[str, Any],
    agg: pd.DataFrame,
    poi: pd.DataFrame,
    profiles: pd.DataFrame,
    steps: pd.DataFrame,
    seconds: pd.DataFrame,
) -> Path:
    """Write ``report_dir/tb/`` afresh (a previous one is removed) and return its path.

    :param report_dir: the suite's report folder
    :param spec: the stored suite spec (its ``name`` titles the layout)
    :param agg: the aggregates table
    :param poi: the probability-of-improvement table
    :param profiles: the performance profiles
    :param steps: the sample-efficiency curves against env steps
    :param seconds: the same against wall-clock seconds
    """
    from sb3_olpomdp.harness.report.cross_task import ALL_TASKS, aggregates_markdown, improvement_markdown

    tb = Path(report_dir) / TB_DIR
    shutil.rmtree(tb, ignore_errors=True)
    base = time.time()
    algos = list(dict.fromkeys(agg["algo"]))
    for algo in algos:
        writer = tensorboard_writer(tb / ROOT / str(algo))
        _write_algo(writer, algo, agg, poi, profiles, {"step": steps, "seconds": seconds}, ALL_TASKS, base)
        writer.close()
    writer = tensorboard_writer(tb / "suite_tables")
    writer.add_text("suite/aggregates", aggregates_markdown(agg, ALL_TASKS), 0, walltime=base)
    if not poi.empty:
        writer.add_text("suite/probability_of_improvement", improvement_markdown(poi, ALL_TASKS), 0, walltime=base)
    tasks_md = Path(report_dir) / "tasks.md"
    if tasks_md.is_file():
        writer.add_text("suite/tasks", tasks_md.read_text(), 0, walltime=base)
    writer.file_writer.add_summary(layout_summary(suite_layout(str(spec.get("name", "")), agg, poi, algos, ALL_TASKS)))
    writer.close()
    return tb
