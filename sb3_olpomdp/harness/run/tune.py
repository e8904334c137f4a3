"""``sb3-olpomdp tune TUNING.yml [--out DIR] [--jobs N]``: tune every cell of a tuning spec
(:mod:`~sb3_olpomdp.harness.spec.tuning`) with rl-zoo3's optuna path, the same budget for each, resumably.

Each tuned cell is one ``sb3-olpomdp train --algo A --env E -optimize`` process (rl-zoo3's sampler for the
algorithm laid over the cell's hyperparameter section, its TPE sampler, median pruner and ``TrialEvalCallback``),
with the cell's env kwargs, env steps per trial and evaluation (``--stochastic-eval`` where the suite samples
actions). Its optuna study is kept in ``OUT/<entry>/<env>/study.log`` (optuna's journal: one JSON line per event),
so a killed tuning loses at most the trials that were running: on the next ``tune`` those are marked failed and
the cell runs until ``trials`` trials have completed or been pruned. Then, per cell, ``trials.csv`` (every trial)
and ``best.yml`` (the best trial's parameters and value), and for the whole spec ``OUT/summary.md`` (written again
as each cell finishes).

Cells run ``--jobs`` at a time, the costliest first (env steps per trial times a rough per-step cost of the
algorithm: an order only, never a result). A cell whose process fails is recorded as failed; the others go on.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import threading
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import yaml

from sb3_olpomdp.harness.run.atomic import write_text_atomic
from sb3_olpomdp.harness.run.interrupts import SweepInterrupted, end_process, stop_on_signals
from sb3_olpomdp.harness.run.lock import sweep_lock
from sb3_olpomdp.harness.spec.tuning import TunedCell, TuningSpec, load_tuning

STUDY_FILE = "study.log"
#: rough learner cost per env step relative to an MLP policy-gradient step, to start the longest cells first
RELATIVE_COST = {"ppo_lstm": 60.0, "qrdqn": 6.0, "dqn": 4.0, "a2c": 1.0, "ppo": 1.5, "ars": 1.0, "olpomdp": 0.3}


def _storage(path: Path) -> Any:
    import optuna
    from optuna.storages.journal import JournalFileBackend

    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


def load_study(path: Path, name: str) -> Any | None:
    """The cell's optuna study, or ``None`` if it has none yet."""
    import optuna

    if not path.is_file():
        return None
    storage = _storage(path)
    if name not in [s.study_name for s in storage.get_all_studies()]:
        return None
    return optuna.load_study(study_name=name, storage=storage)


def close_stale_trials(study: Any) -> int:
    """Mark the trials a killed process left running as failed (no process runs them now); return how many."""
    from optuna.trial import TrialState

    stale = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    for trial in stale:
        study.tell(trial.number, state=TrialState.FAIL)
    return len(stale)


def counted_trials(study: Any | None) -> list[Any]:
    """The trials that count towards the budget: completed or pruned."""
    from optuna.trial import TrialState

    if study is None:
        return []
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED))


def finished(study: Any | None) -> int:
    """How many trials count towards the budget."""
    return len(counted_trials(study))


def counted_seconds(study: Any | None) -> float:
    """The seconds of the trials that count towards the budget. A failed trial is left out: one a killed process
    left running is closed when ``tune`` runs again, so its duration spans the time nothing ran."""
    return sum(t.duration.total_seconds() for t in counted_trials(study) if t.duration is not None)


def best_trial(study: Any | None) -> Any | None:
    """The completed trial with the highest value (``None``: no trial completed)."""
    from optuna.trial import TrialState

    trials = [] if study is None else study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    complete = [t for t in trials if t.value is not None]
    return max(complete, key=lambda t: t.value) if complete else None


def train_argv(cell: TunedCell, tuning: TuningSpec, study_path: Path, log_folder: Path, seed: int) -> list[str]:
    """The ``sb3-olpomdp train -optimize`` command line of one cell."""
    argv = [
        "train", "--algo", cell.algo, "--env", cell.env, "--conf-file", str(cell.conf_file),
        "-optimize", "--n-trials", str(tuning.trials), "--max-total-trials", str(tuning.trials),
        "--n-timesteps", str(cell.n_timesteps), "--n-evaluations", str(tuning.n_evaluations),
        "--eval-episodes", str(cell.eval_episodes), "--n-startup-trials", str(tuning.n_startup_trials),
        "--sampler", tuning.sampler, "--pruner", tuning.pruner, "--n-jobs", "1", "--seed", str(seed),
        "--storage", str(study_path), "--study-name", cell.study_name, "-f", str(log_folder),
        "--no-optim-plots", "--num-threads", "1", "--vec-env", "dummy", "--verbose", "0",
    ]  # fmt: skip
    if tuning.trial_cpu_seconds is not None:  # rl-zoo3's own callback hyperparameter, built afresh per trial
        limit = {"sb3_olpomdp.harness.zoo.trial_limit.TrialCPULimit": {"seconds": tuning.trial_cpu_seconds}}
        argv += ["--hyperparams", f"callback:{[limit]!r}"]
    if not cell.deterministic_eval:
        argv.append("--stochastic-eval")
    if cell.env_kwargs:
        argv += ["--env-kwargs", *[f"{k}:{v!r}" for k, v in cell.env_kwargs.items()]]
    return argv


