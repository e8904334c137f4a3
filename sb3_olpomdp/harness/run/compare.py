"""``sb3-olpomdp compare SPEC.yml [--out DIR] [--jobs N] [--backend local|ray] [--ray-address ADDR] [--resume]``.

Every (algo, seed) of the spec is one run in its own process, logging to ``OUT/<algo>/seed-<k>/``
(see :mod:`sb3_olpomdp.harness.run.runner`). The resolved spec is stored as ``OUT/spec.yml`` for ``report``.
A failed run is recorded in its ``result.json`` and the others go on; ``--resume`` reruns only the
runs whose ``result.json`` is missing or not ``ok``, and only if the spec is the stored one plus added algos
or seeds (:mod:`sb3_olpomdp.harness.run.resume`). SIGINT/SIGTERM stop the whole sweep
(:mod:`sb3_olpomdp.harness.run.interrupts`): finished runs stay, the command says what was interrupted and exits
with 130/143.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import yaml

from sb3_olpomdp.errors import UsageError, UsageParser
from sb3_olpomdp.harness.run.backends import BACKENDS, run_local, run_ray
from sb3_olpomdp.harness.run.interrupts import SweepInterrupted, stop_on_signals
from sb3_olpomdp.harness.run.lock import sweep_lock
from sb3_olpomdp.harness.run.resume import resume_conflicts, run_conflicts
from sb3_olpomdp.harness.run.runner import RunTask, clear_run_dir, read_result, run_dir_for, write_text_atomic
from sb3_olpomdp.harness.spec.comparison import ComparisonSpec
from sb3_olpomdp.harness.spec.names import check_names_fit, inside
from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file

SPEC_COPY = "spec.yml"


def build_parser() -> argparse.ArgumentParser:
    p = UsageParser(prog="sb3-olpomdp compare", description=__doc__.splitlines()[0])
    p.add_argument("spec", help="comparison spec (YAML)")
    p.add_argument("--out", default=None, help="output folder (default: runs/<spec name>)")
    p.add_argument("--jobs", type=int, default=1, help="runs at once (local) / CPUs of a local Ray (ray)")
    p.add_argument("--backend", choices=BACKENDS, default="local", help="local process pool, or Ray tasks")
    p.add_argument("--ray-address", default=None, help="address of a running Ray cluster (default: start a local Ray)")
    p.add_argument("--resume", action="store_true", help="rerun only missing or failed runs")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--gym-packages",
        nargs="+",
        default=[],
        metavar="MODULE",
        help="modules to import before env ids are resolved (they register theirs), as rl-zoo3's flag",
    )
    p.add_argument(
        "--plan",
        action="store_true",
        help="print the cells, env steps and an estimated wall-clock (from a short calibration run of "
        "each cell, for --jobs) and run nothing",
    )
    return p


def resolve_spec_path(name: str) -> Path:
    """``name`` if it is a file, else a shipped spec: ``quick`` or ``quick.yml`` -> ``comparisons/quick.yml``."""
    from sb3_olpomdp.harness.zoo.commands import comparisons_dir

    path = Path(name)
    if path.is_file() or path.parent != Path("."):
        return path
    shipped = comparisons_dir() / (name if name.endswith((".yml", ".yaml")) else f"{name}.yml")
    return shipped if shipped.is_file() else path


def make_tasks(spec: ComparisonSpec, out: Path) -> list[RunTask]:
    """One task per (algo entry, seed), in spec order (an entry of a grid is one cell; a multi-run cell is one
    task training all its runs in one fused engine)."""
    tasks = []
    for entry in spec.algos:
        multirun = spec.multirun
        extra = {"multirun": multirun.cell_settings(entry.runs)} if multirun is not None else {}
        for seed in spec.seeds:
            tasks.append(
                RunTask(
                    label=entry.label,
                    algo=entry.algo,
                    seed=seed,
                    env=spec.env,
                    env_kwargs={**spec.env_kwargs, **entry.env_kwargs},
                    extra=dict(extra),
                    runtime={**(multirun.runtime() if multirun is not None else {}), **_gym_runtime()},
                    eval_env_kwargs=dict(spec.eval_env_kwargs),
                    hyperparams=dict(entry.hyperparams),
                    n_timesteps=entry.n_timesteps,
                    eval_freq=spec.eval.freq,
                    n_eval_episodes=spec.eval.n_episodes,
                    deterministic=spec.eval.deterministic_for(entry.entry or entry.label),
                    run_dir=str(run_dir_for(out, entry.label, seed).resolve()),
                    engine=entry.engine,
                )
            )
    return tasks


def _gym_runtime() -> dict[str, Any]:
    """The ``--gym-packages`` modules a run process imports first (how the run is made, not what it does)."""
    from sb3_olpomdp.harness.spec.envs import gym_packages

    return {"gym_packages": list(gym_packages())} if gym_packages() else {}


def _stored_spec(out: Path) -> dict[str, Any] | None:
    if not (out / SPEC_COPY).is_file():
        return None
    try:
        stored = read_yaml_file(out / SPEC_COPY, "stored spec")
    except UsageError:
        return None
    return stored if isinstance(stored, dict) else None


def check_resume(spec: ComparisonSpec, out: Path, tasks: list[RunTask], todo: list[RunTask]) -> None:
    """Refuse a resume that would mix experiments: one line naming every key that differs."""
    todo_dirs = {t.run_dir for t in todo}
    kept = [t for t in tasks if t.run_dir not in todo_dirs]
    new_spec = yaml.safe_load(yaml.safe_dump(spec.to_dict(), sort_keys=False))
    keys = resume_conflicts(_stored_spec(out), new_spec, kept)
    if keys:
        raise UsageError(
            f"--resume would mix two experiments in {out}: the spec differs from the one its finished runs were "
            f"made with in {', '.join(keys)}; only adding algos or seeds is allowed (use a new --out, or restore "
            "the spec)"
        )


def check_writable(out: Path) -> None:
    """:class:`UsageError` unless ``out`` is (or can be made) a folder this process can write in."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_text_atomic(out / ".write-test", "")
        (out / ".write-test").unlink()
    except OSError as err:
        raise UsageError(f"--out {str(out)!r} cannot be written: {err.strerror or err}") from None


