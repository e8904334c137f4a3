"""``sb3-olpomdp reproduce`` as an experiment of the harness: its settings are the cells of a ``multirun`` spec
(built from the flags by :func:`reproduce_spec`, or ``--spec``), run by ``compare``'s runner and resume logic
(``OUT/runs/<setting>/seed-<k>/``: ``task.json``, ``result.json``, ``cell.npz``, the checkpoint
``cell.partial.npz`` while a cell is trained, TensorBoard curves, ``run.log``); every finished cell is published as
``OUT/settings/<setting>.npz`` and the report of every setting in ``OUT`` is written by
:func:`~sb3_olpomdp.harness.report.multirun.write_multirun_report`.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path
from typing import Any

import numpy as np

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.report.multirun import write_multirun_report
from sb3_olpomdp.harness.run.compare import check_inside, check_writable, launch, make_tasks, select_tasks
from sb3_olpomdp.harness.run.interrupts import SweepInterrupted, stop_on_signals
from sb3_olpomdp.harness.run.lock import sweep_lock
from sb3_olpomdp.harness.run.multirun import CELL_FILE, cell_meta, load_cell, save_cell
from sb3_olpomdp.harness.run.reproduce_args import (
    PROTOCOL_ENVS,
    RUNS_DIR,
    check_arguments,
    curve_options,
    engine_variant,
    variant_meta,
)
from sb3_olpomdp.harness.run.runner import RunTask, read_result
from sb3_olpomdp.harness.spec.comparison import load_spec, parse_spec
from sb3_olpomdp.harness.spec.names import check_names_fit


def reproduce_spec(args: argparse.Namespace) -> dict[str, Any]:
    """The spec (as read from YAML) of what the arguments ask for: the grid alpha x beta of ``multirun`` cells.

    :param args: the parsed and checked (:func:`check_arguments`) arguments
    """
    variant = engine_variant(args)
    policy_kwargs: dict[str, Any] = {"net_arch": [int(n) for n in args.net_arch], "init": args.init}
    if args.init_scale is not None:
        policy_kwargs["init_scale"] = float(args.init_scale)
    if variant["obs_scale"] is not None:
        policy_kwargs["obs_scale"] = variant["obs_scale"]
    hyperparams = {
        key: variant[key] for key in ("baseline", "baseline_rate", "trace_reset", "step_rule", "step_rule_kwargs")
    }
    env_kwargs: dict[str, Any] = {"actions": args.actions}
    if variant["coefficients"]:
        env_kwargs["coefficients"] = variant["coefficients"]
    curve = curve_options(args)
    multirun = {"runs": args.runs, "episodes": args.episodes, "bin": args.bin, "chunk": args.chunk}
    if curve["eval_protocol"] is not None:
        multirun |= curve
    return {
        "name": "reproduce",
        "env": PROTOCOL_ENVS[args.protocol],
        "env_kwargs": env_kwargs,
        "algos": {"olpomdp": {"policy_kwargs": policy_kwargs, **hyperparams}},
        "seeds": [args.seed],
        "multirun": multirun,
        "grid": {"learning_rate": [float(a) for a in args.alpha], "beta": [float(b) for b in args.beta]},
    }


def reproduce_tasks(args: argparse.Namespace, out: Path) -> list[RunTask]:
    """The runner's tasks (one per setting) of ``--spec`` or of the experiment flags, under ``out/runs``.

    :param args: the parsed (and, without ``--spec``, checked) arguments
    :param out: the ``--out`` folder
    """
    if args.spec is not None:
        spec = load_spec(args.spec)
        if spec.multirun is None:
            raise UsageError(f"--spec {args.spec}: reproduce runs 'multirun' specs (see comparisons/paper.yml)")
    else:
        spec = parse_spec(reproduce_spec(args))
    tasks = make_tasks(spec, out / RUNS_DIR)
    for task in tasks:
        task.runtime["threads"] = args.threads
    return tasks


def setting_file(out: Path, task: Any, n_seeds: int = 1) -> Path:
    """``settings/<setting>.npz`` of a task (``<setting>_seed<s>`` if the spec has several seeds)."""
    return out / "settings" / (f"{task.label}.npz" if n_seeds == 1 else f"{task.label}_seed{task.seed}.npz")


def _compatible(found: dict, wanted: dict) -> bool:
    keys = ("alpha", "beta", "episodes", "protocol", "seed", "bin", "net_arch")
    same = all(found.get(k) == wanted[k] for k in keys) and variant_meta(found) == variant_meta(wanted)
    return same and found.get("runs", 0) >= wanted["runs"]


def _check_one_variant(out: Path, wanted: dict) -> None:
    """Refuse an ``--out`` whose settings are of another variant: they would be mixed."""
    for path in sorted((out / "settings").glob("*.npz")) if (out / "settings").is_dir() else []:
        if ".tmp" in path.name or ".partial" in path.name:
            continue
        with np.load(path) as data:
            found = variant_meta(json.loads(str(data["meta"])))
        if found != wanted:
            raise UsageError(
                f"--out {out} holds {path.name} of another variant ({found or 'the paper algorithm'}, asked for "
                f"{wanted or 'the paper algorithm'}); use a separate --out for each variant"
            )


def _to_train(out: Path, tasks: list, n_seeds: int) -> list:
    """The tasks whose setting is not saved yet (a saved one of at least as many runs is skipped)."""
    variants = {json.dumps(variant_meta(cell_meta(t)), sort_keys=True) for t in tasks}
    if len(variants) > 1:
        raise UsageError(f"the settings are of {len(variants)} variants; one --out holds one variant")
    _check_one_variant(out, variant_meta(cell_meta(tasks[0])))
    todo = []
    for task in tasks:
        found = load_cell(setting_file(out, task, n_seeds))
        if found is not None and _compatible(found[0], cell_meta(task)):
            print(f"[reproduce] {task.label}: already done ({found[0]['runs']} runs), skipped")
        else:
            todo.append(task)
    return todo


def _publish(out: Path, tasks: list, n_seeds: int, command: str) -> list[str]:
    """Copy every finished cell to ``settings/<setting>.npz`` (with the command); the errors of the others."""
    errors = []
    for task in tasks:
        result = read_result(Path(task.run_dir)) or {"status": "missing", "error": "no result.json"}
        found = load_cell(Path(task.run_dir) / CELL_FILE) if result.get("status") == "ok" else None
        if found is None:
            errors.append(f"{task.label}: {result.get('error') or result.get('status')}")
            continue
        meta, binned, theta = found
        save_cell(setting_file(out, task, n_seeds), meta | {"command": command}, binned, theta)
        seconds = max(float(meta["seconds"]), 1e-9)
        print(
            f"[reproduce] {task.label}: {meta['runs']} runs x {meta['episodes']} episodes in {seconds:.0f} s "
            f"({meta['env_steps'] / seconds / 1e6:.2f}M env-steps/s); last-bin mean {binned[:, -1].mean():.1f}",
            flush=True,
        )
    return errors


def saved_settings(out: Path) -> tuple[list[tuple[dict, np.ndarray, np.ndarray]], list[str]]:
    """Every saved setting of ``out`` (of earlier invocations too) and its name (the file's stem).

    :param out: the ``--out`` folder
    """
    paths = [p for p in sorted((out / "settings").glob("*.npz")) if ".partial" not in p.name and ".tmp" not in p.name]
    found = [(p.stem, cell) for p in paths if (cell := load_cell(p)) is not None]
    return [cell for _, cell in found], [name for name, _ in found]


def _check_run_options(args: argparse.Namespace) -> None:
    if args.threads is not None:
        import numba

        # numba.core.config sets NUMBA_NUM_THREADS through globals(), which its inline types cannot show
        most: int = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
        if not 1 <= args.threads <= most:
            raise UsageError(f"--threads {args.threads}: allowed 1..{most}")
    if args.jobs < 1:
        raise UsageError(f"--jobs must be >= 1, got {args.jobs}")
    if args.ray_address and args.backend != "ray":
        raise UsageError("--ray-address needs --backend ray")


#: the arguments that say what to run (``--spec`` says it instead)
EXPERIMENT_ARGS = (
    "alpha",
    "beta",
    "runs",
    "episodes",
    "protocol",
    "eval_protocol",
    "eval_every",
    "actions",
    "coefficients",
    "seed",
    "bin",
    "net_arch",
    "baseline",
    "baseline_rate",
    "trace_reset",
    "step_rule",
    "step_rule_kwargs",
    "init",
    "init_scale",
    "obs_scale",
    "chunk",
)


def _check_spec_alone(args: argparse.Namespace) -> None:
    """:class:`UsageError` if ``--spec`` comes with an argument that says what to run (the spec says it)."""
    from sb3_olpomdp.harness.run.reproduce_args import build_parser

    parser = build_parser()
    given = [name for name in EXPERIMENT_ARGS if getattr(args, name) != parser.get_default(name)]
    if given:
        flags = ", ".join("--" + name.replace("_", "-") for name in given)
        raise UsageError(f"--spec {args.spec} says what to run; drop {flags} (or change the spec)")


def run_reproduce(args: argparse.Namespace, argv: list[str]) -> int:
    """Entry point of ``sb3-olpomdp reproduce`` (see the module docstring): the settings as the cells of a
    spec, run by ``compare``'s runner; then the report of every setting in ``--out``."""
    if args.spec is None:
        check_arguments(args)
    else:
        _check_spec_alone(args)
    _check_run_options(args)
    out: Path = args.out
    tasks = reproduce_tasks(args, out)
    check_names_fit(out, [("algos", task.label) for task in tasks])
    check_inside(out / RUNS_DIR, tasks)
    check_writable(out)
    with sweep_lock(out):
        return _reproduce_locked(args, argv, out, tasks)


def _reproduce_locked(args: argparse.Namespace, argv: list[str], out: Path, tasks: list[RunTask]) -> int:
    """:func:`run_reproduce` once it holds ``out``'s lock: train what is not saved yet, publish it, report."""
    n_seeds = len({t.seed for t in tasks})
    todo = _to_train(out, tasks, n_seeds)
    (out / "settings").mkdir(parents=True, exist_ok=True)
    command = "sb3-olpomdp reproduce " + " ".join(shlex.quote(a) for a in argv)
    try:
        with stop_on_signals():
            launch(
                select_tasks(todo, resume=True, rerun_changed=True),
                args.jobs,
                args.backend,
                args.ray_address,
                progress=not args.no_progress,
                root=out / RUNS_DIR,
            )
    except SweepInterrupted as err:
        print(
            f"sb3-olpomdp reproduce: interrupted by {err}; the settings being trained are checkpointed in "
            f"{out / RUNS_DIR}; run the same command again to continue",
            file=sys.stderr,
        )
        return err.exit_code
    errors = _publish(out, todo, n_seeds, command)
    cells, labels = saved_settings(out)
    write_multirun_report(out, cells, figures=not args.no_figures, labels=labels)
    print(f"[reproduce] wrote {out}/curves.csv, summary.md, tb/, figures")
    for error in errors:
        print(f"[reproduce] failed: {error} (see {out / RUNS_DIR}/<setting>/seed-<k>/run.log)", file=sys.stderr)
    return 1 if errors else 0
