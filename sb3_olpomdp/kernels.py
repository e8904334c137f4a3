"""OLPOMDP's step for MLP policies compiled with numba: the closed-form score and Table 1's lines 7-8.

:class:`~sb3_olpomdp.score_function.ClosedFormScore` computes the score of eq. (2)-(6) in NumPy, a dozen small
array operations per layer, each a few microseconds of call overhead on a network of a few thousand weights.
Here the same arithmetic is one compiled call per step for all envs:

* :func:`softmax_score` -- ``Discrete`` and ``MultiDiscrete`` actions: forward pass of Fig. 1, a draw by
  inverse CDF per soft-max (eq. 3; the uniforms come from the caller's NumPy generator), the soft-max error
  ``d_j - Pr_j`` of eq. (4), back-propagated with eq. (5)-(6), each weight's entry ``delta_j * y`` (eq. 2);
* :func:`float_score` -- ``Box`` (diagonal Gaussian) and ``MultiBinary`` (Bernoulli) actions, the same with
  their output-layer errors (``(u - o) / std^2`` and ``u - sigmoid(o)``);
* :func:`sgd_step` -- Table 1 lines 7-8: ``z' = beta z + score``, ``theta += alpha sum_i r_i z'_i``, applied
  only if every new parameter is finite (else nothing moves and it returns False);
* :func:`trace_step` -- line 7 and the ascent direction ``sum_i r_i z'_i``, for the adaptive step rules.

The network is described by a table of its linear layers (:data:`LAYER_COLUMNS`, one row per layer: the offsets
of its weights and bias in the flat parameter vector ``theta``, its sizes, the offset of its input in the
per-env work rows and its activation's code, :data:`ACTIVATIONS`). ``theta``, the score and the traces are the
flat vectors the caller already has (``theta`` a NumPy view of the torch parameters), so the torch policy sees
every update. The kernels are compiled on first use and cached on disk (:mod:`sb3_olpomdp._numba_cache`).

Reductions are compiled with ``fastmath`` reassociation and contraction (sums vectorised, fused multiply-adds):
results differ from NumPy's in float32 rounding only. NaN and infinity keep their IEEE meaning (no ``nnan`` or
``ninf``), which the finite checks rely on.
"""

from __future__ import annotations

import numba
import numpy as np
from torch import nn

from sb3_olpomdp._numba_cache import njit_cached

#: fastmath flags: reassociation (vectorised sums), contraction (FMA), no signed zeros; never nnan/ninf
FASTMATH = {"reassoc", "contract", "nsz"}

#: Hidden-layer activation codes (the output layer is linear: ``IDENTITY``)
IDENTITY, TANH, RELU, LEAKY_RELU, ELU, SIGMOID, SILU = range(7)
ACTIVATIONS: dict[type[nn.Module], int] = {
    nn.Identity: IDENTITY,
    nn.Tanh: TANH,
    nn.ReLU: RELU,
    nn.LeakyReLU: LEAKY_RELU,
    nn.ELU: ELU,
    nn.Sigmoid: SIGMOID,
    nn.SiLU: SILU,
}
#: The columns of the layer table
W_OFF, B_OFF, N_IN, N_OUT, IN_OFF, ACT = range(6)
LAYER_COLUMNS = ("weight offset", "bias offset", "inputs", "outputs", "input offset in a work row", "activation")


def activation_code(module: nn.Module) -> tuple[int, float] | None:
    """``(code, parameter)`` of a torch activation (the parameter: LeakyReLU's slope, ELU's alpha), or None."""
    code = ACTIVATIONS.get(type(module))
    if code is None:
        return None
    return code, float(getattr(module, "negative_slope", getattr(module, "alpha", 0.0)))


