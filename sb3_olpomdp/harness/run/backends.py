"""Where the runs of a sweep execute: ``local`` (a pool of ``--jobs`` worker threads, each starting one
fresh ``python -m sb3_olpomdp.harness.run.runner`` process per run) or ``ray`` (one Ray task per run, on
``ray.init(address=...)`` or on a local Ray started here). Either way a run that crashes or is killed
is recorded as failed and the others go on.

Every run process starts in its own session (so a terminal's Ctrl-C reaches ``compare`` alone, which then
stops the sweep: see :mod:`sb3_olpomdp.harness.run.interrupts`). On :class:`SweepInterrupted` the local backend
starts no further run and ends the running ones; the Ray backend cancels its tasks, whose
:func:`run_in_subprocess` then ends its run process. An interrupted run leaves ``status: interrupted`` (or no
``result.json``), never a ``failed`` record of its own interruption.

On a multi-node Ray cluster, ``--out`` must be a folder every node sees (a shared filesystem).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from sb3_olpomdp.harness.run.interrupts import GRACE_SECONDS, check, deferred, end_process, reinstall
from sb3_olpomdp.harness.run.ray_session import ray_session
from sb3_olpomdp.harness.run.runner import LAUNCHED_AT, RESULT_FILE, TASK_FILE, read_result, write_json_atomic

BACKENDS = ("local", "ray")
LOG_FILE = "run.log"


def _progress(total: int, enabled: bool):  # noqa: ANN202
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="runs", unit="run", disable=not enabled, dynamic_ncols=True)


def _wait(proc: subprocess.Popen, stop: threading.Event | None) -> int | None:
    """``proc``'s exit code; ``None`` if ``stop`` was set first (``proc`` is then ended). Any exception while
    waiting (Ray cancels a task with ``KeyboardInterrupt``) ends ``proc`` too before it propagates."""
    try:
        while True:
            try:
                return proc.wait(timeout=0.2)
            except subprocess.TimeoutExpired:
                if stop is not None and stop.is_set():
                    end_process(proc)
                    return None
    except BaseException:
        end_process(proc)
        raise


def run_in_subprocess(task: dict[str, Any], stop: threading.Event | None = None) -> dict[str, Any] | None:
    """Run one task in a fresh Python process; return its ``result.json`` (a ``failed`` one is written
    here if the process died before writing its own). With ``stop`` set (before or during the run) the run is
    not started, or is ended, and ``None`` is returned."""
    if stop is not None and stop.is_set():
        return None
    run_dir = Path(task["run_dir"])
    run_dir.mkdir(parents=True, exist_ok=True)
    write_json_atomic(run_dir / TASK_FILE, task)
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    env.setdefault("MKL_NUM_THREADS", "1")
    env.setdefault("SDL_VIDEODRIVER", "dummy")
    t0 = time.time()
    env[LAUNCHED_AT] = repr(t0)
    with open(run_dir / LOG_FILE, "w") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "sb3_olpomdp.harness.run.runner", str(run_dir / TASK_FILE)],
            stdout=log,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,  # Ctrl-C in a terminal reaches compare only; compare ends its runs
        )
        returncode = _wait(proc, stop)
    if returncode is None:
        return None
    result = read_result(run_dir)
    if result is None or (returncode != 0 and result.get("status") == "ok"):
        tail = (run_dir / LOG_FILE).read_text(errors="replace").strip().splitlines()[-5:]
        result = {
            "label": task["label"],
            "algo": task["algo"],
            "seed": task["seed"],
            "status": "failed",
            "error": f"run process exited with code {returncode}: " + " | ".join(tail),
            "started_at": t0,
            "finished_at": time.time(),
            "wall_seconds": time.time() - t0,
        }
        write_json_atomic(run_dir / RESULT_FILE, result)
    return result


def run_local(tasks: list[dict[str, Any]], jobs: int = 1, progress: bool = True) -> list[dict[str, Any]]:
    """Run ``tasks`` with at most ``jobs`` processes at once."""
    results: list[dict[str, Any]] = []
    stop = threading.Event()
    pool = ThreadPoolExecutor(max_workers=jobs)
    try:
        with _progress(len(tasks), progress) as bar:
            futures = {pool.submit(run_in_subprocess, t, stop): t for t in tasks}
            for fut in as_completed(futures):
                result = fut.result()
                assert result is not None, "stop is set only after this loop, so every run returns its result"
                results.append(result)
                bar.set_postfix_str(f"{result['label']}/seed-{result['seed']}: {result['status']}")
                bar.update(1)
    except BaseException:  # SweepInterrupted (or a bug): start nothing more, end the running runs
        stop.set()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    finally:
        pool.shutdown(wait=True)
    return results


def _ray_task(task: dict[str, Any]) -> dict[str, Any]:
    """Body of the Ray remote task: the same fresh-process run as the local backend."""
    result = run_in_subprocess(task)
    assert result is not None, "without a stop event every run returns its result"
    return result


def run_ray(
    tasks: list[dict[str, Any]], jobs: int = 2, address: str | None = None, progress: bool = True
) -> list[dict[str, Any]]:
    """Run every task as a Ray task (``num_cpus=1`` each) on the cluster at ``address``, or on a local
    Ray with ``jobs`` CPUs started (and shut down) here."""
    import ray

    with ray_session(jobs, address):
        reinstall()  # ray.init replaced the SIGTERM handler of the sweep
        return _run_on_ray(ray, tasks, progress)


def _run_on_ray(ray: Any, tasks: list[dict[str, Any]], progress: bool) -> list[dict[str, Any]]:
    pending: dict[Any, dict[str, Any]] = {}
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_task)
        pending = {remote.remote(t): t for t in tasks}
        results = []
        with _progress(len(tasks), progress) as bar, deferred():
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1, timeout=0.5)
                check()  # a signal during ray.wait is raised here, between waits
                if not done:
                    continue
                ref = done[0]
                task = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as err:  # noqa: BLE001 - a lost worker is a failed run
                    result = {"label": task["label"], "seed": task["seed"], "status": "failed", "error": repr(err)}
                    write_json_atomic(Path(task["run_dir"]) / RESULT_FILE, result)
                else:
                    # On a cluster without a shared filesystem the worker's file is remote: keep a copy here.
                    if read_result(Path(task["run_dir"])) is None:
                        write_json_atomic(Path(task["run_dir"]) / RESULT_FILE, result)
                results.append(result)
                bar.set_postfix_str(f"{result['label']}/seed-{result['seed']}: {result['status']}")
                bar.update(1)
        return results
    except BaseException:  # SweepInterrupted: cancel every task; a running one ends its run process first
        for ref in pending:
            ray.cancel(ref, force=False)
        deadline = time.monotonic() + 2 * GRACE_SECONDS
        while pending and time.monotonic() < deadline:
            done, _ = ray.wait(list(pending), num_returns=len(pending), timeout=0.5)
            for ref in done:
                pending.pop(ref)
        raise


def dumps(result: dict[str, Any]) -> str:
    """One-line JSON of a result (for logs)."""
    return json.dumps(result, default=str)
