"""One (algo, seed) run of a comparison: train on the spec's env, evaluate on a separate env every
``eval.freq`` env steps, log to TensorBoard under ``OUT/<label>/seed-<k>/`` and write ``result.json``
atomically.

Evaluation scalars (TensorBoard, ``step`` = env steps so far; also logged at step 0 and at the end):

* ``eval/mean_reward``, ``eval/std_reward`` over ``eval.n_episodes`` episodes;
* ``eval/elapsed_seconds``: wall-clock seconds since learning started (training and the evaluations so far
  included; imports, env and model construction and the fused engine's compilation are not: they are
  ``startup_seconds`` in ``result.json``);
* ``eval/eval_seconds``: of which spent in evaluations (subtract it for training-only time).

``result.json`` also records ``settings_hash`` (a hash of the run's own settings, see
:meth:`RunTask.settings_hash`: ``compare --resume`` keeps a finished run only if it matches), ``last_eval_step``
and ``cpu``, the machine it ran on (:func:`~sb3_olpomdp.harness.run.machine.cpu_name`: wall-clock seconds compare
only within one machine); a run ended by SIGTERM/SIGINT records ``status: interrupted``.

Run as ``python -m sb3_olpomdp.harness.run.runner TASK.json`` (what both backends do: one process per run), or
call :func:`run_task` in-process.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import sys
import threading
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, cast

from sb3_olpomdp.harness.run.atomic import write_json_atomic, write_text_atomic
from sb3_olpomdp.harness.run.interrupts import SweepInterrupted, stop_on_signals
from sb3_olpomdp.harness.run.machine import cpu_name

__all__ = ["RunTask", "read_result", "run_task", "write_json_atomic", "write_text_atomic"]

RESULT_FILE = "result.json"
TASK_FILE = "task.json"
#: a multi-run cell's checkpoint while it is trained (kept by :func:`clear_run_dir`)
CHECKPOINT_FILE = "cell.partial.npz"
#: environment variable with the ``time.time()`` at which a backend launched the run process, so that
#: ``startup_seconds`` counts the interpreter's start and the imports too
LAUNCHED_AT = "SB3_OLPOMDP_LAUNCHED_AT"


@dataclass
class RunTask:
    """Everything one run needs (JSON-serialisable, so it crosses process and Ray boundaries)."""

    label: str
    algo: str
    seed: int
    env: str
    env_kwargs: dict[str, Any]
    hyperparams: dict[str, Any]
    n_timesteps: int
    eval_freq: int
    n_eval_episodes: int
    deterministic: bool
    run_dir: str
    engine: str = "sb3"
    extra: dict[str, Any] = field(default_factory=dict)
    #: overrides of ``env_kwargs`` for the evaluation env (the spec's ``eval_env_kwargs``)
    eval_env_kwargs: dict[str, Any] = field(default_factory=dict)
    #: how the run is executed without changing its numbers (a multi-run cell's ``chunk``, ``checkpoint_seconds``,
    #: numba ``threads``): not part of :meth:`settings_hash`, and ``--resume`` does not compare it
    runtime: dict[str, Any] = field(default_factory=dict)

    def settings_hash(self) -> str:
        """SHA-256 (first 16 hex digits) of every setting that shapes the run (all fields but ``run_dir`` and
        ``runtime``)."""
        settings = {k: v for k, v in asdict(self).items() if k not in ("run_dir", "runtime")}
        return hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode()).hexdigest()[:16]


def run_dir_for(out: Path, label: str, seed: int) -> Path:
    """``OUT/<label>/seed-<seed>``."""
    return Path(out) / label / f"seed-{seed}"


def read_result(run_dir: Path) -> dict[str, Any] | None:
    """The run's ``result.json`` (``None`` if absent, unreadable or not a JSON object)."""
    try:
        with open(Path(run_dir) / RESULT_FILE) as f:
            result = json.load(f)
    except (OSError, ValueError, RecursionError):  # RecursionError: nesting deeper than json's parser goes
        return None
    return result if isinstance(result, dict) else None


