"""``sb3-olpomdp report OUT``: TensorBoard event files of a ``compare`` sweep -> ``OUT/report/``
(``report --compare DIR1 DIR2 ... --out OUT``: of several sweeps, see :mod:`~sb3_olpomdp.harness.report.compare`;
on a suite, every task's report and the cross-task one: :mod:`~sb3_olpomdp.harness.report.cross_task`).

Written files:

* ``eval.csv`` — the tidy table (algo, seed, step, elapsed_seconds, mean_reward, std_reward), one row per
  evaluation, read back from the event files (:mod:`~sb3_olpomdp.harness.report.event_reader`);
* ``curve_steps.csv`` / ``curve_seconds.csv`` and ``learning_curves_steps.png`` / ``learning_curves_seconds.png``
  — the evaluation mean over seeds with its 95% bootstrap CI vs env steps and vs wall-clock seconds
  (:mod:`~sb3_olpomdp.harness.report.curves`), drawn with the threshold and each algo's median time to it, on a
  log x axis when budgets differ by more than 10x (:mod:`~sb3_olpomdp.harness.report.figures`);
* ``convergence.csv`` / ``convergence.md`` (+ ``convergence_per_seed.csv``) — per algo, env steps and
  seconds until the evaluation mean FIRST reaches the spec's threshold (``mean_reward >= threshold``):
  median, IQR (25th-75th percentiles, numpy's linear interpolation) and a 95% percentile-bootstrap CI of
  the median, all over the seeds that got there; the fraction of seeds that got there. A seed that never
  reaches the threshold is counted as not converged, never imputed;
* ``rliable.csv`` / ``probability_of_improvement.csv`` — rliable's IQM of the final evaluation return
  (last evaluation of each run) with stratified-bootstrap 95% CIs, and P(X > Y) for every pair;
* ``summary.md`` — the short table (what the console prints): algos ranked by median wall-clock time to
  threshold, in human numbers (:mod:`~sb3_olpomdp.harness.report.tables`);
* ``report.md`` — all tables in one page;
* ``tb/`` — the comparison as TensorBoard data (mean curves, threshold, custom-scalars layout, HParams), so that
  ``tensorboard --logdir OUT`` shows it beside the runs (:mod:`~sb3_olpomdp.harness.report.tensorboard`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sb3_olpomdp.errors import UsageError, UsageParser
from sb3_olpomdp.harness.report import tables
from sb3_olpomdp.harness.report.curves import (
    bootstrap_ci,
    curve_vs_seconds,
    curve_vs_steps,
    first_reach_index,
)
from sb3_olpomdp.harness.report.figures import plot_curves
from sb3_olpomdp.harness.report.run_data import RunProblem, load_runs, startup_note, with_all_seeds
from sb3_olpomdp.harness.report.stored_spec import eval_mode_phrase, load_stored_spec
from sb3_olpomdp.harness.report.tensorboard import write_tensorboard
from sb3_olpomdp.harness.run.atomic import write_text_atomic

REPORT_DIR = "report"
RANK_NOTE = (
    "Ranked by median wall-clock time to threshold {threshold:g} (over the seeds that got there), then by "
    "the fraction of seeds converged."
)


# ---------------------------------------------------------------------------------------------- reading
def load_eval_table(out: Path) -> pd.DataFrame:
    """All evaluation scalars of the runs under ``out`` read in full (see :func:`run_data.load_runs`), as one
    tidy table sorted by (algo, seed, step)."""
    table, _problems = load_runs(out, load_spec_copy(out))
    if table.empty:
        raise UsageError(f"no evaluation scalars (eval/mean_reward) of completed runs under {str(out)!r}")
    return table


def load_spec_copy(out: Path) -> dict[str, Any]:
    """``OUT/spec.yml`` as written by ``compare``, checked as data (:mod:`~sb3_olpomdp.harness.report.stored_spec`)."""
    path = Path(out) / "spec.yml"
    if not path.is_file():
        raise UsageError(f"{str(path)!r} not found: is {str(out)!r} the --out folder of 'sb3-olpomdp compare'?")
    return load_stored_spec(path)


def _kwargs_note(spec: dict[str, Any]) -> str:
    """`` (env_kwargs ..., evaluated with ...)`` for the report's header line; empty when there are none."""
    parts = []
    if spec.get("env_kwargs"):
        parts.append(f"env_kwargs `{spec['env_kwargs']}`")
    if spec.get("eval_env_kwargs"):
        parts.append(f"evaluated with `{spec['eval_env_kwargs']}`")
    return f" ({', '.join(parts)})" if parts else ""