def _summary(cell: TunedCell, tuning: TuningSpec, study: Any | None, error: str = "") -> dict[str, Any]:
    from optuna.trial import TrialState

    trials = [] if study is None else study.get_trials(deepcopy=False)
    count = {s: sum(t.state == s for t in trials) for s in (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)}
    best = best_trial(study)
    return {
        "entry": cell.label,
        "env": cell.env,
        "tuned on": cell.task,
        "shared with": ", ".join(cell.shared_with),
        "steps per trial": cell.n_timesteps,
        "complete": count[TrialState.COMPLETE],
        "pruned": count[TrialState.PRUNED],
        "failed": count[TrialState.FAIL],
        "best value": None if best is None else float(best.value),
        "best trial": None if best is None else best.number,
        "seconds": round(counted_seconds(study), 1),
        "status": error or ("done" if finished(study) >= tuning.trials else "partial"),
    }


def write_records(cell: TunedCell, tuning: TuningSpec, cell_dir: Path, study: Any | None) -> None:
    """``trials.csv`` (every trial, as optuna's ``trials_dataframe``) and ``best.yml`` of one cell."""
    if study is None:
        return
    write_text_atomic(cell_dir / "trials.csv", study.trials_dataframe().to_csv(index=False))
    best = best_trial(study)
    if best is None:
        return
    record = {
        "entry": cell.label,
        "algo": cell.algo,
        "env": cell.env,
        "tuned on": {"task": cell.task, "env_kwargs": cell.env_kwargs, "shared with": list(cell.shared_with)},
        "section": f"{cell.conf_file.name} [{cell.section}]",
        "budget": {
            "trials": tuning.trials,
            "env steps per trial": cell.n_timesteps,
            "evaluations per trial": tuning.n_evaluations,
            "episodes per evaluation": cell.eval_episodes,
            "greedy evaluation": cell.deterministic_eval,
            "sampler": tuning.sampler,
            "pruner": tuning.pruner,
        },
        "best": {
            "trial": best.number,
            "value": float(best.value),
            "params": dict(best.params),
            "user_attrs": {k: v for k, v in best.user_attrs.items() if isinstance(v, (int, float, str, bool))},
        },
    }
    write_text_atomic(cell_dir / "best.yml", yaml.safe_dump(record, sort_keys=False))


class _Children:
    """The running cell processes, so that an interrupt ends them all."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.procs: set[subprocess.Popen] = set()
        self.stopping = False

    def end_all(self) -> None:
        with self.lock:
            self.stopping = True
            procs = list(self.procs)
        for proc in procs:
            end_process(proc)


def tune_cell(cell: TunedCell, tuning: TuningSpec, out: Path, children: _Children) -> dict[str, Any]:
    """Run (or finish) one cell's study; write its records; return its summary row."""
    cell_dir = out / cell.folder
    cell_dir.mkdir(parents=True, exist_ok=True)
    study_path = cell_dir / STUDY_FILE
    study = load_study(study_path, cell.study_name)
    if study is not None:
        close_stale_trials(study)
    error = ""
    if finished(study) < tuning.trials:
        seed = tuning.seed + (0 if study is None else len(study.trials))  # a resumed sampler does not replay
        with tempfile.TemporaryDirectory(prefix="sb3-olpomdp-tune-") as log_folder:
            argv = train_argv(cell, tuning, study_path, Path(log_folder), seed)
            cmd = [sys.executable, "-m", "sb3_olpomdp.cli", *argv]
            with open(cell_dir / "tune.log", "a") as log:
                with children.lock:
                    if children.stopping:
                        return _summary(cell, tuning, study, "interrupted")
                    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
                    children.procs.add(proc)
                code = proc.wait()
                with children.lock:
                    children.procs.discard(proc)
        if code != 0:
            error = f"failed (exit {code}; see {cell.folder}/tune.log)"
        study = load_study(study_path, cell.study_name)
    write_records(cell, tuning, cell_dir, study)
    return _summary(cell, tuning, study, error)