def _make_eval_callback(eval_env: Any, task: RunTask):  # noqa: ANN202
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import sync_envs_normalization

    class TimedEvalCallback(BaseCallback):
        """Evaluate every ``eval_freq`` env steps (and at 0 and at the end), logging ``eval/*`` scalars."""

        def __init__(self) -> None:
            super().__init__(verbose=0)
            self.last_eval_step: int | None = None
            self.eval_seconds = 0.0
            self.last_mean: float | None = None
            #: ``perf_counter()`` when learning started: the clock of ``eval/elapsed_seconds``
            self.t0: float | None = None

        def _evaluate(self) -> None:
            t = time.perf_counter()
            if self.model.get_vec_normalize_env() is not None:  # evaluate with the current obs statistics
                sync_envs_normalization(self.training_env, eval_env)
            mean, std = cast(  # the (mean, std) pair: return_episode_rewards is left False
                "tuple[float, float]",
                evaluate_policy(
                    self.model,
                    eval_env,
                    n_eval_episodes=task.n_eval_episodes,
                    deterministic=task.deterministic,
                    warn=False,
                ),
            )
            self.eval_seconds += time.perf_counter() - t
            self.last_eval_step = self.num_timesteps
            self.last_mean = float(mean)
            self.logger.record("eval/mean_reward", float(mean))
            self.logger.record("eval/std_reward", float(std))
            assert self.t0 is not None, "_on_training_start sets t0 before the first evaluation"
            self.logger.record("eval/elapsed_seconds", time.perf_counter() - self.t0)
            self.logger.record("eval/eval_seconds", self.eval_seconds)
            self.logger.dump(self.num_timesteps)

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()
            self._evaluate()

        def _on_step(self) -> bool:
            assert self.last_eval_step is not None
            if self.num_timesteps - self.last_eval_step >= task.eval_freq:
                self._evaluate()
            return True

        def _on_training_end(self) -> None:
            if self.last_eval_step != self.num_timesteps:
                self._evaluate()

    return TimedEvalCallback()


def _train_sb3(task: RunTask, t_start: float) -> dict[str, Any]:
    import torch as th

    th.set_num_threads(1)
    model, env, eval_env, normalize = make_sb3_model(task)
    callback = _make_eval_callback(eval_env, task)
    model.learn(task.n_timesteps, callback=callback, tb_log_name="tb", progress_bar=False)
    model.save(Path(task.run_dir) / "model.zip")
    if normalize is not None:
        env.save(str(Path(task.run_dir) / "vecnormalize.pkl"))
    return {
        "final_mean_reward": callback.last_mean,
        "eval_seconds": callback.eval_seconds,
        "startup_seconds": callback.t0 - t_start,
        "last_eval_step": callback.last_eval_step,
    }


def make_sb3_model(task: RunTask) -> tuple[Any, Any, Any, dict[str, Any] | None]:
    """The run's model, training env, evaluation env and ``VecNormalize`` kwargs (``None``: none), as the run
    makes them (``compare --plan`` calibrates on the same).

    :param task: the run
    """
    import gymnasium as gym
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from sb3_olpomdp.harness.spec.envs import import_gym_packages, register_project_envs
    from sb3_olpomdp.harness.zoo.commands import algo_class
    from sb3_olpomdp.harness.zoo.hyperparams import normalize_kwargs, to_model_kwargs

    register_project_envs()
    import_gym_packages(task.runtime.get("gym_packages"))
    policy, n_envs, kwargs = to_model_kwargs(task.hyperparams)
    normalize = normalize_kwargs(task.hyperparams)
    env_kwargs = dict(task.env_kwargs)
    if "render_mode" not in env_kwargs and "rgb_array" not in _render_modes(task.env):
        env_kwargs["render_mode"] = None  # make_vec_env asks for rgb_array, which such an env refuses
    env = make_vec_env(task.env, n_envs=n_envs, seed=task.seed, env_kwargs=env_kwargs)
    monitor = Monitor(gym.make(task.env, **{**task.env_kwargs, **task.eval_env_kwargs}))
    monitor.reset(seed=task.seed + 10_000)
    eval_env: Monitor | VecNormalize = monitor
    if normalize is not None:  # rl-zoo3's `normalize`: VecNormalize on the training env, synced to eval
        env = VecNormalize(env, **normalize)
        eval_env = VecNormalize(DummyVecEnv([lambda: monitor]), training=False, norm_reward=False)
        eval_env.seed(task.seed + 10_000)
    cls = algo_class(task.algo)
    model = cls(policy, env, seed=task.seed, tensorboard_log=task.run_dir, verbose=0, device="cpu", **kwargs)
    return model, env, eval_env, normalize


def _render_modes(env_id: str) -> list[str]:
    """The render modes the env's class declares (all are assumed for an entry point that is a function)."""
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    from sb3_olpomdp.harness.spec.envs import registered_id

    entry_point = gym.spec(registered_id(env_id)).entry_point
    creator = load_env_creator(entry_point) if isinstance(entry_point, str) else entry_point
    metadata = getattr(creator, "metadata", None)
    return list(metadata.get("render_modes", [])) if isinstance(metadata, dict) else ["rgb_array"]


def _train_fused(task: RunTask, t_start: float) -> dict[str, Any]:
    from sb3_olpomdp.harness.run.fused import train_fused

    if task.extra.get("multirun"):  # a multi-run cell: R runs in one engine (harness.multirun)
        from sb3_olpomdp.harness.run.multirun import train_cell

        return train_cell(task, t_start)
    from sb3_olpomdp.harness.zoo.hyperparams import normalize_kwargs, to_model_kwargs

    policy, n_envs, kwargs = to_model_kwargs(task.hyperparams)  # policy_kwargs strings -> dicts
    if normalize_kwargs(task.hyperparams) is not None:
        raise ValueError("engine 'fused' feeds the paper's raw observations; it cannot run 'normalize'")
    if n_envs != 1:
        raise ValueError(f"engine 'fused' trains one env per run, got n_envs={n_envs}")
    t_call = time.perf_counter()
    result = dict(
        train_fused(
            task.env,
            task.env_kwargs,
            {"policy": policy, **kwargs},
            task.seed,
            task.n_timesteps,
            task.eval_freq,
            task.n_eval_episodes,
            task.deterministic,
            task.run_dir,
            eval_env_kwargs=task.eval_env_kwargs,
        )
        or {}
    )
    result["startup_seconds"] = t_call - t_start + float(result.get("startup_seconds", 0.0))  # + compile
    return result


