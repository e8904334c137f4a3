"""``compare SPEC --plan [--jobs N]``: what a sweep or a suite will cost on this machine, before it starts.

For every cell (task, algo entry) it prints the seeds, the env steps of one run and of all, and an estimate of
the wall-clock, from a short calibration run of the cell made as its runs make it
(:func:`~sb3_olpomdp.harness.run.runner.make_sb3_model`: the same hyperparameters, ``n_envs``, ``VecNormalize``,
one torch thread):

* **learning**: the cell learns for :data:`CALIBRATION_SECONDS` (and through at least one rollout and update, up
  to 4x as long), with an off-policy algorithm's ``learning_starts`` set to 0 so that the steps timed are the
  ones that update (the few before ``learning_starts`` are cheaper: an upper bound for those);
* **evaluation**: one evaluation episode of the calibrated model is timed per step; every evaluation of the run
  (at step 0, every ``eval.freq`` steps and at the end, ``eval.n_episodes`` episodes each) is counted at the env's
  time limit (an upper bound where a better policy ends its episodes sooner) or, without one, at the measured
  length;
* **start-up**: a fresh interpreter importing what a run imports, timed once, plus the cell's model construction.

A run's estimate is their sum; the sweep's is the runs list-scheduled in launch order onto ``--jobs`` workers
(as the local pool runs them), slowed by ``jobs / cores`` when ``--jobs`` exceeds this machine's cores. The
estimate is only as steady as the machine: other work on its cores during calibration or the sweep changes
both. Engine ``fused`` cells are not calibrated (numba compiles first, for about a minute).
"""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, cast

import pandas as pd

from sb3_olpomdp.harness.report.tables import human_count, human_seconds, markdown
from sb3_olpomdp.harness.run.runner import RunTask

#: seconds of learning per cell's calibration run
CALIBRATION_SECONDS = 1.5


@dataclasses.dataclass(frozen=True)
class Calibration:
    """What one cell's calibration measured."""

    steps_per_second: float
    eval_seconds_per_step: float
    eval_episode_steps: int
    construct_seconds: float


def _time_limit(task: RunTask) -> int | None:
    import gymnasium as gym

    from sb3_olpomdp.harness.spec.envs import registered_id

    limit = task.env_kwargs.get("max_episode_steps") or gym.spec(registered_id(task.env)).max_episode_steps
    return int(limit) if limit else None


def calibrate(task: RunTask, seconds: float = CALIBRATION_SECONDS) -> Calibration:
    """Learn ``task``'s cell for about ``seconds`` and time one evaluation episode.

    :param task: a run of the cell (its ``run_dir`` is replaced by a temporary folder)
    :param seconds: seconds of learning
    """
    import torch as th
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.evaluation import evaluate_policy

    from sb3_olpomdp.harness.run.runner import make_sb3_model

    class StopAfter(BaseCallback):
        """Stop once ``seconds`` have passed and a rollout after the first has started (one update done)."""

        def __init__(self) -> None:
            super().__init__(verbose=0)
            self.t0 = 0.0
            self.rollouts = 0

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def _on_rollout_start(self) -> None:
            self.rollouts += 1

        def _on_step(self) -> bool:
            elapsed = time.perf_counter() - self.t0
            return not (elapsed >= seconds and (self.rollouts >= 2 or elapsed >= 4 * seconds))

    th.set_num_threads(1)
    with tempfile.TemporaryDirectory(prefix="sb3-olpomdp-plan-") as tmp:
        t0 = time.perf_counter()
        model, env, eval_env, _ = make_sb3_model(dataclasses.replace(task, run_dir=tmp))
        construct = time.perf_counter() - t0
        if getattr(model, "learning_starts", 0):
            model.learning_starts = 0
        stop = StopAfter()
        model.learn(task.n_timesteps, callback=stop, progress_bar=False)
        learned = time.perf_counter() - stop.t0
        steps = max(int(model.num_timesteps), 1)
        t1 = time.perf_counter()
        _, lengths = cast(  # the per-episode (rewards, lengths) lists: return_episode_rewards=True
            "tuple[list[float], list[int]]",
            evaluate_policy(
                model,
                eval_env,
                n_eval_episodes=1,
                deterministic=task.deterministic,
                return_episode_rewards=True,
                warn=False,
            ),
        )
        eval_seconds = time.perf_counter() - t1
        env.close()
        eval_env.close()
    length = max(int(lengths[0]), 1)
    return Calibration(steps / learned, eval_seconds / length, length, construct)


def startup_seconds() -> float:
    """Seconds for a fresh interpreter to import what a run imports (timed once)."""
    code = "import sb3_olpomdp.harness.run.runner, stable_baselines3, sb3_contrib, torch, gymnasium, uris_auv"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    return time.perf_counter() - t0


def n_evaluations(task: RunTask) -> int:
    """Evaluations of a run: at step 0, every ``eval_freq`` steps, and at the end."""
    return task.n_timesteps // task.eval_freq + 1 + (task.n_timesteps % task.eval_freq != 0)


