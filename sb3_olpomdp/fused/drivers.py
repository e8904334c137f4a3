"""The driver of :func:`sb3_olpomdp.fused.step.advance`: training, evaluation and replay of R runs in blocks
(:func:`run_blocks`, parallel over blocks).

:func:`run_blocks` cuts the runs into blocks of up to ``block`` and gives them to numba's number of threads;
each thread's :func:`run_block` copies its block into private lane-major arrays (:func:`.state.lanes_of`; no
false sharing between threads), advances it and writes it back, the GIL released.  (Python threads rather than
a ``prange``: the parallel-loop machinery of numba cost a third of a cold start's compilation.)  A block's runs
must be at the same step of their episodes (they reset together); blocks are padded to whole vectors as
:func:`padded_width` says.  Results do not depend on the blocks: a lane does exactly the operations of a single
learner.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numba

from sb3_olpomdp.fused.state import Given, Runs, lanes_of, scratch, store
from sb3_olpomdp.fused.step import advance
from sb3_olpomdp.fused.task import Task
from sb3_olpomdp.fused.update import Options

#: A block of fewer runs than a multiple of this is padded up to one with copies of its first run: a vector
#: holds 8 doubles (AVX-512, :mod:`.simd`), and lanes beyond the last whole vector run in a scalar remainder loop
#: at a fraction of the speed.  (16 padded a setting's 50 runs per thread to 64 lanes: 9% slower than 56,
#: ``benchmarks/fused_throughput.py``.)
LANE_MULTIPLE = 8
#: Fewer runs than this per block take the single-run step, run by run: a block of 2-3 runs padded to a vector
#: is slower than 2-3 single runs.
MIN_BLOCK_RUNS = 4


@numba.njit(cache=True)
def padded_width(n: int, lanes: int) -> int:
    """Lanes a block of ``n`` runs is given: ``n`` rounded up to a multiple of ``lanes`` (when ``lanes > 1``)
    if at least a quarter of the padded lanes are real runs (below that the scalar remainder is faster)."""
    if lanes <= 1:
        return n
    w = -(-n // lanes) * lanes
    return w if 4 * n >= w else n


@numba.njit(cache=True, nogil=True)
def run_block(
    runs: Runs,
    task: Task,
    opts: Options,
    n_steps: int,
    t0: int,
    lo: int,
    hi: int,
    lanes: int,
    learn: bool,
    greedy: bool,
    given: Given | None,
) -> None:
    """Advance runs ``lo .. hi - 1`` (one block, at the same ``ep_step``) by ``n_steps`` steps in lock-step, in place
    (the arguments as :func:`run_blocks`'s)."""
    w = padded_width(hi - lo, lanes)
    blk_lanes = lanes_of(runs, lo, hi, w)
    es0 = runs.ep_step[lo]
    work = scratch(task.layout, task.width, w)
    if w == 1:  # a literal width: the single-run specialisation of the step, its lane loops gone
        es = advance(blk_lanes, work, task, opts, 1, es0, n_steps, t0, learn, greedy, given)
    else:
        es = advance(blk_lanes, work, task, opts, w, es0, n_steps, t0, learn, greedy, given)
    store(runs, blk_lanes, lo, hi, es)


def run_blocks(
    runs: Runs,
    task: Task,
    opts: Options,
    n_steps: int,
    t0: int,
    block: int,
    lanes: int,
    learn: bool,
    greedy: bool,
    given: Given | None,
) -> None:
    """Advance every run by ``n_steps`` steps of Table 1 (``learn``) or of its fixed policy (evaluation), in
    blocks of up to ``block`` runs in lock-step, parallel over blocks (``numba.get_num_threads()`` threads).

    :param runs: the runs (updated in place); the runs of a block must be at the same ``ep_step``
    :param t0: updates done so far (the same for every run)
    :param lanes: pad blocks as :func:`padded_width` says for it (:data:`LANE_MULTIPLE`; 1: never)
    :param greedy: take the most probable actions (evaluation); the uniforms are drawn all the same
    :param given: None (:func:`.state.nothing_given`), or for one run (replay, ``block`` 1) its episode starts and
        uniforms, and the arrays to record its steps in
    """
    n_runs = runs.theta.shape[0]
    spans = [(lo, min(n_runs, lo + block)) for lo in range(0, n_runs, block)]
    n_steps, t0, lanes, learn, greedy = int(n_steps), int(t0), int(lanes), bool(learn), bool(greedy)
    threads = min(numba.get_num_threads(), len(spans))
    if threads <= 1:
        for lo, hi in spans:
            run_block(runs, task, opts, n_steps, t0, lo, hi, lanes, learn, greedy, given)
        return
    with ThreadPoolExecutor(threads) as pool:
        blocks = [
            pool.submit(run_block, runs, task, opts, n_steps, t0, lo, hi, lanes, learn, greedy, given)
            for lo, hi in spans
        ]
        for done in blocks:
            done.result()
