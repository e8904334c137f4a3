"""The ``grid:`` and ``cells:`` sections of a spec: hyperparameters and env kwargs over lists of values.

Example (the paper's Figs. 6-8, :file:`comparisons/paper.yml`)::

    grid:
      learning_rate: [1.0e-4, 1.0e-5, 1.0e-6]   # a hyperparameter of the algos
      beta: [0.999, 0.99, 0.97]
      # env_kwargs.actions: [single, combined]  # an env kwarg
      # policy_kwargs.net_arch: [[3], [8]]      # a key of policy_kwargs
    cells:                                      # optional: overrides of single cells, by name
      a1e-05_b0.999: {runs: 100}

The cartesian product of the axes (in the order written, the last one varying fastest) gives the cells.
A cell is named by its values: ``learning_rate`` as ``a<value>``, ``beta`` as ``b<value>`` (the paper's
setting names, e.g. ``a1e-05_b0.999``), any other key as ``<key>-<value>``, joined by ``_``. ``cells`` may
set, for a named cell, any key a grid may have (except the grid's own axes) and, in a ``multirun`` spec,
``runs``. Every user error is a :class:`~sb3_olpomdp.errors.UsageError` naming the key.
"""

from __future__ import annotations

import itertools
import json
import re
from dataclasses import dataclass
from typing import Any

from sb3_olpomdp.errors import UsageError

ENV_PREFIX = "env_kwargs."
POLICY_PREFIX = "policy_kwargs."
#: keys that a multi-run cell may set besides hyperparameters and env kwargs
MULTIRUN_CELL_KEYS = ("runs",)
#: short names of the paper's axes (Sec. 4: alpha, beta)
SHORT_NAMES = {"learning_rate": "a", "beta": "b"}
#: hyperparameter keys a grid may not vary (they are the spec's own sections)
RESERVED = ("algo", "n_timesteps", "n_envs", "env_kwargs", "policy_kwargs")


@dataclass(frozen=True)
class Cell:
    """One cell of the grid: its name and the value of every key it sets (grid axes, then overrides)."""

    name: str
    values: dict[str, Any]


def _check_key(where: str, key: Any, multirun: bool) -> str:
    """``key`` if a grid (or a cell override) may set it, else :class:`UsageError` naming it."""
    allowed = "a hyperparameter of the algos (e.g. learning_rate), env_kwargs.<name> or policy_kwargs.<name>" + (
        ", or runs" if multirun else ""
    )
    if not isinstance(key, str) or not key:
        raise UsageError(f"spec key {where!r} has a key {key!r}; allowed: {allowed}")
    if key in MULTIRUN_CELL_KEYS:
        if not multirun:
            raise UsageError(f"spec key '{where}.{key}' needs a 'multirun' section; allowed: {allowed}")
        return key
    for prefix in (ENV_PREFIX, POLICY_PREFIX):
        if key.startswith(prefix) and not key[len(prefix) :]:
            raise UsageError(f"spec key '{where}.{key}' names no key after {prefix!r}; allowed: {allowed}")
    if key in RESERVED:
        raise UsageError(f"spec key '{where}.{key}' cannot be varied; allowed: {allowed}")
    return key


def _format_value(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, (int, float)):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "x".join(_format_value(v) for v in value)
    if isinstance(value, dict):
        return "-".join(f"{k}{_format_value(v)}" for k, v in sorted(value.items()))
    return str(value)


def cell_name(values: dict[str, Any]) -> str:
    """The readable name of a cell (see the module docstring), safe as a folder name.

    :param values: grid key -> value, in the order of the axes
    """
    parts = []
    for key, value in values.items():
        short = key.split(".", 1)[1] if key.startswith((ENV_PREFIX, POLICY_PREFIX)) else key
        text = _format_value(value)
        parts.append(f"{SHORT_NAMES[key]}{text}" if key in SHORT_NAMES else f"{short}-{text}")
    return re.sub(r"[^A-Za-z0-9.+_-]", "-", "_".join(parts))


def _axes(grid: Any, multirun: bool) -> dict[str, list[Any]]:
    if not isinstance(grid, dict) or not grid:
        raise UsageError(f"spec key 'grid' must be a non-empty mapping of key -> list of values, got {grid!r}")
    axes = {}
    for key, values in grid.items():
        _check_key("grid", key, multirun)
        if not isinstance(values, list) or not values:
            raise UsageError(f"spec key 'grid.{key}' must be a non-empty list of values, got {values!r}")
        seen = [json.dumps(v, sort_keys=True, default=str) for v in values]
        if len(set(seen)) != len(seen):
            raise UsageError(f"spec key 'grid.{key}' has duplicates: {values!r}")
        if key == "runs" and not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in values):
            raise UsageError(f"spec key 'grid.runs' must list positive ints, got {values!r}")
        axes[key] = list(values)
    return axes


