"""``sb3-olpomdp report OUT`` on a suite: every task's own report, and the comparison across tasks on normalised
scores (Agarwal et al., 2021), written to ``OUT/report/``.

Per task (``OUT/<task>/report/``): the single-env report -- convergence table, curves, figures, TensorBoard data --
as ``report OUT/<task>`` writes it.

Across tasks, a run's score is its final evaluation return normalised by its task's random and reference scores,
``(score - random) / (reference - random)`` (0: the random policy, 1: the reference), and:

* ``scores.csv`` -- every run's final return and normalised score;
* ``aggregates.csv`` -- per algo (over all tasks, and per group of tasks when the suite names groups) rliable's
  median, IQM, mean and optimality gap of normalised scores with 95% stratified-bootstrap intervals (runs resampled
  within each task);
* ``probability_of_improvement.csv`` -- P(X > Y) of every ordered pair with its interval, on the tasks both ran;
* ``performance_profiles.csv`` -- per algo the fraction of runs with a normalised score above each tau, with
  intervals;
* ``sample_efficiency_steps.csv`` / ``sample_efficiency_seconds.csv`` -- per algo the normalised IQM against env
  steps and against wall-clock seconds, with intervals: a run's score at x is its last evaluation at or before x
  (after its last evaluation, its final one), so every task counts at every x;
* ``tasks.md`` -- one table per task in the style of rl-zoo3's benchmark page, with intervals: final return (IQM
  with its CI, mean and std), normalised IQM, budget, seeds converged, env steps and wall-clock to threshold
  (median with the CI of the median) and where the hyperparameters came from;
* the figures (:mod:`~sb3_olpomdp.harness.report.cross_task_figures`), ``summary.md`` (the aggregates table the
  console prints), ``report.md`` (all of it) and ``tb/`` (the same aggregates as TensorBoard data:
  :mod:`~sb3_olpomdp.harness.report.cross_task_tensorboard`).

An algo is aggregated over the tasks it ran (a task it cannot run is listed, never imputed), on the same number of
runs per task (the smallest number read in full; the runs left out are listed). Intervals are percentile
intervals of ``N_BOOT`` replicates from one seeded generator, as rliable computes them
(:mod:`~sb3_olpomdp.harness.report.stratified`).
"""

from __future__ import annotations

import itertools
import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.report import tables
from sb3_olpomdp.harness.report.curves import BOOT_SEED, N_BOOT
from sb3_olpomdp.harness.report.improvement import improvement_intervals
from sb3_olpomdp.harness.report.run_data import RunProblem, machines_sentence, run_machines
from sb3_olpomdp.harness.report.stored_spec import eval_mode_phrase
from sb3_olpomdp.harness.report.stratified import (
    AGGREGATES,
    aggregates,
    bootstrap,
    fraction_above,
    iqm,
    percentile_interval,
)
from sb3_olpomdp.harness.run.atomic import write_text_atomic

REPORT_DIR = "report"
#: points of each sample-efficiency curve (geometric in env steps or seconds) and of a performance profile
N_CURVE_POINTS = 40
N_TAUS = 101
ALL_TASKS = "all tasks"


@dataclass
class TaskData:
    """What the cross-task view needs of one task's report."""

    name: str
    spec: dict[str, Any]
    per_seed: pd.DataFrame
    eval: pd.DataFrame
    conv: pd.DataFrame
    finals: pd.DataFrame
    random: float
    reference: float
    problems: list[RunProblem] = field(default_factory=list)

    def normalise(self, values: Any) -> Any:
        """``(values - random) / (reference - random)``."""
        return (values - self.random) / (self.reference - self.random)


def _score(path: Path) -> float:
    try:
        with open(path) as f:
            return float(json.load(f)["score"])
    except (OSError, ValueError, KeyError, TypeError):
        raise UsageError(
            f"{str(path)!r} is missing or unreadable: run 'sb3-olpomdp compare' on the suite again"
        ) from None


