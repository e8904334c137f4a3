"""Multi-run cells run by compare's runner: the same numbers as the engine driven directly and as ``reproduce``,
with ``--jobs 2`` as with ``--jobs 1``, and after a kill as without one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from tbparse import SummaryReader

from sb3_olpomdp.cli import main
from sb3_olpomdp.fused import FusedOLPOMDP
from sb3_olpomdp.harness.run.compare import make_tasks
from sb3_olpomdp.harness.run.interrupts import SweepInterrupted, stop_on_signals
from sb3_olpomdp.harness.run.multirun import CELL_FILE, PARTIAL_FILE, load_cell, run_cell
from sb3_olpomdp.harness.run.runner import read_result, write_json_atomic
from sb3_olpomdp.harness.spec.comparison import parse_spec

RUNS, EPISODES, BIN, SEED = 3, 200, 50, 2
SPEC = {
    "name": "tiny",
    "env": "URIS/TargetFollowingFixed-v0",
    "algos": {"olpomdp": {"policy_kwargs": {"net_arch": [3]}}},
    "seeds": [SEED],
    "multirun": {"runs": RUNS, "episodes": EPISODES, "bin": BIN, "chunk": 50},
    "grid": {"learning_rate": [1.0e-3, 1.0e-4], "beta": [0.9]},
}
CELLS = {"a0.001_b0.9": 1e-3, "a0.0001_b0.9": 1e-4}


def direct(alpha: float, beta: float = 0.9) -> tuple[np.ndarray, np.ndarray]:
    """The engine driven directly: R runs seeded by SeedSequence(SEED).spawn(R), returns binned as reproduce bins."""
    engine = FusedOLPOMDP(n_runs=RUNS, learning_rate=alpha, beta=beta, net_arch=[3], protocol="fixed", seed=SEED)
    returns = engine.learn_episodes(EPISODES)
    return returns.reshape(RUNS, -1, BIN).mean(axis=2).astype(np.float32), engine.theta


@pytest.fixture(scope="module")
def expected() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return {label: direct(alpha) for label, alpha in CELLS.items()}


def _spec_file(tmp_path: Path, raw: dict = SPEC) -> Path:
    path = tmp_path / "spec.yml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def _reproduce_argv(alphas: list[str], out, *extra: str) -> list[str]:
    """``reproduce`` of the test's setting (beta 0.9, RUNS runs of EPISODES episodes, SEED) for ``alphas``."""
    setting = ["--beta", "0.9", "--runs", str(RUNS), "--episodes", str(EPISODES), "--seed", str(SEED)]
    return ["reproduce", "--alpha", *alphas, *setting, "--out", str(out), *extra, "--no-progress", "--no-figures"]


def test_compare_cells_are_the_engine_driven_directly_with_any_jobs(tmp_path, expected):
    path = _spec_file(tmp_path)
    cells = {}
    for jobs in ("1", "2"):
        out = tmp_path / f"jobs{jobs}"
        assert main(["compare", str(path), "--out", str(out), "--jobs", jobs, "--no-progress"]) == 0
        for label in CELLS:
            run_dir = out / label / f"seed-{SEED}"
            assert read_result(run_dir)["status"] == "ok"
            meta, binned, theta = load_cell(run_dir / CELL_FILE)
            assert meta["alpha"] == CELLS[label] and meta["runs"] == RUNS and meta["seed"] == SEED
            cells[jobs, label] = binned, theta
    for label, (binned, theta) in expected.items():
        for jobs in ("1", "2"):
            np.testing.assert_array_equal(cells[jobs, label][0], binned)
            np.testing.assert_array_equal(cells[jobs, label][1], theta)
    tb = SummaryReader(str(tmp_path / "jobs2" / "a0.001_b0.9" / f"seed-{SEED}")).scalars
    assert set(tb["tag"]) == {"reproduce/mean_return", "reproduce/std_return"}
    assert sorted(tb["step"].unique()) == [50, 100, 150, 200]
    # report of a multirun sweep: reproduce's tables and curves of its cells
    assert main(["report", str(tmp_path / "jobs2")]) == 0
    report = tmp_path / "jobs2" / "report"
    assert "| 0.001 | 0.9 | 3 |" in (report / "summary.md").read_text()
    assert (report / "tb" / "a0.0001_b0.9").is_dir() and (report / "fig_alpha_0.001.png").stat().st_size > 0