def check_inside(out: Path, tasks: list[RunTask]) -> None:
    """:class:`UsageError` unless every task's run folder, symlinks resolved, is a folder inside ``out``."""
    for task in tasks:
        run_dir = Path(task.run_dir)
        if not inside(out, run_dir) or run_dir.resolve() == Path(out).resolve():
            raise UsageError(
                f"run folder {str(run_dir)!r} of {task.label}/seed-{task.seed} is not inside --out "
                f"{str(out)!r} (a symlink?); nothing is written or deleted outside --out"
            )


def select_tasks(tasks: list[RunTask], resume: bool, rerun_changed: bool = False) -> list[RunTask]:
    """Tasks still to run: the resume logic of ``compare`` and ``reproduce``.

    :param tasks: every task of the sweep
    :param resume: keep the finished (``ok``) runs and return the others; without it, any existing run folder is
        an error (never overwritten)
    :param rerun_changed: with ``resume``, also rerun a finished run made with other settings (``reproduce``,
        whose folder accumulates settings); otherwise :func:`check_resume` refuses such a resume
    """
    todo = []
    for task in tasks:
        result = read_result(Path(task.run_dir))
        exists = Path(task.run_dir).exists()
        if resume:
            if result is not None and result.get("status") == "ok":
                if not (rerun_changed and run_conflicts(task)):
                    continue
            todo.append(task)
        elif exists:
            raise UsageError(
                f"{task.run_dir} already exists; pass --resume to finish that sweep, or choose another --out"
            )
        else:
            todo.append(task)
    return todo


def launch(
    todo: list[RunTask],
    jobs: int = 1,
    backend: str = "local",
    ray_address: str | None = None,
    progress: bool = True,
    root: Path | None = None,
) -> None:
    """Run ``todo`` on the backend (each in a cleared run folder; a multi-run cell keeps its checkpoint).

    :param todo: the tasks to run
    :param jobs: runs at once (local) / CPUs of a local Ray (ray)
    :param backend: ``local`` or ``ray``
    :param ray_address: a running Ray cluster (default: start a local Ray)
    :param progress: show the progress bar
    :param root: the folder every run folder must be inside (``--out``): checked before any is cleared
    """
    if root is not None:
        check_inside(root, todo)
    for task in todo:
        clear_run_dir(Path(task.run_dir), root)
    if not todo:
        return
    if backend == "ray":
        run_ray([asdict(t) for t in todo], jobs=jobs, address=ray_address, progress=progress)
    else:
        run_local([asdict(t) for t in todo], jobs=jobs, progress=progress)


def check_out(out: Path, names: list[tuple[str, str]], tasks: list[RunTask]) -> None:
    """Before anything is written: the spec's names fit ``out``'s file system, every run folder is inside ``out``,
    and ``out`` is writable (each a :class:`UsageError` naming what is wrong)."""
    check_names_fit(out, names)
    check_inside(out, tasks)
    check_writable(out)