def read_task(out: Path, name: str, strict: bool) -> tuple[TaskData | None, list[RunProblem], str | None]:
    """Write task ``name``'s own report and read back what the cross-task view needs.

    :return: the task's data (``None`` if none of its runs could be read), its runs left out, and why the whole
        task is left out (or ``None``)
    """
    from sb3_olpomdp.harness.report.sweep import _write_report, load_spec_copy

    task_dir = Path(out) / name
    if not (task_dir / "spec.yml").is_file():
        return None, [], "not run (no OUT/<task>/spec.yml)"
    try:
        report_dir, problems = _write_report(task_dir, strict)
    except UsageError as err:
        if strict:
            raise
        return None, [], str(err)
    data = TaskData(
        name=name,
        spec=load_spec_copy(task_dir),
        per_seed=pd.read_csv(report_dir / "convergence_per_seed.csv"),
        eval=pd.read_csv(report_dir / "eval.csv"),
        conv=pd.read_csv(report_dir / "convergence.csv"),
        finals=pd.read_csv(report_dir / "rliable.csv"),
        random=_score(task_dir / "random_score.json"),
        reference=_score(task_dir / "reference_score.json"),
        problems=list(problems),
    )
    return data, list(problems), None


# ------------------------------------------------------------------------------------------- score arrays
def score_table(tasks: list[TaskData]) -> pd.DataFrame:
    """Every run read in full: task, algo, seed, final return, the task's random and reference scores, the
    normalised score."""
    frames = []
    for t in tasks:
        df = t.per_seed[["algo", "seed", "final_mean_reward"]].rename(columns={"final_mean_reward": "final_return"})
        df.insert(0, "task", t.name)
        df["random"], df["reference"] = t.random, t.reference
        df["normalized"] = t.normalise(df["final_return"])
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def score_array(scores: pd.DataFrame, algo: str, tasks: list[str]) -> tuple[np.ndarray, list[str]]:
    """``algo``'s normalised scores on ``tasks`` as rliable's ``(runs, tasks)`` array (the same number of runs
    per task: the first ones by seed), and the runs left out to make it rectangular."""
    per_task = [scores[(scores["algo"] == algo) & (scores["task"] == t)].sort_values("seed") for t in tasks]
    n = min(len(g) for g in per_task)
    dropped = [f"{t}/{algo}/seed-{int(s)}" for t, g in zip(tasks, per_task) for s in g["seed"].iloc[n:]]
    return np.stack([g["normalized"].to_numpy(dtype=float)[:n] for g in per_task], axis=1), dropped


def tasks_of(scores: pd.DataFrame, algo: str, among: list[str]) -> list[str]:
    """The tasks of ``among`` on which ``algo`` has runs read in full."""
    have = set(scores.loc[scores["algo"] == algo, "task"])
    return [t for t in among if t in have]


def groups_of(tasks: list[TaskData]) -> dict[str, list[str]]:
    """``{"all tasks": every task}``, plus each named group's tasks when the suite names groups."""
    groups = {ALL_TASKS: [t.name for t in tasks]}
    named = sorted({str(t.spec.get("group") or "") for t in tasks} - {""})
    for g in named:
        groups[g] = [t.name for t in tasks if t.spec.get("group") == g]
    return groups


# ------------------------------------------------------------------------------------------- aggregates
def aggregate_table(scores: pd.DataFrame, algos: list[str], groups: dict[str, list[str]]) -> pd.DataFrame:
    """Per (group, algo): median, IQM, mean and optimality gap with 95% intervals, the tasks and runs counted."""
    rng = np.random.RandomState(BOOT_SEED)
    rows = []
    for group, names in groups.items():
        for algo in algos:
            ran = tasks_of(scores, algo, names)
            if not ran:
                continue
            s, _ = score_array(scores, algo, ran)
            point = aggregates(s[None])[0]
            low, high = percentile_interval(bootstrap(s, aggregates, N_BOOT, rng))
            row: dict[str, Any] = {"group": group, "algo": algo, "n_tasks": len(ran), "n_runs": s.size}
            for i, metric in enumerate(AGGREGATES):
                row.update({metric: point[i], f"{metric}_ci_low": low[i], f"{metric}_ci_high": high[i]})
            rows.append(row)
    return pd.DataFrame(rows)


