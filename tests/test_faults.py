"""Faults on real sweeps: interrupts (SIGINT as a terminal's Ctrl-C, SIGTERM, SIGKILL) of a real ``compare``
process on the local backend and on a real local Ray, and corrupted event files, checking what is left on
disk and what ``report`` and ``--resume`` make of it."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sb3_olpomdp.harness.report.run_data import load_runs
from sb3_olpomdp.harness.run.compare import make_tasks, select_tasks
from sb3_olpomdp.harness.spec.comparison import parse_spec

#: 3 quick runs (they finish), then 3 long ones: 2 running (jobs 2) and 1 queued when the signal comes
INTERRUPT_SPEC = {
    "name": "interrupt",
    "env": "CartPole-v1",
    "algos": {"fast": {"algo": "olpomdp", "learning_rate": 1.0e-2}, "slow": {"algo": "olpomdp"}},
    "seeds": 3,
    "n_timesteps": {"fast": 256, "slow": 40_000_000},
    "eval": {"freq": 128, "n_episodes": 1},
    "threshold": 30,
}
#: a finished sweep, to break in several ways
REPORT_SPEC = {
    "name": "corrupt",
    "env": "CartPole-v1",
    "algos": {"olpomdp": {"learning_rate": 1.0e-2}},
    "seeds": 3,
    "n_timesteps": 512,
    "eval": {"freq": 128, "n_episodes": 1},
    "threshold": 30,
}


def _cli(*args: str, **kwargs) -> subprocess.Popen:  # noqa: ANN003
    """``sb3-olpomdp ARGS`` as a real process in its own session (like a shell's foreground job)."""
    return subprocess.Popen(
        [sys.executable, "-m", "sb3_olpomdp.cli", *args],
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kwargs,
    )


def _main(*args: str) -> tuple[int, str, str]:
    """The console entry in-process (``sb3_olpomdp.cli.main``): exit code, stdout, stderr."""
    from sb3_olpomdp.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


def _wait_for(condition: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.2)


def _status(run: Path) -> str | None:
    try:
        return json.loads((run / "result.json").read_text())["status"]
    except FileNotFoundError:
        return None


def _learning(run: Path) -> bool:
    """The run has evaluated once: past its start-up (imports, the compiled kernels' first compilation, which
    on a cold cache can outlast the grace period a SIGTERM gives), inside its learning loop."""
    return any(b"eval/mean_reward" in path.read_bytes() for path in run.rglob("events.out.tfevents.*"))


def _processes_using(out: Path) -> list[int]:
    """Live processes whose command line names a file under ``out`` (the run processes do)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                cmdline = (entry / "cmdline").read_bytes().decode(errors="replace")
                state = (entry / "stat").read_text().split()[2]
            except OSError:
                continue
            if str(out) in cmdline and state != "Z":
                pids.append(int(entry.name))
    return pids


def _snapshot(folder: Path) -> dict[Path, bytes]:
    return {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _start_interrupt_sweep(tmp_path: Path, *extra: str, env: dict | None = None) -> tuple[subprocess.Popen, Path, dict]:
    spec_path = tmp_path / "spec.yml"
    spec_path.write_text(yaml.safe_dump(INTERRUPT_SPEC))
    out = tmp_path / "out"
    proc = _cli("compare", str(spec_path), "--out", str(out), "--jobs", "2", "--no-progress", *extra, env=env)
    _wait_for(lambda: all(_status(out / "fast" / f"seed-{s}") == "ok" for s in range(3)), 240, "the fast runs")
    _wait_for(lambda: _learning(out / "slow" / "seed-0") and _learning(out / "slow" / "seed-1"), 120, "slow runs")
    assert proc.poll() is None
    return proc, out, {s: _snapshot(out / "fast" / f"seed-{s}") for s in range(3)}


def _check_interrupted(proc: subprocess.Popen, out: Path, before: dict, signame: str, code: int) -> None:
    _, stderr = proc.communicate(timeout=90)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1, stderr  # ours alone: nothing of Ray's start-up talk
    assert f"interrupted by {signame}" in lines[0] and "--resume" in lines[0]
    assert "3 of 6 runs finished" in lines[0] and "slow/seed-0" in lines[0] and "1 not started" in lines[0]
    _wait_for(lambda: not _processes_using(out), 15, "every run process to end")
    for seed, files in before.items():  # every finished run intact
        assert _snapshot(out / "fast" / f"seed-{seed}") == files
    for seed in (0, 1):  # the running ones say so in a whole result.json; the queued one never started
        assert _status(out / "slow" / f"seed-{seed}") == "interrupted"
    assert not (out / "slow" / "seed-2").exists()
    assert not list(out.rglob("*.tmp"))
    spec = parse_spec(INTERRUPT_SPEC)
    todo = select_tasks(make_tasks(spec, out), resume=True)
    assert sorted((t.label, t.seed) for t in todo) == [("slow", 0), ("slow", 1), ("slow", 2)]


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_stops_the_whole_local_sweep(tmp_path: Path, signum: int, code: int) -> None:
    proc, out, before = _start_interrupt_sweep(tmp_path)
    if signum == signal.SIGINT:
        os.killpg(proc.pid, signum)  # what Ctrl-C does: the signal goes to the terminal's foreground group
    else:
        proc.send_signal(signum)  # kill -TERM of the compare process alone
    _check_interrupted(proc, out, before, signal.Signals(signum).name, code)


def test_sigterm_stops_the_whole_sweep_on_a_local_ray(tmp_path: Path) -> None:
    """On a machine's first start of Ray too (an empty ``HOME``: Ray generates ``~/.ray/auth_token`` and says
    so on standard error), the sweep's one line is the only line; what Ray said is kept in its session logs."""
    pytest.importorskip("ray")
    home = tmp_path / "home"
    home.mkdir()
    proc, out, before = _start_interrupt_sweep(tmp_path, "--backend", "ray", env=os.environ | {"HOME": str(home)})
    proc.send_signal(signal.SIGTERM)
    _check_interrupted(proc, out, before, "SIGTERM", 143)
    assert (home / ".ray" / "auth_token").exists(), "not a first start: the test would not test it"


