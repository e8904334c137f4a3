"""The driver of :func:`sb3_olpomdp.fused.step.advance`: training, evaluation and replay of R runs in blocks
(:func:`run_blocks`, parallel over blocks).

:func:`run_blocks` cuts the runs into blocks of up to ``block``, one block per ``prange`` iteration, copies each
into private lane-major arrays (:func:`.state.lanes_of`; no false sharing between threads), advances it and
writes it back.  A block's runs must be at the same step of their episodes (they reset together); blocks are
padded to whole vectors as :func:`padded_width` says.  Results do not depend on the blocks: a lane does exactly
the operations of a single learner.
"""

from __future__ import annotations

import numba
from numba import prange

from sb3_olpomdp.fused.state import Given, Runs, lanes_of, scratch, store
from sb3_olpomdp.fused.step import advance
from sb3_olpomdp.fused.task import Task
from sb3_olpomdp.fused.update import Options

#: A block of fewer runs than a multiple of this is padded up to one with copies of its first run: the
#: compiler's vector loop takes 16 lanes at a time (4 doubles x 4 interleaved), and lanes beyond the last
#: multiple of 16 run in a scalar remainder loop at a quarter of the speed (see ``benchmarks/``).
LANE_MULTIPLE = 16


@numba.njit(cache=True)
def padded_width(n: int, lanes: int) -> int:
    """Lanes a block of ``n`` runs is given: ``n`` rounded up to a multiple of ``lanes`` (when ``lanes > 1``)
    if at least a quarter of the padded lanes are real runs (below that the scalar remainder is faster)."""
    if lanes <= 1:
        return n
    w = -(-n // lanes) * lanes
    return w if 4 * n >= w else n


@numba.njit(parallel=True, cache=True)
def run_blocks(runs: Runs, task: Task, opts: Options, n_steps: int, t0: int, block: int, lanes: int, learn: bool,
               greedy: bool, given: Given | None) -> None:  # fmt: skip
    """Advance every run by ``n_steps`` steps of Table 1 (``learn``) or of its fixed policy (evaluation), in
    blocks of up to ``block`` runs in lock-step, parallel over blocks.

    :param runs: the runs (updated in place); the runs of a block must be at the same ``ep_step``
    :param t0: updates done so far (the same for every run)
    :param lanes: pad blocks as :func:`padded_width` says for it (:data:`LANE_MULTIPLE`; 1: never)
    :param greedy: take the most probable actions (evaluation); the uniforms are drawn all the same
    :param given: None (:func:`.state.nothing_given`), or for one run (replay, ``block`` 1) its episode starts and
        uniforms, and the arrays to record its steps in
    """
    n_runs = runs.theta.shape[0]
    n_blocks = (n_runs + block - 1) // block
    for blk in prange(n_blocks):
        lo = blk * block
        hi = min(n_runs, lo + block)
        w = padded_width(hi - lo, lanes)
        blk_lanes = lanes_of(runs, lo, hi, w)
        es0 = runs.ep_step[lo]
        if w == 1:  # a literal width: the single-run specialisation of the step, its lane loops gone
            work = scratch(task.layout, task.width, 1)
            es = advance(blk_lanes, work, task, opts, 1, es0, n_steps, t0, learn, greedy, given)
        else:
            work = scratch(task.layout, task.width, w)
            es = advance(blk_lanes, work, task, opts, w, es0, n_steps, t0, learn, greedy, given)
        store(runs, blk_lanes, lo, hi, es)
