"""The normalising scores of a suite's tasks, measured before any run starts and kept in the output.

For each task, ``OUT/<task>/random_score.json`` holds a uniformly random policy's returns on the task's
evaluation env (``env_kwargs`` with ``eval_env_kwargs``), and ``OUT/<task>/reference_score.json`` the reference:
a given number, the env's ``reward_threshold``, an exact optimum, or a reference controller's returns measured
the same way. A file is reused (``compare --resume``, or a new ``compare`` on the same folder) when it was made
with the same settings; otherwise the score is measured again. Each episode is undiscounted; the first reset
is seeded with the score's ``seed`` (the random policy's action space too), the next ones continue the env's
generator.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.run.atomic import write_json_atomic
from sb3_olpomdp.harness.spec.references import CONTROLLERS, ScoreSpec

RANDOM_FILE = "random_score.json"
REFERENCE_FILE = "reference_score.json"
#: an episode of a measured score longer than this (an env without a time limit) is an error
MAX_EPISODE_STEPS = 100_000


def episode_returns(env: Any, act: Any, episodes: int, seed: int) -> np.ndarray:
    """Undiscounted return of each of ``episodes`` episodes acting with ``act(obs)``.

    :param env: a Gymnasium env
    :param act: observation -> action
    :param episodes: how many episodes
    :param seed: the seed of the first reset
    :raises ValueError: an episode that does not end within :data:`MAX_EPISODE_STEPS` steps
    """
    returns = np.zeros(int(episodes), dtype=np.float64)
    for i in range(int(episodes)):
        obs, _ = env.reset(seed=seed if i == 0 else None)
        total, steps, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs))
            total += float(reward)
            steps += 1
            done = terminated or truncated
            if steps >= MAX_EPISODE_STEPS and not done:
                raise ValueError(f"an episode did not end within {MAX_EPISODE_STEPS} steps (no time limit?)")
        returns[i] = total
    return returns


def _settings(score: ScoreSpec, env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    return json.loads(json.dumps({**dataclasses.asdict(score), "env": env_id, "env_kwargs": env_kwargs}, default=str))


def measure(score: ScoreSpec, env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The score's record: ``score`` (the mean return, or the given value) and how it was obtained.

    :param score: what to measure
    :param env_id: the task's env id
    :param env_kwargs: the task's evaluation env kwargs (``score.env_kwargs`` is applied on top)
    """
    import gymnasium as gym

    record: dict[str, Any] = {"settings": _settings(score, env_id, env_kwargs), "kind": score.kind}
    if not score.measured:
        return {**record, "score": float(score.value)}  # type: ignore[arg-type]
    kwargs = {**env_kwargs, **score.env_kwargs}
    env = gym.make(env_id, **kwargs)
    try:
        if score.kind == "random":
            env.action_space.seed(score.seed)
            act = lambda _obs: env.action_space.sample()  # noqa: E731
        else:
            controller = CONTROLLERS[score.name](env)
            act = lambda obs: controller.predict(obs, deterministic=True)[0]  # noqa: E731
        t0 = time.perf_counter()
        returns = episode_returns(env, act, score.episodes, score.seed)
    except ValueError as err:
        raise UsageError(f"the {score.describe()} cannot be scored on {env_id} with {kwargs}: {err}") from None
    finally:
        env.close()
    return {
        **record,
        "score": float(returns.mean()),
        "std": float(returns.std(ddof=1)) if len(returns) > 1 else 0.0,
        "episodes": int(len(returns)),
        "seconds": time.perf_counter() - t0,
        "returns": returns.tolist(),
    }


def _read(path: Path) -> dict[str, Any] | None:
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def task_scores(task: Any, task_dir: Path) -> dict[str, dict[str, Any]]:
    """``{"random": record, "reference": record}`` of a suite task: read from ``task_dir`` when made with the same
    settings, else measured (not written: see :func:`write_scores`).

    :param task: a :class:`~sb3_olpomdp.harness.spec.suite.TaskSpec`
    :param task_dir: ``OUT/<task>``
    :raises UsageError: a score that cannot be measured, or a reference not above the random score (the
        normalised score would be undefined or reversed)
    """
    env_kwargs = {**task.spec.env_kwargs, **task.spec.eval_env_kwargs}
    out = {}
    for key, score, name in (("random", task.random, RANDOM_FILE), ("reference", task.reference, REFERENCE_FILE)):
        stored = _read(Path(task_dir) / name)
        if stored is not None and stored.get("settings") == _settings(score, task.spec.env, env_kwargs):
            out[key] = stored
        else:
            out[key] = measure(score, task.spec.env, env_kwargs)
    random, reference = out["random"]["score"], out["reference"]["score"]
    if not reference > random:
        raise UsageError(
            f"tasks.{task.name}: the reference score ({task.reference.describe()}: {reference:g}) must be above the "
            f"random policy's ({random:g}), or (score - random) / (reference - random) is not a normalised score"
        )
    return out


def write_scores(task_dir: Path, scores: dict[str, dict[str, Any]]) -> None:
    """Write ``random_score.json`` and ``reference_score.json`` (atomically)."""
    write_json_atomic(Path(task_dir) / RANDOM_FILE, scores["random"])
    write_json_atomic(Path(task_dir) / REFERENCE_FILE, scores["reference"])
