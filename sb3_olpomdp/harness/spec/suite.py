"""A suite: one set of algorithms run on several tasks, each task normalised by a random and a reference score so
that the tasks can be aggregated (rliable's normalised scores, Agarwal et al., 2021).

Example (see :file:`comparisons/suite_quick.yml`)::

    name: suite
    algos: [olpomdp, ppo, dqn]            # shared by every task (names, or name -> overrides, as in a spec)
    seeds: 5
    eval: {freq: 10000, n_episodes: 10}   # optional: the tasks' default evaluation
    hyperparams: zoo_configs              # optional, as in a spec
    tasks:
      cartpole:                           # the task's name: its runs go to OUT/cartpole/<algo>/seed-<k>/
        env: CartPole-v1
        env_kwargs: {}                    # optional, and eval_env_kwargs
        n_timesteps: {default: 100000, dqn: 50000}   # an int, or per algo (with an optional default)
        eval: {freq: 5000, n_episodes: 10}           # optional when the suite has one
        threshold: 475                    # the convergence threshold of its convergence table
        random: {episodes: 100}           # optional: a random policy's mean return, measured by the harness
        reference: reward_threshold       # or a number, {score: X, note: ...}, {optimum: NAME},
                                          # {controller: NAME, episodes: N, env_kwargs: {...}}
        algos: [ppo, dqn]                 # optional: only these of the suite's algos
        group: fully observable           # optional: the report also aggregates each group

Each (algorithm, task) cell takes its hyperparameters from ``zoo_configs/<algo>.yml`` for the task's env id
(``zoo_configs/<label>.yml`` first for an entry labelled apart from its algorithm), else from rl-zoo3's own
files, as rl-zoo3 does; the source is recorded per cell. A cell whose algorithm cannot act in the env's action
space (DQN on ``Box`` actions: SB3's ``supported_action_spaces``) is *not applicable*, listed by name with the
reason before anything runs. Every task is validated as the single-env spec it is
(:func:`~sb3_olpomdp.harness.spec.comparison.parse_spec`); every error names the task.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.comparison import ComparisonSpec, parse_eval_mode, parse_spec, read_spec
from sb3_olpomdp.harness.spec.references import ScoreSpec, parse_random, parse_reference

__all__ = ["SuiteSpec", "TaskSpec", "cannot_run", "is_suite", "load_any_spec", "parse_suite"]

TOP_KEYS_REQUIRED = ("name", "tasks", "algos", "seeds")
TOP_KEYS_OPTIONAL = ("eval", "hyperparams", "engine")
TASK_KEYS_REQUIRED = ("env", "n_timesteps", "threshold")
TASK_KEYS_OPTIONAL = ("reference", "env_kwargs", "eval_env_kwargs", "eval", "random", "algos", "group")
#: a task's name is a folder name under OUT
TASK_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
#: names a task may not have (folders of OUT the harness writes itself)
RESERVED_TASK_NAMES = ("report",)


@dataclass(frozen=True)
class TaskSpec:
    """One task of a suite: the single-env comparison its applicable algorithms make, and its normalisation."""

    name: str
    #: the task as a comparison spec of the algorithms that run on it (runs under ``OUT/<name>/``)
    spec: ComparisonSpec
    random: ScoreSpec
    reference: ScoreSpec
    #: label -> why the algorithm cannot run on the task's env
    not_applicable: dict[str, str] = field(default_factory=dict)
    #: labels the task's own ``algos:`` leaves out
    left_out: tuple[str, ...] = ()
    group: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The task's ``OUT/<name>/spec.yml``: its comparison spec (what ``report OUT/<name>`` reads) and its
        normalisation and cells not run."""
        out = self.spec.to_dict()
        out.update(
            task=self.name,
            group=self.group,
            random=dataclasses.asdict(self.random),
            reference=dataclasses.asdict(self.reference),
            not_applicable=dict(self.not_applicable),
            left_out=list(self.left_out),
        )
        return out


