"""The step of Table 1 for a block of runs: the only place where the task, the policy and the update meet.

Per environment step, for every lane (run) ``b`` of the block (one iteration of Table 1, lines 4-8):

* line 4 -- ``y_t = float32(observe(state_t)) * obs_scale`` (Sec. 3.3: d, e, d_dot, e_dot);
* line 5 -- the forward pass of Fig. 1 (tanh hidden layers, eq. 12; linear output layer), the soft-max of
  eq. (3), and ``u_t`` drawn by inverting the CDF with one float32 uniform -- exactly
  :func:`sb3_olpomdp.score_function.sample_categorical`;
* line 6 -- one RK4 step of eq. (10)-(11) and ``r(i_{t+1}) = reward(d_{t+1})``;
* line 7 / eq. (2), (4)-(6) -- the soft-max error ``e_j = d_j - Pr_j`` (eq. 4) as the output local gradient
  (eq. 5, linear outputs), back-propagated with ``delta_h = (1 - h^2) sum_k delta_k w_kj`` (eq. 6); every
  weight's score is ``delta_j * y`` and ``z <- beta z + score``;
* line 8 / eq. (7) -- ``theta <- theta + alpha (r z)`` (or a variant's step, :mod:`.update`).

:func:`advance` takes these steps ``n_steps`` times.  Training, evaluation and replay (:mod:`.drivers`) are its
flags: ``learn`` (lines 7-8), ``greedy`` (the most probable action), and :class:`~.state.Given` draws with a
record of every step.  A block of any width B (1 included) is advanced in lock-step: every loop over lanes is
independent and free of calls and branches, so LLVM vectorises the whole step across runs, and a lane does the
scalar operations of one learner; for a block, LLVM is told to use 512-bit vectors and that the block's arrays
do not overlap (:mod:`.simd`).  Called with the width a literal 1, numba compiles it once more for a single
run, the loops over lanes gone.  The pieces are inlined (numba IR) into this one function, and it is compiled
without numba's reference counting (``_nrt=False``; the functions it calls are compiled with its flags): its arrays
are all the caller's and it creates none (no slices: element loops), so it needs no counts, while the counts numba
kept of the block's arrays were atomic ``lock`` instructions, about 450 ns per block-step, a third of a 32-lane step
(``benchmarks/profile_step.py``).  (With the counts gone, a piece as a call of its own measured no faster.)  It is
compiled with IEEE-754 arithmetic only (:data:`.simd.IEEE_ONLY`), so that its lanes, its remainders and the
single-run step compute every number alike.
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_olpomdp.fused.policy import back_propagate, choose, draw, forward, most_probable, soft_max
from sb3_olpomdp.fused.rng import uniform_f32
from sb3_olpomdp.fused.simd import IEEE_ONLY, arrays_do_not_overlap, prefer_wide_vectors
from sb3_olpomdp.fused.state import Given, Lanes, Scratch
from sb3_olpomdp.fused.task import Task, draw_start, move_lanes, observe_lanes
from sb3_olpomdp.fused.update import Options, ascend, rule_coefficients, signal


@numba.njit(cache=True, error_model="numpy")
def start_episodes(lanes: Lanes, protocol: int, given: Given | None, n_b: int) -> None:
    """Every lane's episode start: the given one (replay) or drawn (:func:`.task.draw_start`; the first episode's
    for lanes not started)."""
    if given is not None:  # element loops: a slice is a view, which needs NRT (see :func:`advance`)
        e, n_state = lanes.n_done[0], lanes.state.shape[0]
        for q in range(n_state):
            lanes.state[q, 0] = given.starts[e, q]
        for q in range(lanes.target.shape[0]):
            lanes.target[q, 0] = given.starts[e, n_state + q]
        return
    for b in range(n_b):
        draw_start(protocol, lanes.rng, b, lanes.state, lanes.target, not lanes.started[b])
        lanes.started[b] = True
        lanes.ep_return[b] = 0.0


@numba.njit(cache=True, error_model="numpy")
def end_episodes(lanes: Lanes, opts: Options, learn: bool, n_b: int) -> None:
    """Record every lane's return (while ``returns`` has room); with ``trace_reset`` zero the traces."""
    if learn and opts.trace_reset:
        for k in range(lanes.z.shape[0]):
            for b in range(n_b):
                lanes.z[k, b] = np.float32(0.0)
    cap = lanes.returns.shape[1]
    for b in range(n_b):
        if lanes.n_done[b] < cap:
            lanes.returns[b, lanes.n_done[b]] = lanes.ep_return[b]
        lanes.n_done[b] += 1