def improvement_table(scores: pd.DataFrame, algos: list[str], groups: dict[str, list[str]]) -> pd.DataFrame:
    """P(X > Y) of every ordered pair on the tasks of the group both ran, with its 95% interval."""
    rng = np.random.RandomState(BOOT_SEED)
    rows = []
    for group, names in groups.items():
        pairs, common = {}, {}
        for x, y in itertools.permutations(algos, 2):
            both = [t for t in tasks_of(scores, x, names) if t in tasks_of(scores, y, names)]
            if both:
                pairs[(x, y)] = (score_array(scores, x, both)[0], score_array(scores, y, both)[0])
                common[(x, y)] = len(both)
        for (x, y), (p, low, high) in improvement_intervals(pairs, N_BOOT, rng).items():
            rows.append(
                {
                    "group": group,
                    "algo_x": x,
                    "algo_y": y,
                    "n_tasks": common[(x, y)],
                    "p_x_better": p,
                    "ci_low": low,
                    "ci_high": high,
                }
            )
    return pd.DataFrame(rows, columns=["group", "algo_x", "algo_y", "n_tasks", "p_x_better", "ci_low", "ci_high"])


#: the performance profiles start no lower than this normalised score (a run far below the random policy, as a
#: deterministic policy in the short corridor, is below every tau shown either way)
PROFILE_FLOOR = -1.0


def profile_taus(scores: pd.DataFrame) -> np.ndarray:
    """The thresholds of the performance profiles: from min(0, lowest score), but not below
    :data:`PROFILE_FLOOR`, to max(1, highest score)."""
    low = max(min(0.0, float(scores["normalized"].min())), PROFILE_FLOOR)
    high = max(1.0, float(scores["normalized"].max()))
    return np.linspace(low, high, N_TAUS)


