"""The runs of a sweep as ``report`` reads them: every evaluation of every run read in full, and every run
that could not be (with why).

A run the spec asked for is read in full when its ``result.json`` says ``ok``, each of its TensorBoard event
files is whole (every TFRecord's length and CRC check out: :func:`event_file_problem`) and its curve reaches
the last evaluation the run recorded (``last_eval_step``). Anything else is a :class:`RunProblem`: the run is
left out of the curves and tables, still counts in the convergence table's ``n_seeds`` (as not converged),
and is listed by ``report`` (``--strict``: an error).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sb3_olpomdp.harness.run.runner import RESULT_FILE, read_result

EVAL_TAGS = {
    "eval/mean_reward": "mean_reward",
    "eval/std_reward": "std_reward",
    "eval/elapsed_seconds": "elapsed_seconds",
}
COLUMNS = ["algo", "seed", "step", "elapsed_seconds", "mean_reward", "std_reward"]


@dataclass(frozen=True)
class RunProblem:
    """A run of the spec that ``report`` could not read in full."""

    algo: str
    seed: int
    reason: str

    def __str__(self) -> str:
        return f"{self.algo}/seed-{self.seed}: {self.reason}"


def event_file_problem(path: Path) -> str | None:
    """Why the TFRecord file ``path`` is not whole (empty, truncated, a bad CRC), or ``None`` if it is."""
    from sb3_olpomdp.harness.report.event_reader import records

    return records(Path(path).read_bytes(), Path(path).name)[1]


def _read_curve(run_dir: Path) -> tuple[pd.DataFrame, str | None]:
    """The run's evaluation scalars (one pass over its event files, checking each is whole: see
    :mod:`~sb3_olpomdp.harness.report.event_reader`), and why a file is not whole."""
    from sb3_olpomdp.harness.report.event_reader import read_run_scalars

    return read_run_scalars(run_dir, EVAL_TAGS)


def read_run(run_dir: Path) -> tuple[pd.DataFrame, str | None]:
    """``(evaluation curve, None)`` for a run read in full, else ``(empty frame, why not)``."""
    if not run_dir.is_dir():
        return pd.DataFrame(), "not run (no folder)"
    result = read_result(run_dir)
    if result is None and (run_dir / RESULT_FILE).exists():
        return pd.DataFrame(), f"{RESULT_FILE} cannot be read (not a JSON object)"
    if result is None:
        return pd.DataFrame(), "no result.json (unfinished, interrupted or killed)"
    if result.get("status") != "ok":
        return pd.DataFrame(), f"{result.get('status')}: {result.get('error')}"
    if not any(run_dir.rglob("events.out.tfevents.*")):
        return pd.DataFrame(), "no event file"
    curve, problem = _read_curve(run_dir)
    if problem is not None:
        return pd.DataFrame(), problem
    if curve.empty or "mean_reward" not in curve:
        return curve, "no evaluation scalars (eval/mean_reward) in its event files"
    problem = curve_problem(curve)
    if problem is not None:
        return pd.DataFrame(), problem
    last, expected = int(curve["step"].max()), result.get("last_eval_step")
    if expected is not None and not isinstance(expected, int):
        return pd.DataFrame(), f"{RESULT_FILE} has last_eval_step {expected!r}, not an int"
    if expected is not None and last < int(expected):
        return pd.DataFrame(), f"its curve ends at step {last}, but the run evaluated up to step {expected}"
    return curve, None


def curve_problem(curve: pd.DataFrame) -> str | None:
    """Why an evaluation curve read from event files cannot be reported (a tag missing, a non-finite value)."""
    for tag, column in EVAL_TAGS.items():
        if column not in curve:
            return f"its event files have no {tag} scalars"
        bad = curve.loc[~np.isfinite(curve[column].to_numpy(dtype=float)), "step"]
        if len(bad):
            return f"its {tag} is not finite at step {int(bad.iloc[0])}"
    return None


def _read_run_or_why(run_dir: Path) -> tuple[pd.DataFrame, str | None]:
    """:func:`read_run`, with any error reading the run's files as the reason it is left out (a run's files are
    data: whatever is in them, the report goes on with the other runs)."""
    try:
        return read_run(run_dir)
    except Exception as err:  # noqa: BLE001 - any unreadable file leaves its run out, named
        text = str(err).strip().splitlines()
        return pd.DataFrame(), f"cannot be read ({type(err).__name__}: {text[0][:200] if text else ''})"


def expected_runs(spec: dict[str, Any]) -> list[tuple[str, int]]:
    """``(label, seed)`` of every run the stored spec asked for."""
    return [(a["label"], int(s)) for a in spec.get("algos") or [] for s in spec.get("seeds") or []]


def load_runs(out: Path, spec: dict[str, Any]) -> tuple[pd.DataFrame, list[RunProblem]]:
    """The tidy evaluation table of every run read in full, and the problems of the others."""
    frames, problems = [], []
    for label, seed in expected_runs(spec):
        curve, problem = _read_run_or_why(Path(out) / label / f"seed-{seed}")
        if problem is not None:
            problems.append(RunProblem(label, seed, problem))
            continue
        curve.insert(0, "seed", seed)
        curve.insert(0, "algo", label)
        frames.append(curve)
    if not frames:
        return pd.DataFrame(columns=COLUMNS), problems
    table = pd.concat(frames, ignore_index=True)
    for col in COLUMNS:
        if col not in table:
            table[col] = np.nan
    table = table[COLUMNS]
    table["step"] = table["step"].astype(int)
    return table.sort_values(["algo", "seed", "step"], ignore_index=True), problems


def with_all_seeds(conv: pd.DataFrame, spec: dict[str, Any], problems: list[RunProblem]) -> pd.DataFrame:
    """The convergence table with ``n_seeds`` the number the spec asked for: runs that could not be read count
    as not converged (``n_unread``), and an algo none of whose runs could be read still gets its row."""
    n_asked = len(spec.get("seeds") or [])
    labels = [a["label"] for a in spec.get("algos") or []]
    conv = conv.set_index("algo").reindex(labels).rename_axis("algo").reset_index()
    unread = pd.Series([p.algo for p in problems], dtype=object).value_counts()
    conv["n_converged"] = conv["n_converged"].fillna(0).astype(int)
    conv["n_seeds"] = n_asked
    conv["fraction_converged"] = conv["n_converged"] / n_asked
    conv.insert(2, "n_unread", [int(unread.get(label, 0)) for label in conv["algo"]])
    return conv


def startup_note(out: Path, spec: dict[str, Any]) -> str:
    """One sentence on what the wall clock counts, with each algo's median start-up seconds."""
    per_algo: dict[str, list[float]] = {}
    for label, seed in expected_runs(spec):
        value = (read_result(Path(out) / label / f"seed-{seed}") or {}).get("startup_seconds")
        if isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value):
            per_algo.setdefault(label, []).append(float(value))
    medians = ", ".join(f"{a} {np.median(v):.2f} s" for a, v in per_algo.items())
    machines = machines_sentence(run_machines(out, spec))
    return (
        "Wall-clock seconds count from when learning starts (training and evaluations); each run's start-up "
        "(imports, env and model construction, the fused engine's compilation) is outside them and recorded as "
        "`startup_seconds` in its result.json"
        + (f" (median start-up: {medians})." if medians else ".")
        + (f" {machines}" if machines else "")
    )


NOT_RECORDED = "not recorded"


def run_machines(out: Path, spec: dict[str, Any]) -> Counter[str]:
    """How many of the spec's runs under ``out`` ran on each CPU (``result.json``'s ``cpu``; runs that did not
    record one count as ``"not recorded"``, runs without a result not at all)."""
    counts: Counter[str] = Counter()
    for label, seed in expected_runs(spec):
        result = read_result(Path(out) / label / f"seed-{seed}")
        if result is not None:
            cpu = result.get("cpu")
            counts[cpu if isinstance(cpu, str) and cpu else NOT_RECORDED] += 1
    return counts


def machines_sentence(counts: Counter[str]) -> str:
    """The CPUs the runs ran on, most runs first, and that wall-clock seconds compare within one machine only
    (nothing for runs none of which recorded its CPU: those made before ``result.json`` had ``cpu``)."""
    if set(counts) <= {NOT_RECORDED}:
        return ""
    each = "; ".join(f"{cpu}: {n} run{'s' if n != 1 else ''}" for cpu, n in counts.most_common())
    more = " Wall-clock seconds compare only between runs on the same machine." if len(counts) > 1 else ""
    return f"The runs ran on {each}.{more}"
