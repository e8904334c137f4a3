"""``compare`` of a suite: every (task, algo, seed) is one run, in ``OUT/<task>/<algo>/seed-<k>/``.

Before any run starts the cells that cannot run are listed (not applicable, with the reason; left out by a
task's ``algos:``), each task's normalising scores are measured or read back (:mod:`.scores`), and the spec is
stored twice: the suite as ``OUT/spec.yml`` (what ``report OUT`` reads) and each task as the single-env spec it
is, ``OUT/<task>/spec.yml`` (so ``report OUT/<task>`` works too). All the runs of all the tasks then share one
local pool or one Ray session, so ``--jobs`` spans tasks. ``--resume`` continues only the same suite: tasks may
be added, and each task resumes as a single-env sweep does (:func:`~sb3_olpomdp.harness.run.compare.check_resume`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.run.compare import (
    SPEC_COPY,
    check_out,
    check_resume,
    launch,
    make_tasks,
    select_tasks,
)
from sb3_olpomdp.harness.run.lock import sweep_lock
from sb3_olpomdp.harness.run.runner import RunTask, read_result, write_text_atomic
from sb3_olpomdp.harness.run.scores import task_scores, write_scores
from sb3_olpomdp.harness.spec.suite import SuiteSpec
from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file

#: what a stored task keeps that must not change under ``--resume`` (it changes what the report says)
TASK_REPORT_KEYS = ("env", "random", "reference")


def suite_tasks(suite: SuiteSpec, out: Path) -> list[RunTask]:
    """One run per (task, algo entry, seed), in task order."""
    return [t for task in suite.tasks for t in make_tasks(task.spec, Path(out) / task.name)]


def skipped_cells(suite: SuiteSpec) -> list[str]:
    """One line per (task, algo) that does not run: not applicable (and why), or left out by the task."""
    lines = []
    for task in suite.tasks:
        for label, why in task.not_applicable.items():
            lines.append(f"not applicable: {label} on {task.name} ({task.spec.env}): {why}")
        lines += [f"left out by the spec: {label} on {task.name}" for label in task.left_out]
    return lines


def _stored(path: Path) -> dict[str, Any] | None:
    """The suite a folder stored (``spec.yml``, read as bounded data), or None if there is none to read."""
    if not path.is_file():
        return None
    try:
        data = read_yaml_file(path, "stored spec")
    except UsageError:
        return None
    return data if isinstance(data, dict) else None


def check_suite_resume(suite: SuiteSpec, out: Path, tasks: list[RunTask], todo: list[RunTask]) -> None:
    """Refuse a resume that would mix two suites: a task dropped or changed in what its report says, or any
    task's own conflicts (one line naming every key)."""
    stored = _stored(Path(out) / SPEC_COPY) or {}
    new = suite.to_dict()
    keys = [f"tasks.{name} (dropped)" for name in (stored.get("tasks") or {}) if name not in new["tasks"]]
    if stored and stored.get("name") != new["name"]:
        keys.append("name")
    for name, task in (stored.get("tasks") or {}).items():
        if name in new["tasks"]:
            keys += [f"tasks.{name}.{k}" for k in TASK_REPORT_KEYS if task.get(k) != new["tasks"][name].get(k)]
    if keys:
        raise UsageError(
            f"--resume would mix two experiments in {out}: the suite differs from the one its finished runs were "
            f"made with in {', '.join(keys)}; only adding tasks, algos or seeds is allowed (use a new --out)"
        )
    for task in suite.tasks:
        task_dir = str((Path(out) / task.name).resolve())
        of_task = [t for t in tasks if t.run_dir.startswith(task_dir + "/")]
        try:
            check_resume(task.spec, Path(out) / task.name, of_task, [t for t in todo if t in of_task])
        except UsageError as err:
            raise UsageError(f"tasks.{task.name}: {err}") from None


def run_suite(
    suite: SuiteSpec,
    out: Path,
    jobs: int = 1,
    backend: str = "local",
    ray_address: str | None = None,
    resume: bool = False,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run (or finish, with ``resume``) every task of the suite; return the ``result.json`` of every run.

    :param suite: the validated suite
    :param out: the output folder
    :param jobs: runs at once (local) / CPUs of a local Ray (ray)
    :param backend: ``local`` or ``ray``
    :param ray_address: a running Ray cluster (default: start a local Ray)
    :param resume: keep the finished runs and run the others
    :param progress: show the progress bar
    """
    out = Path(out)
    tasks = suite_tasks(suite, out)
    check_out(out, [("tasks", task.name) for task in suite.tasks] + [("algos", label) for label in suite.algos], tasks)
    with sweep_lock(out):
        todo = select_tasks(tasks, resume)
        if resume:
            check_suite_resume(suite, out, tasks, todo)
        scores = {task.name: task_scores(task, out / task.name) for task in suite.tasks}  # before anything is written
        write_text_atomic(out / SPEC_COPY, yaml.safe_dump(suite.to_dict(), sort_keys=False))
        for task in suite.tasks:
            task_dir = out / task.name
            task_dir.mkdir(parents=True, exist_ok=True)
            write_text_atomic(task_dir / SPEC_COPY, yaml.safe_dump(task.to_dict(), sort_keys=False))
            write_scores(task_dir, scores[task.name])
        launch(todo, jobs, backend, ray_address, progress, root=out)
    return [read_result(Path(t.run_dir)) or {"label": t.label, "seed": t.seed, "status": "missing"} for t in tasks]