# ------------------------------------------------------------------------------------------ convergence
def first_crossings(table: pd.DataFrame, threshold: float) -> pd.DataFrame:
    """Per (algo, seed): the first evaluation with ``mean_reward >= threshold`` (NaN if none)."""
    rows = []
    for (algo, seed), run in table.groupby(["algo", "seed"], sort=True):
        run = run.sort_values("step")
        index = first_reach_index(run["mean_reward"].to_numpy(), threshold)
        first = None if index is None else run.iloc[index]
        rows.append(
            {
                "algo": algo,
                "seed": int(seed),
                "converged": first is not None,
                "steps_to_threshold": float(first["step"]) if first is not None else np.nan,
                "seconds_to_threshold": float(first["elapsed_seconds"]) if first is not None else np.nan,
                "final_step": int(run["step"].iloc[-1]),
                "final_mean_reward": float(run["mean_reward"].iloc[-1]),
            }
        )
    return pd.DataFrame(rows)


def convergence_table(per_seed: pd.DataFrame) -> pd.DataFrame:
    """Per algo: fraction of seeds converged; median, IQR and bootstrap CI of the median of steps and
    seconds to threshold over the converged seeds."""
    rows = []
    for algo, g in per_seed.groupby("algo", sort=True):
        row: dict[str, Any] = {
            "algo": algo,
            "n_seeds": len(g),
            "n_converged": int(g["converged"].sum()),
            "fraction_converged": float(g["converged"].mean()),
        }
        for col, name in (("steps_to_threshold", "steps"), ("seconds_to_threshold", "seconds")):
            vals = g.loc[g["converged"], col].to_numpy(dtype=float)
            if len(vals):
                q25, med, q75 = np.percentile(vals, [25, 50, 75])
            else:
                q25 = med = q75 = np.nan
            lo, hi = bootstrap_ci(vals, np.median)
            row.update({f"{name}_median": med, f"{name}_q25": q25, f"{name}_q75": q75})
            row.update({f"{name}_median_ci_low": lo, f"{name}_median_ci_high": hi})
        rows.append(row)
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------------- rliable
def rliable_tables(per_seed: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """IQM of final returns (stratified bootstrap CIs) and pairwise probability of improvement: rliable's
    estimates, vectorised (:mod:`~sb3_olpomdp.harness.report.final_returns`)."""
    from sb3_olpomdp.harness.report.final_returns import final_return_tables

    return final_return_tables(per_seed)


# ---------------------------------------------------------------------------------------------- writing
def spec_line(spec: dict[str, Any]) -> str:
    """The report's header line: env, kwargs, seeds, evaluation and threshold of a stored spec."""
    return (
        f"env `{spec.get('env')}`{_kwargs_note(spec)}, seeds {spec.get('seeds')}, evaluation every "
        f"{spec['eval']['freq']} steps ({spec['eval']['n_episodes']} episodes, "
        f"{eval_mode_phrase(spec['eval']['deterministic'])}), threshold {float(spec['threshold']):g}."
    )


def _check_problems(out: Path, problems: list[RunProblem], strict: bool) -> None:
    if strict and problems:
        raise UsageError(
            f"--strict: {len(problems)} run(s) under {str(out)!r} could not be read in full: "
            + "; ".join(map(str, problems))
        )


def write_report(out: Path, strict: bool = False) -> Path:
    """Write ``OUT/report/`` and return its path.

    :param strict: any run of the spec that could not be read in full (failed, unfinished, a missing,
        empty, truncated or corrupt event file) is an error instead of a listed, left-out run
    """
    return _write_report(out, strict)[0]


def _write_report(out: Path, strict: bool) -> tuple[Path, list[RunProblem]]:
    out = Path(out)
    if not out.is_dir():
        raise UsageError(f"{str(out)!r} is not a folder (pass the --out folder of 'sb3-olpomdp compare')")
    spec = load_spec_copy(out)
    if spec.get("tasks"):  # a suite: every task's report, then the cross-task one
        from sb3_olpomdp.harness.report.cross_task import write_suite_report

        return write_suite_report(out, spec, strict)
    if spec.get("multirun"):  # cells of R runs each: reproduce's tables, curves and figures
        from sb3_olpomdp.harness.report.multirun import write_sweep_report

        return write_sweep_report(out, spec, strict), []
    table, problems = load_runs(out, spec)
    _check_problems(out, problems, strict)
    if table.empty:
        raise UsageError(
            f"no run under {str(out)!r} could be read in full: " + "; ".join([str(p) for p in problems] or ["no runs"])
        )
    report_dir = out / REPORT_DIR
    try:
        report_dir.mkdir(exist_ok=True)
    except OSError as err:
        raise UsageError(f"cannot write the report to {str(report_dir)!r}: {err.strerror or err}") from None
    left_out = [f"- {p}" for p in problems]
    render_report(report_dir, spec, table, left_out, spec_line(spec), problems, startup_note(out, spec))
    return report_dir, problems


def render_report(
    report_dir: Path,
    spec: dict[str, Any],
    table: pd.DataFrame,
    failed: list[str],
    header: str,
    problems: list[RunProblem] | None = None,
    startup: str = "",
) -> Path:
    """Write every file of the report of ``table`` into ``report_dir`` and return it.

    :param report_dir: the report folder (created).
    :param spec: the stored spec (``threshold``, ``name``, ``algos``).
    :param table: the tidy evaluation table (:func:`load_eval_table`).
    :param failed: Markdown lines naming the runs left out (could not be read in full).
    :param header: the line under the report's title (what was run).
    :param problems: the runs of ``spec`` left out; with them ``n_seeds`` is what the spec asked for and the
        left-out runs count as not converged (``n_unread``). None: the table's runs only (``report --compare``).
    :param startup: the sentence on what the wall clock counts (:func:`run_data.startup_note`).
    """
    threshold = float(spec["threshold"])
    report_dir.mkdir(parents=True, exist_ok=True)
    table.to_csv(report_dir / "eval.csv", index=False)
    per_seed = first_crossings(table, threshold)
    per_seed.to_csv(report_dir / "convergence_per_seed.csv", index=False)
    conv = convergence_table(per_seed)
    if problems is not None:
        conv = with_all_seeds(conv, spec, problems)
    conv.to_csv(report_dir / "convergence.csv", index=False)
    agg, poi = rliable_tables(per_seed)
    agg.to_csv(report_dir / "rliable.csv", index=False)
    poi.to_csv(report_dir / "probability_of_improvement.csv", index=False)
    steps_curve, seconds_curve = curve_vs_steps(table), curve_vs_seconds(table)
    steps_curve.to_csv(report_dir / "curve_steps.csv", index=False)
    seconds_curve.to_csv(report_dir / "curve_seconds.csv", index=False)
    name = spec.get("name", report_dir.parent.name)
    order = list(tables.rank(conv)["algo"])
    plot_curves(steps_curve, seconds_curve, conv, threshold, name, report_dir, order)
    write_tensorboard(report_dir, steps_curve, seconds_curve, per_seed, spec, threshold)

    short_md = tables.markdown(tables.short_table(conv, agg, threshold))
    write_text_atomic(report_dir / "summary.md", f"{RANK_NOTE.format(threshold=threshold)}\n\n{short_md}\n")
    conv_md = tables.markdown(tables.full_table(conv))
    write_text_atomic(
        report_dir / "convergence.md",
        f"Threshold: evaluation mean >= {threshold:g}. Medians/IQR/CIs over converged seeds only.\n\n{conv_md}\n",
    )
    sections = {
        "short": short_md,
        "convergence": conv_md,
        "startup": startup,
        "rliable": tables.markdown(tables.humanize(_in_order(agg, order))),
        "improvement": tables.markdown(tables.humanize(poi)),
        "per_seed": tables.markdown(tables.humanize(per_seed)),
    }
    md = _report_page(f"# Report: {name}", header, threshold, report_dir, sections)
    if failed:
        md += ["## Runs left out (could not be read in full)", "", *failed, ""]
    write_text_atomic(report_dir / "report.md", "\n".join(md))
    return report_dir


def _in_order(table: pd.DataFrame, order: list[str]) -> pd.DataFrame:
    """The rows of ``table`` in the ``order`` of their ``algo`` (an algo none of whose runs was read has none)."""
    present = set(table["algo"])
    return table.set_index("algo").loc[[a for a in order if a in present]].reset_index()


def _report_page(title: str, header: str, threshold: float, report_dir: Path, sections: dict[str, str]) -> list[str]:
    """The lines of ``report.md`` (before the runs left out).

    :param title: its first line
    :param header: the line under it (what was run)
    :param threshold: the spec's threshold
    :param report_dir: the report folder (for the TensorBoard hint)
    :param sections: the Markdown tables ``short``, ``convergence``, ``rliable``, ``improvement``, ``per_seed`` and
        the ``startup`` sentence
    """
    return [
        title,
        "",
        header,
        "",
        "## Which converges faster",
        "",
        RANK_NOTE.format(threshold=threshold),
        "",
        sections["short"],
        "",
        f"In TensorBoard: `tensorboard --logdir {report_dir.parent}` (scalars `vs_env_steps/*` and `vs_wallclock_ms/*` "
        "of the runs `report/tb/mean/<algo>`, the custom-scalars layout, and one HParams session per run).",
        "",
        "## Convergence (first evaluation with mean >= threshold)",
        "",
        "Medians, IQR (q25-q75) and 95% bootstrap CIs of the median are over the seeds that converged; "
        "seeds that never reached the threshold count only in `seeds converged`. `n_seeds` is what the spec "
        "asked for: runs that could not be read in full (`n_unread`, listed below) count as not converged.",
        "",
        sections["startup"],
        "",
        sections["convergence"],
        "",
        "## Final evaluation return (rliable, stratified bootstrap 95% CIs)",
        "",
        sections["rliable"],
        "",
        "## Probability of improvement P(X > Y) of final returns",
        "",
        sections["improvement"],
        "",
        "## Per seed",
        "",
        sections["per_seed"],
        "",
        "![learning curves vs env steps](learning_curves_steps.png)",
        "",
        "![learning curves vs wall-clock](learning_curves_seconds.png)",
        "",
    ]


def report_main(argv: Sequence[str]) -> int:
    """CLI entry: ``sb3-olpomdp report OUT`` or ``sb3-olpomdp report --compare DIR1 DIR2 ... --out OUT``."""
    p = UsageParser(
        prog="sb3-olpomdp report",
        description="learning curves, convergence table, rliable aggregates, and the comparison as TensorBoard data",
    )
    p.add_argument("out", nargs="?", help="the --out folder of 'sb3-olpomdp compare'")
    p.add_argument(
        "--compare",
        nargs="+",
        metavar="DIR",
        help="one report across several --out folders of 'sb3-olpomdp compare' "
        "that share an env, evaluation env and threshold (written to --out)",
    )
    p.add_argument("--out", dest="compare_out", metavar="OUT", help="with --compare: the report goes to OUT/report/")
    p.add_argument("--strict", action="store_true", help="fail (exit 2) if any run could not be read in full")
    p.add_argument(
        "--gym-packages",
        nargs="+",
        default=[],
        metavar="MODULE",
        help="modules to import first (the env packages of the sweep), as compare's flag",
    )
    args = p.parse_args(list(argv))
    from sb3_olpomdp.harness.spec.envs import import_gym_packages

    import_gym_packages(args.gym_packages)
    problems: list[RunProblem] = []
    if args.compare:
        if args.out is not None or args.compare_out is None:
            raise UsageError("--compare DIR1 DIR2 ... takes --out OUT (where the report goes) and no positional OUT")
        from sb3_olpomdp.harness.report.compare import write_compare_report

        report_dir = write_compare_report([Path(d) for d in args.compare], Path(args.compare_out))
    elif args.out is None or args.compare_out is not None:
        raise UsageError("pass the --out folder of 'sb3-olpomdp compare' (or --compare DIR1 DIR2 ... --out OUT)")
    else:
        report_dir, problems = _write_report(Path(args.out), strict=args.strict)
    print((report_dir / "summary.md").read_text())
    if problems:
        print(f"{len(problems)} run(s) left out (could not be read in full; see report.md):")
        print("\n".join(f"  {p}" for p in problems))
    print(
        f"report written to {report_dir} (full tables in report.md; in TensorBoard: tensorboard --logdir "
        f"{report_dir.parent})"
    )
    return 0