def _overrides(cells: Any, names: list[str], axes: dict[str, list[Any]], multirun: bool) -> dict[str, dict]:
    if not isinstance(cells, dict):
        raise UsageError(f"spec key 'cells' must be a mapping of cell name -> overrides, got {cells!r}")
    out = {}
    for name, values in cells.items():
        if name not in names:
            raise UsageError(
                f"spec key 'cells' names {name!r}, which is not a cell of the grid; cells: {', '.join(names)}"
            )
        if not isinstance(values, dict) or not values:
            raise UsageError(f"spec key 'cells.{name}' must be a non-empty mapping of key -> value, got {values!r}")
        for key, value in values.items():
            _check_key(f"cells.{name}", key, multirun)
            if key in axes:
                raise UsageError(f"spec key 'cells.{name}.{key}' sets an axis of the grid; set it in 'grid'")
            if key == "runs" and (not isinstance(value, int) or isinstance(value, bool) or value < 1):
                raise UsageError(f"spec key 'cells.{name}.runs' must be a positive int, got {value!r}")
        out[str(name)] = dict(values)
    return out


def parse_grid(grid: Any, cells: Any, multirun: bool) -> tuple[Cell, ...]:
    """The cells of a spec: one unnamed cell without ``grid``, else the cartesian product of its axes.

    :param grid: the spec's ``grid`` (None: no grid)
    :param cells: the spec's ``cells`` (None: no per-cell overrides)
    :param multirun: whether the spec has a ``multirun`` section (``runs`` may then be set)
    :raises UsageError: a bad key, value, duplicate or cell name (the message names it)
    """
    if grid is None:
        if cells is not None:
            raise UsageError("spec key 'cells' needs a 'grid' (it overrides cells of the grid by name)")
        return (Cell(name="", values={}),)
    axes = _axes(grid, multirun)
    combos = [dict(zip(axes, combo, strict=True)) for combo in itertools.product(*axes.values())]
    names = [cell_name(values) for values in combos]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise UsageError(f"spec key 'grid' gives two cells the same name {dup[0]!r}; make the values distinct")
    overrides = _overrides(cells or {}, names, axes, multirun)
    return tuple(Cell(name=n, values={**v, **overrides.get(n, {})}) for n, v in zip(names, combos, strict=True))


def _policy_kwargs(label: str, hyperparams: dict[str, Any]) -> dict[str, Any]:
    """The entry's ``policy_kwargs`` as a dict of plain values (rl-zoo3 writes it as a string)."""
    from sb3_olpomdp.harness.spec.expressions import parse_expression

    value = hyperparams.get("policy_kwargs") or {}
    if isinstance(value, str):
        value = parse_expression("policy_kwargs", value)
    if not isinstance(value, dict):
        raise UsageError(f"algos.{label}: policy_kwargs must be a mapping to be varied by a grid, got {value!r}")
    plain = json.loads(json.dumps(value, default=lambda v: None))
    if plain != value:
        raise UsageError(
            f"algos.{label}: policy_kwargs {hyperparams['policy_kwargs']!r} holds values that are not data "
            "(e.g. a class); write it as a YAML mapping to vary its keys by a grid"
        )
    return dict(value)


def apply_cell(label: str, hyperparams: dict[str, Any], cell: Cell) -> tuple[dict[str, Any], dict[str, Any], int]:
    """A cell's hyperparameters, its env kwargs overrides and its number of runs (1 if it sets none).

    :param label: the algo entry (for error messages)
    :param hyperparams: the entry's hyperparameters (zoo section and overrides)
    :param cell: the cell
    """
    hp, env_kwargs, runs = dict(hyperparams), {}, 0
    policy_kwargs = None
    for key, value in cell.values.items():
        if key == "runs":
            runs = int(value)
        elif key.startswith(ENV_PREFIX):
            env_kwargs[key[len(ENV_PREFIX) :]] = value
        elif key.startswith(POLICY_PREFIX):
            policy_kwargs = _policy_kwargs(label, hp) if policy_kwargs is None else policy_kwargs
            policy_kwargs[key[len(POLICY_PREFIX) :]] = value
        else:
            hp[key] = value
    if policy_kwargs is not None:
        hp["policy_kwargs"] = policy_kwargs
    return hp, env_kwargs, runs
