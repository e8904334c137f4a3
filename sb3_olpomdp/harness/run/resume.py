"""``compare --resume`` continues only the same experiment.

A finished (``ok``) run is kept only if its recorded settings (``task.json``, summarised by
``settings_hash`` in ``result.json``) are those the spec now asks for, and the spec differs from the stored
``OUT/spec.yml`` at most by added algos or seeds. :func:`resume_conflicts` names every key that differs
(as the spec spells it, e.g. ``n_timesteps.olpomdp``, ``algos.ppo.learning_rate``, ``eval.freq``).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from sb3_olpomdp.harness.run.runner import TASK_FILE, RunTask, read_result

#: spec keys that do not shape any run but that the stored spec must keep (they change what the report says)
REPORT_KEYS = ("name", "threshold")
#: RunTask field -> how the spec spells it ({label} is the algo entry)
_SPEC_NAMES = {
    "eval_freq": "eval.freq",
    "n_eval_episodes": "eval.n_episodes",
    "deterministic": "eval.deterministic",
    "n_timesteps": "n_timesteps.{label}",
    "engine": "engine.{label}",
    "algo": "algos.{label}.algo",
    "hyperparams": "algos.{label}",
}
_NESTED = ("hyperparams", "env_kwargs", "eval_env_kwargs")


def _diff(old: Any, new: Any, prefix: str) -> list[str]:
    """Dotted keys where ``old`` and ``new`` differ (one level into dicts)."""
    if isinstance(old, dict) and isinstance(new, dict):
        return [f"{prefix}.{k}" for k in sorted(set(old) | set(new), key=str) if old.get(k) != new.get(k)]
    return [] if old == new else [prefix]


def _stored_settings(run_dir: Path) -> dict[str, Any] | None:
    try:
        with open(run_dir / TASK_FILE) as f:
            stored = json.load(f)
    except (OSError, ValueError, RecursionError):
        return None
    return stored if isinstance(stored, dict) else None


def run_conflicts(task: RunTask) -> list[str]:
    """Keys in which the finished run at ``task.run_dir`` was made with other settings than ``task``'s."""
    run_dir = Path(task.run_dir)
    stored = _stored_settings(run_dir)
    if stored is None:
        result = read_result(run_dir) or {}
        recorded = result.get("settings_hash")
        return [] if recorded in (None, task.settings_hash()) else [f"settings_hash of {task.label}/seed-{task.seed}"]
    new = json.loads(json.dumps(asdict(task), default=str))  # the same JSON form as the stored copy
    keys = []
    for name in sorted((set(stored) | set(new)) - {"run_dir", "label", "seed", "runtime"}):
        old, value = stored.get(name), new.get(name)
        if old == value:
            continue
        if name == "extra":  # a multi-run cell's settings: as the spec's multirun section spells them
            keys += _diff((old or {}).get("multirun"), (value or {}).get("multirun"), f"multirun (cell {task.label})")
            continue
        spec_name = _SPEC_NAMES.get(name, name).format(label=task.label)
        keys += _diff(old, value, spec_name) if name in _NESTED else [spec_name]
    return keys


def spec_conflicts(stored: dict[str, Any] | None, new: dict[str, Any]) -> list[str]:
    """Keys of the stored spec that the new one changes or drops (adding algos or seeds is allowed)."""
    if not stored:
        return []
    keys = [key for key in REPORT_KEYS if stored.get(key) != new.get(key)]
    dropped_seeds = sorted(set(stored.get("seeds") or []) - set(new.get("seeds") or []))
    if dropped_seeds:
        keys.append(f"seeds (drops {dropped_seeds})")
    labels = {a["label"] for a in new.get("algos") or []}
    keys += [f"algos.{a['label']} (dropped)" for a in stored.get("algos") or [] if a["label"] not in labels]
    return keys


def resume_conflicts(stored_spec: dict[str, Any] | None, new_spec: dict[str, Any], kept: list[RunTask]) -> list[str]:
    """Every key in which resuming would mix two experiments (empty: the resume is safe)."""
    keys = spec_conflicts(stored_spec, new_spec)
    for task in kept:
        keys += [k for k in run_conflicts(task) if k not in keys]
    return keys