def test_reproduce_gives_the_cells_of_the_spec(tmp_path, expected):
    out = tmp_path / "r"
    assert main(_reproduce_argv(["1e-3"], out, "--chunk", "100")) == 0
    meta, binned, theta = load_cell(out / "settings" / "a0.001_b0.9.npz")
    np.testing.assert_array_equal(binned, expected["a0.001_b0.9"][0])
    np.testing.assert_array_equal(theta, expected["a0.001_b0.9"][1])
    assert meta["command"].startswith("sb3-olpomdp reproduce --alpha 1e-3")
    assert read_result(out / "runs" / "a0.001_b0.9" / f"seed-{SEED}")["status"] == "ok"
    # the same cells from a spec file: reproduce --spec finds the first done and trains the other
    spec = _spec_file(tmp_path)
    assert main(["reproduce", "--spec", str(spec), "--out", str(out), "--no-progress", "--no-figures"]) == 0
    _, binned_b, _ = load_cell(out / "settings" / "a0.0001_b0.9.npz")
    np.testing.assert_array_equal(binned_b, expected["a0.0001_b0.9"][0])
    assert "| 0.0001 | 0.9 | 3 |" in (out / "summary.md").read_text()


def _task(tmp_path: Path, out: Path):
    (task,) = [t for t in make_tasks(parse_spec(SPEC), out) if t.label == "a0.001_b0.9"]
    return task


