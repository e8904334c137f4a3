"""The soft-max policy of Fig. 1 on the lanes of a block: forward pass, soft-max, draw (Table 1 line 5) and the
back-propagation of the score (eq. 4-6).

Arrays are lane-major, one lane per run: ``theta`` (K, B) float32, laid out like
:meth:`sb3_olpomdp.policies.OLPOMDPPolicy.flatten_parameters` (per layer the weight matrix row-major
``(n_out, n_in)`` then the bias), ``layout[l] = (w_offset, b_offset, n_in, n_out)``.  The work arrays are
those of :class:`sb3_olpomdp.fused.state.Scratch`: ``acts[l]`` (width + 1, B) holds the input of layer ``l``
and, at row ``n_in``, the constant 1 whose weight is the bias; ``delta[l]`` (width, B) the local gradients of
layer ``l``'s outputs.  Every loop over lanes is free of calls and branches (selects only), so LLVM
vectorises it; the float32 operations of a lane are those of ``sb3_olpomdp.score_function``, in its order.

``tanh`` uses :func:`.lanemath.tanh` (float64) and the soft-max :func:`.lanemath.expf` (float32); libm calls do not
vectorise.
"""

from __future__ import annotations

import numba
import numpy as np

from sb3_olpomdp.fused import lanemath
from sb3_olpomdp.fused.state import Scratch

#: Soft-max numerators (and trace entries, :mod:`.update`) below this magnitude are set to 0: a probability
#: below 1e-30 is never drawn, and keeping it out of float32's subnormals keeps the arithmetic fast.
SUBNORMAL_FLUSH = np.float32(1e-30)

#: The lane functions are inlined into the step (numba IR; see :mod:`.step`).
_jit = numba.njit(cache=True, error_model="numpy", inline="always")


@numba.njit(cache=True, error_model="numpy", inline="always")
def tanh32(a: np.float32) -> np.float32:
    """float32 ``tanh`` (eq. 12) via a float64 one: within 1 ulp of ``np.tanh`` on float32.

    libm's ``tanhf`` costs ~90 ns here, four times the rest of a hidden unit; :func:`.lanemath.tanh` (float64,
    within a few ulp, branch-free, one division) rounded to float32 is correctly rounded but for rare
    double-rounding ties, and a loop over lanes vectorises it.
    """
    return np.float32(lanemath.tanh(float(a)))


@numba.njit(cache=True, error_model="numpy", inline="always")
def exp32(a: np.float32) -> np.float32:
    """float32 ``exp`` of the soft-max (eq. 3): :func:`.lanemath.expf`, within 1 ulp of ``float32(e^a)`` like the
    SB3 path's float32 soft-max (vectorisable, 16 floats a vector; the float64 ``exp`` it replaced cost the single
    run 9% of its step)."""
    return lanemath.expf(a)


@numba.njit(cache=True, error_model="numpy", inline="always")
def param_index(w_off: int, b_off: int, n_in: int, j: int, i: int) -> np.uint64:
    """Index in ``theta`` of the weight from input ``i`` to unit ``j``; input ``n_in`` is the bias's constant 1.

    Unsigned, so that numba indexes with it as it is (a signed index is first wrapped when negative).
    """
    return np.uint64(w_off + j * n_in + i if i < n_in else b_off + j)


@_jit
def forward(theta: np.ndarray, layout: np.ndarray, work: Scratch, n_b: int) -> None:
    """The forward pass of Fig. 1: tanh hidden layers (eq. 12) into ``work.acts[l + 1]``, the linear output layer
    (Sec. 3.3) into ``work.delta[L - 1]`` (the logits ``o_j``).  ``work.acts[0]`` must hold ``y_t``."""
    acts, delta, acc = work.acts, work.delta, work.acc
    last = layout.shape[0] - 1
    for layer in range(last + 1):
        w_off, b_off, n_in, n_out = layout[layer, 0], layout[layer, 1], layout[layer, 2], layout[layer, 3]
        for j in range(n_out):
            k = param_index(w_off, b_off, n_in, j, 0)
            for b in range(n_b):  # the first term as it is (0 + p == p): no zeroing, which LLVM makes a memset call
                acc[b] = theta[k, b] * acts[layer, 0, b]
            for i in range(1, n_in + 1):  # o_j = sum_i w_ji y_i + bias_j (the bias last)
                k = param_index(w_off, b_off, n_in, j, i)
                for b in range(n_b):
                    acc[b] += theta[k, b] * acts[layer, i, b]
            if layer < last:
                for b in range(n_b):
                    acts[layer + 1, j, b] = tanh32(acc[b])
            else:
                for b in range(n_b):
                    delta[last, j, b] = acc[b]