@dataclass(frozen=True)
class SuiteSpec:
    """A validated suite spec."""

    name: str
    tasks: tuple[TaskSpec, ...]
    #: every algo label of the suite, in spec order, and its rl-zoo3 algorithm
    algos: dict[str, str]
    seeds: tuple[int, ...]
    hyperparams_dir: Path
    source: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """What ``compare`` stores as ``OUT/spec.yml`` (``report`` recognises a suite by its ``tasks``)."""
        tasks = {}
        for task in self.tasks:
            tasks[task.name] = {
                "env": task.spec.env,
                "env_kwargs": dict(task.spec.env_kwargs),
                "eval_env_kwargs": dict(task.spec.eval_env_kwargs),
                "eval": task.spec.eval.to_dict(),
                "threshold": task.spec.threshold,
                "group": task.group,
                "random": dataclasses.asdict(task.random),
                "reference": dataclasses.asdict(task.reference),
                "algos": [a.label for a in task.spec.algos],
                "n_timesteps": {a.label: a.n_timesteps for a in task.spec.algos},
                "hyperparams_source": {a.label: a.hyperparams_source for a in task.spec.algos},
                "not_applicable": dict(task.not_applicable),
                "left_out": list(task.left_out),
            }
        return {
            "name": self.name,
            "algos": [{"label": label, "algo": algo} for label, algo in self.algos.items()],
            "seeds": list(self.seeds),
            "hyperparams_dir": str(self.hyperparams_dir),
            "tasks": tasks,
        }

    def cells(self) -> list[tuple[TaskSpec, Any]]:
        """Every (task, algo entry) that runs, in task order then spec order."""
        return [(task, entry) for task in self.tasks for entry in task.spec.algos]


def is_suite(raw: Any) -> bool:
    """Whether a spec as read from YAML is a suite (it has ``tasks``)."""
    return isinstance(raw, dict) and "tasks" in raw


def load_any_spec(path: str | Path) -> ComparisonSpec | SuiteSpec:
    """Read and validate a spec file: a suite if it has ``tasks``, else a single-env comparison spec.

    :raises UsageError: the file is missing, is not YAML, or does not validate.
    """
    raw = read_spec(path)
    if isinstance(raw, dict) and "suite" in raw and "trials" in raw:
        raise UsageError(f"{path} is a tuning spec (it names a suite and trials): run it with sb3-olpomdp tune")
    if is_suite(raw):
        return parse_suite(raw, base_dir=Path(path).parent)
    return parse_spec(raw, base_dir=Path(path).parent)


def _check_keys(where: str, mapping: dict[str, Any], required: tuple[str, ...], optional: tuple[str, ...]) -> None:
    for key in mapping:
        if key not in required + optional:
            raise UsageError(f"unknown key {where}{key!r} in spec; allowed: {', '.join(required + optional)}")
    for key in required:
        if key not in mapping:
            raise UsageError(f"missing key {where}{key!r} in spec; required: {', '.join(required)}")


def _entries(raw: Any) -> dict[str, dict[str, Any]]:
    """The suite's ``algos`` as label -> overrides (including ``algo`` when the label is not the algorithm)."""
    if isinstance(raw, list) and raw:
        for a in raw:
            if not isinstance(a, str):
                raise UsageError(f"spec key 'algos[]' must be str, got {type(a).__name__} {a!r}")
        return {a: {} for a in raw}
    if isinstance(raw, dict) and raw:
        out = {}
        for label, overrides in raw.items():
            if overrides is not None and not isinstance(overrides, dict):
                raise UsageError(f"spec key 'algos.{label}' must be a mapping of hyperparameters, got {overrides!r}")
            out[str(label)] = dict(overrides or {})
        return out
    raise UsageError(f"spec key 'algos' must be a non-empty list or mapping, got {raw!r}")