def test_a_cell_stopped_by_sigterm_is_checkpointed_and_resumed_with_the_same_numbers(tmp_path, expected, capsys):
    """SIGTERM during a cell (in a run process, between two engine calls): the cell is checkpointed and the
    runner records it interrupted; ``compare --resume`` continues from the checkpoint to the same numbers."""
    out = tmp_path / "out"
    path = _spec_file(tmp_path)
    task = _task(tmp_path, out)
    run_dir = Path(task.run_dir)
    calls = []

    def progress(n: int) -> None:
        calls.append(n)
        if len(calls) == 2:  # after the 2nd engine call (100 episodes)
            os.kill(os.getpid(), signal.SIGTERM)

    with pytest.raises(SweepInterrupted), stop_on_signals():
        run_cell(task, checkpoint=run_dir / PARTIAL_FILE, progress=progress)
    write_json_atomic(run_dir / "result.json", {"label": task.label, "seed": SEED, "status": "interrupted"})
    with np.load(run_dir / PARTIAL_FILE) as data:
        assert int(data["done"]) == 100 and not data["binned"][:, 2:].any()
    assert main(["compare", str(path), "--out", str(out), "--resume", "--no-progress"]) == 0
    assert "resumed at episode 100" in (run_dir / "run.log").read_text()
    assert not (run_dir / PARTIAL_FILE).exists()
    for label, (binned, theta) in expected.items():
        meta, got, got_theta = load_cell(out / label / f"seed-{SEED}" / CELL_FILE)
        np.testing.assert_array_equal(got, binned)
        np.testing.assert_array_equal(got_theta, theta)
    # a finished sweep resumes to nothing; a changed cell is refused (it would mix two experiments)
    capsys.readouterr()
    assert main(["compare", str(path), "--out", str(out), "--resume", "--no-progress"]) == 0
    changed = json.loads(json.dumps(SPEC))
    changed["multirun"]["runs"] = 4
    assert main(["compare", str(_spec_file(tmp_path, changed)), "--out", str(out), "--resume", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "multirun (cell a0.001_b0.9).runs" in err[0]


def test_a_checkpoint_of_other_settings_is_not_resumed(tmp_path, expected):
    task = _task(tmp_path, tmp_path / "out")
    checkpoint = Path(task.run_dir) / PARTIAL_FILE
    assert run_cell(task, checkpoint=checkpoint, checkpoint_seconds=1e9, max_chunks=2) is None
    other = replace(task, seed=SEED + 1)
    binned, _, _ = run_cell(other, checkpoint=checkpoint)
    assert not np.array_equal(binned, expected["a0.001_b0.9"][0])
    binned, _, _ = run_cell(task, checkpoint=checkpoint)
    np.testing.assert_array_equal(binned, expected["a0.001_b0.9"][0])


def test_reproduce_spec_takes_no_experiment_flags(tmp_path, capsys):
    argv = ["reproduce", "--spec", str(_spec_file(tmp_path)), "--runs", "5", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "drop --runs" in err[0]
    assert main(["reproduce", "--spec", str(tmp_path / "missing.yml"), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_sigterm_to_compare_checkpoints_the_running_cell_and_resume_ends_with_the_same_numbers(tmp_path):
    """A real ``compare`` process running a multi-run cell gets SIGTERM once the cell has a checkpoint: it exits
    143, the cell says interrupted and keeps its checkpoint, and ``--resume`` continues it to the numbers of the
    engine driven directly."""
    episodes = 8000
    raw = json.loads(json.dumps(SPEC))
    raw["multirun"] = {"runs": 1, "episodes": episodes, "bin": BIN, "chunk": 50, "checkpoint_seconds": 0}
    raw["grid"] = {"learning_rate": [1.0e-3], "beta": [0.9]}
    path, out = _spec_file(tmp_path, raw), tmp_path / "out"
    run_dir = out / "a0.001_b0.9" / f"seed-{SEED}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "sb3_olpomdp.cli", "compare", str(path), "--out", str(out), "--no-progress"],
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 240  # a safety net, not a measurement
        while not (run_dir / PARTIAL_FILE).exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGTERM)
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 143, stderr
    assert read_result(run_dir)["status"] == "interrupted"
    with np.load(run_dir / PARTIAL_FILE) as data:
        done = int(data["done"])
    assert 0 < done < episodes
    assert main(["compare", str(path), "--out", str(out), "--resume", "--no-progress"]) == 0
    assert f"resumed at episode {done:,}" in (run_dir / "run.log").read_text()
    engine = FusedOLPOMDP(n_runs=1, learning_rate=1e-3, beta=0.9, net_arch=[3], protocol="fixed", seed=SEED)
    returns = engine.learn_episodes(episodes)
    _, binned, theta = load_cell(run_dir / CELL_FILE)
    np.testing.assert_array_equal(binned, returns.reshape(1, -1, BIN).mean(axis=2).astype(np.float32))
    np.testing.assert_array_equal(theta, engine.theta)


def test_reproduce_on_a_local_ray_gives_the_same_cells(tmp_path, expected):
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    assert main(_reproduce_argv(["1e-3", "1e-4"], out, "--backend", "ray", "--jobs", "2")) == 0
    pids = set()
    for label, (binned, theta) in expected.items():
        _, got, got_theta = load_cell(out / "settings" / f"{label}.npz")
        np.testing.assert_array_equal(got, binned)
        np.testing.assert_array_equal(got_theta, theta)
        pids.add(read_result(out / "runs" / label / f"seed-{SEED}")["pid"])
    assert len(pids) == 2  # every cell in its own process


def test_a_grid_over_an_env_kwarg_names_its_cells_in_the_report(tmp_path):
    """Cells that share alpha and beta (a grid over the action set) are told apart by name in curves.csv,
    summary.csv/.md and the figure's legend, not merged into one (alpha, beta) row."""
    raw = dict(
        SPEC,
        grid={"env_kwargs.actions": ["single", "combined"]},
        multirun={"runs": 2, "episodes": 100, "bin": 50, "chunk": 50},
    )
    raw["algos"] = {"olpomdp": {"learning_rate": 1e-3, "beta": 0.9, "policy_kwargs": {"net_arch": [3]}}}
    sweep = tmp_path / "sweep"
    assert main(["compare", str(_spec_file(tmp_path, raw)), "--out", str(sweep), "--jobs", "2", "--no-progress"]) == 0
    assert main(["report", str(sweep)]) == 0
    out = sweep / "report"
    summary = pd.read_csv(out / "summary.csv")
    assert sorted(summary["cell"]) == sorted(p.parent.parent.name for p in sweep.glob(f"*/seed-*/{CELL_FILE}"))
    assert len(summary) == 2 and summary["alpha"].nunique() == 1 and summary["beta"].nunique() == 1
    curves = pd.read_csv(out / "curves.csv")
    assert curves.groupby("cell").size().tolist() == [2, 2]  # 100 episodes in bins of 50, per cell
    table = (out / "summary.md").read_text()
    assert all(f"| {name} |" in table for name in summary["cell"])
    assert (out / "fig_alpha_0.001.png").stat().st_size > 0


def test_report_compare_puts_the_cells_of_two_multirun_sweeps_in_one_report(tmp_path):
    raw = dict(SPEC, multirun={"runs": 2, "episodes": 100, "bin": 50, "chunk": 50})
    for name, seed in (("first", 0), ("second", 1)):
        spec = _spec_file(tmp_path, dict(raw, seeds=[seed]))
        assert main(["compare", str(spec), "--out", str(tmp_path / name), "--no-progress"]) == 0
    out = tmp_path / "both"
    assert main(["report", "--compare", str(tmp_path / "first"), str(tmp_path / "second"), "--out", str(out)]) == 0
    summary = pd.read_csv(out / "report" / "summary.csv")
    assert sorted(summary["cell"]) == sorted(f"{d}/{c}" for d in ("first", "second") for c in CELLS)
    for d, seed in (("first", 0), ("second", 1)):  # each row is its folder's cell
        _, binned, _ = load_cell(tmp_path / d / "a0.001_b0.9" / f"seed-{seed}" / CELL_FILE)
        row = summary[summary["cell"] == f"{d}/a0.001_b0.9"].iloc[0]
        assert row["converged_mean"] == pytest.approx(float(binned[:, -20:].mean(axis=1).mean()))
    assert (out / "report" / "tb" / "second" / "a0.0001_b0.9").is_dir()
