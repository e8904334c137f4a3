"""Every ```python and ```bash example of README.md runs, as written except for its budgets.

Each block runs in a fresh folder (Python blocks with ``python``, shell blocks with ``bash -e``), after these
changes and no others:

* budgets shrink by :data:`SHRINK` (``learn(1_000_000)`` -> ``learn(2_000)``, ``reproduce --runs 100 --episodes
  100000`` -> ``--runs 2 --episodes 50``, ``-n`` for rl-zoo3's ``train`` and ``enjoy``, ...); every rule must
  still match the README, so a changed example cannot silently run at full size;
* a comparison spec a command names (``comparisons/X.yml``) is the repository's spec shrunk to one seed,
  2,048 env steps per algo and an evaluation every 1,024 steps, written at the same relative path in that
  folder, so ``compare`` and ``report`` run as written;
* commands in :data:`SKIP` are left out, each for the reason given there.

The harness block took 89-141 s on our 2 shared cores, and 570 s at a load average of about 10: hence a
20-minute timeout per block.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BLOCK = re.compile(r"^```(python|bash)\n(.*?)^```", re.S | re.M)

#: (pattern, replacement): the budget of an example -> a small one
SHRINK: list[tuple[str, str]] = [
    (r"\.learn\(\s*[\d_]+", ".learn(2_000"),
    (r"(--n-trials) \d+", r"\1 2 -n 1000 --n-evaluations 1 --eval-episodes 2"),
    (r"^(sb3-olpomdp train (?!.*-optimize).*)$", r"\1 -n 2000"),
    (r"^(sb3-olpomdp enjoy .*)$", r"\1 -n 50"),
    (r"(--runs) \d+", r"\1 2"),
    (r"(--episodes) \d+", r"\1 50"),
    (r"(--eval-every) \d+", r"\1 50"),
]
#: command prefix -> why it is left out
SKIP = {
    "python -m pip install": "installing is CI's own first step; the test runs in that installed checkout",
    "python -m pytest": "the test suite itself",
}
SPEC_BUDGET = {"seeds": 1, "n_timesteps": 2048, "eval": {"freq": 1024, "n_episodes": 1, "deterministic": False}}


def examples() -> list[tuple[str, str, int]]:
    """(language, code, line number) of every ```python / ```bash block of the README."""
    text = README.read_text()
    return [(m.group(1), m.group(2), text.count("\n", 0, m.start()) + 1) for m in BLOCK.finditer(text)]


def _strip_comment(line: str) -> str:
    return re.sub(r"\s+#.*$", "", line) if not line.lstrip().startswith("#") else ""


def shell_commands(code: str) -> list[str]:
    """The commands of a shell block (``&&`` chains split), comments dropped and :data:`SKIP` left out."""
    commands = []
    for line in code.splitlines():
        for cmd in _strip_comment(line).split("&&"):
            cmd = cmd.strip()
            if cmd and not any(cmd.startswith(prefix) for prefix in SKIP):
                commands.append(cmd)
    return commands


def shrink(code: str, used: set[int] | None = None) -> str:
    """``code`` with :data:`SHRINK` applied (line by line); the indices of the rules that matched go in ``used``."""
    lines = []
    for line in code.splitlines():
        for i, (pattern, repl) in enumerate(SHRINK):
            line, n = re.subn(pattern, repl, line)
            if n and used is not None:
                used.add(i)
        lines.append(line)
    return "\n".join(lines) + "\n"


def write_small_specs(script: str, cwd: Path) -> None:
    """The repository's comparison specs that ``script`` names, shrunk to :data:`SPEC_BUDGET`, under ``cwd``."""
    for rel in sorted(set(re.findall(r"comparisons/[\w.-]+\.yml", script))):
        spec = yaml.safe_load((ROOT / rel).read_text())
        spec.update({k: v for k, v in SPEC_BUDGET.items()})
        (cwd / rel).parent.mkdir(parents=True, exist_ok=True)
        (cwd / rel).write_text(yaml.safe_dump(spec))


def test_readme_has_python_and_shell_examples_and_every_shrink_rule_matches() -> None:
    blocks = examples()
    assert {lang for lang, _, _ in blocks} == {"python", "bash"}
    used: set[int] = set()
    for lang, code, _ in blocks:
        shrink("\n".join(shell_commands(code)) if lang == "bash" else code, used)
    assert used == set(range(len(SHRINK))), [SHRINK[i] for i in set(range(len(SHRINK))) - used]


@pytest.mark.parametrize("lang, code, line", examples(), ids=[f"README.md:{line}" for _, _, line in examples()])
def test_readme_example_runs(lang: str, code: str, line: int, tmp_path: Path) -> None:
    path = os.pathsep.join([str(ROOT), str(ROOT / "envs"), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path, "MPLBACKEND": "Agg"}
    if lang == "python":
        script = tmp_path / "example.py"
        script.write_text(shrink(code))
        cmd = [sys.executable, str(script)]
    else:
        commands = shell_commands(code)
        if not commands:
            pytest.skip(f"every command of the block at README.md:{line} is in SKIP")
        text = shrink("\n".join(commands))
        write_small_specs(text, tmp_path)
        cmd = ["bash", "-e", "-o", "pipefail", "-c", text]
    proc = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, f"README.md:{line} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
