"""Learner cost per env step of OLPOMDP and SB3's algorithms on the SB3 path, side by side in one process.

    python benchmarks/throughput.py [--steps 10000] [--baseline-steps 2000] [--repeats 5] [--clock cpu]

For each env (``CartPole-v1``, ``URIS/TargetFollowing-v0``) and number of envs (1 and 8; SB3's
``make_vec_env``, a DummyVecEnv of Monitor-wrapped envs) every contender learns with its defaults on CPU:

* OLPOMDP with ``MlpPolicy`` (SB3's ``[64, 64]``) and with the paper's ``[3]``, each on the compiled closed
  form (:mod:`sb3_olpomdp.kernels`, the default) and on the NumPy closed form (``SB3_OLPOMDP_KERNELS=numpy``,
  the path before the kernels, and the fallback without numba);
* ARS (sb3-contrib, ``LinearPolicy``, 8 deltas), A2C, PPO, DQN and QR-DQN (sb3-contrib), as SB3 sets them up.

The learner time per env step is the time of ``learn`` minus the time of as many random-action steps of a twin
of the same vectorised env (built the same way; the random actions drawn before the clock starts), divided by
the env steps taken (counted at the env: PPO collects whole rollouts, ARS whole episodes). Env-steps/s is env
steps over the time of ``learn``. Each contender is warmed up first (OLPOMDP's kernels are compiled or loaded
from their cache there; PPO, whose ``learn`` is at least one 2048-step rollout per env, is not). OLPOMDP, the
cheapest, is measured in ``--repeats`` chunks of ``--steps / --repeats`` env steps, each followed by the env's
own chunk, and the best learn and the best env chunk are kept; the others are measured once, with
``--baseline-steps`` (PPO: one rollout).

The clock is this process's CPU time (``--clock cpu``, the default; BLAS and OpenMP are held to one thread, as
torch is, so it is one thread's time): on an idle machine it is the wall-clock time, and on a shared one it
leaves out the time other processes hold the cores, which otherwise swamps a learner cost of a few microseconds
(``--clock wall`` measures wall-clock time). Absolute times still depend on the machine and its load: the CPU and
the load average are printed, and the ratios to OLPOMDP's NumPy path, measured in the same run, are what to
compare across machines.
"""

# ruff: noqa: E402  (BLAS and OpenMP are held to one thread before NumPy and torch are imported)
from __future__ import annotations

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # before NumPy and torch load
    os.environ.setdefault(_name, "1")

import argparse
import contextlib
import platform
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import torch as th
import uris_auv  # noqa: F401  (registers the URIS ids)
from sb3_contrib import ARS, QRDQN
from stable_baselines3 import A2C, DQN, PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.harness.run.machine import cpu_name
from sb3_olpomdp.score_function import KERNELS_ENV

ENVS = ("CartPole-v1", "URIS/TargetFollowing-v0")
N_ENVS = (1, 8)


