"""Third-party env packages as in rl-zoo3: ``--gym-packages MODULE ...`` on compare, report and train, Gymnasium's
``module:EnvId`` form, and a spec that names a module the command line did not (never imported). A real module
on PYTHONPATH registers a real env id, as a package like MiniGrid does."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.envs import check_env_id

MODULE = """
import gymnasium as gym

gym.register("Toy/ShortPole-v0", entry_point="gymnasium.envs.classic_control.cartpole:CartPoleEnv",
             max_episode_steps=50)
"""
PPO = {"n_steps": 64, "n_envs": 1, "batch_size": 32, "n_epochs": 1}


@pytest.fixture(scope="module")
def package(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("pkgs")
    (root / "toy_gym_pkg.py").write_text(MODULE)
    return root


def _cli(package: Path, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(package), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", *args], capture_output=True, text=True, timeout=300, env=env, cwd=cwd
    )


def _one_line(proc: subprocess.CompletedProcess, *words: str) -> None:
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert all(w in lines[0] for w in words), lines[0]


def _suite(env_ids: list[str]) -> dict:
    tasks = {
        f"t{i}": {"env": e, "n_timesteps": 128, "threshold": 20, "reference": 50, "random": {"episodes": 2}}
        for i, e in enumerate(env_ids)
    }
    return {"name": "toy", "algos": {"ppo": PPO}, "seeds": 1, "eval": {"freq": 64, "n_episodes": 1}, "tasks": tasks}


def test_compare_refuses_a_package_id_without_the_flag(package: Path, tmp_path: Path) -> None:
    spec = tmp_path / "s.yml"
    spec.write_text(yaml.safe_dump(_suite(["Toy/ShortPole-v0"])))
    _one_line(_cli(package, "compare", str(spec), "--out", str(tmp_path / "o")), "Toy/ShortPole-v0", "--gym-packages")
    spec.write_text(yaml.safe_dump(_suite(["toy_gym_pkg:Toy/ShortPole-v0"])))
    _one_line(
        _cli(package, "compare", str(spec), "--out", str(tmp_path / "o")), "toy_gym_pkg", "--gym-packages toy_gym_pkg"
    )
    assert not (tmp_path / "o").exists()


def test_compare_and_report_with_the_flag_run_both_forms(package: Path, tmp_path: Path) -> None:
    spec = tmp_path / "s.yml"
    spec.write_text(yaml.safe_dump(_suite(["Toy/ShortPole-v0", "toy_gym_pkg:Toy/ShortPole-v0"])))
    out = tmp_path / "o"
    proc = _cli(package, "compare", str(spec), "--out", str(out), "--gym-packages", "toy_gym_pkg", "--no-progress")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for task in ("t0", "t1"):
        run = out / task / "ppo" / "seed-0"
        assert json.loads((run / "result.json").read_text())["status"] == "ok"
        assert json.loads((run / "task.json").read_text())["runtime"]["gym_packages"] == ["toy_gym_pkg"]
    random = json.loads((out / "t0" / "random_score.json").read_text())
    assert max(random["returns"]) <= 50  # the package's env: a 50-step limit
    proc = _cli(package, "report", str(out / "t0"), "--gym-packages", "toy_gym_pkg")
    assert proc.returncode == 0, proc.stderr


def test_train_with_the_flag_and_with_the_module_form(package: Path, tmp_path: Path) -> None:
    common = ["-n", "64", "--hyperparams", "n_steps:64", "n_envs:1", "--log-folder", str(tmp_path / "logs")]
    flag = ["--gym-packages", "toy_gym_pkg"]
    proc = _cli(package, "train", "--algo", "ppo", "--env", "Toy/ShortPole-v0", *flag, *common)
    assert proc.returncode == 0, proc.stderr[-2000:]
    proc = _cli(package, "train", "--algo", "ppo", "--env", "toy_gym_pkg:Toy/ShortPole-v0", *common)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert len(list((tmp_path / "logs" / "ppo").glob("Toy-ShortPole-v0_*"))) == 2


@pytest.mark.parametrize("command", ["compare", "report", "train"])
def test_a_module_that_does_not_import_is_one_line(package: Path, tmp_path: Path, command: str) -> None:
    (package / "broken_gym_pkg.py").write_text("raise RuntimeError('this package is broken')\n")
    target = {"compare": ["quick"], "report": [str(tmp_path)], "train": ["--algo", "ppo", "--env", "CartPole-v1"]}
    for name, words in (("no_such_gym_pkg", ["ModuleNotFoundError"]), ("broken_gym_pkg", ["this package is broken"])):
        proc = _cli(package, command, *target[command], "--gym-packages", name, cwd=tmp_path)
        _one_line(proc, "--gym-packages", name, *words)
    assert not (tmp_path / "runs").exists() and not (tmp_path / "logs").exists()


def test_a_spec_never_imports_a_module_the_command_line_did_not_name(package: Path, monkeypatch) -> None:
    (package / "unnamed_gym_pkg.py").write_text("raise SystemExit('imported!')\n")
    monkeypatch.syspath_prepend(str(package))
    with pytest.raises(UsageError, match="--gym-packages unnamed_gym_pkg"):
        check_env_id("unnamed_gym_pkg:Toy/ShortPole-v0")
    assert "unnamed_gym_pkg" not in sys.modules
