"""The spec ``compare`` stored as ``OUT/spec.yml``, read back by ``report`` as data: bounded YAML
(:mod:`~sb3_olpomdp.harness.spec.yaml_limits`), the keys the report reads present and of their types, and every
label a name (:mod:`~sb3_olpomdp.harness.spec.names`: the report files curves under ``report/tb/mean/<label>``), so
a folder someone sent you cannot make ``report`` write outside it or fail with a traceback."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.names import check_path_name
from sb3_olpomdp.harness.spec.seeds import check_seed
from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _problem(spec: Any) -> str | None:
    """Why ``spec`` is not a spec ``compare`` wrote (None if it is one)."""
    if not isinstance(spec, dict):
        return f"is a {type(spec).__name__}, not a mapping"
    algos, seeds = spec.get("algos"), spec.get("seeds")
    if not isinstance(algos, list) or not all(isinstance(a, dict) and isinstance(a.get("label"), str) for a in algos):
        return "has no list 'algos' of entries with a 'label'"
    if not isinstance(seeds, list):
        return "has no list 'seeds'"
    if spec.get("multirun"):
        return None
    if "tasks" in spec:  # a suite: each task's own OUT/<task>/spec.yml holds its threshold and evaluation
        tasks = spec["tasks"]
        if not isinstance(tasks, dict) or not all(isinstance(name, str) for name in tasks):
            return "has no mapping 'tasks' of task names"
        return None
    ev = spec.get("eval")
    if not _number(spec.get("threshold")):
        return "has no finite number 'threshold'"
    if not isinstance(ev, dict) or not all(_number(ev.get(k)) for k in ("freq", "n_episodes")):
        return "has no 'eval' with numbers 'freq' and 'n_episodes'"
    mode = ev.get("deterministic")
    if not isinstance(mode, bool) and not (isinstance(mode, dict) and all(isinstance(v, bool) for v in mode.values())):
        return "has no 'eval.deterministic' (true, false or a mapping of algo entries to true or false)"
    return None


def load_stored_spec(path: Path) -> dict[str, Any]:
    """``OUT/spec.yml``, checked (see the module docstring).

    :param path: the file
    :raises UsageError: unreadable, not bounded YAML, not a spec ``compare`` wrote, or a label that is a path
    """
    spec = read_yaml_file(path, "stored spec")
    problem = _problem(spec)
    if problem is not None:
        raise UsageError(f"{str(path)!r} {problem}: is it the spec.yml 'sb3-olpomdp compare' wrote?")
    try:
        for entry in spec["algos"]:
            check_path_name("algos", entry["label"])
        for name in spec.get("tasks") or {}:
            check_path_name("tasks", name)
        for i, seed in enumerate(spec["seeds"]):
            check_seed(f"spec key 'seeds[{i}]'", seed)
    except UsageError as err:
        raise UsageError(f"{str(path)!r}: {err}") from None
    return spec


def eval_mode_phrase(mode: Any) -> str:
    """A stored ``eval.deterministic`` in words: ``greedy actions``, ``sampled actions``, or per entry
    (``greedy for dqn, qrdqn; sampled for the others``)."""
    if not isinstance(mode, dict):
        return "greedy actions" if mode else "sampled actions"
    default = bool(mode.get("default", True))
    others = [label for label, value in mode.items() if label != "default" and bool(value) != default]
    if not others:
        return eval_mode_phrase(default)
    first, rest = ("greedy", "sampled") if not default else ("sampled", "greedy")
    return f"{first} for {', '.join(others)}; {rest} for the others"