def run_task(task: RunTask | dict[str, Any]) -> dict[str, Any]:
    """Run one (algo, seed), write ``result.json`` atomically and return it. Never raises for a failed run:
    the error is recorded with ``status: failed``."""
    if isinstance(task, dict):
        task = RunTask(**task)
    run_dir = Path(task.run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    write_json_atomic(run_dir / TASK_FILE, asdict(task))
    started = time.time()
    t_start = time.perf_counter()
    result: dict[str, Any] = {
        "label": task.label,
        "algo": task.algo,
        "seed": task.seed,
        "env": task.env,
        "engine": task.engine,
        "n_timesteps": task.n_timesteps,
        "started_at": started,
        "pid": os.getpid(),
        "settings_hash": task.settings_hash(),
        "cpu": cpu_name(),
    }
    interrupted = None
    try:
        extra = (_train_fused if task.engine == "fused" else _train_sb3)(task, t_start)
        result.update(extra)
        result.update(status="ok", error=None)
    except SweepInterrupted as err:  # SIGTERM/SIGINT: recorded as interrupted (--resume reruns it), then re-raised
        interrupted = err
        result.update(status="interrupted", error=f"interrupted by {err}")
    except Exception as err:  # noqa: BLE001 - a failed run is recorded, the sweep goes on
        result.update(status="failed", error=f"{type(err).__name__}: {err}", traceback=traceback.format_exc())
    if "startup_seconds" in result:  # + the process start and imports before run_task, when a backend says
        result["startup_seconds"] += max(0.0, started - float(os.environ.get(LAUNCHED_AT, started)))
    result["finished_at"] = time.time()
    result["wall_seconds"] = time.perf_counter() - t_start
    write_json_atomic(run_dir / RESULT_FILE, result)
    if interrupted is not None:
        raise interrupted
    return result


def clear_run_dir(run_dir: Path, root: Path | None = None) -> None:
    """Remove a previous attempt's files so a rerun does not mix event files of two attempts; a multi-run
    cell's checkpoint (:data:`CHECKPOINT_FILE`) stays, for the rerun to resume (only if it is of the same setting).

    :param run_dir: the run's folder
    :param root: the folder it must be inside, symlinks resolved (``--out``)
    :raises UsageError: ``run_dir`` is not a run folder (``seed-<k>``) or not inside ``root``
    """
    run_dir = Path(run_dir)
    if not run_dir.exists():
        return
    _check_removable(run_dir, root)
    if not (run_dir / CHECKPOINT_FILE).exists():
        shutil.rmtree(run_dir)
        return
    for path in run_dir.iterdir():
        if path.name != CHECKPOINT_FILE:
            shutil.rmtree(path) if path.is_dir() else path.unlink()


def _check_removable(run_dir: Path, root: Path | None) -> None:
    """:class:`UsageError` unless ``run_dir`` resolves to a ``seed-<k>`` folder strictly inside ``root``."""
    from sb3_olpomdp.errors import UsageError

    resolved = run_dir.resolve()
    name = resolved.name
    is_run_dir = name.startswith("seed-") and name[len("seed-") :].isdigit()
    if root is not None:
        root_resolved = Path(root).resolve()
        is_run_dir = is_run_dir and root_resolved in resolved.parents
    if not is_run_dir:
        where = f" inside {str(root)!r}" if root is not None else ""
        raise UsageError(f"refusing to clear {str(run_dir)!r} (resolves to {str(resolved)!r}): not a run folder{where}")


def _stop_when_orphaned(interval: float = 0.5) -> None:
    """Send this process SIGTERM once its parent is gone (e.g. a ``compare`` or Ray worker that was killed),
    so an orphaned run never keeps writing into OUT."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="orphan-watchdog", daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    """``python -m sb3_olpomdp.harness.run.runner TASK.json``: exit 0 if the run succeeded, 1 if it failed,
    128 + the signal number if SIGINT/SIGTERM interrupted it."""
    args = sys.argv[1:] if argv is None else argv
    with open(args[0]) as f:
        task = RunTask(**json.load(f))
    _stop_when_orphaned()
    try:
        with stop_on_signals():
            result = run_task(task)
    except SweepInterrupted as err:
        print(f"run {task.label}/seed-{task.seed} interrupted by {err}", file=sys.stderr)
        return err.exit_code
    if result["status"] != "ok":
        print(result.get("traceback", result["error"]), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