def test_killed_compare_leaves_no_run_writing_into_out(tmp_path: Path) -> None:
    proc, out, before = _start_interrupt_sweep(tmp_path)
    proc.kill()  # SIGKILL: compare cannot clean up; its runs notice they are orphaned and stop
    proc.communicate(timeout=30)
    _wait_for(lambda: not _processes_using(out), 15, "the orphaned run processes to end")
    for seed, files in before.items():
        assert _snapshot(out / "fast" / f"seed-{seed}") == files
    assert {_status(out / "slow" / f"seed-{s}") for s in (0, 1)} == {"interrupted"}
    assert not list(out.rglob("*.tmp"))


# ----------------------------------------------------------------------------------------- corrupt data
@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("corrupt")
    (root / "spec.yml").write_text(yaml.safe_dump(REPORT_SPEC))
    proc = _cli("compare", str(root / "spec.yml"), "--out", str(root / "out"), "--jobs", "2", "--no-progress")
    proc.communicate(timeout=300)
    assert proc.returncode == 0
    return root / "out"


@pytest.fixture
def sweep(finished_sweep: Path, tmp_path: Path) -> Path:
    """A private copy of the finished sweep, to break."""
    return Path(shutil.copytree(finished_sweep, tmp_path / "out"))


def _event_file(run: Path) -> Path:
    (path,) = run.rglob("events.out.tfevents.*")
    return path