class CountSteps(VecEnvWrapper):
    """Counts the env steps taken (``num_envs`` per vectorised step)."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.steps = 0

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        self.steps += self.num_envs
        return self.venv.step_wait()


@dataclass
class Contender:
    """How to build one learner and warm it up."""

    name: str
    make: Callable[[VecEnv], Any]
    #: env steps of the warm-up per env (0: none)
    warmup: int
    #: the closed form's implementation (OLPOMDP only): ``SB3_OLPOMDP_KERNELS`` while it learns
    kernels: str | None = None
    #: measured --repeats times (the cheap ones) rather than once
    repeat: bool = False
    #: --steps (True) or --baseline-steps
    full_steps: bool = False


def contenders() -> list[Contender]:
    def olpomdp(arch: list[int]) -> Callable[[VecEnv], OLPOMDP]:
        return lambda env: OLPOMDP("MlpPolicy", env, policy_kwargs=dict(net_arch=arch), seed=0, device="cpu")

    out = []
    for arch in ([64, 64], [3]):
        for kernels, label in (("numba", "compiled"), ("numpy", "NumPy, before the kernels")):
            out.append(Contender(f"OLPOMDP {arch} ({label})", olpomdp(arch), 64, kernels, repeat=True, full_steps=True))
    out += [
        Contender(
            "ARS (LinearPolicy, 8 deltas)", lambda env: ARS("LinearPolicy", env, n_delta=8, seed=0), 1, full_steps=True
        ),
        Contender("A2C", lambda env: A2C("MlpPolicy", env, seed=0, device="cpu"), 20),
        Contender("PPO", lambda env: PPO("MlpPolicy", env, seed=0, device="cpu"), 0),
        Contender("DQN", lambda env: DQN("MlpPolicy", env, seed=0, device="cpu"), 200),
        Contender("QR-DQN", lambda env: QRDQN("MlpPolicy", env, seed=0, device="cpu"), 200),
    ]
    return out


@contextlib.contextmanager
def kernels_setting(value: str | None) -> Iterator[None]:
    """``SB3_OLPOMDP_KERNELS=value`` for the duration (None: left as it is)."""
    before = os.environ.get(KERNELS_ENV)
    if value is not None:
        os.environ[KERNELS_ENV] = value
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(KERNELS_ENV, None)
        else:
            os.environ[KERNELS_ENV] = before


def counted_env(env_id: str, n_envs: int, seed: int) -> CountSteps:
    return CountSteps(make_vec_env(env_id, n_envs=n_envs, seed=seed))


#: The clock of the measurements (set by --clock): this process's CPU time, or wall-clock time
clock = time.process_time


def random_steps_seconds(env: CountSteps, n_steps: int) -> float:
    """Seconds for ``n_steps`` env steps of ``env`` with random actions drawn beforehand."""
    env.action_space.seed(0)
    n_calls = n_steps // env.num_envs
    actions = [np.array([env.action_space.sample() for _ in range(env.num_envs)]) for _ in range(n_calls)]
    env.reset()
    start = clock()
    for action in actions:
        env.step(action)
    return clock() - start


@dataclass
class Result:
    learner_us: float
    steps_per_second: float
    env_us: float


def measure(contender: Contender, env_id: str, n_envs: int, steps: int, repeats: int) -> Result:
    """Learner microseconds per env step, env-steps/s of learning, and the env's own microseconds per step."""
    env, twin = counted_env(env_id, n_envs, 0), counted_env(env_id, n_envs, 1)
    with kernels_setting(contender.kernels):
        model = contender.make(env)
        if contender.warmup:
            model.learn(contender.warmup * n_envs)
        learn_per_step = env_per_step = float("inf")
        chunks = repeats if contender.repeat else 1
        chunk = max(n_envs, steps // chunks // n_envs * n_envs)
        for _ in range(chunks):
            before = env.steps
            start = clock()
            model.learn(chunk, reset_num_timesteps=False)
            seconds = clock() - start
            taken = env.steps - before
            learn_per_step = min(learn_per_step, seconds / taken)
            env_per_step = min(env_per_step, random_steps_seconds(twin, taken) / taken)
    return Result((learn_per_step - env_per_step) * 1e6, 1.0 / learn_per_step, env_per_step * 1e6)


def load_average() -> str:
    """The 1-, 5- and 15-minute load averages (other processes competing for the cores)."""
    try:
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"


def parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10_000, help="env steps of OLPOMDP and ARS per measurement")
    parser.add_argument("--baseline-steps", type=int, default=2_000, help="env steps of A2C, DQN and QR-DQN")
    parser.add_argument("--repeats", type=int, default=5, help="chunks of each OLPOMDP measurement (best kept)")
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu", help="this process's CPU time, or wall")
    parser.add_argument("--threads", type=int, default=1, help="torch threads for every contender")
    parser.add_argument("--envs", nargs="+", default=list(ENVS))
    parser.add_argument("--n-envs", nargs="+", type=int, default=list(N_ENVS))
    parser.add_argument("--only", nargs="+", default=None, help="contenders whose name starts with one of these")
    return parser.parse_args()


def main() -> None:
    global clock
    args = parse()
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    th.set_num_threads(args.threads)
    chosen = [c for c in contenders() if args.only is None or any(c.name.startswith(p) for p in args.only)]
    settings = [(env_id, n) for env_id in args.envs for n in args.n_envs]
    print(f"CPU: {cpu_name()}; load average {load_average()}; clock: {args.clock} time")
    print(
        f"Python {platform.python_version()}, torch {th.__version__} ({args.threads} thread(s)), numba "
        f"{numba.__version__}; OLPOMDP and ARS {args.steps} env steps (OLPOMDP: best of {args.repeats} chunks), "
        f"A2C/DQN/QR-DQN {args.baseline_steps}, PPO one rollout"
    )
    results: dict[tuple[str, str, int], Result] = {}
    for env_id, n_envs in settings:
        for contender in chosen:
            steps = args.steps if contender.full_steps else args.baseline_steps
            result = measure(contender, env_id, n_envs, steps, args.repeats)
            results[contender.name, env_id, n_envs] = result
            print(
                f"  {env_id} n_envs={n_envs} {contender.name}: {result.learner_us:,.1f} us/env-step, "
                f"{result.steps_per_second:,.0f} env-steps/s",
                flush=True,
            )
    print(f"\nload average at the end: {load_average()}")
    print("Learner microseconds per env step (learn minus random-action env steps) / env-steps per second of learn")
    print()
    header = " | ".join(f"{env_id} n_envs={n}" for env_id, n in settings)
    print(f"| contender | {header} |")
    print("|---|" + "---:|" * len(settings))
    for contender in chosen:
        cells = [results[contender.name, env_id, n] for env_id, n in settings]
        print(
            f"| {contender.name} | "
            + " | ".join(f"{r.learner_us:,.1f} / {r.steps_per_second:,.0f}" for r in cells)
            + " |"
        )
    env_alone = [min(r.env_us for (_, e, n), r in results.items() if (e, n) == s) for s in settings]
    print("| the env alone (random actions) | " + " | ".join(f"{us:.1f} / {1e6 / us:,.0f}" for us in env_alone) + " |")
    for arch in ("[64, 64]", "[3]"):
        compiled, numpy_path = f"OLPOMDP {arch} (compiled)", f"OLPOMDP {arch} (NumPy, before the kernels)"
        if any(c.name == compiled for c in chosen) and any(c.name == numpy_path for c in chosen):
            ratio = {s: results[(numpy_path, *s)].learner_us / results[(compiled, *s)].learner_us for s in settings}
            ratios = ", ".join(f"{env_id} n_envs={n} {ratio[env_id, n]:.1f}x" for env_id, n in settings)
            print(f"\nOLPOMDP {arch}: learner time of the NumPy path / the compiled path: {ratios}")


if __name__ == "__main__":
    main()
