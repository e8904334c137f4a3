"""Every ```python and ```bash example of README.md and of the docs (``docs/**/*.md``) runs, as written except for
its budgets.

Each block runs in a fresh folder (Python blocks with ``python``, shell blocks with ``bash -e``), after these
changes and no others:

* budgets shrink by :data:`SHRINK` (``learn(1_000_000)`` -> ``learn(2_000)``, ``reproduce --runs 100 --episodes
  100000`` -> ``--runs 2 --episodes 50``, ``-n`` for rl-zoo3's ``train`` and ``enjoy``, ...); every rule must
  still match the README, so a changed example cannot silently run at full size;
* a comparison spec a command names (``comparisons/X.yml``) is the repository's spec shrunk to one seed,
  2,048 env steps per algo and an evaluation every 1,024 steps, written at the same relative path in that
  folder, so ``compare`` and ``report`` run as written;
* commands in :data:`SKIP` are left out, each for the reason given there;
* in the docs, a block right after ``<!-- docs-test: skip REASON -->`` is left out for that reason (a benchmark,
  a full-size experiment), and one after ``<!-- docs-test: same-as-readme -->`` runs as the README's block it
  must equal (checked here), not twice.

The harness block took 89-141 s on our 2 shared cores, and 570 s at a load average of about 10: hence a
20-minute timeout per block.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: the pages whose examples run: the README, then every page of the docs
PAGES = [README, *sorted((ROOT / "docs").rglob("*.md"))]
BLOCK = re.compile(r"^```(python|bash)\n(.*?)^```", re.S | re.M)
#: ``<!-- docs-test: skip REASON -->`` or ``<!-- docs-test: same-as-readme -->`` on the line before a block
MARKER = re.compile(r"<!--\s*docs-test:\s*(skip|same-as-readme)\s*(.*?)\s*-->\s*$")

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
    "tensorboard --logdir": "a server that runs until stopped; tests/test_report_comparison.py reads the report's "
    "TensorBoard data through a real TensorBoard server",
}
SPEC_BUDGET = {"seeds": 1, "n_timesteps": 2048, "eval": {"freq": 1024, "n_episodes": 1, "deterministic": False}}


class Example(NamedTuple):
    """A ```python or ```bash block of a page, and the marker on the line before it (if any)."""

    lang: str
    code: str
    page: Path
    line: int
    marker: str = ""
    reason: str = ""

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT).as_posix()}:{self.line}"


def examples(page: Path = README) -> list[Example]:
    """Every ```python / ```bash block of ``page``, with its ``docs-test`` marker."""
    text = page.read_text()
    found = []
    for m in BLOCK.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        mark = MARKER.search(before)
        marker, reason = (mark.group(1), mark.group(2)) if mark else ("", "")
        found.append(Example(m.group(1), m.group(2), page, line, marker, reason))
    return found


def all_examples() -> list[Example]:
    return [example for page in PAGES for example in examples(page)]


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
        folder = spec.get("hyperparams")  # a hyperparameter folder beside the spec comes along, as in the checkout
        if folder and (ROOT / rel).parent.joinpath(folder).is_dir():
            shutil.copytree((ROOT / rel).parent / folder, (cwd / rel).parent / folder, dirs_exist_ok=True)


def test_readme_has_python_and_shell_examples_and_every_shrink_rule_matches() -> None:
    assert {example.lang for example in examples(README)} == {"python", "bash"}
    used: set[int] = set()
    for example in all_examples():
        if example.marker:
            continue
        shrink("\n".join(shell_commands(example.code)) if example.lang == "bash" else example.code, used)
    assert used == set(range(len(SHRINK))), [SHRINK[i] for i in set(range(len(SHRINK))) - used]


def test_docs_markers_are_known_and_skips_say_why() -> None:
    readme_blocks = {example.code for example in examples(README)}
    for page in PAGES[1:]:
        text = page.read_text()
        for line in text.splitlines():
            if line.lstrip().startswith("<!--") and "docs-test" in line:
                assert MARKER.search(line), f"{page}: unknown docs-test marker {line!r}"
        for example in examples(page):
            if example.marker == "skip":
                assert example.reason, f"{example.where}: a skipped block must say why"
            if example.marker == "same-as-readme":
                assert example.code in readme_blocks, f"{example.where} is marked same-as-readme; no README block is it"


@pytest.mark.parametrize("example", all_examples(), ids=[example.where for example in all_examples()])
def test_example_runs(example: Example, tmp_path: Path) -> None:
    if example.marker == "skip":
        pytest.skip(f"{example.where}: {example.reason}")
    if example.marker == "same-as-readme":
        pytest.skip(f"{example.where} is a block of the README, which runs it")
    path = os.pathsep.join([str(ROOT), str(ROOT / "envs"), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path, "MPLBACKEND": "Agg"}
    if example.lang == "python":
        script = tmp_path / "example.py"
        script.write_text(shrink(example.code))
        cmd = [sys.executable, str(script)]
    else:
        commands = shell_commands(example.code)
        if not commands:
            pytest.skip(f"every command of the block at {example.where} is in SKIP")
        text = shrink("\n".join(commands))
        write_small_specs(text, tmp_path)
        cmd = ["bash", "-e", "-o", "pipefail", "-c", text]
    proc = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, f"{example.where} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
