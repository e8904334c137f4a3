"""Env steps per second of RecurrentPPO on URIS (rates hidden) under three settings, one after the other in one
process: why the suite study's RecurrentPPO settings are what they are (zoo_configs/ppo_lstm.yml).

    python benchmarks/lstm_settings.py [--steps 8192] [--only NAME ...]

``defaults``: n_steps 128, batch 256, 10 epochs, a 256-unit LSTM (sb3-contrib's defaults but the batch, and the
study's earlier placeholder); ``study``: one minibatch per rollout (batch 1024 = 8 envs x 128 steps), 4 epochs, a
64-unit LSTM; ``study_256``: the same with a 256-unit LSTM. Each learns ``--steps`` env steps on 8 envs with one
torch thread; wall-clock env steps per second are printed (the CPU is named), and the ratios are what carry over
to another machine.
"""

from __future__ import annotations

import argparse
import time

import torch as th
import uris_auv  # noqa: F401  (registers the URIS ids)
from sb3_contrib import RecurrentPPO
from stable_baselines3.common.env_util import make_vec_env

from sb3_olpomdp.harness.run.machine import cpu_name

SETTINGS = {
    "defaults": dict(n_steps=128, batch_size=256, n_epochs=10, policy_kwargs=dict(net_arch=[64, 64], ortho_init=False)),
    "study": dict(
        n_steps=128,
        batch_size=1024,
        n_epochs=4,
        policy_kwargs=dict(net_arch=[64, 64], ortho_init=False, lstm_hidden_size=64),
    ),
    "study_256": dict(
        n_steps=128, batch_size=1024, n_epochs=4, policy_kwargs=dict(net_arch=[64, 64], ortho_init=False)
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=8192)
    parser.add_argument("--only", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    args = parser.parse_args()
    th.set_num_threads(1)
    print(f"CPU: {cpu_name()}; torch {th.__version__}, 1 thread; {args.steps} env steps each")
    rates = {}
    for name in args.only:
        env = make_vec_env("URIS/TargetFollowing-v0", n_envs=8, env_kwargs={"observe_rates": False}, seed=0)
        model = RecurrentPPO(
            "MlpLstmPolicy", env, learning_rate=1e-3, gamma=0.98, seed=0, device="cpu", **SETTINGS[name]
        )
        start = time.perf_counter()
        model.learn(args.steps)
        rates[name] = args.steps / (time.perf_counter() - start)
        print(f"  {name}: {rates[name]:,.0f} env steps/s", flush=True)
    if "defaults" in rates:
        for name, rate in rates.items():
            print(f"{name}: {rate / rates['defaults']:.1f}x the env steps/s of 'defaults'")


if __name__ == "__main__":
    main()
