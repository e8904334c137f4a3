"""Where the fused engine's step spends its time: ``perf`` samples mapped onto the compiled step's instructions.

    python benchmarks/profile_step.py [--runs 32] [--steps 2000000] [--threads 1] [--out DIR] [--window 100]

Trains ``--runs`` runs of the paper's 4-3-4 network on the fixed protocol for ``--steps`` env steps while
``perf record -e cpu-clock`` (a software event: it works where the hardware counters are not exposed, as on
our machines) samples this process. numba's code is JIT-compiled, so perf knows no symbols for it: the
script reads the hottest samples' memory mapping back from this process, disassembles it with ``objdump``
and writes ``DIR/annotated.txt`` (every instruction with its sample count) and prints the hottest windows of
``--window`` instructions with their share of the samples. A window is then read by its instructions: the
``vdivpd`` and the fdlibm ``exp`` chain of ``tanh32``, the float32 ``vmulps``/``vaddps`` of the trace update,
the ``vsqrtpd`` of the reward, and so on (the step is one function: :func:`sb3_olpomdp.fused.step.advance`).

Needs ``perf`` (Debian's linux-perf) and ``objdump`` (binutils); nothing of the project depends on it. With
``--threads 1`` and 32 runs the block is the one each of the two threads advances when 64 runs train.
"""

from __future__ import annotations

import argparse
import collections
import ctypes
import os
import re
import signal
import subprocess
import tempfile
import time
from pathlib import Path


def _parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--steps", type=int, default=2_000_000, help="env steps per run while sampling")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path(tempfile.gettempdir()) / "sb3_olpomdp_profile")
    parser.add_argument("--window", type=int, default=100, help="instructions per reported window")
    parser.add_argument("--top", type=int, default=12, help="windows to print")
    return parser.parse_args()


def sample(engine, n_steps: int, data: Path) -> tuple[list[int], float]:
    """(instruction pointers of perf's cpu-clock samples of this process, env-steps/s) while ``engine`` trains."""
    cmd = ["perf", "record", "-e", "cpu-clock", "-F", "9999", "-p", str(os.getpid()), "-o", str(data)]
    perf = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)  # perf attached
    start = time.perf_counter()
    engine.learn_steps(n_steps)
    rate = engine.n_runs * n_steps / (time.perf_counter() - start)
    perf.send_signal(signal.SIGINT)
    perf.wait()
    out = subprocess.run(["perf", "script", "-i", str(data), "-F", "ip"], capture_output=True, text=True, check=True)
    return [int(word, 16) for word in out.stdout.split()], rate


def mapping_of(address: int) -> tuple[int, int]:
    """The ``[start, end)`` of this process's memory mapping that holds ``address``."""
    with open("/proc/self/maps") as maps:
        for line in maps:
            lo, hi = (int(x, 16) for x in line.split()[0].split("-"))
            if lo <= address < hi:
                return lo, hi
    raise LookupError(f"{address:#x} is in no mapping of this process")


def annotate(ips: list[int], out: Path) -> tuple[list[tuple[int, str]], int]:
    """Disassemble the mapping of the most sampled page; ``[(samples, instruction line)]`` and the samples in it."""
    top = collections.Counter(ip >> 12 for ip in ips).most_common(1)[0][0] << 12
    lo, hi = mapping_of(top)
    code = out / "code.bin"
    code.write_bytes(ctypes.string_at(lo, hi - lo))
    hist = collections.Counter(ip for ip in ips if lo <= ip < hi)
    cmd = ["objdump", "-D", "-b", "binary", "-m", "i386:x86-64", f"--adjust-vma={lo:#x}", "--no-show-raw-insn"]
    cmd.append(str(code))
    rows = []
    for line in subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(.*)", line)
        if m:
            rows.append((hist.get(int(m.group(1), 16), 0), f"{m.group(1)}  {m.group(2)}"))
    (out / "annotated.txt").write_text("\n".join(f"{n:7d}  {text}" for n, text in rows) + "\n")
    return rows, sum(hist.values())


def hottest_windows(rows: list[tuple[int, str]], window: int, top: int) -> list[tuple[int, int]]:
    """``top`` non-overlapping windows of ``window`` instructions, most samples first: ``(samples, first row)``."""
    sums = sorted(((sum(n for n, _ in rows[k : k + window]), k) for k in range(0, len(rows), 10)), reverse=True)
    chosen: list[tuple[int, int]] = []
    for s, k in sums:
        if s and all(abs(k - j) >= window for _, j in chosen):
            chosen.append((s, k))
        if len(chosen) == top:
            break
    return chosen


def main() -> None:
    args = _parse()
    import numba

    numba.set_num_threads(args.threads)
    from sb3_olpomdp.fused import FusedOLPOMDP

    args.out.mkdir(parents=True, exist_ok=True)
    engine = FusedOLPOMDP(n_runs=args.runs, learning_rate=1e-5, beta=0.999, net_arch=[3], protocol="fixed")
    engine.learn_steps(1000)  # compile / load
    ips, rate = sample(engine, args.steps, args.out / "perf.data")
    rows, inside = annotate(ips, args.out)
    print(
        f"{args.runs} runs, {args.threads} thread(s): {rate / 1e6:.1f}M env-steps/s while sampled; {len(ips)} "
        f"samples, {inside} ({100 * inside / len(ips):.0f}%) in the compiled step's mapping"
    )
    for s, k in hottest_windows(rows, args.window, args.top):
        hot = max(rows[k : k + args.window])
        print(
            f"{100 * s / len(ips):5.1f}%  rows {k}-{k + args.window} of {args.out / 'annotated.txt'}"
            f"  (hottest: {hot[1]})"
        )


if __name__ == "__main__":
    main()
