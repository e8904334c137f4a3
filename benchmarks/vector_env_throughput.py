"""Env-steps/s of OLPOMDP on URIS through SB3's DummyVecEnv and the native vector env, and SB3 PPO and DQN.

    python benchmarks/vector_env_throughput.py [--steps 20000] [--repeats 3] [--threads 1]

(``benchmarks/throughput.py`` is the learner-cost table of every algorithm on CartPole and URIS.)

Each contender learns ``URIS/TargetFollowingFixed-v0`` for the same number of env steps; OLPOMDP with
the paper's 4-3-4 network at n_envs = 1 and 8 (and the autograd path for reference), PPO and DQN with
SB3's default hyperparameters at n_envs = 1. "n_envs=8" is SB3's ``make_vec_env`` (a DummyVecEnv of 8
Monitor-wrapped scalar envs); "n_envs=8 vector" is the native vector env,
``VecMonitor(GymnasiumVectorEnvAdapter(gym.make_vec(ENV_ID, 8, vectorization_mode="vector_entry_point")))``,
with its default kernels (at 8 vehicles, the float RK4 kernel vehicle by vehicle), and "n_envs=8 vector array"
the same with ``kernels="array"`` (one NumPy RK4 step for the 8 vehicles). The contenders are interleaved
over the repeats and the best repeat of each is kept, so machine noise hits them alike; the ratios are what
to read.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import torch as th
import uris_auv  # noqa: F401
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecMonitor

from sb3_olpomdp import OLPOMDP, GymnasiumVectorEnvAdapter

ENV_ID = "URIS/TargetFollowingFixed-v0"
PAPER = dict(learning_rate=1e-5, beta=0.999, policy_kwargs=dict(net_arch=[3]))


def vector_env(n_envs: int, kernels: str = "auto") -> VecMonitor:
    """The native URIS vector env as an SB3 VecEnv, with SB3's episode statistics."""
    venv = gym.make_vec(ENV_ID, num_envs=n_envs, vectorization_mode="vector_entry_point", kernels=kernels)
    return VecMonitor(GymnasiumVectorEnvAdapter(venv))


def contenders():
    return {
        "olpomdp n_envs=1": lambda: OLPOMDP("MlpPolicy", make_vec_env(ENV_ID, 1, seed=0), seed=0, **PAPER),
        "olpomdp n_envs=8": lambda: OLPOMDP("MlpPolicy", make_vec_env(ENV_ID, 8, seed=0), seed=0, **PAPER),
        "olpomdp n_envs=8 vector": lambda: OLPOMDP("MlpPolicy", vector_env(8), seed=0, **PAPER),
        "olpomdp n_envs=8 vector array": lambda: OLPOMDP("MlpPolicy", vector_env(8, "array"), seed=0, **PAPER),
        "olpomdp autograd n_envs=1": lambda: OLPOMDP(
            "MlpPolicy", make_vec_env(ENV_ID, 1, seed=0), seed=0, closed_form=False, **PAPER
        ),
        "ppo n_envs=1": lambda: PPO("MlpPolicy", make_vec_env(ENV_ID, 1, seed=0), seed=0, device="cpu"),
        "dqn n_envs=1": lambda: DQN("MlpPolicy", make_vec_env(ENV_ID, 1, seed=0), seed=0, device="cpu"),
    }


def measure(make, steps: int) -> float:
    model = make()
    model.learn(min(steps, 2048), log_interval=None)  # warm-up (allocations, first dump, caches)
    start = time.perf_counter()
    model.learn(steps, log_interval=None, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1, help="torch threads for every contender")
    args = parser.parse_args()
    th.set_num_threads(args.threads)
    print(f"{args.steps} env steps per contender, best of {args.repeats}, torch threads = {args.threads}")
    best: dict[str, float] = {}
    for _ in range(args.repeats):
        for name, make in contenders().items():
            steps = args.steps if "autograd" not in name else args.steps // 4
            best[name] = max(best.get(name, 0.0), measure(make, steps - steps % 8))
    ppo = best["ppo n_envs=1"]
    print(f"{'contender':<28} {'env-steps/s':>12} {'x PPO':>7}")
    for name, fps in best.items():
        print(f"{name:<28} {fps:>12,.0f} {fps / ppo:>7.2f}")
    print(f"olpomdp n_envs=8 / n_envs=1: {best['olpomdp n_envs=8'] / best['olpomdp n_envs=1']:.2f}x")
    for name in ("olpomdp n_envs=8 vector", "olpomdp n_envs=8 vector array"):
        print(f"{name} / n_envs=1: {best[name] / best['olpomdp n_envs=1']:.2f}x")
    print(f"olpomdp closed form / autograd: {best['olpomdp n_envs=1'] / best['olpomdp autograd n_envs=1']:.2f}x")


if __name__ == "__main__":
    main()
