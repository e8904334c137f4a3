"""Learner cost per env step of every cell of a suite, with the suite's own hyperparameters, side by side in one
process: the study's claim C2 (comparisons/results/suite/README.md).

    python benchmarks/suite_cost.py [--spec comparisons/suite.yml] [--steps 4096] [--repeats 3]
                                    [--tasks uris corridor ...] [--clock cpu] [--out FILE.csv]

Each cell's model, training env (its ``n_envs``, env kwargs, ``VecNormalize``) and hyperparameters are made as the
study's runs make them (:func:`sb3_olpomdp.harness.run.runner.make_sb3_model`, seed 0). The learner time per env step
is the time of ``learn`` minus the time of as many random-action steps of a twin of the same training env, divided
by the env steps taken (counted at the env), as in ``benchmarks/throughput.py``: after a warm-up of one chunk
(``learning_starts`` set to 0 so that the steps timed are learning steps), ``--repeats`` chunks of ``--steps``
env steps (at least one rollout: PPO, A2C and RecurrentPPO learn in whole rollouts), the chunks of every cell of a
task interleaved round by round, and the best chunk kept. The clock is this process's CPU time with torch, BLAS
and OpenMP held to one thread (``--clock wall`` for wall-clock): the CPU and the load average are printed, and the
ratios to the task's ``olpomdp_paper`` cell, measured in the same run, are what to compare across machines.
"""

# ruff: noqa: E402  (BLAS and OpenMP are held to one thread before NumPy and torch are imported)
from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch as th
from stable_baselines3.common.vec_env import VecEnvWrapper

sys.path.insert(0, str(Path(__file__).resolve().parent))
import throughput  # noqa: E402  (this folder's own benchmark: its step counter, env timing and machine lines)
from throughput import CountSteps, load_average  # noqa: E402

from sb3_olpomdp.harness.run.compare import make_tasks
from sb3_olpomdp.harness.run.machine import cpu_name
from sb3_olpomdp.harness.run.runner import RunTask, make_sb3_model
from sb3_olpomdp.harness.spec.suite import SuiteSpec, load_any_spec

ROOT = Path(__file__).resolve().parents[1]
#: the cell each task's ratios are to
BASELINE = "olpomdp_paper"
clock = time.process_time


@dataclasses.dataclass
class Cell:
    """One cell being measured: its model, its counted env, a twin env for the env's own time, and the results."""

    task: str
    label: str
    model: Any
    counted: CountSteps
    twin: Any
    chunk: int
    #: per chunk: seconds per env step of learn, and of the twin env's random steps
    learn: list[float] = dataclasses.field(default_factory=list)
    env: list[float] = dataclasses.field(default_factory=list)

    @property
    def learner_us(self) -> list[float]:
        """Learner microseconds per env step of each chunk."""
        return [(a - b) * 1e6 for a, b in zip(self.learn, self.env)]


def _count(model: Any) -> CountSteps:
    """Wrap the innermost VecEnv of ``model.env`` (below VecNormalize) in :class:`CountSteps`."""
    outer, env = None, model.env
    while isinstance(env, VecEnvWrapper):
        outer, env = env, env.venv
    counted = CountSteps(env)
    if outer is None:
        model.env = counted
    else:
        outer.venv = counted
    return counted


def make_cell(task_name: str, run: RunTask, steps: int) -> Cell:
    """The cell's model as its run makes it, ready to learn in chunks of at least one rollout."""
    tmp = tempfile.mkdtemp(prefix="sb3-olpomdp-cost-")
    model, _, _, _ = make_sb3_model(dataclasses.replace(run, run_dir=tmp, seed=0))
    twin, _, _, _ = make_sb3_model(dataclasses.replace(run, run_dir=tmp, seed=1))
    if getattr(model, "learning_starts", 0):
        model.learning_starts = 0
    n_envs = model.n_envs
    rollout = int(getattr(model, "n_steps", 1) or 1) * n_envs  # on-policy learners learn whole rollouts
    chunk = max(steps, rollout) // n_envs * n_envs
    raw_twin = twin.env
    while isinstance(raw_twin, VecEnvWrapper):  # the env's own steps: below any VecNormalize
        raw_twin = raw_twin.venv
    cell = Cell(task_name, run.label, model, _count(model), raw_twin, chunk)
    model.learn(chunk, progress_bar=False)  # warm-up: first-call costs, buffers, compiled kernels
    return cell


def measure_round(cell: Cell) -> None:
    """One chunk of learning and one of the twin env's random steps, per env step."""
    before = cell.counted.steps
    start = clock()
    cell.model.learn(cell.chunk, reset_num_timesteps=False, progress_bar=False)
    seconds = clock() - start
    taken = cell.counted.steps - before
    cell.learn.append(seconds / taken)
    cell.env.append(throughput.random_steps_seconds(cell.twin, taken) / taken)


def table(cells: list[Cell]) -> pd.DataFrame:
    """One row per cell: learner microseconds per env step (the best chunk's learn minus the best chunk's env, and
    the range over chunks), env-steps/s of learning, and the ratio to the task's ``olpomdp_paper`` cell."""
    rows = []
    for cell in cells:
        learner = (min(cell.learn) - min(cell.env)) * 1e6
        rows.append(
            {
                "task": cell.task,
                "algo": cell.label,
                "learner us/step": learner,
                "chunks min": min(cell.learner_us),
                "chunks max": max(cell.learner_us),
                "env-steps/s": 1 / min(cell.learn),
            }
        )
    df = pd.DataFrame(rows)
    base = df[df.algo == BASELINE].set_index("task")["learner us/step"]
    df[f"x {BASELINE}"] = [r["learner us/step"] / base.get(r["task"], np.nan) for _, r in df.iterrows()]
    return df


def main() -> None:
    global clock
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--spec", default=str(ROOT / "comparisons/suite.yml"))
    parser.add_argument("--steps", type=int, default=4096, help="env steps per chunk (at least one rollout)")
    parser.add_argument("--repeats", type=int, default=3, help="chunks per cell (the best is kept)")
    parser.add_argument("--tasks", nargs="+", default=None, help="only these tasks")
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu")
    parser.add_argument("--out", default=None, help="also write the table as CSV")
    args = parser.parse_args()
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    throughput.clock = clock
    th.set_num_threads(1)
    suite = load_any_spec(args.spec)
    if not isinstance(suite, SuiteSpec):
        raise SystemExit(f"{args.spec} is not a suite spec")
    print(f"CPU: {cpu_name()}; load average {load_average()}; clock: {args.clock} time; torch {th.__version__}")
    cells: list[Cell] = []
    for task in suite.tasks:
        if args.tasks and task.name not in args.tasks:
            continue
        runs = [r for r in make_tasks(task.spec, Path(tempfile.gettempdir())) if r.seed == task.spec.seeds[0]]
        of_task = [make_cell(task.name, run, args.steps) for run in runs]
        for _ in range(args.repeats):  # round by round, so that a change of load hits every cell of the task
            for cell in of_task:
                measure_round(cell)
        cells += of_task
        for cell in of_task:
            print(f"  {task.name} {cell.label}: {min(cell.learner_us):,.1f} us/env-step", flush=True)
    df = table(cells)
    print(f"\nload average at the end: {load_average()}")
    print(df.to_markdown(index=False, floatfmt=",.1f"))
    if args.out:
        df.to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