def run_seconds(task: RunTask, cal: Calibration, startup: float) -> float:
    """The estimated wall-clock of one run of a calibrated cell (start-up, learning and evaluations)."""
    episode = _time_limit(task) or cal.eval_episode_steps
    evaluating = n_evaluations(task) * task.n_eval_episodes * episode * cal.eval_seconds_per_step
    return startup + cal.construct_seconds + task.n_timesteps / cal.steps_per_second + evaluating


def makespan(durations: list[float], jobs: int) -> float:
    """Wall-clock of running ``durations`` in order on ``jobs`` workers, each run to the first free worker."""
    free = [0.0] * max(int(jobs), 1)
    for d in durations:
        i = min(range(len(free)), key=free.__getitem__)
        free[i] += d
    return max(free) if durations else 0.0


def usable_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _cells(spec: Any) -> list[tuple[str, list[RunTask]]]:
    """(task name, the runs of one algo entry) per cell, in launch order."""
    from sb3_olpomdp.harness.run.compare import make_tasks
    from sb3_olpomdp.harness.spec.suite import SuiteSpec

    specs = [(t.name, t.spec) for t in spec.tasks] if isinstance(spec, SuiteSpec) else [("", spec)]
    cells = []
    for name, task_spec in specs:
        runs = make_tasks(task_spec, Path(tempfile.gettempdir()) / "plan" / name)
        for entry in task_spec.algos:
            cells.append((name, [r for r in runs if r.label == entry.label]))
    return cells


def plan(spec: Any, jobs: int = 1, seconds: float = CALIBRATION_SECONDS, progress: bool = True) -> dict[str, Any]:
    """Calibrate every cell of ``spec`` and estimate the sweep's wall-clock with ``jobs`` runs at once.

    :param spec: a :class:`~sb3_olpomdp.harness.spec.comparison.ComparisonSpec` or a suite
    :param jobs: runs at once (``--jobs``)
    :param seconds: seconds of learning per calibration
    :param progress: print one line per calibrated cell to stderr
    :return: ``cells`` (a table, one row per cell), ``runs``, ``env_steps``, ``seconds`` (the sweep's estimate),
        ``run_seconds`` (their sum), ``jobs``, ``cores`` and ``startup_seconds``
    """
    startup = startup_seconds()
    cores = usable_cores()
    slowdown = max(1.0, jobs / cores)
    rows, durations = [], []
    for name, runs in _cells(spec):
        first = runs[0]
        row: dict[str, Any] = {"task": name, "algo": first.label, "seeds": len(runs)}
        row.update(steps_per_run=first.n_timesteps, env_steps=sum(r.n_timesteps for r in runs))
        if first.engine == "fused" or first.extra.get("multirun"):
            row.update(steps_per_second=math.nan, seconds_per_run=math.nan, note="engine fused: not calibrated")
            rows.append(row)
            continue
        cal = calibrate(first, seconds)
        per_run = [run_seconds(r, cal, startup) * slowdown for r in runs]
        durations += per_run
        row.update(steps_per_second=cal.steps_per_second, seconds_per_run=per_run[0], note="")
        rows.append(row)
        if progress:
            where = f"{name}/" if name else ""
            print(f"calibrated {where}{first.label}: {cal.steps_per_second:,.0f} steps/s", file=sys.stderr)
    cells = pd.DataFrame(rows)
    return {
        "cells": cells,
        "runs": int(cells["seeds"].sum()),
        "env_steps": int(cells["env_steps"].sum()),
        "seconds": makespan(durations, jobs),
        "run_seconds": float(sum(durations)),
        "jobs": jobs,
        "cores": cores,
        "startup_seconds": startup,
    }


def _hours(seconds: float) -> str:
    if seconds < 120:
        return human_seconds(seconds)
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.2f} h"


def render(result: dict[str, Any]) -> str:
    """The plan as text: the cells' table and the sweep's estimate."""
    cells = result["cells"]
    table = pd.DataFrame(
        {
            **({"task": cells["task"]} if (cells["task"] != "").any() else {}),
            "algo": cells["algo"],
            "seeds": cells["seeds"].astype(str),
            "env steps per run": cells["steps_per_run"].map(human_count),
            "env steps": cells["env_steps"].map(human_count),
            "calibrated steps/s": cells["steps_per_second"].map(lambda v: "—" if math.isnan(v) else f"{v:,.0f}"),
            "est. per run": cells["seconds_per_run"].map(lambda v: "—" if math.isnan(v) else _hours(v)),
        }
    )
    notes = [f"- {r.task + '/' if r.task else ''}{r.algo}: {r.note}" for r in cells.itertuples() if r.note]
    lines = [
        markdown(table),
        "",
        f"{result['runs']} runs, {human_count(result['env_steps'])} env steps; estimated wall-clock with --jobs "
        f"{result['jobs']} on this machine ({result['cores']} cores): {_hours(result['seconds'])} "
        f"(runs' sum {_hours(result['run_seconds'])}; each run's start-up {result['startup_seconds']:.1f} s; "
        "evaluations counted at the time limit).",
    ]
    return "\n".join(lines + (["Not estimated:", *notes] if notes else []))


def plan_main(spec: Any, jobs: int) -> int:
    """``compare --plan``: print the plan, run nothing."""
    print(render(plan(spec, jobs)))
    return 0
