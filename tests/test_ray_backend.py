"""The tiny sweep on the Ray backend, on a local Ray that ``compare`` starts (and stops) itself."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml

pytest.importorskip("ray")

from sb3_olpomdp.harness.report.sweep import write_report  # noqa: E402
from sb3_olpomdp.harness.run.compare import compare_main  # noqa: E402


def test_tiny_compare_on_local_ray(tmp_path: Path) -> None:
    import ray

    spec = {
        "name": "tiny-ray",
        "env": "CartPole-v1",
        "algos": {
            "olpomdp": {"learning_rate": 1.0e-2},
            "ppo": {"n_envs": 1, "n_steps": 256, "batch_size": 64, "n_epochs": 2},
        },
        "seeds": [0, 1],
        "n_timesteps": 1024,
        "eval": {"freq": 512, "n_episodes": 2, "deterministic": False},
        "threshold": 20,
    }
    path = tmp_path / "spec.yml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    assert compare_main([str(path), "--out", str(out), "--backend", "ray", "--jobs", "2", "--no-progress"]) == 0
    assert not ray.is_initialized()  # the local Ray it started is shut down again
    pids = set()
    for algo in ("olpomdp", "ppo"):
        for seed in (0, 1):
            run = out / algo / f"seed-{seed}"
            result = json.loads((run / "result.json").read_text())
            assert result["status"] == "ok"
            pids.add(result["pid"])
            assert list(run.rglob("events.out.tfevents.*"))
    assert len(pids) == 4  # every run in its own process
    report = write_report(out)
    tidy = pd.read_csv(report / "eval.csv")
    assert sorted(tidy.groupby(["algo", "seed"]).size().index.tolist()) == [
        ("olpomdp", 0),
        ("olpomdp", 1),
        ("ppo", 0),
        ("ppo", 1),
    ]
    assert set(tidy["step"]) == {0, 512, 1024}


def test_a_suite_on_local_ray(tmp_path: Path) -> None:
    """A suite's runs of every task share one Ray session; the layout and the reports are the local backend's."""
    spec = {
        "name": "suite-ray",
        "algos": {"ppo": {"n_envs": 1, "n_steps": 128, "batch_size": 64, "n_epochs": 1}},
        "seeds": 1,
        "eval": {"freq": 128, "n_episodes": 1, "deterministic": False},
        "tasks": {
            name: {"env": env, "n_timesteps": 256, "threshold": 0, "reference": ref, "random": {"episodes": 2}}
            for name, env, ref in (("cartpole", "CartPole-v1", "reward_threshold"), ("pendulum", "Pendulum-v1", -150))
        },
    }
    path = tmp_path / "suite.yml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    out = tmp_path / "out"
    assert compare_main([str(path), "--out", str(out), "--backend", "ray", "--jobs", "2", "--no-progress"]) == 0
    for task in ("cartpole", "pendulum"):
        assert json.loads((out / task / "ppo" / "seed-0" / "result.json").read_text())["status"] == "ok"
    report = write_report(out)
    assert set(pd.read_csv(report / "scores.csv")["task"]) == {"cartpole", "pendulum"}