def profile_table(scores: pd.DataFrame, algos: list[str], tasks: list[str]) -> pd.DataFrame:
    """Per algo and tau: the fraction of runs (over the tasks it ran) with a normalised score above tau, with its
    95% interval (rliable's score distributions)."""
    rng = np.random.RandomState(BOOT_SEED)
    taus = profile_taus(scores)
    frames = []
    for algo in algos:
        ran = tasks_of(scores, algo, tasks)
        if not ran:
            continue
        s, _ = score_array(scores, algo, ran)
        low, high = percentile_interval(bootstrap(s, lambda x: fraction_above(x, taus), N_BOOT, rng))
        frames.append(
            pd.DataFrame(
                {
                    "algo": algo,
                    "tau": taus,
                    "fraction": fraction_above(s[None], taus)[0],
                    "ci_low": low,
                    "ci_high": high,
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


# ------------------------------------------------------------------------------------ sample efficiency
def _grid(values: np.ndarray) -> np.ndarray:
    positive = values[values > 0]
    if not len(positive):
        return np.array([0.0])
    return np.unique(np.geomspace(positive.min(), positive.max(), N_CURVE_POINTS))


def _at(run: pd.DataFrame, x: str, grid: np.ndarray) -> np.ndarray:
    """A run's evaluation return at each grid point: its last evaluation at or before it (its first before the
    first, its last after the last)."""
    run = run.dropna(subset=[x]).sort_values(x)
    idx = np.clip(np.searchsorted(run[x].to_numpy(dtype=float), grid, side="right") - 1, 0, len(run) - 1)
    return run["mean_reward"].to_numpy(dtype=float)[idx]


def efficiency_table(tasks: list[TaskData], scores: pd.DataFrame, algos: list[str], x: str) -> pd.DataFrame:
    """Per algo and grid point: the normalised IQM over runs and tasks of the runs' scores at ``x`` (``step`` or
    ``elapsed_seconds``) with its 95% interval."""
    by_name = {t.name: t for t in tasks}
    evals = pd.concat([t.eval.assign(task=t.name) for t in tasks], ignore_index=True)
    grid = _grid(evals[x].dropna().to_numpy(dtype=float))
    rng = np.random.RandomState(BOOT_SEED)
    frames = []
    for algo in algos:
        ran = tasks_of(scores, algo, [t.name for t in tasks])
        if not ran:
            continue
        _, dropped = score_array(scores, algo, ran)
        columns = []
        for name in ran:
            kept = scores[(scores["algo"] == algo) & (scores["task"] == name)].sort_values("seed")["seed"]
            kept = [s for s in kept if f"{name}/{algo}/seed-{int(s)}" not in dropped]
            runs = evals[(evals["task"] == name) & (evals["algo"] == algo)]
            columns.append(np.stack([by_name[name].normalise(_at(runs[runs["seed"] == s], x, grid)) for s in kept]))
        curves = np.stack(columns, axis=1)  # (runs, tasks, points)
        low, high = percentile_interval(bootstrap(curves, iqm, N_BOOT, rng))
        frames.append(
            pd.DataFrame(
                {
                    "algo": algo,
                    "x": grid,
                    "iqm": iqm(curves[None])[0],
                    "ci_low": low,
                    "ci_high": high,
                    "n_tasks": len(ran),
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


# ------------------------------------------------------------------------------------------------ tables
def _interval(point: float, low: float, high: float, fmt: Any = "{:.2f}".format) -> str:
    if any(tables._missing(v) for v in (point, low, high)):
        return tables.NA
    return f"{fmt(point)} [{fmt(low)}, {fmt(high)}]"


def aggregates_markdown(agg: pd.DataFrame, group: str) -> str:
    """The aggregates of one group for readers: algos ranked by IQM."""
    g = agg[agg["group"] == group].sort_values("iqm", ascending=False)
    out = pd.DataFrame({"algo": g["algo"], "tasks": g["n_tasks"].astype(str), "runs": g["n_runs"].astype(str)})
    for metric, title in (("iqm", "IQM"), ("median", "median"), ("mean", "mean"), ("optimality_gap", "optimality gap")):
        out[f"{title} [95% CI]"] = [
            _interval(r[metric], r[f"{metric}_ci_low"], r[f"{metric}_ci_high"]) for _, r in g.iterrows()
        ]
    return tables.markdown(out)


def improvement_markdown(poi: pd.DataFrame, group: str) -> str:
    """P(X > Y) of one group as a matrix: row X, column Y, ``p [low, high]``."""
    g = poi[poi["group"] == group]
    algos = list(dict.fromkeys(list(g["algo_x"]) + list(g["algo_y"])))
    cell = {(r.algo_x, r.algo_y): _interval(r.p_x_better, r.ci_low, r.ci_high) for r in g.itertuples()}
    rows = [{"P(row > column)": x, **{y: cell.get((x, y), tables.NA) for y in algos}} for x in algos]
    return tables.markdown(pd.DataFrame(rows))


def task_markdown(task: TaskData) -> str:
    """One task's table in the style of rl-zoo3's benchmark page, with intervals."""
    spec = task.spec
    entries = {e["label"]: e for e in spec.get("algos") or []}
    finals = task.finals.set_index("algo")
    conv = task.conv.set_index("algo")
    threshold = float(spec["threshold"])
    rows = []
    for algo in finals.index:
        f, c, runs = finals.loc[algo], conv.loc[algo] if algo in conv.index else None, task.per_seed
        returns = runs.loc[runs["algo"] == algo, "final_mean_reward"].to_numpy(dtype=float)
        row = {
            "algo": algo,
            "final return: IQM [95% CI]": _interval(f["iqm"], f["iqm_ci_low"], f["iqm_ci_high"], tables.human_return),
            "mean ± std": f"{tables.human_return(returns.mean())} ± {tables.human_return(returns.std(ddof=0))}",
            "normalised IQM [95% CI]": _interval(
                *task.normalise(np.array([f["iqm"], f["iqm_ci_low"], f["iqm_ci_high"]]))
            ),
            "env steps": tables.human_count(entries.get(algo, {}).get("n_timesteps")),
            "seeds converged": tables.NA if c is None else f"{int(c['n_converged'])}/{int(c['n_seeds'])}",
        }
        for name, fmt, title in (
            ("steps", tables.human_count, "env steps"),
            ("seconds", tables.human_seconds, "wall-clock"),
        ):
            row[f"{title} to {threshold:g}: median [95% CI]"] = (
                tables.NA
                if c is None
                else _interval(c[f"{name}_median"], c[f"{name}_median_ci_low"], c[f"{name}_median_ci_high"], fmt)
            )
        row["hyperparameters"] = entries.get(algo, {}).get("hyperparams_source") or tables.NA
        rows.append(row)
    kwargs = f", env_kwargs `{spec['env_kwargs']}`" if spec.get("env_kwargs") else ""
    if spec.get("eval_env_kwargs"):
        kwargs += f", evaluated with `{spec['eval_env_kwargs']}`"
    header = (
        f"### {task.name}: `{spec['env']}`{kwargs}\n\nThreshold {threshold:g}; normalised by the {_lower_phrase(spec)} "
        f"({task.random:.4g}) and the reference ({_reference_phrase(spec)}: {task.reference:.4g}); "
        f"{len(spec.get('seeds') or [])} seeds; evaluation every {spec['eval']['freq']} steps, "
        f"{spec['eval']['n_episodes']} episodes ({eval_mode_phrase(spec['eval']['deterministic'])})."
    )
    skipped = [f"- not applicable: {a}: {why}" for a, why in (spec.get("not_applicable") or {}).items()]
    skipped += [f"- left out by the spec: {a}" for a in spec.get("left_out") or []]
    return "\n".join([header, "", tables.markdown(pd.DataFrame(rows)), *([""] + skipped if skipped else [])])


def _lower_phrase(spec: dict[str, Any]) -> str:
    """The lower anchor of a task's normalisation: the random policy, or the best deterministic memoryless one."""
    kind = (spec.get("random") or {}).get("kind", "random")
    return "best deterministic memoryless policy" if kind == "deterministic_exact" else "random policy"


def _reference_phrase(spec: dict[str, Any]) -> str:
    ref = spec.get("reference") or {}
    kind = ref.get("kind", "")
    if kind in ("controller", "optimum"):
        return f"{kind} {str(ref.get('name', '')).rsplit('.', 1)[-1]}"
    return "reward_threshold" if kind == "reward_threshold" else (ref.get("note") or "given")


# ----------------------------------------------------------------------------------------------- writing
def write_suite_report(out: Path, spec: dict[str, Any], strict: bool = False) -> tuple[Path, list[RunProblem]]:
    """Every task's report, then the cross-task report in ``OUT/report/``; return its path and the runs left out.

    :param out: the suite's ``--out`` folder
    :param spec: its stored spec (``OUT/spec.yml``)
    :param strict: any run that could not be read in full is an error
    """
    from sb3_olpomdp.harness.report.cross_task_figures import plot_suite
    from sb3_olpomdp.harness.report.cross_task_tensorboard import write_suite_tensorboard

    tasks, problems, missing = [], [], []
    for name in spec.get("tasks") or {}:
        data, task_problems, why = read_task(Path(out), name, strict)
        problems += [RunProblem(f"{name}/{p.algo}", p.seed, p.reason) for p in task_problems]
        if data is None:
            missing.append(f"- task {name}: {why}")
        else:
            tasks.append(data)
    if not tasks:
        raise UsageError(f"no task of the suite under {str(out)!r} could be read: " + "; ".join(missing))
    report_dir = Path(out) / REPORT_DIR
    report_dir.mkdir(exist_ok=True)
    algos = [a["label"] for a in spec.get("algos") or []]
    scores = score_table(tasks)
    algos = [a for a in algos if a in set(scores["algo"])]
    groups = groups_of(tasks)
    agg = aggregate_table(scores, algos, groups)
    poi = improvement_table(scores, algos, groups)
    profiles = profile_table(scores, algos, groups[ALL_TASKS])
    steps = efficiency_table(tasks, scores, algos, "step")
    seconds = efficiency_table(tasks, scores, algos, "elapsed_seconds")
    dropped = sorted({d for a in algos for d in score_array(scores, a, tasks_of(scores, a, groups[ALL_TASKS]))[1]})
    for name, df in (
        ("scores", scores),
        ("aggregates", agg),
        ("probability_of_improvement", poi),
        ("performance_profiles", profiles),
        ("sample_efficiency_steps", steps),
        ("sample_efficiency_seconds", seconds),
    ):
        df.to_csv(report_dir / f"{name}.csv", index=False)
    figures = plot_suite(report_dir, str(spec.get("name", "")), agg, poi, profiles, steps, seconds, algos)
    write_suite_tensorboard(report_dir, spec, agg, poi, profiles, steps, seconds)
    summary = aggregates_markdown(agg, ALL_TASKS)
    write_text_atomic(report_dir / "summary.md", f"{SUMMARY_NOTE}\n\n{summary}\n")
    per_task = "\n\n".join(task_markdown(t) for t in tasks)
    write_text_atomic(report_dir / "tasks.md", per_task + "\n")
    page = _page(Path(out), spec, tasks, agg, poi, groups, figures, per_task)
    left = (
        [f"- {p}" for p in problems]
        + missing
        + [f"- {d}: left out of the aggregates (fewer runs on another task)" for d in dropped]
    )
    if left:
        page += ["## Runs left out", "", *left, ""]
    write_text_atomic(report_dir / "report.md", "\n".join(page))
    return report_dir, problems


SUMMARY_NOTE = (
    "Normalised final scores (0: random policy, 1: reference) aggregated over the tasks each algo ran, with 95% "
    "stratified-bootstrap CIs (rliable); ranked by IQM."
)


POI_NOTE = (
    "P(X > Y): the chance that a run of the row's algo scores above one of the column's on a task, averaged over "
    "the tasks both ran, with its 95% CI."
)


def _page(
    out: Path,
    spec: dict[str, Any],
    tasks: list[TaskData],
    agg: pd.DataFrame,
    poi: pd.DataFrame,
    groups: dict[str, list[str]],
    figures: dict[str, str],
    per_task: str,
) -> list[str]:
    """The lines of ``report.md``."""
    name = spec.get("name", "")
    lines = [
        f"# Report: suite {name}",
        "",
        f"{len(tasks)} tasks ({', '.join(t.name for t in tasks)}), seeds {spec.get('seeds')}. Each task's own "
        "report is in `<task>/report/`. A run's score is its final evaluation return normalised by its task: "
        "(score - random) / (reference - random).",
        "",
    ]
    machines = sum((run_machines(out / t.name, t.spec) for t in tasks), Counter())
    if machines:
        lines += [machines_sentence(machines), ""]
    for group, names in groups.items():
        lines += [f"## Aggregates: {group} ({', '.join(names)})", "", SUMMARY_NOTE, "", aggregates_markdown(agg, group)]
        lines += [
            "",
            f"### Probability of improvement, {group}",
            "",
            POI_NOTE,
            "",
            improvement_markdown(poi, group),
            "",
        ]
    lines += [f"![{title}]({path})" for title, path in figures.items()]
    lines += [
        "",
        "Sample-efficiency curves: a run's score at x is its last evaluation at or before x (its final "
        "one after its end), so every task counts at every x.",
        "",
        f"In TensorBoard: `tensorboard --logdir {out}` (run `report/tb/suite/<algo>`, the "
        "custom-scalars layout `suite: ...`, and each task's `<task>/report/tb/`).",
        "",
        "## Per task",
        "",
        per_task,
        "",
    ]
    return lines