@numba.njit(fastmath=FASTMATH)
def _activate(code: int, param: np.float32, a: np.float32) -> np.float32:
    """The hidden layer's output ``phi(a)`` (``tanh``: eq. 12), in float32."""
    one = np.float32(1.0)
    if code == TANH:
        return np.tanh(a)
    if code == RELU:
        return a if a > 0 else np.float32(0.0)
    if code == LEAKY_RELU:
        return a if a > 0 else param * a
    if code == ELU:
        return a if a > 0 else param * np.expm1(a)
    if code == SIGMOID:
        return one / (one + np.exp(-a))
    if code == SILU:
        return a * (one / (one + np.exp(-a)))
    return a


@numba.njit(fastmath=FASTMATH)
def _derivative(code: int, param: np.float32, a: np.float32, h: np.float32) -> np.float32:
    """``phi'`` of eq. (6) at pre-activation ``a`` with output ``h = phi(a)`` (``tanh' = 1 - tanh^2``)."""
    one = np.float32(1.0)
    if code == TANH:
        return one - h * h
    if code == RELU:
        return one if a > 0 else np.float32(0.0)
    if code == LEAKY_RELU:
        return one if a > 0 else param
    if code == ELU:
        return one if a > 0 else h + param
    if code == SIGMOID:
        return h * (one - h)
    if code == SILU:
        s = one / (one + np.exp(-a))
        return s * (one + a * (one - s))
    return one


@numba.njit(fastmath=FASTMATH)
def _forward(theta, layers, params, x, scale, acts, pres):  # noqa: ANN001, ANN202
    """Fig. 1 for one env: every layer's input in ``acts``, pre-activations in ``pres``; returns the offset of the
    linear output ``o`` in ``acts``. (Loops run over slices: a computed index would cost numba's negative-index
    check on every access, which keeps LLVM from vectorising.)"""
    n_in0 = layers[0, N_IN]
    first = acts[:n_in0]
    for m in range(n_in0):
        first[m] = x[m] * scale[m]  # the policy's fixed input scale (ones when it has none)
    for k in range(layers.shape[0]):
        w_off, b_off, n_in, n_out = layers[k, W_OFF], layers[k, B_OFF], layers[k, N_IN], layers[k, N_OUT]
        in_off, code, param = layers[k, IN_OFF], layers[k, ACT], params[k]
        y = acts[in_off : in_off + n_in]
        bias = theta[b_off : b_off + n_out]
        out = acts[in_off + n_in : in_off + n_in + n_out]
        pre = pres[in_off + n_in : in_off + n_in + n_out]
        for j in range(n_out):
            w = theta[w_off + j * n_in : w_off + (j + 1) * n_in]
            s = np.float32(0.0)
            for m in range(n_in):
                s += w[m] * y[m]
            pre[j] = s + bias[j]
        for j in range(n_out):
            out[j] = _activate(code, param, pre[j])
    last = layers.shape[0] - 1
    return layers[last, IN_OFF] + layers[last, N_IN]


@numba.njit(fastmath=FASTMATH)
def _backward(theta, layers, params, acts, pres, deltas, grad):  # noqa: ANN001, ANN202
    """Eq. (5)-(6) for one env: from the output error in ``deltas`` (at the output's offset), every weight's
    score ``delta_j * y`` (eq. 2) and every bias's ``delta_j`` into ``grad``."""
    for k in range(layers.shape[0] - 1, -1, -1):
        w_off, b_off, n_in, n_out = layers[k, W_OFF], layers[k, B_OFF], layers[k, N_IN], layers[k, N_OUT]
        in_off = layers[k, IN_OFF]
        y = acts[in_off : in_off + n_in]
        delta = deltas[in_off + n_in : in_off + n_in + n_out]
        grad_b = grad[b_off : b_off + n_out]
        for j in range(n_out):
            grad_b[j] = delta[j]
        for j in range(n_out):
            d = delta[j]
            grad_w = grad[w_off + j * n_in : w_off + (j + 1) * n_in]
            for m in range(n_in):
                grad_w[m] = d * y[m]
        if k > 0:  # delta of the layer below: phi'(a) * sum_j delta_j w_jm  (eq. 6)
            below = deltas[in_off : in_off + n_in]
            for m in range(n_in):
                below[m] = 0.0
            for j in range(n_out):
                d = delta[j]
                w = theta[w_off + j * n_in : w_off + (j + 1) * n_in]
                for m in range(n_in):
                    below[m] += d * w[m]
            code, param = layers[k - 1, ACT], params[k - 1]
            pre = pres[in_off : in_off + n_in]
            for m in range(n_in):
                below[m] *= _derivative(code, param, pre[m], y[m])


