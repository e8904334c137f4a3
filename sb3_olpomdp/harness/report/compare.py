"""``sb3-olpomdp report --compare DIR1 DIR2 ... --out OUT``: one report across several ``compare`` outputs.

The folders must share the env id, the evaluation env (``env_kwargs`` with ``eval_env_kwargs`` applied) and the
threshold, or the returns and times to threshold would not mean the same thing; anything else (budgets, seeds,
evaluation frequency) may differ and is listed in the report's header. Nothing is copied: each folder's runs
are read where they are and the report (tables, figures, TensorBoard data) is written to ``OUT/report/``.

Labels are kept as they are when no two folders share one; otherwise every label is prefixed with its folder's
name (``random_starts/ppo``), or with its parent's too when folder names collide.

Folders of ``multirun`` sweeps (cells of R runs each) are compared with each other the same way: their cells go into
one multi-run report (``reproduce``'s tables, curves and figures), each named ``<folder>/<cell>``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.report.run_data import load_runs
from sb3_olpomdp.harness.report.sweep import REPORT_DIR, load_spec_copy, render_report, spec_line


def evaluation_env(spec: dict[str, Any]) -> dict[str, Any]:
    """What the returns of a stored spec were measured on: env id and the evaluation env's kwargs."""
    return {"env": spec.get("env"), "kwargs": {**(spec.get("env_kwargs") or {}), **(spec.get("eval_env_kwargs") or {})}}


def check_comparable(specs: dict[Path, dict[str, Any]]) -> None:
    """Raise :class:`UsageError` naming the folders and values when the specs differ in env, evaluation env or
    threshold.

    :param specs: the stored spec of each folder.
    """
    (first, ref), *rest = specs.items()
    for path, spec in rest:
        checks = (
            ("env", ref.get("env"), spec.get("env")),
            ("evaluation env kwargs", evaluation_env(ref)["kwargs"], evaluation_env(spec)["kwargs"]),
            ("threshold", float(ref["threshold"]), float(spec["threshold"])),
        )
        for what, a, b in checks:
            if a != b:
                raise UsageError(
                    f"--compare needs folders with the same {what}: {str(first)!r} has {a!r}, {str(path)!r} has {b!r}"
                )


def folder_tags(dirs: Sequence[Path]) -> list[str]:
    """A distinct short name per folder: its name, or ``parent/name`` when names collide."""
    for depth in (1, 2, 3):
        tags = ["/".join(Path(d).resolve().parts[-depth:]) for d in dirs]
        if len(set(tags)) == len(tags):
            return tags
    raise UsageError(f"--compare got the same folder twice: {[str(d) for d in dirs]}")


def _relabel(entries: list[Any], tag: str | None) -> list[dict[str, Any]]:
    out = []
    for e in entries:
        e = dict(e) if isinstance(e, dict) else {"label": str(e), "algo": str(e)}
        if tag is not None:
            e["label"] = f"{tag}/{e['label']}"
        out.append(e)
    return out


def write_compare_report(dirs: Sequence[Path], out: Path) -> Path:
    """Write one report of the runs of every folder of ``dirs`` to ``out/report/`` and return its path.

    :param dirs: ``--out`` folders of ``sb3-olpomdp compare`` (at least two).
    :param out: where the report goes (created; must not be one of ``dirs``).
    """
    dirs = [Path(d) for d in dirs]
    if len(dirs) < 2:
        raise UsageError("--compare needs at least two --out folders of 'sb3-olpomdp compare'")
    for d in dirs:
        if not d.is_dir():
            raise UsageError(f"{str(d)!r} is not a folder (pass --out folders of 'sb3-olpomdp compare')")
        if Path(out).resolve() == d.resolve():
            raise UsageError(f"--out {str(out)!r} is one of the compared folders: pass a new folder")
    specs = {d: load_spec_copy(d) for d in dirs}
    check_comparable(specs)
    kinds = {d: bool(spec.get("multirun")) for d, spec in specs.items()}
    if any(kinds.values()):
        return _write_multirun_compare(dirs, specs, kinds, Path(out))
    loaded = {d: load_runs(d, specs[d]) for d in dirs}  # (table, runs not read in full) per folder
    tables = {d: table for d, (table, _) in loaded.items()}
    for d, table in tables.items():
        if table.empty:
            raise UsageError(f"no run under {str(d)!r} could be read in full")
    labels = [set(t["algo"]) for t in tables.values()]
    shared = len(set().union(*labels)) < sum(len(s) for s in labels)
    tags = folder_tags(dirs)

    frames, entries, failed, header = [], [], [], ["Runs of:", ""]
    for d, tag in zip(dirs, tags):
        spec, prefix = specs[d], tag if shared else None
        frames.append(tables[d].assign(algo=lambda t, p=prefix: t["algo"] if p is None else f"{p}/" + t["algo"]))
        entries += _relabel(spec.get("algos") or [], prefix)
        failed += [f"- {tag}/{problem}" for problem in loaded[d][1]]
        prefixed = f", labels prefixed `{prefix}/`" if prefix else ""
        header.append(f"- `{d}` (`{spec.get('name', d.name)}`{prefixed}): {spec_line(spec)}")
    first = specs[dirs[0]]
    merged = {**first, "name": " + ".join(str(s.get("name", d.name)) for d, s in specs.items()), "algos": entries}
    table = pd.concat(frames, ignore_index=True).sort_values(["algo", "seed", "step"], ignore_index=True)
    Path(out).mkdir(parents=True, exist_ok=True)
    return render_report(Path(out) / REPORT_DIR, merged, table, failed, "\n".join(header))


def _write_multirun_compare(
    dirs: list[Path], specs: dict[Path, dict[str, Any]], kinds: dict[Path, bool], out: Path
) -> Path:
    """``--compare`` of ``multirun`` sweeps: the cells of every folder in one multi-run report (``reproduce``'s
    tables, curves and figures), each cell named ``<folder>/<cell>``; cells not finished are named and left out."""
    from sb3_olpomdp.harness.report.multirun import load_sweep_cells, write_loaded_cells

    single = [str(d) for d, multirun in kinds.items() if not multirun]
    if single:
        raise UsageError(
            f"--compare mixes multirun sweeps with runs of single learners ({', '.join(single)}): "
            "compare multirun sweeps with multirun sweeps"
        )
    cells, labels, problems = [], [], []
    for d, tag in zip(dirs, folder_tags(dirs), strict=True):
        found, names, missing = load_sweep_cells(d, specs[d])
        cells += found
        labels += [f"{tag}/{name}" for name in names]
        problems += [f"{tag}/{problem}" for problem in missing]
    return write_loaded_cells(out / REPORT_DIR, cells, labels, problems, str([str(d) for d in dirs]))
