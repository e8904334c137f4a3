"""The learner state as data: R runs as the engine holds them (:class:`Runs`), a block of them lane-major
(:class:`Lanes`), the copies between the two, and a step's work arrays (:class:`Scratch`).

One learner is one row of every :class:`Runs` array: its flat parameter vector ``theta`` (float32, laid out like
:meth:`sb3_olpomdp.policies.OLPOMDPPolicy.flatten_parameters`), its eligibility trace ``z`` (float32), the
moments of its step rule, its OLGARB baseline, the vehicle state ``(x, y, psi, v_x, v_psi)`` and the target
(float64), the position in the current episode and a SplitMix64 generator state (:mod:`.rng`).  A block of B
runs is advanced in lock-step as :class:`Lanes`: the same arrays transposed, one lane (column) per run, so that
every loop over lanes reads contiguous memory and vectorises.  Adding a state array is a field here, in
:func:`lanes_of` and :func:`store`, and in the engine's ``Runs``.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

#: The copies' element loops are inlined into :func:`lanes_of` and :func:`store` (numba IR): one compiled function
#: each, not one per array type (a cold start compiles faster).
_inline = numba.njit(cache=True, inline="always")


class Runs(NamedTuple):
    """The arrays of R runs a kernel call advances, one row per run (all updated in place).

    :param theta: (R, K) float32 parameters; ``z``: (R, K) float32 eligibility traces ((R, 0) to evaluate)
    :param m1: (R, K) float32 Adam first moments; ``m2``: (R, K) Adam / RMSprop second moments ((R, 0) if unused)
    :param baseline: (R,) float64 OLGARB baselines ``b``
    :param state: (R, 5) float64 vehicle states; ``target``: (R, 2) float64
    :param rng: (R,) uint64 SplitMix64 states
    :param started: (R,) bool, False until the first episode started (chase places the robot then)
    :param ep_step: (R,) int64 steps taken in the current episode (0: draw a start first)
    :param ep_return: (R,) float64 return of the current episode so far
    :param n_done: (R,) int64 episodes finished so far into ``returns``
    :param returns: (R, E) float64; each finished episode's return goes to ``returns[r, n_done[r]]`` (ignored
        once ``n_done[r] == E``)
    """

    theta: np.ndarray
    z: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    baseline: np.ndarray
    state: np.ndarray
    target: np.ndarray
    rng: np.ndarray
    started: np.ndarray
    ep_step: np.ndarray
    ep_return: np.ndarray
    n_done: np.ndarray
    returns: np.ndarray


class Lanes(NamedTuple):
    """A block of :class:`Runs`, lane-major: ``theta``, ``z``, ``m1``, ``m2`` (K, B), ``state`` (5, B), ``target``
    (2, B), the per-run vectors (B,) and ``returns`` (B, E) -- the fields of :class:`Runs`, in their order, but
    ``ep_step``: the block's step in the episode is one number for all its lanes (they reset together)."""

    theta: np.ndarray
    z: np.ndarray
    m1: np.ndarray
    m2: np.ndarray
    baseline: np.ndarray
    state: np.ndarray
    target: np.ndarray
    rng: np.ndarray
    started: np.ndarray
    ep_return: np.ndarray
    n_done: np.ndarray
    returns: np.ndarray


class Given(NamedTuple):
    """Draws given instead of taken from the generators, and the record of each step (replay, for tests); None
    (:func:`nothing_given`) to draw and record nothing.

    :param starts: (n_episodes, 7) float64 episode starts ``(x, y, psi, v_x, v_psi, tx, ty)`` of lane 0
    :param uniforms: (k,) float32 action uniforms of lane 0, one per step
    :param states: (k, 5) float64 state after each step; ``actions``: (k,) int64; ``rewards``: (k,) float64
    """

    starts: np.ndarray
    uniforms: np.ndarray
    states: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray


def nothing_given() -> Given | None:
    """No :class:`Given`: draws from the generators, no record (None, typed as the kernels' ``given`` argument: the
    kernels' branches for a replay are compiled out)."""
    return None


class Scratch(NamedTuple):
    """The work arrays of one step of a block of B lanes (:func:`scratch`).

    :param acts: (L + 1, width + 1, B) float32; ``acts[l]`` is layer ``l``'s input, and ``acts[l, n_in]`` the
        constant 1 whose weight is the bias
    :param delta: (L, width, B) float32 local gradients of each layer's outputs (first the logits)
    :param acc: (B,) float32 sums; ``mx``, ``total``, ``cum``: (B,) float32 the soft-max's max, sum and cumulative
        sum; ``best``: (B,) float32 the greedy choice's best probability (every array of the step is a field of its
        own: a view such as ``delta[l]`` would count a reference at every step)
    :param u: (B,) float32 action uniforms of the step; ``sig``: (B,) float32 reward signal of eq. (7)
    :param action: (B,) int64 chosen actions; ``tau``: (2, B) float64 their thrusts; ``reward``: (B,) float64
    """

    acts: np.ndarray
    delta: np.ndarray
    acc: np.ndarray
    mx: np.ndarray
    total: np.ndarray
    cum: np.ndarray
    best: np.ndarray
    u: np.ndarray
    sig: np.ndarray
    action: np.ndarray
    tau: np.ndarray
    reward: np.ndarray


