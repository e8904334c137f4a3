"""What the CLI tests share: the smallest comparison spec, and the real console entry run in a real process."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

#: the smallest comparison: one olpomdp run of 200 steps on CartPole
TINY = {
    "name": "t",
    "env": "CartPole-v1",
    "algos": {"olpomdp": {}},
    "seeds": 1,
    "n_timesteps": 200,
    "eval": {"freq": 100, "n_episodes": 1},
    "threshold": 0,
}


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 180) -> subprocess.CompletedProcess:
    """``python -m sb3_olpomdp.cli ARGS`` in ``cwd``, which is also on the process's import path (so that a module
    planted there could be imported, if anything tried)."""
    env = os.environ | {"PYTHONPATH": os.pathsep.join(p for p in (str(cwd or ""), os.environ.get("PYTHONPATH")) if p)}
    return subprocess.run(
        [sys.executable, "-m", "sb3_olpomdp.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=env,
    )
