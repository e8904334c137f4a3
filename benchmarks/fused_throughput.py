"""Throughput of the fused OLPOMDP engine vs the SB3 path, in the same process (issue 4, "Speed").

    python benchmarks/fused_throughput.py [--runs 64] [--steps 100000] [--sb3-steps 20000] [--threads N] [--repeats 3]
        [--blocks 16 32]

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
    out = subprocess.run([sys.executable, "-c", _STARTUP], env=env, check=True, capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


def engine_throughput(n_runs: int, n_steps: int, block: int | None = None) -> tuple[float, float]:
    """(wall-clock env-steps/s, env-steps per CPU-second) of the engine, R runs x n_steps each.

    ``block`` None is the engine's default lock-step structure-of-arrays layout (blocks of up to 64 runs, padded
    to whole vectors); 1 is blocks of one run each (the step compiled for a width of 1).
    """
    from sb3_olpomdp.fused import FusedOLPOMDP

    layout = {} if block is None else {"block": block}
    engine = FusedOLPOMDP(n_runs=n_runs, learning_rate=1e-5, beta=0.999, net_arch=[3], protocol="fixed", **layout)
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
    parser.add_argument("--repeats", type=int, default=1, help="interleaved repeats; the best of each is kept")
    parser.add_argument(
        "--blocks",
        type=int,
        nargs="*",
        default=[],
        help="other lock-step block sizes to run alongside the default and 1",
    )
    args = parser.parse_args()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; numba threads: {numba.get_num_threads()}")
    if not args.skip_startup:
        with tempfile.TemporaryDirectory() as cache:
            cold = startup_seconds(cache)
            warm = startup_seconds(cache)
        print(f"engine start-up: first (compiling) {cold:.1f} s, second (cached) {warm:.1f} s")
    best: dict[str, tuple[float, float]] = {}
    for _ in range(args.repeats):  # interleaved, so machine noise hits every contender alike
        contenders = [
            ("fused engine (default blocks)", lambda: engine_throughput(args.runs, args.steps)),
            ("fused engine (one loop per run)", lambda: engine_throughput(args.runs, args.steps, 1)),
            ("SB3 path (OLPOMDP.learn, n_envs=1)", lambda: sb3_throughput(args.sb3_steps)),
        ]
        for b in sorted(set(args.blocks) - {1}):
            run_b = lambda b=b: engine_throughput(args.runs, args.steps, b)  # noqa: E731
            contenders.append((f"fused engine (blocks of {b} runs)", run_b))
        for name, run in contenders:
            wall, cpu = run()
            old = best.get(name, (0.0, 0.0))
            best[name] = (max(old[0], wall), max(old[1], cpu))
    print(f"{args.runs} runs x {args.steps} steps each (4-3-4 net, fixed protocol); best of {args.repeats}")
    print(f"{'contender':<36} {'env-steps/s':>14} {'per CPU-second':>15}")
    for name, (wall, cpu) in best.items():
        print(f"{name:<36} {wall:>14,.0f} {cpu:>15,.0f}")
    eng, scalar, sb3 = (best[name] for name, _ in contenders[:3])
    print(f"blocks / one loop per run: {eng[0] / scalar[0]:.2f}x wall-clock, {eng[1] / scalar[1]:.2f}x per CPU-second")
    print(f"engine / SB3 path: {eng[0] / sb3[0]:,.0f}x wall-clock, {eng[1] / sb3[1]:,.0f}x per CPU-second")


if __name__ == "__main__":
    main()
