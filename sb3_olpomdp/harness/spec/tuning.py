"""A tuning spec: which cells of a suite are tuned with rl-zoo3's optuna path, and the one budget every tuned cell
gets. ``sb3-olpomdp tune`` runs it (:mod:`~sb3_olpomdp.harness.run.tune`).

Example (see :file:`comparisons/suite_tuning.yml`)::

    name: suite_tuning
    suite: spec.yml                # the suite whose cells are tuned (relative to this file)
    trials: 8                      # per tuned (algo entry, env id): the same for every one
    n_evaluations: 4               # evaluations per trial (the objective is the last; the pruner sees all)
    n_startup_trials: 4            # random trials before TPE (and the median pruner's own start)
    sampler: tpe                   # rl-zoo3's --sampler: tpe | random
    pruner: median                 # rl-zoo3's --pruner: median | halving | none
    seed: 0                        # the sampler's seed
    trial_cpu_seconds: 600         # optional: a trial still learning after this much CPU time is pruned
    fixed:                         # (entry, env id) cells that are not tuned, with the reason
      olpomdp_paper: {URIS/TargetFollowing-v0: "the paper's alpha, beta and network (Sec. 3.3)"}
    export_also:                   # --export writes these cells' sections into a second file too
      olpomdp_variant: {file: olpomdp.yml, envs: [CartPole-v1, Acrobot-v1]}

Which cells are tuned: every (algo entry, env id) of the suite whose hyperparameter section is not rl-zoo3's own
published one (those are tuned already) and not ``fixed``. Tasks that share an env id (a task and its variants by
env kwargs) share its section, as rl-zoo3's files are keyed by env id: the cell is tuned on the first such task,
with that task's budget (``n_timesteps`` per trial), env kwargs and evaluation (episodes, and greedy or sampled
actions per entry, as the suite evaluates it).
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.suite import SuiteSpec, load_any_spec
from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file
from sb3_olpomdp.harness.zoo.hyperparams import is_published, locate_section

__all__ = ["TunedCell", "TuningSpec", "load_tuning"]

KEYS_REQUIRED = ("name", "suite", "trials")
KEYS_OPTIONAL = (
    "n_evaluations",
    "n_startup_trials",
    "sampler",
    "pruner",
    "seed",
    "trial_cpu_seconds",
    "fixed",
    "export_also",
)
SAMPLERS = ("tpe", "random")
PRUNERS = ("median", "halving", "none")
#: a tuned cell's folder under ``--out``: ``<entry>/<env id with '/' as '_'>``
_ENV_FOLDER = re.compile(r"[^A-Za-z0-9_.-]")


@dataclass(frozen=True)
class TunedCell:
    """One (algo entry, env id) to tune: what rl-zoo3's ``train -optimize`` is given."""

    label: str
    algo: str
    env: str
    #: the task it is tuned on (the first of the suite with this env id), and the others that share its section
    task: str
    shared_with: tuple[str, ...]
    env_kwargs: dict[str, Any]
    #: env steps per trial (the task's budget for the entry)
    n_timesteps: int
    eval_episodes: int
    deterministic_eval: bool
    #: the hyperparameter file whose section the sampled values are laid over, and that section's key
    conf_file: Path
    section: str

    @property
    def folder(self) -> str:
        """The cell's folder under ``--out``, relative."""
        return f"{self.label}/{_ENV_FOLDER.sub('_', self.env)}"

    @property
    def study_name(self) -> str:
        """The optuna study's name."""
        return f"{self.label}:{self.env}"


@dataclass(frozen=True)
class TuningSpec:
    """A validated tuning spec."""

    name: str
    suite: SuiteSpec
    suite_path: Path
    trials: int
    n_evaluations: int
    n_startup_trials: int
    sampler: str
    pruner: str
    seed: int
    #: CPU seconds after which a trial still learning is pruned (``None``: no cap)
    trial_cpu_seconds: float | None
    cells: tuple[TunedCell, ...]
    #: (entry, env id, why) of every cell of the suite that is not tuned
    not_tuned: tuple[tuple[str, str, str], ...] = field(default=())
    #: (entry, env id) -> the other hyperparameter file ``--export`` writes the cell's section into
    export_also: dict[tuple[str, str], Path] = field(default_factory=dict)