@_jit
def soft_max(layout: np.ndarray, work: Scratch, n_b: int) -> None:
    """eq. (3)'s numerators in place of the logits in ``work.delta[L - 1]``: ``exp(o_j - max o)``, stabilised by the
    max like the SB3 path, those below :data:`SUBNORMAL_FLUSH` set to 0; their sum into ``work.total``."""
    last = layout.shape[0] - 1
    n_act = layout[last, 3]
    delta, mx, total = work.delta, work.mx, work.total
    for b in range(n_b):
        mx[b] = delta[last, 0, b]
        total[b] = np.float32(0.0)
    for j in range(1, n_act):
        for b in range(n_b):
            mx[b] = max(mx[b], delta[last, j, b])
    for j in range(n_act):
        for b in range(n_b):
            ex = exp32(delta[last, j, b] - mx[b])
            if ex < SUBNORMAL_FLUSH:
                ex = np.float32(0.0)
            delta[last, j, b] = ex
            total[b] += ex


@_jit
def draw(layout: np.ndarray, work: Scratch, n_b: int) -> None:
    """Table 1 line 5: ``u_t ~ mu(theta, y_t)`` by inverting the CDF with one float32 uniform ``work.u[b]``
    (``sb3_olpomdp.score_function.sample_categorical``: the count of ``cumsum(Pr) <= u``), into ``work.action``.

    ``work.delta[L - 1]`` must hold the soft-max numerators and ``work.total`` their sum (:func:`soft_max`);
    it is left holding ``-Pr_j`` (eq. 4 with ``d_j = 0``, completed by :func:`choose`).
    """
    last = layout.shape[0] - 1
    n_act = layout[last, 3]
    delta, u, action, total, cum = work.delta, work.u, work.action, work.total, work.cum
    for b in range(n_b):
        cum[b] = np.float32(0.0)
        action[b] = 0
    for j in range(n_act):
        for b in range(n_b):
            p = delta[last, j, b] / total[b]
            delta[last, j, b] = -p
            cum[b] += p
            if cum[b] <= u[b]:
                action[b] += 1


@_jit
def most_probable(layout: np.ndarray, work: Scratch, n_b: int) -> None:
    """The first most probable action instead of the drawn one (greedy evaluation), from ``-Pr_j`` (:func:`draw`)."""
    last = layout.shape[0] - 1
    delta, best, action = work.delta, work.best, work.action
    for b in range(n_b):
        best[b] = np.float32(-1.0)
        action[b] = 0
    for j in range(layout[last, 3]):
        for b in range(n_b):
            p = -delta[last, j, b]
            better = p > best[b]
            best[b] = p if better else best[b]
            action[b] = j if better else action[b]


@_jit
def choose(layout: np.ndarray, work: Scratch, n_b: int) -> None:
    """The action taken, ``u_t`` clipped to n - 1 (``sample_categorical``), and the soft-max error of eq. (4),
    ``e_j = d_j - Pr_j`` with ``d_j = 1`` for it, in ``work.delta[L - 1]``: the output layer's local gradient
    (eq. 5, the outputs being linear)."""
    last = layout.shape[0] - 1
    n_act = layout[last, 3]
    delta, action = work.delta, work.action
    for b in range(n_b):
        action[b] = min(action[b], n_act - 1)
    for j in range(n_act):  # a select, so that the loop vectorises
        for b in range(n_b):
            dj = delta[last, j, b]
            delta[last, j, b] = (dj + np.float32(1.0)) if action[b] == j else dj


@_jit
def back_propagate(theta: np.ndarray, layout: np.ndarray, work: Scratch, layer: int, n_b: int) -> None:
    """eq. (6): the local gradients of layer ``layer``'s inputs, ``delta_i = (1 - h_i^2) sum_j delta_j w_ji``
    (tanh' = 1 - h^2), into ``delta[layer - 1]``; with ``theta`` before this step's update (the score is
    taken at theta_t)."""
    acts, delta, acc = work.acts, work.delta, work.acc
    w_off, n_in, n_out = layout[layer, 0], layout[layer, 2], layout[layer, 3]
    for i in range(n_in):
        for b in range(n_b):  # the first term as it is (see :func:`forward`)
            acc[b] = delta[layer, 0, b] * theta[w_off + i, b]
        for j in range(1, n_out):
            k = np.uint64(w_off + j * n_in + i)  # unsigned: see :func:`param_index`
            for b in range(n_b):
                acc[b] += delta[layer, j, b] * theta[k, b]
        for b in range(n_b):
            h = acts[layer, i, b]
            delta[layer - 1, i, b] = (np.float32(1.0) - h * h) * acc[b]
