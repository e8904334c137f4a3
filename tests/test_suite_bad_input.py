"""Bad input to a suite through the real console entry: one line, exit 2, before any run starts (no --out folder
is made), for compare and compare --plan alike. (A --gym-packages module that does not import: test_gym_packages.)"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

GOOD = {
    "name": "bad",
    "algos": ["ppo", "dqn"],
    "seeds": 1,
    "eval": {"freq": 128, "n_episodes": 1},
    "tasks": {
        "cartpole": {"env": "CartPole-v1", "n_timesteps": 256, "threshold": 30, "reference": "reward_threshold"},
        "pendulum": {"env": "Pendulum-v1", "n_timesteps": 256, "threshold": -900, "reference": -150},
    },
}


def _with(change: dict) -> dict:
    spec = json.loads(json.dumps(GOOD))
    for path, value in change.items():
        *parents, key = path.split(".")
        node = spec
        for p in parents:
            node = node[p]
        if value is None:
            node.pop(key)
        else:
            node[key] = value
    return spec


CASES = {
    "env that does not exist": (
        {"tasks.pendulum.env": "Pendulum-v9"},
        ["unknown env", "Pendulum-v9", "tasks.pendulum.env", "Pendulum-v1"],
    ),
    "task without a threshold": ({"tasks.cartpole.threshold": None}, ["missing key", "tasks.cartpole.", "threshold"]),
    "task without a reference": (
        {"tasks.pendulum.reference": None},
        ["missing key", "tasks.pendulum.reference", "reward_threshold"],
    ),
    "algorithm unknown to rl-zoo3 and to us": ({"algos": ["ppo", "dqnn"]}, ["unknown algo", "dqnn", "qrdqn"]),
    "reference not on the allow-list": (
        {"tasks.pendulum.reference": {"controller": "os.system"}},
        ["tasks.pendulum.reference.controller", "os.system"],
    ),
    "task name that is a path": ({"tasks": {"../up": GOOD["tasks"]["cartpole"]}}, ["task name", "../up"]),
    "a task's algos not in the suite": ({"tasks.cartpole.algos": ["ppo", "sac"]}, ["tasks.cartpole.algos", "sac"]),
    "budget for an unknown algo": (
        {"tasks.cartpole.n_timesteps": {"ppo": 256, "dqn": 256, "a2c": 256}},
        ["tasks.cartpole.n_timesteps", "a2c"],
    ),
}


#: compare --plan validates through the same path: two cases suffice
PLAN_CASES = ("env that does not exist", "task without a reference")


@pytest.mark.parametrize(("case", "plan"), [(c, False) for c in CASES] + [(c, True) for c in PLAN_CASES])
def test_bad_suite_is_one_line_before_anything_runs(case: str, plan: bool, tmp_path: Path) -> None:
    change, words = CASES[case]
    spec = tmp_path / "bad.yml"
    spec.write_text(yaml.safe_dump(_with(change), sort_keys=False))
    out = tmp_path / "out"
    argv = ["compare", str(spec), "--out", str(out), *(["--plan"] if plan else [])]
    proc = subprocess.run([sys.executable, "-m", "sb3_olpomdp.cli", *argv], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert all(w in lines[0] for w in words), lines[0]
    assert not out.exists()
