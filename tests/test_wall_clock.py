"""Seconds to threshold do not depend on imports or numba's cache: each run's clock starts when learning
starts, and the start-up (imports, env and model construction, compilation) is recorded apart."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sb3_olpomdp.harness.run.backends import run_in_subprocess
from sb3_olpomdp.harness.run.runner import RunTask


def _scalars(run_dir: Path, tag: str) -> dict[int, float]:
    out = {}
    for d in {p.parent for p in run_dir.rglob("events.out.tfevents.*")}:
        acc = EventAccumulator(str(d))
        acc.Reload()
        if tag in acc.Tags()["scalars"]:
            out.update({e.step: e.value for e in acc.Scalars(tag)})
    return out


def _task(tmp_path: Path, engine: str, env: str) -> dict:
    task = RunTask(
        label="olpomdp",
        algo="olpomdp",
        seed=0,
        env=env,
        env_kwargs={},
        hyperparams={"policy_kwargs": "dict(net_arch=[3])", "learning_rate": 1e-3, "n_envs": 1},
        n_timesteps=2000,
        eval_freq=1000,
        n_eval_episodes=1,
        deterministic=False,
        run_dir=str(tmp_path / "run"),
        engine=engine,
    )
    from dataclasses import asdict

    return asdict(task)


def test_sb3_clock_starts_when_learning_starts(tmp_path: Path) -> None:
    """In a fresh run process torch/SB3 are imported and the model is built before learning: none of it is in
    ``eval/elapsed_seconds``, whose value at step 0 is the first evaluation's time alone."""
    result = run_in_subprocess(_task(tmp_path, "sb3", "CartPole-v1"))
    assert result["status"] == "ok", result.get("error")
    elapsed = _scalars(tmp_path / "run", "eval/elapsed_seconds")
    evaluating = _scalars(tmp_path / "run", "eval/eval_seconds")
    assert elapsed[0] - evaluating[0] < 0.05
    assert result["startup_seconds"] > 0.2  # the imports were there, outside the clock
    assert result["wall_seconds"] >= elapsed[2000]


def test_sb3_clock_excludes_the_kernels_compilation(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With an empty numba cache OLPOMDP's kernels (sb3_olpomdp.kernels) are compiled in ``learn`` before the
    callbacks' ``on_training_start``, which starts the clock: 1000 steps of learning and two evaluations take a
    small part of it, the compilation (seconds) counts as start-up."""
    pytest.importorskip("numba")
    monkeypatch.setitem(os.environ, "NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))  # the run process's cache
    result = run_in_subprocess(_task(tmp_path, "sb3", "CartPole-v1"))
    assert result["status"] == "ok", result.get("error")
    assert list((tmp_path / "numba-cache").rglob("kernels*.nbi"))  # it did compile, into the empty cache
    elapsed = _scalars(tmp_path / "run", "eval/elapsed_seconds")
    assert elapsed[1000] < 0.25 * result["startup_seconds"]


def test_fused_clock_excludes_compilation(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """With an empty numba cache the kernels are compiled (seconds) before the clock starts: 1000 steps of
    learning and an evaluation take milliseconds of it, the compilation counts as start-up."""
    from sb3_olpomdp.harness.spec.comparison import fused_available

    if not fused_available():
        pytest.skip("no fused engine in this checkout")
    monkeypatch.setitem(os.environ, "NUMBA_CACHE_DIR", str(tmp_path / "numba-cache"))  # the run process's cache
    result = run_in_subprocess(_task(tmp_path, "fused", "URIS/TargetFollowing-v0"))
    assert result["status"] == "ok", result.get("error")
    assert list((tmp_path / "numba-cache").rglob("*.nbi"))  # it did compile, into the empty cache
    elapsed = _scalars(tmp_path / "run", "eval/elapsed_seconds")
    assert sorted(elapsed) == [1000, 2000]
    assert elapsed[1000] < 0.25 * result["startup_seconds"]
    assert json.loads((tmp_path / "run" / "result.json").read_text())["startup_seconds"] == result["startup_seconds"]