@numba.njit(cache=True)
def scratch(layout: np.ndarray, width: int, n_b: int) -> Scratch:
    """Work arrays for a block of ``n_b`` lanes, with every layer's bias input set to 1."""
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width + 1, n_b), dtype=np.float32)
    for layer in range(n_layers):
        acts[layer, layout[layer, 2], :] = np.float32(1.0)
    delta = np.zeros((n_layers, width, n_b), dtype=np.float32)
    f32 = [np.zeros(n_b, dtype=np.float32) for _ in range(7)]  # acc, mx, total, cum, best, u, sig
    action = np.zeros(n_b, dtype=np.int64)
    return Scratch(
        acts, delta, f32[0], f32[1], f32[2], f32[3], f32[4], f32[5], f32[6], action, np.zeros((2, n_b)), np.zeros(n_b)
    )


@_inline
def _lane_columns(rows: np.ndarray, lo: int, hi: int, width: int) -> np.ndarray:
    """Rows ``lo .. hi - 1`` of ``rows`` (R, m) as columns, (m, width) C-contiguous, the columns from ``hi - lo`` on
    copies of row ``lo`` (element loops: a slice assignment would compile numba's shape-mismatch messages)."""
    out = np.empty((rows.shape[1], width), dtype=rows.dtype)
    for b in range(width):
        r = lo + b if lo + b < hi else lo
        for q in range(rows.shape[1]):
            out[q, b] = rows[r, q]
    return out


@_inline
def _lane_values(values: np.ndarray, lo: int, hi: int, width: int) -> np.ndarray:
    """Entries ``lo .. hi - 1`` of ``values`` (R,), padded to ``width`` with copies of entry ``lo``."""
    out = np.empty(width, dtype=values.dtype)
    for b in range(width):
        out[b] = values[lo + b if lo + b < hi else lo]
    return out


@_inline
def _lane_rows(rows: np.ndarray, lo: int, hi: int, width: int) -> np.ndarray:
    """Rows ``lo .. hi - 1`` of ``rows`` (R, m), padded to ``width`` rows with copies of row ``lo`` (not transposed)."""
    out = np.empty((width, rows.shape[1]), dtype=rows.dtype)
    for b in range(width):
        r = lo + b if lo + b < hi else lo
        for q in range(rows.shape[1]):
            out[b, q] = rows[r, q]
    return out


@numba.njit(cache=True)
def lanes_of(runs: Runs, lo: int, hi: int, width: int) -> Lanes:
    """Private, lane-major copies of runs ``lo .. hi - 1``, padded to ``width`` lanes with copies of run ``lo``
    (padded lanes compute what run ``lo`` computes and are discarded by :func:`store`)."""
    return Lanes(
        _lane_columns(runs.theta, lo, hi, width),
        _lane_columns(runs.z, lo, hi, width),
        _lane_columns(runs.m1, lo, hi, width),
        _lane_columns(runs.m2, lo, hi, width),
        _lane_values(runs.baseline, lo, hi, width),
        _lane_columns(runs.state, lo, hi, width),
        _lane_columns(runs.target, lo, hi, width),
        _lane_values(runs.rng, lo, hi, width),
        _lane_values(runs.started, lo, hi, width),
        _lane_values(runs.ep_return, lo, hi, width),
        _lane_values(runs.n_done, lo, hi, width),
        _lane_rows(runs.returns, lo, hi, width),
    )


@_inline
def _store_columns(rows: np.ndarray, columns: np.ndarray, lo: int, hi: int) -> None:
    """``rows[lo + b, q] = columns[q, b]`` for the first ``hi - lo`` columns (the inverse of :func:`_lane_columns`)."""
    for b in range(hi - lo):
        for q in range(rows.shape[1]):
            rows[lo + b, q] = columns[q, b]


@_inline
def _store_values(values: np.ndarray, lanes: np.ndarray, lo: int, hi: int) -> None:
    """``values[lo + b] = lanes[b]`` for the first ``hi - lo`` lanes."""
    for b in range(hi - lo):
        values[lo + b] = lanes[b]


@numba.njit(cache=True)
def store(runs: Runs, lanes: Lanes, lo: int, hi: int, ep_step: int) -> None:
    """Write the first ``hi - lo`` lanes back to runs ``lo .. hi - 1``, now at step ``ep_step`` of their episode."""
    _store_columns(runs.theta, lanes.theta, lo, hi)
    _store_columns(runs.z, lanes.z, lo, hi)
    _store_columns(runs.m1, lanes.m1, lo, hi)
    _store_columns(runs.m2, lanes.m2, lo, hi)
    _store_values(runs.baseline, lanes.baseline, lo, hi)
    _store_columns(runs.state, lanes.state, lo, hi)
    _store_columns(runs.target, lanes.target, lo, hi)
    _store_values(runs.rng, lanes.rng, lo, hi)
    _store_values(runs.started, lanes.started, lo, hi)
    for b in range(hi - lo):
        runs.ep_step[lo + b] = ep_step
    _store_values(runs.ep_return, lanes.ep_return, lo, hi)
    _store_values(runs.n_done, lanes.n_done, lo, hi)
    for b in range(hi - lo):
        for e in range(runs.returns.shape[1]):
            runs.returns[lo + b, e] = lanes.returns[b, e]