@njit_cached(fastmath=FASTMATH)
def softmax_score(theta, layers, params, x, scale, uniforms, blocks, grad, work, actions):  # noqa: ANN001, ANN201
    """
    Draw ``u ~ mu(theta, y)`` per env from one soft-max per block of outputs and write ``grad log mu_u``.

    :param theta: The flat parameters (float32)
    :param layers: The layer table (int64, one row per linear layer, :data:`LAYER_COLUMNS`)
    :param params: Each layer's activation parameter (float32)
    :param x: The inputs, one row per env (float32)
    :param scale: Per-input factors (float32)
    :param uniforms: One uniform in [0, 1) per env and block (float32), inverted through the block's CDF
    :param blocks: The blocks' output boundaries (int64, ``[0, n]`` for a Discrete action)
    :param grad: Out: the score, one row per env, laid out like ``theta``
    :param work: Scratch of shape (3, n_envs, width): layer inputs, pre-activations, errors
    :param actions: Out: the drawn index per env and block (int64)
    :return: The policy's entropy summed over blocks, averaged over envs
    """
    n_envs = x.shape[0]
    entropy = 0.0
    for i in range(n_envs):
        acts, pres, deltas = work[0, i], work[1, i], work[2, i]
        o = _forward(theta, layers, params, x[i], scale, acts, pres)
        for b in range(blocks.shape[0] - 1):
            lo, hi = o + blocks[b], o + blocks[b + 1]
            top = acts[lo]
            for j in range(lo + 1, hi):
                top = max(top, acts[j])
            total = np.float32(0.0)
            for j in range(lo, hi):
                e = np.exp(acts[j] - top)
                deltas[j] = e
                total += e
            log_total = np.log(total)
            cdf, count = np.float32(0.0), 0
            u = uniforms[i, b]
            for j in range(lo, hi):  # eq. (3); the error d_j - Pr_j of eq. (4) without d yet
                p = deltas[j] / total
                cdf += p
                if cdf <= u:
                    count += 1
                entropy -= p * ((acts[j] - top) - log_total)
                deltas[j] = -p
            chosen = min(count, hi - lo - 1)
            actions[i, b] = chosen
            deltas[lo + chosen] += 1.0
        _backward(theta, layers, params, acts, pres, deltas, grad[i])
    return entropy / n_envs


@njit_cached(fastmath=FASTMATH)
def float_score(theta, layers, params, x, scale, draws, gaussian, log_std_offset, grad, work, actions):  # noqa: ANN001, ANN201
    """
    Draw a Gaussian (``Box``) or Bernoulli (``MultiBinary``) action per env and write ``grad log mu_u``.

    Gaussian: ``u = o + std * N(0, 1)``, ``d log mu / d o = (u - o) / std^2`` and, for the log standard
    deviations, ``((u - o) / std)^2 - 1``. Bernoulli: ``u = 1`` where a uniform falls below ``sigmoid(o)``,
    ``d log mu / d o = u - sigmoid(o)``.

    :param theta: The flat parameters (float32)
    :param layers: The layer table (:data:`LAYER_COLUMNS`)
    :param params: Each layer's activation parameter (float32)
    :param x: The inputs, one row per env (float32)
    :param scale: Per-input factors (float32)
    :param draws: Standard normal (Gaussian) or uniform (Bernoulli) draws, one per env and output (float32)
    :param gaussian: Gaussian (True) or Bernoulli (False)
    :param log_std_offset: The offset of the log standard deviations in ``theta`` (Gaussian only)
    :param grad: Out: the score, one row per env
    :param work: Scratch of shape (3, n_envs, width)
    :param actions: Out: the actions (float32), one row per env
    :return: The policy's entropy averaged over envs
    """
    n_envs, n_out = actions.shape
    one = np.float32(1.0)
    entropy = 0.0
    if gaussian:
        for j in range(n_out):
            entropy += theta[log_std_offset + j] + 0.5 * (1.0 + np.log(2.0 * np.pi))
    for i in range(n_envs):
        acts, pres, deltas = work[0, i], work[1, i], work[2, i]
        o = _forward(theta, layers, params, x[i], scale, acts, pres)
        for j in range(n_out):
            mean = acts[o + j]
            if gaussian:
                std = np.exp(theta[log_std_offset + j])
                u = mean + std * draws[i, j]
                standardized = (u - mean) / std
                grad[i, log_std_offset + j] = standardized * standardized - one
                deltas[o + j] = standardized / std
            else:
                p = one / (one + np.exp(-mean))
                u = one if draws[i, j] < p else np.float32(0.0)
                deltas[o + j] = u - p
                softplus = max(mean, np.float32(0.0)) + np.log1p(np.exp(-abs(mean)))
                entropy += (softplus - mean * p) / n_envs
            actions[i, j] = u
        _backward(theta, layers, params, acts, pres, deltas, grad[i])
    return entropy