def run_compare(
    spec: ComparisonSpec,
    out: Path,
    jobs: int = 1,
    backend: str = "local",
    ray_address: str | None = None,
    resume: bool = False,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run (or finish, with ``resume``) the sweep; return the ``result.json`` of every run."""
    out = Path(out)
    tasks = make_tasks(spec, out)
    check_out(out, [("algos", entry.label) for entry in spec.algos], tasks)
    with sweep_lock(out):
        todo = select_tasks(tasks, resume)
        if resume:
            check_resume(spec, out, tasks, todo)
        write_text_atomic(out / SPEC_COPY, yaml.safe_dump(spec.to_dict(), sort_keys=False))
        launch(todo, jobs, backend, ray_address, progress, root=out)
    return [read_result(Path(t.run_dir)) or {"label": t.label, "seed": t.seed, "status": "missing"} for t in tasks]


def compare_main(argv: Sequence[str]) -> int:
    """CLI entry: exit 0 if every run is ok, 1 if some failed (their errors are printed)."""
    args = build_parser().parse_args(list(argv))
    if args.jobs < 1:
        raise UsageError(f"--jobs must be >= 1, got {args.jobs}")
    if args.ray_address and args.backend != "ray":
        raise UsageError("--ray-address needs --backend ray")
    from sb3_olpomdp.harness.run.suite import run_suite, skipped_cells, suite_tasks
    from sb3_olpomdp.harness.spec.envs import import_gym_packages
    from sb3_olpomdp.harness.spec.suite import SuiteSpec, load_any_spec

    import_gym_packages(args.gym_packages)
    spec = load_any_spec(resolve_spec_path(args.spec))
    suite = isinstance(spec, SuiteSpec)
    if isinstance(spec, SuiteSpec):
        print("\n".join(skipped_cells(spec)) or "every (task, algo) cell of the suite runs")
    if args.plan:
        from sb3_olpomdp.harness.run.plan import plan_main

        return plan_main(spec, args.jobs)
    out = Path(args.out) if args.out else Path("runs") / spec.name

    def tasks_of(spec: ComparisonSpec | SuiteSpec, out: Path) -> list[RunTask]:
        return suite_tasks(spec, out) if isinstance(spec, SuiteSpec) else make_tasks(spec, out)

    try:
        with stop_on_signals():
            sweep = (args.jobs, args.backend, args.ray_address, args.resume, not args.no_progress)
            results = run_suite(spec, out, *sweep) if isinstance(spec, SuiteSpec) else run_compare(spec, out, *sweep)
    except SweepInterrupted as err:
        print(
            f"sb3-olpomdp compare: {interrupted_summary(err, tasks_of(spec, out))}; continue with: "
            f"sb3-olpomdp compare {args.spec} --out {out} --resume",
            file=sys.stderr,
        )
        return err.exit_code
    failed = [r for r in results if r.get("status") != "ok"]
    n = len(results)
    hint = f"; report with: sb3-olpomdp report {out}" if not failed else ""
    print(f"{n - len(failed)}/{n} runs ok in {out}{hint}")
    task_of = {id(r): f"{Path(t.run_dir).parts[-3]}/" if suite else "" for t, r in zip(tasks_of(spec, out), results)}
    for r in failed:
        name = f"{task_of.get(id(r), '')}{r.get('label')}"
        print(f"  failed: {name} seed {r.get('seed')}: {r.get('error') or r.get('status')}")
    if failed:
        print(f"rerun the failed/missing runs with: sb3-olpomdp compare {args.spec} --out {out} --resume")
    return 1 if failed else 0


def interrupted_summary(err: SweepInterrupted, tasks: list[RunTask]) -> str:
    """``interrupted by SIGINT: 3 of 6 runs finished and kept, 1 interrupted (ppo/seed-0), 2 not started``."""
    finished, interrupted, not_started = [], [], []
    for task in tasks:
        status = (read_result(Path(task.run_dir)) or {}).get("status")
        name = f"{task.label}/seed-{task.seed}"
        if status in ("ok", "failed"):
            finished.append(name)
        elif status == "interrupted" or Path(task.run_dir).exists():
            interrupted.append(name)
        else:
            not_started.append(name)
    parts = [f"{len(finished)} of {len(tasks)} runs finished and kept"]
    parts.append(f"{len(interrupted)} interrupted" + (f" ({', '.join(interrupted)})" if interrupted else ""))
    parts.append(f"{len(not_started)} not started")
    return f"interrupted by {err}: " + ", ".join(parts)
