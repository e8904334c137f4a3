"""Throughput of the fused OLPOMDP engine vs the SB3 path, in the same process (issue 14, "Speed").

    python benchmarks/fused_throughput.py [--runs 64] [--steps 100000] [--sb3-steps 20000] [--threads N]
        [--repeats 3] [--blocks 16 32] [--protocol-runs 100] [--setting-episodes 0]
        [--baseline-path DIR --baseline-package NAME]

Prints, for the paper's 4-3-4 network on the fixed protocol, the env-steps/s (wall clock, aggregated over all
threads) and env-steps per CPU-second of

* the engine with ``--runs`` runs (default blocks, and one loop per run), and with ``--protocol-runs`` runs (the
  paper's 100 runs of a setting), from which it projects the paper's full protocol (9 settings x 100 runs x
  100,000 episodes x 500 steps = 4.5e10 env steps; ``--setting-episodes 100000`` measures one whole setting);
* one run, training (``FusedOLPOMDP(n_runs=1)``) and ``evaluate`` of one weight vector;
* ``OLPOMDP("MlpPolicy", "URIS/TargetFollowingFixed-v0", policy_kwargs=dict(net_arch=[3])).learn`` (n_envs=1);

their ratios, and the engine's start-up in a fresh interpreter with an empty numba cache (compilation) and again
with the cache filled.  The contenders are interleaved and the best of ``--repeats`` kept, so that machine noise
hits all alike; CPU time is printed because the machine may be shared.  ``--baseline-package`` names a copy of
``sb3_olpomdp`` under another name (e.g. an older commit, its imports renamed) found in ``--baseline-path``: its
engine runs beside this one and the ratios new / baseline are printed.
"""

from __future__ import annotations

import argparse
import importlib
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

#: The paper's full protocol (Sec. 4): 9 (alpha, beta) settings x 100 runs x 100,000 episodes x 500 steps.
PAPER_SETTINGS, PAPER_RUNS, PAPER_EPISODES, EPISODE_STEPS = 9, 100, 100_000, 500
PAPER_STEPS = PAPER_SETTINGS * PAPER_RUNS * PAPER_EPISODES * EPISODE_STEPS

_STARTUP = (
    "import time; t = time.perf_counter(); "
    "from PKG.fused import FusedOLPOMDP, evaluate; "
    "e = FusedOLPOMDP(n_runs=2); e.learn_steps(10); evaluate(e.theta, 1); "
    "print(time.perf_counter() - t)"
)