@numba.njit(fastmath=FASTMATH)
def _traces_and_direction(traces, grad, beta, signal, next_traces, direction):  # noqa: ANN001, ANN202
    """Line 7, ``z'_i = beta z_i + score_i``, into ``next_traces``; ``direction = sum_i signal_i z'_i``."""
    b = np.float32(beta)
    for i in range(traces.shape[0]):
        z, g, z_next, s = traces[i], grad[i], next_traces[i], signal[i]
        if i == 0:
            for p in range(z.shape[0]):
                z_next[p] = b * z[p] + g[p]
                direction[p] = s * z_next[p]
        else:
            for p in range(z.shape[0]):
                z_next[p] = b * z[p] + g[p]
                direction[p] += s * z_next[p]


@njit_cached(fastmath=FASTMATH)
def trace_step(traces, grad, beta, signal, next_traces, direction):  # noqa: ANN001, ANN201
    """
    Table 1 line 7 (eq. 2) and the ascent direction of line 8, for a step rule applied by the caller.

    :param traces: The traces ``z``, one row per env (float32, read only)
    :param grad: The score of this step, one row per env (float32)
    :param beta: The trace discount
    :param signal: The reward (minus the baseline) per env (float32)
    :param next_traces: Out: ``beta z + score``
    :param direction: Out: ``sum_i signal_i next_traces_i``
    """
    _traces_and_direction(traces, grad, beta, signal, next_traces, direction)


@njit_cached(fastmath=FASTMATH)
def sgd_step(theta, traces, grad, beta, signal, alpha, next_traces, delta):  # noqa: ANN001, ANN201
    """
    Table 1 lines 7-8: ``z' = beta z + score`` and ``theta += alpha sum_i signal_i z'_i`` (eq. 7), if finite.

    ``theta`` changes only if every one of its new entries is finite; the caller adopts ``next_traces`` when
    this returns True, so a non-finite step leaves the learner state as it was.

    :param theta: The flat parameters (float32, updated in place)
    :param traces: The traces ``z``, one row per env (float32, read only)
    :param grad: The score of this step, one row per env (float32)
    :param beta: The trace discount
    :param signal: The reward (minus the baseline) per env (float32)
    :param alpha: The step size
    :param next_traces: Out: ``beta z + score``
    :param delta: Scratch: the step ``alpha sum_i signal_i z'_i``
    :return: Whether the step was finite (and applied)
    """
    _traces_and_direction(traces, grad, beta, signal, next_traces, delta)
    a = np.float32(alpha)
    finite = True
    for p in range(theta.shape[0]):
        delta[p] *= a
        if not np.isfinite(theta[p] + delta[p]):
            finite = False
    if finite:
        for p in range(theta.shape[0]):
            theta[p] += delta[p]
    return finite
