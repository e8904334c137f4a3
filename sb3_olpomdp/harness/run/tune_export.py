"""``sb3-olpomdp tune TUNING.yml --export``: write each finished cell's best trial into the hyperparameter file its
section came from, as rl-zoo3 would read it, with a comment recording where it came from.

The section written is the cell's section with the best trial's values laid over it, exactly as rl-zoo3's
objective built the trial's model (``kwargs.update(sampled)``): its converter (``HYPERPARAMS_CONVERTER``) turns
optuna's flat parameters into keyword arguments, and ``policy_kwargs`` is written back in rl-zoo3's string form
(``"dict(net_arch=[64, 64], activation_fn=nn.ReLU)"``), which the harness reads as data. The file is edited as text:
its comments and other sections stay; a replaced section that other env ids alias (``X: *anchor``) is first copied
into those aliases, so they keep what they had.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.run.atomic import write_text_atomic
from sb3_olpomdp.harness.spec.tuning import TunedCell, TuningSpec
from sb3_olpomdp.harness.zoo.hyperparams import TUNED_RECORD

#: the first line of a written section's record (what the harness reads back: ``hyperparams.TUNED_RECORD``)
RECORD_MARK = TUNED_RECORD.removesuffix(" (")


def _expression(value: Any) -> str:
    """``value`` in rl-zoo3's Python-expression form (dicts as ``dict(...)``, torch classes as ``nn.Name``)."""
    if isinstance(value, dict):
        if all(isinstance(k, str) and k.isidentifier() for k in value):
            return "dict(" + ", ".join(f"{k}={_expression(v)}" for k, v in value.items()) + ")"
        return "{" + ", ".join(f"{k!r}: {_expression(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        inner = ", ".join(_expression(v) for v in value)
        return f"[{inner}]" if isinstance(value, list) else f"({inner}{',' if len(value) == 1 else ''})"
    if isinstance(value, type):
        if value.__module__.startswith("torch.nn"):
            return f"nn.{value.__name__}"
        raise UsageError(f"cannot write the class {value.__module__}.{value.__name__} into a hyperparameter file")
    if isinstance(value, (bool, int, float, str)) or value is None:
        return repr(value)
    raise UsageError(f"cannot write {type(value).__name__} {value!r} into a hyperparameter file")


def _scalar(value: Any) -> Any:
    import numpy as np

    return value.item() if isinstance(value, np.generic) else value


def tuned_section(cell: TunedCell, params: dict[str, Any]) -> dict[str, Any]:
    """The cell's section with the trial's ``params`` (optuna's flat parameters) laid over it, as written."""
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER

    from sb3_olpomdp.harness.zoo import hyperparams_opt
    from sb3_olpomdp.harness.zoo.hyperparams import find_section

    hyperparams_opt.register()
    section, _ = find_section(cell.conf_file.parent, cell.algo, cell.env, fallback=False, label=cell.label)
    sampled = HYPERPARAMS_CONVERTER[cell.algo](dict(params))
    out = {k: v for k, v in section.items() if k not in sampled}
    for key, value in sampled.items():
        value = _scalar(value)
        out[key] = _expression(value) if isinstance(value, (dict, list, tuple, type)) else value
    return out


def _block_bounds(lines: list[str], key: str) -> tuple[int, int, str | None]:
    """Lines ``[start, end)`` of the top-level section ``key`` (its own comment lines excluded) and its anchor
    (a ``key: *other`` alias line is a section of one line)."""
    head = re.compile(rf"^{re.escape(key)}:(\s+&(\S+))?\s*(#.*)?$")
    alias = re.compile(rf"^{re.escape(key)}:\s+\*\S+\s*(#.*)?$")
    for i, line in enumerate(lines):
        if alias.match(line):  # the section is another's: only this line is replaced
            return i, i + 1, None
        match = head.match(line)
        if match:
            end = i + 1
            while end < len(lines) and (lines[end].startswith((" ", "\t")) or not lines[end].strip()):
                end += 1
            while end > i + 1 and not lines[end - 1].strip():
                end -= 1
            return i, end, match.group(2)
    raise UsageError(f"no top-level section {key!r} to replace")


def _expand_aliases(lines: list[str], anchor: str, body: list[str]) -> list[str]:
    """``lines`` with every ``KEY: *anchor`` written out as ``KEY:`` and ``body``."""
    alias = re.compile(rf"^(\S.*):\s+\*{re.escape(anchor)}\s*$")
    out: list[str] = []
    for line in lines:
        match = alias.match(line)
        out += [f"{match.group(1)}:", *body] if match else [line]
    return out


def replace_section(text: str, key: str, section: dict[str, Any], record: list[str]) -> str:
    """``text`` (an rl-zoo3 hyperparameter file) with section ``key`` replaced by ``section`` and its record (an
    earlier record of the section is replaced too); a section not there yet is added at the end."""
    lines = text.splitlines()
    dumped = yaml.safe_dump({key: section}, sort_keys=False, default_flow_style=False, width=1000).splitlines()
    try:
        start, end, anchor = _block_bounds(lines, key)
    except UsageError:
        return "\n".join([*lines, "", *record, *dumped]) + "\n"
    if anchor:  # the aliases keep the old values
        lines = _expand_aliases(lines, anchor, lines[start + 1 : end])
        start, end, _ = _block_bounds(lines, key)
    if start >= 2 and lines[start - 2].startswith(RECORD_MARK) and lines[start - 1].startswith("#   best:"):
        start -= 2
    return "\n".join([*lines[:start], *record, *dumped, *lines[end:]]) + "\n"


def _record(cell: TunedCell, tuning: TuningSpec, best: dict[str, Any], record_dir: str) -> list[str]:
    shared = f" (shared with {', '.join(cell.shared_with)})" if cell.shared_with else ""
    return [
        f"{RECORD_MARK} ({tuning.name}): {tuning.trials} trials of {cell.n_timesteps} env steps on task "
        f"{cell.task}{shared}, sampler {tuning.sampler}, pruner {tuning.pruner};",
        f"#   best: trial {best['trial']}, last evaluation {best['value']:.4g} ({cell.eval_episodes} episodes, "
        f"{'greedy' if cell.deterministic_eval else 'sampled'} actions); record: {record_dir}/",
    ]


def export_cell(cell: TunedCell, tuning: TuningSpec, out: Path, root: Path | None = None) -> list[Path]:
    """Write one cell's best trial into its hyperparameter file (and its ``export_also`` file); return the files
    written (none: the cell has no best trial yet)."""
    best_file = out / cell.folder / "best.yml"
    if not best_file.is_file():
        return []
    best = yaml.safe_load(best_file.read_text())["best"]
    section = tuned_section(cell, best["params"])
    try:
        record_dir = str((out / cell.folder).resolve().relative_to((root or Path.cwd()).resolve()))
    except ValueError:
        record_dir = str((out / cell.folder).resolve())
    record = _record(cell, tuning, best, record_dir)
    written = [
        cell.conf_file,
        *([tuning.export_also[key]] if (key := (cell.label, cell.env)) in tuning.export_also else []),
    ]
    for path in written:
        write_text_atomic(path, replace_section(path.read_text(), cell.env, section, record))
    return written