def cannot_run(algo: str, env: Any) -> str | None:
    """Why ``algo`` cannot act in ``env``'s action space, or ``None`` if it can.

    Decided by the algorithm itself: its constructor is called without building a model
    (``_init_setup_model=False``), so SB3's check of the env's action space against the algorithm's
    ``supported_action_spaces`` (an ``AssertionError``) is the one that runs.

    :param algo: the rl-zoo3 algorithm name
    :param env: the task's env (made with its kwargs)
    """
    from sb3_olpomdp.harness.zoo.commands import algo_class

    cls: Callable[..., object] = algo_class(algo)  # the concrete algorithms take _init_setup_model
    policy = next(iter(getattr(cls, "policy_aliases", {}).values()), None)
    if policy is None:  # pragma: no cover - every SB3 algorithm names its policies
        return None
    try:
        cls(policy, env, _init_setup_model=False, device="cpu")
    except AssertionError as err:
        message = str(err).strip().splitlines()[0] if str(err).strip() else f"it refuses {env.action_space}"
        return re.sub(r"<class '(?:[\w]+\.)*(\w+)'>", r"\1", message)
    except Exception:  # noqa: BLE001 - anything else is about hyperparameters: parse_spec names it
        return None
    return None


def _budgets(where: str, raw: Any, labels: list[str]) -> int | dict[str, int]:
    """A task's ``n_timesteps``: one int, or per label (``default`` for the others)."""
    if isinstance(raw, dict):
        unknown = sorted(set(raw) - set(labels) - {"default"})
        if unknown:
            raise UsageError(
                f"spec key {where!r} names {unknown[0]!r}, which is not one of its algos ({', '.join(labels)})"
            )
        missing = [label for label in labels if label not in raw and "default" not in raw]
        if missing:
            raise UsageError(f"spec key {where!r} has no budget for {missing[0]!r} (give it, or a 'default')")
        return {label: raw[label] if label in raw else raw["default"] for label in labels}
    return raw


def _task_algos(where: str, raw: Any, labels: list[str]) -> list[str]:
    if raw is None:
        return list(labels)
    if not isinstance(raw, list) or not raw or not all(isinstance(a, str) for a in raw):
        raise UsageError(f"spec key {where!r} must be a non-empty list of the suite's algos, got {raw!r}")
    unknown = [a for a in raw if a not in labels]
    if unknown:
        raise UsageError(f"spec key {where!r} names {unknown[0]!r}, which is not in 'algos' ({', '.join(labels)})")
    return [label for label in labels if label in raw]


def _task_eval(where: str, raw: Any, runnable: list[str], labels: list[str]) -> Any:
    """The task's ``eval`` for its own spec: a per-entry ``deterministic`` mapping may name any of the suite's
    algos (checked here) and keeps only the task's."""
    if not isinstance(raw, dict) or not isinstance(raw.get("deterministic"), dict):
        return raw
    try:
        parse_eval_mode(raw["deterministic"], runnable, known=labels)
    except UsageError as err:
        raise UsageError(f"{where}: {err}") from None
    kept = {k: v for k, v in raw["deterministic"].items() if k == "default" or k in runnable}
    return {**raw, "deterministic": kept}