def summary_markdown(tuning: TuningSpec, rows: list[dict[str, Any]]) -> str:
    """``OUT/summary.md``: the budget, every tuned cell's trials and best value, and the cells not tuned."""
    import pandas as pd

    lines = [
        f"# {tuning.name}: tuning of `{tuning.suite_path.name}` ({tuning.suite.name})",
        "",
        f"Every tuned cell: {tuning.trials} trials (completed or pruned) with rl-zoo3's optuna path, sampler "
        f"`{tuning.sampler}` (first {tuning.n_startup_trials} random, seed {tuning.seed}), pruner `{tuning.pruner}`, "
        f"{tuning.n_evaluations} evaluations per trial; each trial trains for its task's budget and its objective is "
        "the last evaluation's mean return"
        + (
            f"; a trial still learning after {tuning.trial_cpu_seconds:g} CPU seconds is pruned."
            if tuning.trial_cpu_seconds
            else "."
        )
        + " `seconds`: the wall-clock seconds of the completed and pruned trials.",
        "",
        pd.DataFrame(rows).to_markdown(index=False),
        "",
        "Not tuned:",
        "",
        *[f"- {label} on {env}: {why}" for label, env, why in tuning.not_tuned],
        "",
    ]
    return "\n".join(lines)


def run_tuning(tuning: TuningSpec, out: Path, jobs: int = 1) -> list[dict[str, Any]]:
    """Tune every cell (``jobs`` at once, the costliest first); write ``OUT/summary.md``; return its rows."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    order = sorted(tuning.cells, key=lambda c: -c.n_timesteps * RELATIVE_COST.get(c.algo, 1.0))
    children = _Children()
    with sweep_lock(out):
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            futures = {id(cell): pool.submit(tune_cell, cell, tuning, out, children) for cell in order}
            try:
                with stop_on_signals():
                    for future in as_completed(futures.values()):
                        future.result()
                        write_text_atomic(out / "summary.md", summary_markdown(tuning, _rows(tuning, out, futures)))
            except BaseException:
                children.end_all()
                raise
        rows = _rows(tuning, out, futures)
        write_text_atomic(out / "summary.md", summary_markdown(tuning, rows))
    return rows


def _rows(tuning: TuningSpec, out: Path, futures: dict[int, Any]) -> list[dict[str, Any]]:
    """The summary rows: a finished cell's own, the others' from their studies as they stand."""
    rows = []
    for cell in tuning.cells:
        future = futures.get(id(cell))
        if future is not None and future.done() and future.exception() is None:
            rows.append(future.result())
        else:
            study = load_study(out / cell.folder / STUDY_FILE, cell.study_name)
            rows.append(_summary(cell, tuning, study, "not finished"))
    return rows


def export_main(tuning: TuningSpec, out: Path) -> int:
    """``tune --export``: the finished cells' sections written; the others named (exit 1 if any)."""
    from sb3_olpomdp.harness.run.tune_export import export_cell

    unfinished = []
    for cell in tuning.cells:
        study = load_study(out / cell.folder / STUDY_FILE, cell.study_name)
        if finished(study) < tuning.trials:
            unfinished.append(f"{cell.label} on {cell.env} ({finished(study)} of {tuning.trials} trials)")
            continue
        files = export_cell(cell, tuning, out)
        if files:
            print(f"exported {cell.label} on {cell.env} to {', '.join(str(f) for f in files)}")
        else:
            print(f"not exported, no trial completed (all pruned or failed): {cell.label} on {cell.env}")
    for line in unfinished:
        print(f"not exported, tuning not finished: {line}")
    return 1 if unfinished else 0


def tune_main(argv: Sequence[str]) -> int:
    """``sb3-olpomdp tune``."""
    parser = argparse.ArgumentParser(prog="sb3-olpomdp tune", description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", help="tuning spec (YAML)")
    parser.add_argument("--out", default=None, help="output folder (default: the spec's folder / tuning)")
    parser.add_argument("--jobs", type=int, default=1, help="cells tuned at once")
    parser.add_argument(
        "--list", action="store_true", help="print the cells to tune (with their trials done) and those not tuned"
    )
    parser.add_argument(
        "--export",
        action="store_true",
        help="write every finished cell's best trial into its hyperparameter file, run nothing",
    )
    args = parser.parse_args(list(argv))
    tuning = load_tuning(args.spec)
    out = Path(args.out) if args.out else Path(args.spec).parent / "tuning"
    if args.export:
        return export_main(tuning, out)
    if args.list:
        for cell in tuning.cells:
            mode = "greedy" if cell.deterministic_eval else "sampled"
            done = finished(load_study(out / cell.folder / STUDY_FILE, cell.study_name))
            print(
                f"tune {cell.label} on {cell.env} ({cell.task}; {cell.n_timesteps} steps/trial, {mode} eval): "
                f"{done} of {tuning.trials} trials done in {out}"
            )
        for label, env, why in tuning.not_tuned:
            print(f"not tuned: {label} on {env}: {why}")
        return 0
    try:
        rows = run_tuning(tuning, out, jobs=max(1, args.jobs))
    except SweepInterrupted as err:
        print(
            f"sb3-olpomdp tune: interrupted by {err}; the finished trials are kept in {out}; continue with: "
            f"sb3-olpomdp tune {args.spec} --out {out}",
            file=sys.stderr,
        )
        return err.exit_code
    print(summary_markdown(tuning, rows))
    return 0 if all(r["status"] == "done" for r in rows) else 1
