"""The comparison spec: a YAML file naming one env, the algorithms, seeds, budgets, evaluation and the
convergence threshold. :func:`load_spec` validates it and returns a :class:`ComparisonSpec`.

Example::

    name: quick
    env: URIS/TargetFollowingFixed-v0
    env_kwargs: {}
    eval_env_kwargs: {}                 # optional: overrides of env_kwargs for the evaluation env
    algos: [olpomdp, dqn, ppo]          # or a mapping name -> hyperparameter overrides
    seeds: 3                            # a count (0..n-1) or a list of ints
    n_timesteps: {olpomdp: 30000, dqn: 30000, ppo: 30000}   # or one int for all
    eval: {freq: 5000, n_episodes: 5, deterministic: true}   # or per entry: {default: false, dqn: true}
    threshold: -150
    hyperparams: zoo_configs            # optional folder of rl-zoo3 yml files (default: the shipped ones)
    engine: {olpomdp: fused}            # optional: algo -> sb3 | fused

Optional sections (see :mod:`~sb3_olpomdp.harness.spec.grid` and :mod:`~sb3_olpomdp.harness.spec.multirun`):
``grid`` (hyperparameters or env kwargs over lists of values: every cell of their product is its own entry,
labelled e.g. ``a1e-05_b0.999``), ``cells`` (overrides of single cells) and ``multirun`` (a cell is R runs
of OLPOMDP in one fused engine, the paper's experiment; see :file:`comparisons/paper.yml`).

An entry of ``algos`` may carry a label different from the algorithm: ``olpomdp_tuned: {algo: olpomdp,
learning_rate: 1.0e-3}`` runs OLPOMDP with the overrides and reports it as ``olpomdp_tuned``.
Every user error raises :class:`~sb3_olpomdp.errors.UsageError` with one line naming the key.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.checks import check_env_kwargs, check_hyperparameter_names, fused_available
from sb3_olpomdp.harness.spec.grid import Cell, apply_cell, parse_grid
from sb3_olpomdp.harness.spec.multirun import MultirunSpec, parse_multirun
from sb3_olpomdp.harness.spec.names import check_path_name
from sb3_olpomdp.harness.spec.seeds import check_seed, check_seed_count
from sb3_olpomdp.harness.spec.yaml_limits import read_yaml_file
from sb3_olpomdp.harness.zoo.hyperparams import find_section, normalize_kwargs, to_model_kwargs

__all__ = [
    "AlgoSpec",
    "ComparisonSpec",
    "EvalSpec",
    "check_hyperparameter_names",
    "fused_available",
    "load_spec",
    "parse_spec",
]

TOP_KEYS_REQUIRED = ("name", "env", "algos", "seeds", "n_timesteps", "eval", "threshold")
TOP_KEYS_OPTIONAL = ("env_kwargs", "eval_env_kwargs", "hyperparams", "engine", "grid", "cells", "multirun")
#: the required keys of a spec with a ``multirun`` section (its budget and curves are there)
MULTIRUN_KEYS_REQUIRED = ("name", "env", "algos", "seeds", "multirun")
EVAL_KEYS_REQUIRED = ("freq",)
EVAL_KEYS_OPTIONAL = ("n_episodes", "deterministic")
ENGINES = ("sb3", "fused")


@dataclass(frozen=True)
class EvalSpec:
    """Periodic evaluation on a separate env: every ``freq`` env steps, ``n_episodes`` episodes, with greedy
    (``deterministic``) or sampled actions.

    ``deterministic`` may differ per algo entry (``by_entry``): e.g. each learner's policy as the method defines it,
    greedy for a value method (DQN's exploration is a device of training) and sampled for a stochastic policy.
    """

    freq: int
    n_episodes: int = 5
    deterministic: bool = True
    #: entry label -> greedy or not, for the entries that differ from ``deterministic``
    by_entry: dict[str, bool] = field(default_factory=dict)

    def deterministic_for(self, entry: str) -> bool:
        """Whether the algo entry ``entry`` is evaluated with greedy actions."""
        return self.by_entry.get(entry, self.deterministic)

    def to_dict(self) -> dict[str, Any]:
        """The ``eval`` section as a spec writes it (``deterministic`` a bool, or a mapping with ``default``)."""
        mode: Any = {"default": self.deterministic, **self.by_entry} if self.by_entry else self.deterministic
        return {"freq": self.freq, "n_episodes": self.n_episodes, "deterministic": mode}


@dataclass(frozen=True)
class AlgoSpec:
    """One entry of ``algos``: the label runs are filed under, the rl-zoo3 algorithm, its hyperparameters."""

    label: str
    algo: str
    hyperparams: dict[str, Any]
    n_timesteps: int
    engine: str = "sb3"
    #: the grid cell's overrides of the spec's ``env_kwargs`` (its ``env_kwargs.<name>`` axes)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    #: the grid cell's name ("" without a grid)
    cell: str = ""
    #: independent runs of the cell in one fused engine (``multirun``; 1 otherwise)
    runs: int = 1
    #: where the hyperparameters came from: the rl-zoo3-format file and section, and the spec's overrides
    hyperparams_source: str = ""
    #: the ``algos`` entry the cell belongs to ("": the label is the entry)
    entry: str = ""


@dataclass(frozen=True)
class ComparisonSpec:
    """A validated comparison spec."""

    name: str
    env: str
    env_kwargs: dict[str, Any]
    algos: tuple[AlgoSpec, ...]
    seeds: tuple[int, ...]
    eval: EvalSpec
    threshold: float
    hyperparams_dir: Path
    #: overrides of ``env_kwargs`` for the evaluation env (e.g. ``{protocol: fixed}``: train from random starts,
    #: evaluate from the fixed corners); empty: the evaluation env is the training env
    eval_env_kwargs: dict[str, Any] = field(default_factory=dict)
    #: the ``multirun`` section (None: every (algo, seed) is one run evaluated every ``eval.freq`` steps)
    multirun: MultirunSpec | None = None
    #: the ``grid`` section as written (key -> values; empty without a grid)
    grid: dict[str, Any] = field(default_factory=dict)
    source: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON/YAML-friendly form (what ``compare`` stores as ``OUT/spec.yml`` for ``report``)."""
        out = dataclasses.asdict(self)
        out["eval"] = self.eval.to_dict()
        out["hyperparams_dir"] = str(self.hyperparams_dir)
        out.pop("source")
        return out


def _type_name(t: type | tuple[type, ...]) -> str:
    if isinstance(t, tuple):
        return " or ".join(x.__name__ for x in t)
    return t.__name__


def _check_type(key: str, value: Any, expected: type | tuple[type, ...]) -> Any:
    bad_bool = isinstance(value, bool) and bool not in (expected if isinstance(expected, tuple) else (expected,))
    if bad_bool or not isinstance(value, expected):
        raise UsageError(f"spec key {key!r} must be {_type_name(expected)}, got {type(value).__name__} {value!r}")
    return value


def _check_keys(where: str, mapping: dict[str, Any], required: tuple[str, ...], optional: tuple[str, ...]) -> None:
    for key in mapping:
        if key not in required and key not in optional:
            allowed = ", ".join(required + optional)
            raise UsageError(f"unknown key {where}{key!r} in spec; allowed: {allowed}")
    for key in required:
        if key not in mapping:
            raise UsageError(f"missing key {where}{key!r} in spec; required: {', '.join(required)}")


def _positive_int(key: str, value: Any) -> int:
    _check_type(key, value, int)
    if value <= 0:
        raise UsageError(f"spec key {key!r} must be a positive int, got {value!r}")
    return int(value)


def _check_finite(where: str, value: Any) -> None:
    """:class:`UsageError` naming the first NaN or infinite number anywhere in ``value``."""
    if isinstance(value, float) and not math.isfinite(value):
        raise UsageError(f"spec key {where!r} is {value!r}; numbers in a spec must be finite")
    if isinstance(value, dict):
        for key, item in value.items():
            _check_finite(f"{where}.{key}" if where else str(key), item)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _check_finite(f"{where}[{i}]", item)


def default_hyperparams_dir() -> Path:
    from sb3_olpomdp.harness.zoo.commands import zoo_configs_dir

    return zoo_configs_dir()


def _parse_env(raw: dict[str, Any], multirun: bool) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """The env id, its kwargs and the evaluation env's overrides (each made once: bad kwargs are spec errors)."""
    from sb3_olpomdp.harness.spec.envs import check_env_id

    env_id = check_env_id(_check_type("env", raw["env"], str))
    env_kwargs = _check_type("env_kwargs", raw.get("env_kwargs") or {}, dict)
    eval_env_kwargs = _check_type("eval_env_kwargs", raw.get("eval_env_kwargs") or {}, dict)
    checks = [("env_kwargs", env_kwargs)]
    if eval_env_kwargs:
        checks.append(("eval_env_kwargs", {**env_kwargs, **eval_env_kwargs}))
    for key, kwargs in checks:
        check_env_kwargs(key, env_id, kwargs)
    return env_id, dict(env_kwargs), dict(eval_env_kwargs)


def _parse_seeds(raw: Any) -> tuple[int, ...]:
    seeds_raw = _check_type("seeds", raw, (int, list))
    if isinstance(seeds_raw, int):
        return tuple(range(check_seed_count("spec key 'seeds'", _positive_int("seeds", seeds_raw))))
    if not seeds_raw:
        raise UsageError("spec key 'seeds' must not be empty")
    check_seed_count("spec key 'seeds'", len(seeds_raw))
    seeds = tuple(check_seed(f"spec key 'seeds[{i}]'", s) for i, s in enumerate(seeds_raw))
    if len(set(seeds)) != len(seeds):
        raise UsageError(f"spec key 'seeds' has duplicates: {list(seeds)}")
    return seeds


def _parse_eval(raw: Any, entries: list[str]) -> EvalSpec:
    ev = _check_type("eval", raw, dict)
    _check_keys("eval.", ev, EVAL_KEYS_REQUIRED, EVAL_KEYS_OPTIONAL)
    default, by_entry = parse_eval_mode(ev.get("deterministic", True), entries)
    return EvalSpec(
        freq=_positive_int("eval.freq", ev["freq"]),
        n_episodes=_positive_int("eval.n_episodes", ev.get("n_episodes", 5)),
        deterministic=default,
        by_entry=by_entry,
    )


def parse_eval_mode(raw: Any, entries: list[str], known: list[str] | None = None) -> tuple[bool, dict[str, bool]]:
    """``eval.deterministic``: a bool, or ``{default: BOOL, <entry>: BOOL, ...}``; returns ``(default, by entry)``.

    :param raw: the value as read
    :param entries: the spec's algo entries
    :param known: the entries a key may name (default: ``entries``; a suite's task allows all the suite's)
    :raises UsageError: not a bool, a value not a bool, or a key that names no entry
    """
    if isinstance(raw, bool):
        return raw, {}
    form = "true, false or a mapping {default: BOOL, <algo entry>: BOOL, ...}"
    if not isinstance(raw, dict):
        raise UsageError(f"spec key 'eval.deterministic' must be {form}, got {raw!r}")
    allowed = ["default", *(entries if known is None else known)]
    for key, value in raw.items():
        if key not in allowed:
            raise UsageError(f"spec key 'eval.deterministic.{key}' names no algo entry; allowed: {', '.join(allowed)}")
        if not isinstance(value, bool):
            raise UsageError(f"spec key 'eval.deterministic.{key}' must be true or false, got {value!r}")
    return raw.get("default", True), {k: v for k, v in raw.items() if k != "default"}


def _parse_hp_dir(raw: Any, base_dir: Path | None) -> Path:
    if raw is None:
        return default_hyperparams_dir()
    hp_dir = Path(_check_type("hyperparams", raw, str)).expanduser()
    if not hp_dir.is_absolute() and base_dir is not None and not hp_dir.is_dir():
        hp_dir = base_dir / hp_dir
    if not hp_dir.is_dir():
        raise UsageError(f"spec key 'hyperparams': folder {str(hp_dir)!r} does not exist")
    return hp_dir


def _parse_entries(raw: dict[str, Any]) -> tuple[dict[str, dict], Any, dict[str, Any]]:
    """The algo entries (label -> overrides), the raw budgets and the engines, cross-checked."""
    algos_raw = _check_type("algos", raw["algos"], (list, dict))
    if not algos_raw:
        raise UsageError("spec key 'algos' must not be empty")
    if isinstance(algos_raw, list):
        entries: dict[str, dict] = {_check_type("algos[]", a, str): {} for a in algos_raw}
    else:
        entries = {str(k): dict(_check_type(f"algos.{k}", v or {}, dict)) for k, v in algos_raw.items()}
    n_raw = _check_type("n_timesteps", raw["n_timesteps"], (int, dict)) if "n_timesteps" in raw else None
    engine_raw = _check_type("engine", raw.get("engine") or {}, dict)
    for key, mapping in (("engine", engine_raw), ("n_timesteps", n_raw if isinstance(n_raw, dict) else {})):
        for label in mapping:
            if label not in entries:
                raise UsageError(f"spec key {key!r} names {label!r}, which is not in 'algos' ({', '.join(entries)})")
    return entries, n_raw, engine_raw


def _engine_of(label: str, algo: str, engine_raw: dict[str, Any], multirun: MultirunSpec | None) -> str:
    engine = _check_type(f"engine.{label}", engine_raw.get(label, "fused" if multirun else "sb3"), str)
    if engine not in ENGINES:
        raise UsageError(f"spec key 'engine.{label}' must be one of {', '.join(ENGINES)}, got {engine!r}")
    if multirun is not None and engine != "fused":
        raise UsageError(f"spec key 'engine.{label}': a 'multirun' spec runs on engine 'fused', got {engine!r}")
    if engine == "fused":
        if algo != "olpomdp":
            raise UsageError(f"engine 'fused' runs only olpomdp, not {algo!r} (entry {label!r})")
        if not fused_available():
            raise UsageError(
                "engine 'fused' needs sb3_olpomdp.harness.run.fused.train_fused, which this install does not "
                "provide yet; use engine 'sb3'"
            )
    return engine


def _budget(label: str, n_raw: Any, multirun: MultirunSpec | None, env_kwargs: dict[str, Any]) -> int:
    if multirun is not None:
        from uris_auv.dynamics import EPISODE_STEPS

        return multirun.episodes * int(env_kwargs.get("max_episode_steps", EPISODE_STEPS))
    if isinstance(n_raw, dict):
        if label not in n_raw:
            raise UsageError(f"spec key 'n_timesteps' has no budget for {label!r}")
        return _positive_int(f"n_timesteps.{label}", n_raw[label])
    return _positive_int("n_timesteps", n_raw)


@dataclass(frozen=True)
class _Context:
    env_id: str
    env_kwargs: dict[str, Any]
    hp_dir: Path
    multirun: MultirunSpec | None
    n_raw: Any
    engine_raw: dict[str, Any]


def _cell_spec(ctx: _Context, entry: str, algo: str, overrides: dict, cell: Cell, n_entries: int) -> AlgoSpec:
    """The :class:`AlgoSpec` of one (algo entry, grid cell), validated."""
    label = entry if not cell.name else (cell.name if n_entries == 1 else f"{entry}_{cell.name}")
    where = f"{entry} (grid cell {cell.name})" if cell.name else label
    engine = _engine_of(entry, algo, ctx.engine_raw, ctx.multirun)
    hp, source = find_section(ctx.hp_dir, algo, ctx.env_id, label=entry)
    hp.update(overrides)
    if overrides:
        source += " + spec overrides: " + ", ".join(sorted(overrides))
    hp, cell_env, runs = apply_cell(label, hp, cell)
    if cell_env:
        check_env_kwargs(f"grid.env_kwargs (cell {cell.name})", ctx.env_id, {**ctx.env_kwargs, **cell_env})
    n_timesteps = _budget(entry, ctx.n_raw, ctx.multirun, {**ctx.env_kwargs, **cell_env})
    policy, n_envs, kwargs = to_model_kwargs(hp)  # validates the section
    check_hyperparameter_names(where, algo, engine, ctx.env_id, policy, kwargs)
    if ctx.multirun is not None:
        from sb3_olpomdp.harness.run.multirun import check_cell

        try:
            check_cell(ctx.env_id, {**ctx.env_kwargs, **cell_env}, hp)
        except (ValueError, TypeError) as err:
            raise UsageError(f"algos.{where}: {err}") from None
    if engine == "fused" and normalize_kwargs(hp) is not None:
        raise UsageError(f"engine 'fused' cannot run 'normalize' (entry {label!r}); use engine 'sb3'")
    if engine == "fused":
        from uris_auv.sensing import SENSING_DEFAULTS, sensing_kwargs

        if sensing := sensing_kwargs({**ctx.env_kwargs, **cell_env}):
            raise UsageError(
                f"engine 'fused' takes no sensing env_kwargs {list(SENSING_DEFAULTS)} (it simulates the paper's "
                f"exact observation), got {sensing} (entry {label!r}); use engine 'sb3'"
            )
    if algo == "olpomdp" and n_timesteps % n_envs:
        raise UsageError(f"n_timesteps for {label!r} ({n_timesteps}) must be a multiple of n_envs ({n_envs})")
    runs = runs or (ctx.multirun.runs if ctx.multirun is not None else 1)
    return AlgoSpec(
        label=label,
        algo=algo,
        hyperparams=hp,
        n_timesteps=n_timesteps,
        engine=engine,
        env_kwargs=cell_env,
        cell=cell.name,
        runs=runs,
        hyperparams_source=source,
        entry=entry,
    )


def _check_path_names(name: str, entries: dict[str, dict], cells: tuple[Cell, ...]) -> None:
    """The names that become folders (:mod:`~sb3_olpomdp.harness.spec.names`): the spec's (the default ``--out``
    is ``runs/<name>``), its entries' labels and its grid's cells'."""
    check_path_name("name", name)
    for label in entries:
        check_path_name("algos", label)
    for cell in cells:
        if cell.name:
            check_path_name("grid", cell.name)


def parse_spec(raw: Any, base_dir: Path | None = None) -> ComparisonSpec:
    """Validate a spec already read from YAML.

    :param raw: the spec as read from YAML
    :param base_dir: resolves a relative ``hyperparams`` folder
    :raises UsageError: one line naming the key and what is allowed
    """
    from sb3_olpomdp.harness.zoo.commands import known_algos
    from sb3_olpomdp.harness.zoo.dropin_envs import register_dropin_envs

    register_dropin_envs()
    if not isinstance(raw, dict):
        raise UsageError(
            f"a spec must be a YAML mapping with keys {', '.join(TOP_KEYS_REQUIRED)}, got {type(raw).__name__}"
        )
    multirun = parse_multirun(raw["multirun"], raw) if "multirun" in raw else None
    required = MULTIRUN_KEYS_REQUIRED if multirun is not None else TOP_KEYS_REQUIRED
    _check_keys("", raw, required, TOP_KEYS_OPTIONAL + tuple(k for k in TOP_KEYS_REQUIRED if k not in required))
    _check_finite("", raw)
    name = _check_type("name", raw["name"], str)
    env_id, env_kwargs, eval_env_kwargs = _parse_env(raw, multirun is not None)
    seeds = _parse_seeds(raw["seeds"])
    entries, n_raw, engine_raw = _parse_entries(raw)
    if multirun is None:
        eval_spec = _parse_eval(raw["eval"], list(entries))
        threshold = float(_check_type("threshold", raw["threshold"], (int, float)))
    else:  # the curves are bins of episodes; the summary's thresholds are fixed
        eval_spec, threshold = EvalSpec(freq=1, n_episodes=multirun.bin, deterministic=False), -150.0
    hp_dir = _parse_hp_dir(raw.get("hyperparams"), base_dir)
    cells = parse_grid(raw.get("grid"), raw.get("cells"), multirun is not None)
    _check_path_names(name, entries, cells)
    ctx = _Context(env_id, env_kwargs, hp_dir, multirun, n_raw, engine_raw)
    algo_specs = []
    for label, overrides in entries.items():
        algo = str(overrides.pop("algo", label))
        if algo not in known_algos(algo):
            raise UsageError(f"unknown algo {algo!r} in 'algos'; allowed: {', '.join(sorted(known_algos(algo)))}")
        algo_specs += [_cell_spec(ctx, label, algo, dict(overrides), cell, len(entries)) for cell in cells]
    for entry in algo_specs:  # a cell's label joins its entry's and its cell's names
        check_path_name("algos", entry.label)
    return ComparisonSpec(
        name=name,
        env=env_id,
        env_kwargs=env_kwargs,
        algos=tuple(algo_specs),
        seeds=seeds,
        eval=eval_spec,
        threshold=threshold,
        hyperparams_dir=hp_dir.resolve(),
        eval_env_kwargs=eval_env_kwargs,
        multirun=multirun,
        grid=dict(raw.get("grid") or {}),
        source=raw,
    )


def load_spec(path: str | Path) -> ComparisonSpec:
    """Read and validate a spec file.

    :raises UsageError: the file is missing, is not YAML (or not bounded YAML:
        :mod:`~sb3_olpomdp.harness.spec.yaml_limits`), or does not validate.
    """
    return parse_spec(read_spec(path), base_dir=Path(path).parent)


def read_spec(path: str | Path) -> Any:
    """A spec file as read from YAML, not yet validated (a comparison spec or a suite's).

    :raises UsageError: the file is missing or is not YAML.
    """
    path = Path(path)
    return read_yaml_file(path, "spec file")