# ``_nrt`` (see above) is a private flag of numba's, which its type stubs do not list: hence the ignore
@numba.njit(cache=True, error_model="numpy", _nrt=False, fastmath=IEEE_ONLY)  # type: ignore[call-overload]
def advance(
    lanes: Lanes,
    work: Scratch,
    task: Task,
    opts: Options,
    n_b: int,
    es: int,
    n_steps: int,
    t0: int,
    learn: bool,
    greedy: bool,
    given: Given | None,
) -> int:
    """``n_steps`` steps of Table 1 (lines 4-8) for the first ``n_b`` lanes of a block, in place.

    :param lanes: the block; ``work``: its work arrays (:func:`.state.scratch`, allocated by the caller: the step
        creates no array)
    :param task: the network and the env; ``opts``: the learning rule
    :param n_b: the block's width (a literal 1 for a single run)
    :param es: the block's step in the current episode (0: start episodes first)
    :param t0: updates done before (Adam's bias correction and the running mean's ``1/t`` count from it)
    :param learn: do lines 7-8 (training, replay), or not (evaluation: ``theta`` fixed)
    :param greedy: take the most probable action instead of drawing (evaluation; the uniforms are drawn all the same)
    :param given: None, or draws to use instead of the generators' and arrays to record each step in (lane 0;
        replay).  A type, not a value, so that numba compiles the replay apart: its stores into ``given`` could
        alias the lanes' arrays, which made the single-run step 25% slower.
    :return: the block's step in the episode after the call
    """
    prefer_wide_vectors(n_b)  # :mod:`.simd`: 8 doubles or 16 floats per vector on AVX-512
    arrays_do_not_overlap(n_b)  # the block's arrays are private copies, the task's read only
    layout = task.layout
    t = t0
    for i in range(n_steps):
        if es == 0:
            start_episodes(lanes, task.protocol, given, n_b)
        if given is None:
            for b in range(n_b):
                work.u[b] = uniform_f32(lanes.rng, b)
        else:
            work.u[0] = given.uniforms[i]
        observe_lanes(lanes, task.obs_scale, work, n_b)  # line 4: y_t
        forward(lanes.theta, layout, work, n_b)  # line 5: Fig. 1, eq. (12)
        soft_max(layout, work, n_b)  # line 5: eq. (3)
        draw(layout, work, n_b)  # line 5: u_t
        if greedy:
            most_probable(layout, work, n_b)
        choose(layout, work, n_b)  # line 7: eq. (4)
        move_lanes(lanes, task.coef, work, n_b)  # line 6: eq. (10)-(11), r(i_{t+1})
        if learn:  # lines 7-8, layers output to input: eq. (5)-(6) with theta_t, then eq. (2) and (7)
            t += 1
            signal(lanes.baseline, work, opts, t, n_b)
            c = rule_coefficients(opts, t)
            for layer in range(layout.shape[0] - 1, -1, -1):
                if layer > 0:
                    back_propagate(lanes.theta, layout, work, layer, n_b)
                ascend(lanes, layout, work, opts, c, layer, n_b)
        es += 1
        if es >= task.episode_steps:
            es = 0
            end_episodes(lanes, opts, learn, n_b)
        if given is not None:
            for q in range(given.states.shape[1]):  # an element loop: a slice is a view, which needs NRT
                given.states[i, q] = lanes.state[q, 0]
            given.actions[i] = work.action[0]
            given.rewards[i] = work.reward[0]
    return es