def _parse_task(
    name: str, raw_task: Any, raw: dict[str, Any], entries: dict[str, dict], base_dir: Path | None
) -> TaskSpec:
    where = f"tasks.{name}"
    if not isinstance(name, str) or not TASK_NAME.match(name) or name in RESERVED_TASK_NAMES:
        raise UsageError(
            f"task name {name!r} must be a folder name: letters, digits, '_', '.', '-' (at most 64, not "
            f"{', '.join(RESERVED_TASK_NAMES)})"
        )
    if not isinstance(raw_task, dict):
        raise UsageError(f"spec key {where!r} must be a mapping (env, n_timesteps, threshold, reference ...)")
    _check_keys(f"{where}.", raw_task, TASK_KEYS_REQUIRED, TASK_KEYS_OPTIONAL)
    if "reference" not in raw_task:  # required too: its error says which forms it may take
        parse_reference(f"{where}.reference", None, "")
    if "eval" not in raw_task and "eval" not in raw:
        raise UsageError(f"missing key {where}.'eval' in spec (or a suite-wide 'eval')")
    import gymnasium as gym

    from sb3_olpomdp.harness.spec.envs import check_env_id

    env_id = check_env_id(raw_task["env"], f"{where}.env")
    env_kwargs = raw_task.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise UsageError(f"spec key {where + '.env_kwargs'!r} must be a mapping, got {env_kwargs!r}")
    try:
        env = gym.make(env_id, **env_kwargs)
    except Exception as err:  # noqa: BLE001 - any constructor error is the user's kwargs
        raise UsageError(
            f"spec key {where + '.env_kwargs'!r}: {env_id} cannot be made with {env_kwargs}: {err}"
        ) from None
    chosen = _task_algos(f"{where}.algos", raw_task.get("algos"), list(entries))
    not_applicable: dict[str, str] = {}
    try:
        for label in chosen:
            reason = cannot_run(str(entries[label].get("algo", label)), env)
            if reason is not None:
                not_applicable[label] = reason
    finally:
        env.close()
    runnable = [label for label in chosen if label not in not_applicable]
    if not runnable:
        raise UsageError(
            f"{where}: none of its algos can run on {env_id}: "
            + "; ".join(f"{label}: {why}" for label, why in not_applicable.items())
        )
    sub: dict[str, Any] = {
        "name": f"{raw['name']}.{name}",  # a name, not a path (the harness's names become folders)
        "env": env_id,
        "env_kwargs": env_kwargs,
        "eval_env_kwargs": raw_task.get("eval_env_kwargs") or {},
        "algos": {label: dict(entries[label]) for label in runnable},
        "seeds": raw["seeds"],
        "n_timesteps": _budgets(f"{where}.n_timesteps", raw_task["n_timesteps"], runnable),
        "eval": _task_eval(f"{where}.eval", raw_task.get("eval", raw.get("eval")), runnable, list(entries)),
        "threshold": raw_task["threshold"],
    }
    if raw.get("hyperparams") is not None:
        sub["hyperparams"] = raw["hyperparams"]
    engine = raw.get("engine") or {}
    if not isinstance(engine, dict):
        raise UsageError(f"spec key 'engine' must be a mapping algo -> sb3 | fused, got {engine!r}")
    if any(label in engine for label in runnable):
        sub["engine"] = {label: value for label, value in engine.items() if label in runnable}
    try:
        spec = parse_spec(sub, base_dir=base_dir)
    except UsageError as err:
        raise UsageError(f"{where}: {err}") from None
    group = raw_task.get("group", "")
    if not isinstance(group, str):
        raise UsageError(f"spec key {where + '.group'!r} must be a string, got {group!r}")
    return TaskSpec(
        name=name,
        spec=spec,
        random=parse_random(f"{where}.random", raw_task.get("random")),
        reference=parse_reference(f"{where}.reference", raw_task["reference"], env_id),
        not_applicable=not_applicable,
        left_out=tuple(label for label in entries if label not in chosen),
        group=group,
    )


def parse_suite(raw: Any, base_dir: Path | None = None) -> SuiteSpec:
    """Validate a suite spec already read from YAML.

    :param raw: the spec as read from YAML
    :param base_dir: resolves a relative ``hyperparams`` folder
    :raises UsageError: one line naming the key (and the task) and what is allowed
    """
    from sb3_olpomdp.harness.zoo.commands import known_algos

    if not isinstance(raw, dict):
        raise UsageError(f"a suite spec must be a YAML mapping with keys {', '.join(TOP_KEYS_REQUIRED)}")
    _check_keys("", raw, TOP_KEYS_REQUIRED, TOP_KEYS_OPTIONAL)
    if not isinstance(raw["name"], str) or not raw["name"]:
        raise UsageError(f"spec key 'name' must be a non-empty string, got {raw['name']!r}")
    tasks_raw = raw["tasks"]
    if not isinstance(tasks_raw, dict) or not tasks_raw:
        raise UsageError("spec key 'tasks' must be a non-empty mapping: task name -> {env, n_timesteps, ...}")
    entries = _entries(raw["algos"])
    algos = {}
    for label, overrides in entries.items():
        algo = overrides.get("algo", label)
        if not isinstance(algo, str) or algo not in known_algos(algo):
            raise UsageError(f"unknown algo {algo!r} in 'algos'; allowed: {', '.join(sorted(known_algos(None)))}")
        algos[label] = algo
    tasks = tuple(_parse_task(str(name), task, raw, entries, base_dir) for name, task in tasks_raw.items())
    first = tasks[0].spec
    return SuiteSpec(
        name=raw["name"],
        tasks=tasks,
        algos=algos,
        seeds=first.seeds,
        hyperparams_dir=first.hyperparams_dir,
        source=raw,
    )