def startup_seconds(cache_dir: str, package: str = "sb3_olpomdp", path: str | None = None) -> tuple[float, float]:
    """(wall seconds from import to the first finished kernel call, CPU seconds of the whole interpreter), in a
    fresh interpreter using ``cache_dir``."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    if path:
        env["PYTHONPATH"] = os.pathsep.join([path, env.get("PYTHONPATH", "")])
    code = _STARTUP.replace("PKG", package)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return float(out.stdout.strip().splitlines()[-1]), cpu


def _timed(n_steps: int, run: Callable[[], object]) -> tuple[float, float]:
    """(env-steps/s on the wall clock, env-steps per CPU-second) of ``run``, which takes ``n_steps`` env steps."""
    wall, cpu = time.perf_counter(), time.process_time()
    run()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return n_steps / wall, n_steps / cpu


def engine_throughput(package: str, n_runs: int, n_steps: int, block: int | None = None) -> tuple[float, float]:
    """Training throughput of ``package``'s engine, ``n_runs`` runs x ``n_steps`` each.

    ``block`` None is the engine's default lock-step layout (blocks of up to 64 runs, padded to whole vectors);
    1 is blocks of one run each (the step compiled for a width of 1).
    """
    fused = importlib.import_module(f"{package}.fused")
    layout = {} if block is None else {"block": block}
    engine = fused.FusedOLPOMDP(n_runs=n_runs, learning_rate=1e-5, beta=0.999, net_arch=[3], protocol="fixed", **layout)
    engine.learn_steps(1000)  # compile / load, warm up
    return _timed(n_runs * n_steps, lambda: engine.learn_steps(n_steps))


def evaluate_throughput(package: str, n_episodes: int) -> tuple[float, float]:
    """Throughput of ``evaluate`` for one weight vector, ``n_episodes`` episodes of 500 steps."""
    fused = importlib.import_module(f"{package}.fused")
    theta = fused.FusedOLPOMDP(n_runs=1).theta[0]
    fused.evaluate(theta, 1)
    return _timed(n_episodes * EPISODE_STEPS, lambda: fused.evaluate(theta, n_episodes))


def setting_seconds(n_runs: int, n_episodes: int) -> tuple[float, float]:
    """(wall, CPU) seconds of one setting of the protocol: ``n_runs`` runs x ``n_episodes`` episodes."""
    from sb3_olpomdp.fused import FusedOLPOMDP

    engine = FusedOLPOMDP(n_runs=n_runs, learning_rate=1e-5, beta=0.999, net_arch=[3], protocol="fixed")
    wall, cpu = time.perf_counter(), time.process_time()
    engine.learn_episodes(n_episodes, chunk_episodes=1000)
    return time.perf_counter() - wall, time.process_time() - cpu


def sb3_throughput(n_steps: int) -> tuple[float, float]:
    """Throughput of the SB3 path (OLPOMDP.learn, n_envs = 1)."""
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
    return _timed(n_steps, lambda: model.learn(n_steps, reset_num_timesteps=False))


def _contenders(args: argparse.Namespace, package: str, tag: str) -> list[tuple[str, Callable]]:
    """The engine's contenders of one package, named with ``tag``."""
    one = max(args.steps * 4, 100_000)
    out = [
        (f"{tag}{args.runs} runs (default blocks)", lambda: engine_throughput(package, args.runs, args.steps)),
        (f"{tag}{args.runs} runs (one loop per run)", lambda: engine_throughput(package, args.runs, args.steps, 1)),
        (
            f"{tag}{args.protocol_runs} runs (a setting)",
            lambda: engine_throughput(package, args.protocol_runs, args.steps),
        ),
        (f"{tag}1 run, training", lambda: engine_throughput(package, 1, one)),
        (f"{tag}1 run, evaluate", lambda: evaluate_throughput(package, one // EPISODE_STEPS)),
    ]
    for b in sorted(set(args.blocks) - {1}):
        out.append(
            (f"{tag}{args.runs} runs (blocks of {b})", lambda b=b: engine_throughput(package, args.runs, args.steps, b))
        )
    return out


def _parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100_000, help="env steps per run")
    parser.add_argument("--sb3-steps", type=int, default=20_000)
    parser.add_argument("--protocol-runs", type=int, default=PAPER_RUNS, help="runs of one setting")
    parser.add_argument(
        "--setting-episodes",
        type=int,
        default=0,
        help="also train one setting of --protocol-runs runs for this many episodes (100000: whole)",
    )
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
    parser.add_argument("--baseline-path", default=None, help="directory holding --baseline-package")
    parser.add_argument("--baseline-package", default=None, help="a renamed copy of sb3_olpomdp to compare with")
    return parser.parse_args()


def main() -> None:
    args = _parse()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    if args.baseline_path:
        sys.path.insert(0, args.baseline_path)
    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; threads: {numba.get_num_threads()}")
    if not args.skip_startup:
        for package in filter(None, ("sb3_olpomdp", args.baseline_package)):
            with tempfile.TemporaryDirectory() as cache:
                cold = startup_seconds(cache, package, args.baseline_path)
                warm = startup_seconds(cache, package, args.baseline_path)
            print(
                f"{package} start-up: first (compiling) {cold[0]:.1f} s ({cold[1]:.1f} s CPU), "
                f"second (cached) {warm[0]:.1f} s ({warm[1]:.1f} s CPU)"
            )
    contenders = _contenders(args, "sb3_olpomdp", "")
    if args.baseline_package:
        contenders += _contenders(args, args.baseline_package, "baseline: ")
    contenders.append(("SB3 path (OLPOMDP.learn, n_envs=1)", lambda: sb3_throughput(args.sb3_steps)))
    best: dict[str, tuple[float, float]] = {}
    for _ in range(args.repeats):  # interleaved, so machine noise hits every contender alike
        for name, run in contenders:
            wall, cpu = run()
            old = best.get(name, (0.0, 0.0))
            best[name] = (max(old[0], wall), max(old[1], cpu))
    _report(args, best)


def _report(args: argparse.Namespace, best: dict[str, tuple[float, float]]) -> None:
    print(f"{args.runs} runs x {args.steps} steps each (4-3-4 net, fixed protocol); best of {args.repeats}")
    print(f"{'contender':<44} {'env-steps/s':>14} {'per CPU-second':>15}")
    for name, (wall, cpu) in best.items():
        print(f"{name:<44} {wall:>14,.0f} {cpu:>15,.0f}")
    eng, scalar = best[f"{args.runs} runs (default blocks)"], best[f"{args.runs} runs (one loop per run)"]
    sb3 = best["SB3 path (OLPOMDP.learn, n_envs=1)"]
    print(f"blocks / one loop per run: {eng[0] / scalar[0]:.2f}x wall-clock, {eng[1] / scalar[1]:.2f}x per CPU-second")
    print(f"engine / SB3 path: {eng[0] / sb3[0]:,.0f}x wall-clock, {eng[1] / sb3[1]:,.0f}x per CPU-second")
    if args.baseline_package:
        for name in [n for n in best if not n.startswith(("baseline: ", "SB3"))]:
            new, old = best[name], best[f"baseline: {name}"]
            print(f"new / baseline, {name}: {new[0] / old[0]:.2f}x wall-clock, {new[1] / old[1]:.2f}x per CPU-second")
    setting = best[f"{args.protocol_runs} runs (a setting)"]
    print(
        f"the paper's full protocol ({PAPER_STEPS:.1e} env steps) at the {args.protocol_runs}-run rate: "
        f"{PAPER_STEPS / setting[0] / 60:.1f} min on the wall clock "
        f"({PAPER_STEPS / setting[1] / 60:.1f} CPU-minutes)"
    )
    if args.setting_episodes:
        wall, cpu = setting_seconds(args.protocol_runs, args.setting_episodes)
        steps = args.protocol_runs * args.setting_episodes * EPISODE_STEPS
        scale = PAPER_SETTINGS * PAPER_EPISODES / args.setting_episodes
        print(
            f"measured: {args.protocol_runs} runs x {args.setting_episodes} episodes ({steps:.1e} env steps) in "
            f"{wall:.0f} s wall, {cpu:.0f} s CPU ({steps / wall:,.0f} env-steps/s); the full protocol at this "
            f"rate: {wall * scale / 60:.1f} min"
        )


if __name__ == "__main__":
    main()
