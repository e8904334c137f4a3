"""One multi-run cell (a task of the runner): R independent OLPOMDP runs of one setting in one fused engine.

Run r is seeded by ``SeedSequence(seed).spawn(R)[r]`` (:class:`~sb3_olpomdp.fused.FusedOLPOMDP`). Every
``bin`` training episodes give one curve point per run (the mean return of the bin), or, with ``eval_protocol``,
every ``eval_every`` training episodes the current policies play ``bin`` fresh episodes of that protocol (no
learning) whose mean is the point. Written in the run's folder:

* ``cell.npz`` -- ``binned`` (R, points), ``theta`` (R, n_params), ``meta`` (JSON: the setting, as
  ``reproduce`` has always recorded it, plus ``seconds`` and ``env_steps``);
* ``cell.partial.npz`` while the cell is trained -- the engine's whole state and the points so far, written
  (atomically) at most every ``checkpoint_seconds``, when SIGINT/SIGTERM stops the cell (between two engine
  calls) and after the last call; a checkpoint of the same setting is resumed: an interrupted cell ends
  with the same numbers as an uninterrupted one;
* TensorBoard scalars ``reproduce/mean_return``, ``reproduce/std_return`` (step = training episodes) and
  ``result.json`` (the runner's).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sb3_olpomdp.fused import EngineConfig, FusedOLPOMDP, evaluate
from sb3_olpomdp.harness.run.atomic import write_npz_atomic
from sb3_olpomdp.harness.run.fused import engine_config
from sb3_olpomdp.harness.run.interrupts import SweepInterrupted, check, deferred
from sb3_olpomdp.harness.run.runner import CHECKPOINT_FILE, RunTask

CELL_FILE = "cell.npz"
PARTIAL_FILE = CHECKPOINT_FILE
#: env kwargs that are not model coefficients (the rest of ``env_kwargs`` overrides coefficients)
_ENV_OPTIONS = ("protocol", "continuous", "max_episode_steps", "actions", "coefficients")


def cell_config(task: RunTask) -> EngineConfig:
    """The fused engine's configuration of a multi-run task (validated by :func:`.fused.engine_config`).

    :param task: a multi-run task (``extra["multirun"]``)
    """
    return _config(task.env, task.env_kwargs, task.hyperparams)


def _config(env_id: str, env_kwargs: dict[str, Any], hyperparams: dict[str, Any]) -> EngineConfig:
    from sb3_olpomdp.harness.zoo.hyperparams import to_model_kwargs

    policy, _, kwargs = to_model_kwargs(hyperparams)
    return engine_config(env_id, env_kwargs, {"policy": policy, **kwargs})


def check_cell(env_id: str, env_kwargs: dict[str, Any], hyperparams: dict[str, Any]) -> None:
    """``ValueError`` (naming the option and what is allowed) unless the fused engine takes the cell's options:
    a spec's error before any cell starts.

    :param env_id: the spec's env
    :param env_kwargs: the cell's env kwargs
    :param hyperparams: the cell's hyperparameters
    """
    FusedOLPOMDP.from_config(_config(env_id, env_kwargs, hyperparams), 1, 0)


def _coefficients(env_kwargs: dict[str, Any]) -> dict[str, Any] | None:
    """The model coefficients the env kwargs set (``coefficients`` and any coefficient given by name)."""
    coefs = {**(env_kwargs.get("coefficients") or {})}
    coefs.update({k: v for k, v in env_kwargs.items() if k not in _ENV_OPTIONS})
    return coefs or None


def cell_meta(task: RunTask, config: EngineConfig | None = None) -> dict[str, Any]:
    """The setting's identity, as ``settings/<setting>.npz`` records it: alpha, beta, runs, episodes, protocol,
    seed, bin, net_arch and the options that differ from the paper's algorithm (``reproduce.variant_meta``).

    :param task: a multi-run task
    :param config: its :func:`cell_config` (computed if not given)
    """
    from sb3_olpomdp.harness.run.reproduce_args import options_variant, variant_meta

    config = cell_config(task) if config is None else config
    options, settings = config.options, task.extra["multirun"]
    found = options_variant(options, config.task.actions, _coefficients(task.env_kwargs))
    found |= {"eval_protocol": settings["eval_protocol"], "eval_every": settings["eval_every"]}
    return {
        "alpha": options.learning_rate,
        "beta": options.beta,
        "runs": int(settings["runs"]),
        "episodes": int(settings["episodes"]),
        "protocol": config.task.protocol,
        "seed": int(task.seed),
        "bin": int(settings["bin"]),
        "net_arch": [int(n) for n in options.net_arch],
    } | variant_meta(found)


def evaluation_point(engine: FusedOLPOMDP, settings: dict[str, Any], seed: int, k: int) -> np.ndarray:
    """(R,) mean return of ``bin`` fresh ``eval_protocol`` episodes of each run's current (stochastic) policy,
    the ``k``-th evaluation (its own seed ``1000 + k`` for seed 0, so every point has new starts).

    :param engine: the cell's engine
    :param settings: the task's ``extra["multirun"]``
    :param seed: the task's seed
    :param k: the index of the point
    """
    returns = evaluate(
        engine.theta,
        settings["bin"],
        engine.net_arch,
        settings["eval_protocol"],
        seed=seed * 1_000_003 + 1_000 + k,
        coefficients=engine.coefficients,
        episode_steps=engine.episode_steps,
        obs_scale=engine.options.obs_scale,
        actions=engine.actions,
    )
    return returns.mean(axis=1)


def _resume(engine: Any, checkpoint: Path | None, meta: dict[str, Any], binned: np.ndarray) -> tuple[int, float]:
    """Load a checkpoint of the same setting into ``engine`` and ``binned``; (episodes done, seconds so far)."""
    if checkpoint is None or not checkpoint.exists():
        return 0, 0.0
    with np.load(checkpoint) as data:
        if json.loads(str(data["meta"])) != meta:
            return 0, 0.0
        engine.load_state_dict({k[len("engine_") :]: data[k] for k in data.files if k.startswith("engine_")})
        binned[:] = data["binned"]
        done, seconds = int(data["done"]), float(data["seconds"])
    print(f"[multirun] resumed at episode {done:,}", flush=True)
    return done, seconds


def run_cell(
    task: RunTask,
    checkpoint: Path | None = None,
    checkpoint_seconds: float | None = None,
    max_chunks: int | None = None,
    progress: Callable[[int], Any] | None = None,
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Train the cell's R runs; return binned returns (R, points), weights (R, n_params) and seconds.

    :param task: a multi-run task
    :param checkpoint: where to checkpoint (and resume from a checkpoint of the same setting); None: nowhere
    :param checkpoint_seconds: at most this often (default: the task's ``runtime``, else 60)
    :param max_chunks: stop after that many engine calls and return None (for tests: a killed cell)
    :param progress: called with the episodes of every engine call
    """
    config = cell_config(task)
    settings, meta = task.extra["multirun"], cell_meta(task, config)
    engine = FusedOLPOMDP.from_config(config, int(settings["runs"]), task.seed)
    runs, episodes, bin_, every = (
        int(settings[k]) if settings[k] else 0 for k in ("runs", "episodes", "bin", "eval_every")
    )
    period = task.runtime.get("checkpoint_seconds", 60.0) if checkpoint_seconds is None else checkpoint_seconds
    binned = np.zeros((runs, episodes // (every or bin_)), dtype=np.float32)
    chunk = every or max(bin_, (int(task.runtime.get("chunk", 500)) // bin_) * bin_)
    done, seconds_before = _resume(engine, checkpoint, meta, binned)
    if progress is not None and done:
        progress(done)
    start = time.perf_counter()
    last_save, chunks = start, 0

    def save(path: Path) -> None:
        state = {f"engine_{k}": v for k, v in engine.state_dict().items()}
        write_npz_atomic(
            path,
            meta=json.dumps(meta),
            binned=binned,
            done=done,
            seconds=seconds_before + time.perf_counter() - start,
            **state,
        )

    with deferred():  # SIGINT/SIGTERM are raised between engine calls, after a checkpoint
        while done < episodes:
            n = min(chunk, episodes - done)
            returns = engine.learn_episodes(n, chunk_episodes=n)
            if not every:
                binned[:, done // bin_ : (done + n) // bin_] = returns.reshape(runs, -1, bin_).mean(axis=2)
            else:  # one point: bin episodes of the current policy on the evaluation protocol, no learning
                binned[:, done // chunk] = evaluation_point(engine, settings, task.seed, done // chunk)
            done, chunks = done + n, chunks + 1
            if progress is not None:
                progress(n)
            stop = max_chunks is not None and chunks >= max_chunks and done < episodes
            now = time.perf_counter()
            if checkpoint is not None and (now - last_save >= period or done >= episodes or stop):
                save(checkpoint)
                last_save = now
            if stop:
                return None
            try:
                check()
            except SweepInterrupted:
                if checkpoint is not None:
                    save(checkpoint)
                raise
    return binned, engine.theta, seconds_before + time.perf_counter() - start


def save_cell(path: Path, meta: dict[str, Any], binned: np.ndarray, theta: np.ndarray) -> None:
    """A finished cell (or ``reproduce``'s setting) as a compressed ``.npz``, atomically.

    :param path: the file
    :param meta: the setting (JSON-serialisable)
    :param binned: (R, points) curve points
    :param theta: (R, n_params) final weights
    """
    write_npz_atomic(path, True, meta=json.dumps(meta), binned=binned, theta=theta)


def load_cell(path: Path) -> tuple[dict[str, Any], np.ndarray, np.ndarray] | None:
    """``(meta, binned, theta)`` of a saved cell; None if there is no such file.

    :param path: the file
    """
    if not Path(path).exists():
        return None
    with np.load(path) as data:
        return json.loads(str(data["meta"])), data["binned"], data["theta"]


def train_cell(task: RunTask, t_start: float) -> dict[str, Any]:
    """The runner's body of a multi-run task: train (resuming its checkpoint), save ``cell.npz`` and the
    TensorBoard curves, return what ``result.json`` adds.

    :param task: a multi-run task
    :param t_start: ``perf_counter()`` when the runner started the task
    """
    from sb3_olpomdp.harness.report.multirun import curves_table, write_curve_scalars

    threads = task.runtime.get("threads")
    if threads is not None:
        import numba

        numba.set_num_threads(int(threads))
    run_dir = Path(task.run_dir)
    t_call = time.perf_counter()
    trained = run_cell(task, checkpoint=run_dir / PARTIAL_FILE)
    assert trained is not None, "run_cell returns None only when max_chunks stops it"
    binned, theta, seconds = trained
    settings = task.extra["multirun"]
    meta = cell_meta(task) | {"seconds": round(seconds, 1), "env_steps": int(settings["runs"]) * task.n_timesteps}
    save_cell(run_dir / CELL_FILE, meta, binned, theta)
    (run_dir / PARTIAL_FILE).unlink(missing_ok=True)
    write_curve_scalars(run_dir, curves_table([(meta, binned, theta)]))
    print(
        f"[multirun] {task.label}: {settings['runs']} runs x {settings['episodes']} episodes in {seconds:.0f} s "
        f"({meta['env_steps'] / max(seconds, 1e-9) / 1e6:.2f}M env-steps/s); last-point mean "
        f"{binned[:, -1].mean():.1f}",
        flush=True,
    )
    return {
        "final_mean_reward": float(binned[:, -1].mean()),
        "elapsed_seconds": seconds,
        "runs": int(settings["runs"]),
        "env_steps": meta["env_steps"],
        "startup_seconds": t_call - t_start,
        "last_eval_step": task.n_timesteps,
    }
