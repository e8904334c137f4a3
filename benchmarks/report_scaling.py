"""How ``sb3-olpomdp report`` grows with runs, algorithms and tasks: seconds and peak RSS on synthetic suites.

Each synthetic suite is what ``compare`` leaves for ``report``: ``OUT/spec.yml`` and per task its ``spec.yml``,
``random_score.json`` and ``reference_score.json``, and per run a ``result.json`` and one real TensorBoard event file
(TFRecords of ``Event`` protocol buffers, CRCs included) holding what an SB3 run logs: the evaluation scalars
(``eval/mean_reward``, ``eval/std_reward``, ``eval/elapsed_seconds``, ``eval/eval_seconds``) every ``--eval-every``
steps and, between evaluations, SB3's own logger keys (``rollout/*``, ``time/*``, ``train/*``, ``--dump-keys`` of
them every ``--dump-every`` steps), one event per scalar as SB3's TensorBoard writer logs them. With the defaults a
run's file is about 170 kB and 2,900 records, the size of the runs in ``comparisons/results/convergence``.

Every grid point is reported in a fresh process (``python -m sb3_olpomdp.cli report OUT``, so imports count), its
wall-clock seconds and peak resident memory (``ru_maxrss`` of the child) printed side by side::

    python benchmarks/report_scaling.py                         # the default grid, ending at 10 x 7 x 10 = 700 runs
    python benchmarks/report_scaling.py --grid 1x6x10 10x7x10   # tasks x algos x seeds
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from sb3_olpomdp.harness.run.machine import cpu_name

DEFAULT_GRID = ("1x3x10", "1x6x10", "1x7x10", "3x7x10", "10x7x5", "10x7x10")
SB3_KEYS = (
    "rollout/ep_rew_mean",
    "rollout/ep_len_mean",
    "time/fps",
    "time/iterations",
    "time/time_elapsed",
    "time/total_timesteps",
    "train/loss",
    "train/learning_rate",
    "train/entropy_loss",
    "train/value_loss",
    "train/approx_kl",
    "train/clip_fraction",
)


def _record(payload: bytes) -> bytes:
    from sb3_olpomdp.harness.report.event_reader import masked_crc32c

    length = struct.pack("<Q", len(payload))
    return length + struct.pack("<I", masked_crc32c(length)) + payload + struct.pack("<I", masked_crc32c(payload))


def _event(step: int, wall: float, tag: str, value: float) -> bytes:
    from tensorboard.compat.proto import event_pb2, summary_pb2

    summary = summary_pb2.Summary(value=[summary_pb2.Summary.Value(tag=tag, simple_value=value)])
    return _record(event_pb2.Event(step=step, wall_time=wall, summary=summary).SerializeToString())


def write_run(
    run_dir: Path,
    rng: np.random.Generator,
    n_timesteps: int,
    eval_every: int,
    dump_every: int,
    dump_keys: int,
    level: float,
) -> None:
    """One run's ``result.json`` and event file (a noisy learning curve rising towards ``level``)."""
    from tensorboard.compat.proto import event_pb2

    tb = run_dir / "tb_1"
    tb.mkdir(parents=True)
    wall0 = 1.7e9
    chunks = [_record(event_pb2.Event(wall_time=wall0, file_version="brain.Event:2").SerializeToString())]
    seconds_per_step = 1e-3 * (1 + rng.random())
    for step in range(0, n_timesteps + 1, dump_every):
        wall = wall0 + step * seconds_per_step
        if step % eval_every == 0:
            progress = step / n_timesteps
            mean = -500 + (level + 500) * progress + rng.normal(0, 20)
            values = {"eval/mean_reward": mean, "eval/std_reward": abs(rng.normal(0, 30))}
            values["eval/elapsed_seconds"] = step * seconds_per_step
            values["eval/eval_seconds"] = 0.01 * step / eval_every
            chunks += [_event(step, wall, tag, float(v)) for tag, v in values.items()]
        if step:
            chunks += [_event(step, wall, key, float(rng.normal())) for key in SB3_KEYS[:dump_keys]]
    (tb / "events.out.tfevents.1700000000.bench.1.0").write_bytes(b"".join(chunks))
    result = {
        "status": "ok",
        "error": None,
        "last_eval_step": n_timesteps - n_timesteps % eval_every,
        "startup_seconds": 2.0,
        "wall_seconds": n_timesteps * seconds_per_step,
    }
    (run_dir / "result.json").write_text(json.dumps(result))