def _cut_to_last_eval_record(path: Path) -> None:
    """Cut a valid event file at a record boundary before its last evaluation: a whole file, a shorter curve."""
    import struct

    data = path.read_bytes()
    starts, pos = [], 0
    while pos < len(data):
        starts.append(pos)
        pos += 12 + struct.unpack_from("<Q", data, pos)[0] + 4
    path.write_bytes(data[: starts[len(starts) // 2]])


def _cut_in_half(run: Path) -> None:
    path = _event_file(run)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _flip_a_byte(run: Path) -> None:
    path = _event_file(run)
    data = bytearray(path.read_bytes())
    data[200] ^= 0xFF
    path.write_bytes(bytes(data))


def _fail(run: Path) -> None:
    """Redo the run as a real failed one: the runner itself, with a learning rate OLPOMDP refuses."""
    from sb3_olpomdp.harness.run.runner import clear_run_dir, run_task

    (task,) = [t for t in make_tasks(parse_spec(REPORT_SPEC), run.parents[1]) if Path(t.run_dir) == run.resolve()]
    clear_run_dir(run)
    task.hyperparams["learning_rate"] = -1.0
    assert run_task(task)["status"] == "failed"


CORRUPTIONS: dict[str, tuple[Callable[[Path], None], str]] = {
    "failed": (_fail, "failed: ValueError: learning_rate=-1"),
    "cut to half its size": (_cut_in_half, "truncated"),
    "cut at a record boundary": (lambda run: _cut_to_last_eval_record(_event_file(run)), "curve ends at step"),
    "one byte flipped": (_flip_a_byte, "corrupt"),
    "emptied": (lambda run: _event_file(run).write_bytes(b""), "empty"),
    "event file deleted": (lambda run: _event_file(run).unlink(), "no event file"),
    "result.json deleted": (lambda run: (run / "result.json").unlink(), "no result.json"),
}


def test_untouched_sweep_reads_in_full(sweep: Path) -> None:
    table, problems = load_runs(sweep, yaml.safe_load((sweep / "spec.yml").read_text()))
    assert sorted(table.groupby(["algo", "seed"]).size().index.tolist()) == [("olpomdp", s) for s in range(3)]
    assert problems == []


@pytest.mark.parametrize("kind", list(CORRUPTIONS))
def test_every_run_not_read_in_full_is_named_with_why(sweep: Path, kind: str) -> None:
    corrupt, word = CORRUPTIONS[kind]
    corrupt(sweep / "olpomdp" / "seed-0")
    table, problems = load_runs(sweep, yaml.safe_load((sweep / "spec.yml").read_text()))
    named = {(p.algo, p.seed): p.reason for p in problems}
    assert set(named) == {("olpomdp", 0)} and word in named[("olpomdp", 0)], named
    assert set(table["seed"]) == {1, 2}


def test_report_lists_counts_and_strict_refuses(sweep: Path) -> None:
    _cut_in_half(sweep / "olpomdp" / "seed-0")
    _fail(sweep / "olpomdp" / "seed-1")
    code, stdout, stderr = _main("report", str(sweep))
    assert code == 0, stderr
    assert "olpomdp/seed-0: event file" in stdout and "truncated" in stdout and "olpomdp/seed-1: failed" in stdout
    md = (sweep / "report" / "report.md").read_text()
    assert "olpomdp/seed-0: event file" in md and "olpomdp/seed-1: failed" in md
    assert "startup_seconds" in md
    conv = pd.read_csv(sweep / "report" / "convergence.csv").set_index("algo")
    assert conv.loc["olpomdp", "n_seeds"] == 3 and conv.loc["olpomdp", "n_unread"] == 2
    assert conv.loc["olpomdp", "fraction_converged"] == pytest.approx(conv.loc["olpomdp", "n_converged"] / 3)
    assert set(pd.read_csv(sweep / "report" / "eval.csv")["seed"]) == {2}

    code, _, stderr = _main("report", str(sweep), "--strict")
    assert code == 2
    assert len(stderr.strip().splitlines()) == 1 and "olpomdp/seed-0" in stderr and "2 run(s)" in stderr


# ----------------------------------------------------------------------------------------------- resume
def _resume(sweep: Path, spec: dict) -> subprocess.CompletedProcess:
    path = sweep.parent / "edited.yml"
    path.write_text(yaml.safe_dump(spec))
    cmd = [
        sys.executable,
        "-m",
        "sb3_olpomdp.cli",
        "compare",
        str(path),
        "--out",
        str(sweep),
        "--resume",
        "--jobs",
        "2",
        "--no-progress",
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(
    ("change", "keys"),
    [
        ({"n_timesteps": 1024}, ["n_timesteps.olpomdp"]),
        ({"eval": {"freq": 256, "n_episodes": 1}}, ["eval.freq"]),
        ({"algos": {"olpomdp": {"learning_rate": 1.0e-3}}}, ["algos.olpomdp.learning_rate"]),
        ({"algos": {"renamed": {"algo": "olpomdp", "learning_rate": 1.0e-2}}}, ["algos.olpomdp (dropped)"]),
        ({"seeds": [0, 1]}, ["seeds"]),
        ({"threshold": 40}, ["threshold"]),
    ],
)
def test_resume_refuses_another_experiment_naming_the_keys(sweep: Path, change: dict, keys: list[str]) -> None:
    stored = (sweep / "spec.yml").read_bytes()
    before = _snapshot(sweep)
    path = sweep.parent / "edited.yml"
    path.write_text(yaml.safe_dump({**REPORT_SPEC, **change}))
    code, _, stderr = _main("compare", str(path), "--out", str(sweep), "--resume", "--no-progress")
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1, stderr
    for key in keys:
        assert key in lines[0]
    assert (sweep / "spec.yml").read_bytes() == stored and _snapshot(sweep) == before


def test_resume_that_adds_seeds_keeps_every_finished_run(sweep: Path) -> None:
    results = {s: json.loads((sweep / "olpomdp" / f"seed-{s}" / "result.json").read_text()) for s in range(3)}
    tasks = {t.seed: t for t in make_tasks(parse_spec(REPORT_SPEC), sweep) if t.label == "olpomdp"}
    assert {s: r["settings_hash"] for s, r in results.items()} == {s: tasks[s].settings_hash() for s in range(3)}
    kept = {s: _snapshot(sweep / "olpomdp" / f"seed-{s}") for s in range(3)}
    proc = _resume(sweep, {**REPORT_SPEC, "seeds": 4})
    assert proc.returncode == 0, proc.stderr
    assert {s: _snapshot(sweep / "olpomdp" / f"seed-{s}") for s in range(3)} == kept
    assert _status(sweep / "olpomdp" / "seed-3") == "ok"
    assert yaml.safe_load((sweep / "spec.yml").read_text())["seeds"] == [0, 1, 2, 3]
