"""Throughput of the fused OLPOMDP engine vs the SB3 path, in the same process (issue 4, "Speed").

    python benchmarks/fused_throughput.py [--runs 64] [--steps 100000] [--sb3-steps 20000] [--threads N]

Prints env-steps/s of the engine (4-3-4 network, fixed protocol, aggregated over all numba threads),
of ``OLPOMDP("MlpPolicy", "URIS/TargetFollowingFixed-v0", policy_kwargs=dict(net_arch=[3])).learn``
(n_envs=1), their ratio, and the start-up time of the engine in a fresh interpreter with an empty
numba cache (compilation) and again with the cache filled.  Also prints the CPU time used, since the
machine may be shared (wall-clock throughput is then lower than the engine's).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

_STARTUP = (
    "import time; t = time.perf_counter(); "
    "from sb3_olpomdp.fused import FusedOLPOMDP, evaluate; "
    "e = FusedOLPOMDP(n_runs=2); e.learn_steps(10); evaluate(e.theta, 1); "
    "print(time.perf_counter() - t)"
)


def startup_seconds(cache_dir: str) -> float:
    """Seconds from import to the first finished kernel call, in a fresh interpreter using ``cache_dir``."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run(
        [sys.executable, "-c", _STARTUP], env=env, check=True, capture_output=True, text=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def engine_throughput(n_runs: int, n_steps: int) -> tuple[float, float]:
    """(wall-clock env-steps/s, env-steps per CPU-second) of the engine, R runs x n_steps each."""
    from sb3_olpomdp.fused import FusedOLPOMDP

    engine = FusedOLPOMDP(n_runs=n_runs, learning_rate=1e-5, beta=0.999, net_arch=[3], protocol="fixed")
    engine.learn_steps(1000)  # compile / load, warm up
    wall, cpu = time.perf_counter(), time.process_time()
    engine.learn_steps(n_steps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return n_runs * n_steps / wall, n_runs * n_steps / cpu


def sb3_throughput(n_steps: int) -> tuple[float, float]:
    """(wall-clock env-steps/s, env-steps per CPU-second) of the SB3 path (OLPOMDP.learn, n_envs = 1)."""
    import uris_auv  # noqa: F401

    from sb3_olpomdp import OLPOMDP

    model = OLPOMDP(
        "MlpPolicy",
        "URIS/TargetFollowingFixed-v0",
        learning_rate=1e-5,
        beta=0.999,
        policy_kwargs={"net_arch": [3]},
        seed=0,
    )
    model.learn(1000)
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(n_steps, reset_num_timesteps=False)
    return n_steps / (time.perf_counter() - wall), n_steps / (time.process_time() - cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100_000, help="env steps per run")
    parser.add_argument("--sb3-steps", type=int, default=20_000)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--skip-startup", action="store_true")
    args = parser.parse_args()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    print(
        f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; numba threads: {numba.get_num_threads()}"
    )
    if not args.skip_startup:
        with tempfile.TemporaryDirectory() as cache:
            cold = startup_seconds(cache)
            warm = startup_seconds(cache)
        print(f"engine start-up: first (compiling) {cold:.1f} s, second (cached) {warm:.1f} s")
    wall, per_cpu = engine_throughput(args.runs, args.steps)
    print(f"fused engine: {wall / 1e6:.2f}M env-steps/s wall-clock ({per_cpu / 1e6:.2f}M per CPU-second), "
          f"{args.runs} runs x {args.steps} steps, 4-3-4 net")  # fmt: skip
    sb3, sb3_cpu = sb3_throughput(args.sb3_steps)
    print(
        f"SB3 path (OLPOMDP.learn, n_envs=1): {sb3:,.0f} env-steps/s wall-clock ({sb3_cpu:,.0f} per CPU-second)"
    )
    print(f"ratio engine / SB3 path: {wall / sb3:,.0f}x wall-clock, {per_cpu / sb3_cpu:,.0f}x per CPU-second")


if __name__ == "__main__":
    main()
