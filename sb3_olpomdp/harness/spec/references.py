"""The scores that normalise a task of a suite: a random policy's mean return (measured by the harness) and a
reference -- a number, the env's registered ``reward_threshold``, a known optimum, or a reference controller
scored by the harness.

Optima and controllers are looked up by name in :data:`OPTIMA` and :data:`CONTROLLERS` only: a spec is data,
and a name in it never imports anything else. Each entry says what it is; add one here to allow it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from sb3_olpomdp.errors import UsageError

#: episodes a random policy or a controller is scored over when the spec does not say
DEFAULT_EPISODES = 100


def _short_corridor_optimum() -> float:
    from aliased_tasks import short_corridor_optimum

    return float(short_corridor_optimum()[1])


def _gridworld_optimum() -> float:
    from aliased_tasks import gridworld_optimum

    return float(gridworld_optimum()[1])


def _uniform_return(task: str, env_id: str) -> float:
    import gymnasium as gym
    import numpy as np
    from aliased_tasks import memoryless_return
    from aliased_tasks.optimum import TASKS

    n_observations, n_actions = TASKS[task]
    policy = np.full((n_observations, n_actions), 1.0 / n_actions)
    return float(memoryless_return(task, policy, horizon=gym.spec(env_id).max_episode_steps))


#: task name -> the exact expected return of the uniformly random policy within the registered time limit (where
#: it is known exactly; a Monte Carlo mean can land on the wrong side of a near-random optimum)
RANDOM_RETURNS: dict[str, Callable[[], float]] = {
    "aliased_tasks.short_corridor": lambda: _uniform_return("short_corridor", "Aliased/ShortCorridor-v0"),
    "aliased_tasks.gridworld": lambda: _uniform_return("gridworld", "Aliased/Gridworld-v0"),
}


def _best_deterministic_return(task: str, env_id: str) -> float:
    import itertools

    import gymnasium as gym
    import numpy as np
    from aliased_tasks import memoryless_return
    from aliased_tasks.optimum import TASKS

    n_observations, n_actions = TASKS[task]
    horizon = gym.spec(env_id).max_episode_steps
    choices = itertools.product(range(n_actions), repeat=n_observations)
    return max(float(memoryless_return(task, np.eye(n_actions)[list(c)], horizon=horizon)) for c in choices)


#: task name -> the exact expected return of the best deterministic memoryless policy within the registered time
#: limit (every greedy policy of a memoryless value method is one of these): a lower anchor for an aliased task on
#: which the random policy is nearly optimal (the short corridor: random -12, optimum -11.66, deterministic -500)
DETERMINISTIC_RETURNS: dict[str, Callable[[], float]] = {
    "aliased_tasks.short_corridor_best_deterministic": lambda: _best_deterministic_return(
        "short_corridor", "Aliased/ShortCorridor-v0"
    ),
    "aliased_tasks.gridworld_best_deterministic": lambda: _best_deterministic_return(
        "gridworld", "Aliased/Gridworld-v0"
    ),
}

#: optimum name -> the expected return of the best policy of its task (exact)
OPTIMA: dict[str, Callable[[], float]] = {
    "aliased_tasks.short_corridor_optimum": _short_corridor_optimum,
    "aliased_tasks.gridworld_optimum": _gridworld_optimum,
}


def _pursuit_controller(env: Any) -> Any:
    """URIS's :class:`~uris_auv.controllers.PursuitController` set up for ``env``'s action set."""
    from gymnasium import spaces
    from uris_auv.controllers import PursuitController

    unwrapped = env.unwrapped
    return PursuitController(
        continuous=isinstance(env.action_space, spaces.Box), actions=getattr(unwrapped, "actions", "single")
    )


#: controller name -> a factory taking the (evaluation) env and returning an object with SB3's ``predict``
CONTROLLERS: dict[str, Callable[[Any], Any]] = {
    "uris_auv.controllers.PursuitController": _pursuit_controller,
}


@dataclass(frozen=True)
class ScoreSpec:
    """How one normalising score of a task is obtained.

    ``kind`` is ``random`` (a uniformly random policy, measured), ``random_exact`` (its exact expected return,
    :data:`RANDOM_RETURNS`), ``deterministic_exact`` (the best deterministic memoryless policy's, exact:
    :data:`DETERMINISTIC_RETURNS`), ``number`` (given), ``reward_threshold`` (the env's registered solved threshold),
    ``optimum`` (:data:`OPTIMA`) or ``controller`` (:data:`CONTROLLERS`, measured). ``value`` is known at parse
    time for every kind but the measured ones.
    """

    kind: str
    value: float | None = None
    name: str = ""
    episodes: int = DEFAULT_EPISODES
    seed: int = 0
    #: overrides of the task's evaluation env kwargs for measuring (e.g. the controller on full sensing)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    note: str = ""

    @property
    def measured(self) -> bool:
        """Whether the harness measures it (``random``, ``controller``)."""
        return self.kind in ("random", "controller")

    def describe(self) -> str:
        """One phrase for tables: ``random policy (100 episodes)``, ``PursuitController``, ``reward_threshold``."""
        if self.kind == "random":
            return f"random policy ({self.episodes} episodes)"
        if self.kind == "random_exact":
            return "random policy (exact expected return)"
        if self.kind == "deterministic_exact":
            return "best deterministic memoryless policy (exact expected return)"
        if self.kind == "controller":
            return f"{self.name.rsplit('.', 1)[-1]} ({self.episodes} episodes)"
        if self.kind == "optimum":
            return f"optimum {self.name.rsplit('.', 1)[-1]}"
        return self.kind if self.kind == "reward_threshold" else (self.note or "given")


_SCORE_KEYS = ("episodes", "seed", "env_kwargs")


def _positive(where: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise UsageError(f"spec key {where!r} must be a positive int, got {value!r}")
    return int(value)


def _measure_options(where: str, raw: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if "episodes" in raw:
        out["episodes"] = _positive(f"{where}.episodes", raw["episodes"])
    if "seed" in raw:
        seed = raw["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
            raise UsageError(f"spec key {where + '.seed'!r} must be an int in [0, 2**31), got {seed!r}")
        out["seed"] = seed
    if "env_kwargs" in raw:
        if not isinstance(raw["env_kwargs"], dict):
            raise UsageError(f"spec key {where + '.env_kwargs'!r} must be a mapping, got {raw['env_kwargs']!r}")
        out["env_kwargs"] = dict(raw["env_kwargs"])
    return out


def parse_random(where: str, raw: Any) -> ScoreSpec:
    """The task's ``random:`` entry (optional), the lower anchor of its normalisation: ``{episodes: N, seed: S}``
    (a uniformly random policy, measured), or ``{exact: NAME}``: the uniformly random policy's exact expected return
    (:data:`RANDOM_RETURNS`) or the best deterministic memoryless policy's (:data:`DETERMINISTIC_RETURNS`).

    :param where: the spec key (``tasks.<name>.random``)
    :param raw: the entry as read (``None``: the defaults)
    """
    raw = {} if raw is None else raw
    if not isinstance(raw, dict):
        raise UsageError(f"spec key {where!r} must be a mapping like {{episodes: 100}}, got {raw!r}")
    if "exact" in raw:
        _only(where, raw, ("exact",))
        table = {**RANDOM_RETURNS, **DETERMINISTIC_RETURNS}
        name = _allowed(f"{where}.exact", raw["exact"], table)
        try:
            value = table[name]()
        except ImportError as err:
            raise UsageError(f"spec key {where + '.exact'!r}: {name} needs a package that is missing: {err}") from None
        kind = "random_exact" if name in RANDOM_RETURNS else "deterministic_exact"
        return ScoreSpec(kind=kind, value=value, name=name)
    unknown = sorted(set(raw) - {"episodes", "seed"})
    if unknown:
        raise UsageError(f"unknown key {where}.{unknown[0]!r} in spec; allowed: episodes, seed (or exact)")
    return ScoreSpec(kind="random", **_measure_options(where, raw))


def parse_reference(where: str, raw: Any, env_id: str) -> ScoreSpec:
    """The task's ``reference:`` entry: a number, ``reward_threshold``, ``{score: X, note: TEXT}``,
    ``{optimum: NAME}`` or ``{controller: NAME, episodes: N, seed: S, env_kwargs: {...}}``.

    :param where: the spec key (``tasks.<name>.reference``)
    :param raw: the entry as read
    :param env_id: the task's env id (for ``reward_threshold``)
    :raises UsageError: a missing or unknown form, or a name not in the allow-lists
    """
    forms = "a number, 'reward_threshold', {score: X, note: TEXT}, {optimum: NAME} or {controller: NAME, episodes: N}"
    if raw is None:
        raise UsageError(
            f"missing key {where!r} in spec: a task needs the reference score that normalises it ({forms})"
        )
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        return ScoreSpec(kind="number", value=float(raw))
    if raw == "reward_threshold":
        return ScoreSpec(kind="reward_threshold", value=_reward_threshold(where, env_id))
    if not isinstance(raw, dict) or len({"score", "optimum", "controller"} & set(raw)) != 1:
        raise UsageError(f"spec key {where!r} must be {forms}, got {raw!r}")
    if "score" in raw:
        _only(where, raw, ("score", "note"))
        score = raw["score"]
        if isinstance(score, bool) or not isinstance(score, (int, float)):
            raise UsageError(f"spec key {where + '.score'!r} must be a number, got {score!r}")
        return ScoreSpec(kind="number", value=float(score), note=str(raw.get("note", "")))
    if "optimum" in raw:
        _only(where, raw, ("optimum",))
        name = _allowed(f"{where}.optimum", raw["optimum"], OPTIMA)
        try:
            value = OPTIMA[name]()
        except ImportError as err:
            raise UsageError(
                f"spec key {where + '.optimum'!r}: {name} needs a package that is missing: {err}"
            ) from None
        return ScoreSpec(kind="optimum", value=value, name=name)
    _only(where, raw, ("controller", *_SCORE_KEYS))
    name = _allowed(f"{where}.controller", raw["controller"], CONTROLLERS)
    return ScoreSpec(kind="controller", name=name, **_measure_options(where, raw))


def _only(where: str, raw: dict[str, Any], allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(raw) - set(allowed))
    if unknown:
        raise UsageError(f"unknown key {where}.{unknown[0]!r} in spec; allowed: {', '.join(allowed)}")


def _allowed(where: str, name: Any, table: dict[str, Any]) -> str:
    if not isinstance(name, str) or name not in table:
        raise UsageError(f"spec key {where!r}: {name!r} is not one of the allowed names: {', '.join(sorted(table))}")
    return name


def _reward_threshold(where: str, env_id: str) -> float:
    import gymnasium as gym

    from sb3_olpomdp.harness.spec.envs import registered_id

    threshold = gym.spec(registered_id(env_id)).reward_threshold
    if threshold is None:
        raise UsageError(
            f"spec key {where!r}: {env_id} registers no reward_threshold; give the reference score as a number"
        )
    return float(threshold)