def make_suite(out: Path, tasks: int, algos: int, seeds: int, args: argparse.Namespace) -> int:
    """A synthetic suite under ``out``; returns the number of runs."""
    rng = np.random.default_rng(0)
    labels = [f"algo{a}" for a in range(algos)]
    entries = [
        {
            "label": label,
            "algo": "ppo",
            "hyperparams": {"learning_rate": 3e-4},
            "n_timesteps": args.steps,
            "engine": "sb3",
            "hyperparams_source": "synthetic",
        }
        for label in labels
    ]
    task_specs = {}
    for t in range(tasks):
        name = f"task{t}"
        spec = {
            "name": f"bench/{name}",
            "env": "CartPole-v1",
            "env_kwargs": {},
            "eval_env_kwargs": {},
            "algos": entries,
            "seeds": list(range(seeds)),
            "threshold": -150.0,
            "eval": {"freq": args.eval_every, "n_episodes": 10, "deterministic": True},
            "task": name,
            "group": "",
            "not_applicable": {},
            "left_out": [],
            "random": {"kind": "random"},
            "reference": {"kind": "number", "value": 0.0},
        }
        (out / name).mkdir(parents=True)
        (out / name / "spec.yml").write_text(yaml.safe_dump(spec, sort_keys=False))
        (out / name / "random_score.json").write_text(json.dumps({"score": -500.0}))
        (out / name / "reference_score.json").write_text(json.dumps({"score": 0.0}))
        for a, label in enumerate(labels):
            for seed in range(seeds):
                write_run(
                    out / name / label / f"seed-{seed}",
                    rng,
                    args.steps,
                    args.eval_every,
                    args.dump_every,
                    args.dump_keys,
                    level=-300 + 40 * a,
                )
        task_specs[name] = {"env": "CartPole-v1", "algos": labels}
    suite = {
        "name": "bench",
        "algos": [{"label": label, "algo": "ppo"} for label in labels],
        "seeds": list(range(seeds)),
        "tasks": task_specs,
    }
    (out / "spec.yml").write_text(yaml.safe_dump(suite, sort_keys=False))
    return tasks * algos * seeds


def measure(out: Path) -> tuple[float, float]:
    """Seconds and peak RSS (MB) of ``sb3-olpomdp report OUT`` in a fresh process (imports included)."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "--child", str(out)], capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    return seconds, float(proc.stdout.strip().splitlines()[-1].split()[-1])


def _child(out: str) -> None:
    """The report in this process, then its peak RSS in MB on the last line."""
    import contextlib
    import io

    from sb3_olpomdp.cli import main as cli_main

    with contextlib.redirect_stdout(io.StringIO()):
        code = cli_main(["report", out])
    if code:
        sys.exit(code)
    print(f"peak_rss_mb {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.1f}")


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--child":
        _child(sys.argv[2])
        return
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", nargs="+", default=list(DEFAULT_GRID), help="TASKSxALGOSxSEEDS points")
    p.add_argument("--steps", type=int, default=100_000, help="env steps per run")
    p.add_argument("--eval-every", type=int, default=1000, help="env steps between evaluations")
    p.add_argument("--dump-every", type=int, default=500, help="env steps between SB3 logger dumps")
    p.add_argument("--dump-keys", type=int, default=12, help="SB3 logger keys per dump (at most 12)")
    args = p.parse_args()
    print(
        f"CPU: {cpu_name()}, {len(os.sched_getaffinity(0))} cores; "
        f"Python {platform.python_version()}; {args.steps} steps/run, evaluation every {args.eval_every}, "
        f"{args.dump_keys} SB3 keys every {args.dump_every}"
    )
    print(f"{'tasks x algos x seeds':>22} {'runs':>6} {'event MB':>9} {'seconds':>8} {'s/run':>7} {'peak RSS MB':>12}")
    for point in args.grid:
        tasks, algos, seeds = (int(v) for v in point.split("x"))
        root = Path(tempfile.mkdtemp(prefix="report-scaling-"))
        try:
            runs = make_suite(root / "out", tasks, algos, seeds, args)
            size = sum(f.stat().st_size for f in (root / "out").rglob("events.out.tfevents.*")) / 1e6
            seconds, peak = measure(root / "out")
            print(
                f"{point:>22} {runs:>6} {size:>9.1f} {seconds:>8.1f} {seconds / runs:>7.3f} {peak:>12.0f}", flush=True
            )
        finally:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