def _int(key: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise UsageError(f"tuning spec key {key!r} must be an int >= {low}, got {value!r}")
    return value


def _choice(key: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise UsageError(f"tuning spec key {key!r} must be one of {', '.join(allowed)}, got {value!r}")
    return str(value)


def _fixed(raw: Any, suite: SuiteSpec) -> dict[tuple[str, str], str]:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise UsageError(f"tuning spec key 'fixed' must map algo entries to {{env id: reason}}, got {raw!r}")
    envs = {task.spec.env for task in suite.tasks}
    out = {}
    for label, by_env in raw.items():
        if label not in suite.algos:
            raise UsageError(f"tuning spec key 'fixed.{label}' names no algo of the suite ({', '.join(suite.algos)})")
        if not isinstance(by_env, dict):
            raise UsageError(f"tuning spec key 'fixed.{label}' must map env ids to reasons, got {by_env!r}")
        for env, why in by_env.items():
            if env not in envs:
                raise UsageError(f"tuning spec key 'fixed.{label}.{env}' names no env id of the suite's tasks")
            if not isinstance(why, str) or not why.strip():
                raise UsageError(f"tuning spec key 'fixed.{label}.{env}' must be the reason (a string)")
            out[(label, env)] = why
    return out


def _export_also(raw: Any, cells: list[TunedCell], hp_dir: Path) -> dict[tuple[str, str], Path]:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise UsageError(f"tuning spec key 'export_also' must map algo entries to {{file, envs}}, got {raw!r}")
    tuned = {(c.label, c.env) for c in cells}
    out = {}
    for label, target in raw.items():
        where = f"export_also.{label}"
        if not isinstance(target, dict) or set(target) != {"file", "envs"} or not isinstance(target["envs"], list):
            raise UsageError(f"tuning spec key {where!r} must be {{file: NAME.yml, envs: [ENV ID, ...]}}")
        name = target["file"]
        if not isinstance(name, str) or "/" in name or not name.endswith(".yml") or name.startswith("."):
            raise UsageError(f"tuning spec key {where + '.file'!r} must name a .yml file of the hyperparameter folder")
        for env in target["envs"]:
            if (label, env) not in tuned:
                raise UsageError(f"tuning spec key {where + '.envs'!r}: {label} is not tuned on {env!r}")
            out[(label, env)] = hp_dir / name
    return out


def tuned_cells(
    suite: SuiteSpec, fixed: dict[tuple[str, str], str]
) -> tuple[list[TunedCell], list[tuple[str, str, str]]]:
    """The cells of ``suite`` to tune, and those not tuned with the reason (see the module docstring)."""
    first: dict[tuple[str, str], TunedCell] = {}
    shared: dict[tuple[str, str], list[str]] = {}
    not_tuned: dict[tuple[str, str], str] = {}
    for task in suite.tasks:
        for entry in task.spec.algos:
            key = (entry.entry or entry.label, task.spec.env)
            if key in first or key in not_tuned:
                shared.setdefault(key, []).append(task.name)
                continue
            path, section, source = locate_section(suite.hyperparams_dir, entry.algo, key[1], label=key[0])
            if key in fixed:
                not_tuned[key] = f"fixed: {fixed[key]}"
            elif is_published(source):
                not_tuned[key] = f"published: {source}"
            elif "+ spec overrides" in entry.hyperparams_source:
                raise UsageError(
                    f"algos.{key[0]}: a tuned cell takes its hyperparameters from its section alone, but the suite "
                    "overrides some; move them to the hyperparameter file or list the cell under 'fixed'"
                )
            else:
                first[key] = TunedCell(
                    label=key[0],
                    algo=entry.algo,
                    env=key[1],
                    task=task.name,
                    shared_with=(),
                    env_kwargs=dict(task.spec.env_kwargs),
                    n_timesteps=entry.n_timesteps,
                    eval_episodes=task.spec.eval.n_episodes,
                    deterministic_eval=task.spec.eval.deterministic_for(key[0]),
                    conf_file=path,
                    section=section,
                )
    cells = [dataclasses.replace(cell, shared_with=tuple(shared.get(key, []))) for key, cell in first.items()]
    return cells, [(label, env, why) for (label, env), why in not_tuned.items()]


def load_tuning(path: str | Path) -> TuningSpec:
    """Read and validate a tuning spec (and the suite it names).

    :raises UsageError: one line naming the key and what is allowed
    """
    path = Path(path)
    raw = read_yaml_file(path, "tuning spec")
    if not isinstance(raw, dict):
        raise UsageError(f"a tuning spec must be a YAML mapping with keys {', '.join(KEYS_REQUIRED)}")
    for key in raw:
        if key not in KEYS_REQUIRED + KEYS_OPTIONAL:
            raise UsageError(f"unknown key {key!r} in tuning spec; allowed: {', '.join(KEYS_REQUIRED + KEYS_OPTIONAL)}")
    missing = [k for k in KEYS_REQUIRED if k not in raw]
    if missing:
        raise UsageError(f"missing key {missing[0]!r} in tuning spec")
    if not isinstance(raw["name"], str) or not raw["name"]:
        raise UsageError(f"tuning spec key 'name' must be a non-empty string, got {raw['name']!r}")
    if not isinstance(raw["suite"], str):
        raise UsageError(f"tuning spec key 'suite' must be the suite spec's path, got {raw['suite']!r}")
    suite_path = (path.parent / raw["suite"]).resolve()
    suite = load_any_spec(suite_path)
    if not isinstance(suite, SuiteSpec):
        raise UsageError(f"tuning spec key 'suite': {raw['suite']!r} is a single-env spec, not a suite (no 'tasks')")
    n_evaluations = _int("n_evaluations", raw.get("n_evaluations", 4), 1)
    cells, not_tuned = tuned_cells(suite, _fixed(raw.get("fixed"), suite))
    return TuningSpec(
        name=raw["name"],
        suite=suite,
        suite_path=suite_path,
        trials=_int("trials", raw["trials"], 1),
        n_evaluations=n_evaluations,
        n_startup_trials=_int("n_startup_trials", raw.get("n_startup_trials", 5), 0),
        sampler=_choice("sampler", raw.get("sampler", "tpe"), SAMPLERS),
        pruner=_choice("pruner", raw.get("pruner", "median"), PRUNERS),
        seed=_int("seed", raw.get("seed", 0), 0),
        trial_cpu_seconds=None
        if raw.get("trial_cpu_seconds") is None
        else _int("trial_cpu_seconds", raw["trial_cpu_seconds"], 1),
        cells=tuple(cells),
        not_tuned=tuple(not_tuned),
        export_also=_export_also(raw.get("export_also"), cells, suite.hyperparams_dir),
    )
