"""OLPOMDP's step for MLP policies compiled with numba: the closed-form score and Table 1's lines 7-8.

:class:`~sb3_olpomdp.score_function.ClosedFormScore` computes the score of eq. (2)-(6) in NumPy, a dozen small
array operations per layer, each a few microseconds of call overhead on a network of a few thousand weights.
Here the same arithmetic is one compiled call per step for all envs:

* :func:`softmax_score` -- ``Discrete`` and ``MultiDiscrete`` actions: forward pass of Fig. 1, a draw by
  inverse CDF per soft-max (eq. 3; the uniforms come from the caller's NumPy generator), the soft-max error
  ``d_j - Pr_j`` of eq. (4), back-propagated with eq. (5)-(6), each weight's entry ``delta_j * y`` (eq. 2);
* :func:`float_score` -- ``Box`` (diagonal Gaussian) and ``MultiBinary`` (Bernoulli) actions, the same with
  their output-layer errors (``(u - o) / std^2`` and ``u - sigmoid(o)``);
* :func:`sgd_step` -- Table 1 line 8: ``theta += alpha sum_i r_i z_i`` (eq. 7), applied only if every new
  parameter is finite (else nothing moves and it returns False).

The score kernels write line 7 as they back-propagate, ``z'_i = beta z_i + score_i`` into an output array
(``traces`` untouched): the score itself is never stored, and line 8 then reads ``z'`` once. With ``beta = 0``
and zero traces the output is the score. Each of these arrays is ``n_envs x n_params`` (147 KB for 8 envs and
SB3's ``[64, 64]`` on CartPole), and the passes over them, not the arithmetic, are most of a step's time.

The network is described by a table of its linear layers (:data:`LAYER_COLUMNS`, one row per layer: the offsets
of its weights and bias in the flat parameter vector ``theta``, its sizes, the offset of its input in the
per-env work rows and its activation's code, :data:`ACTIVATIONS`). ``theta``, the score and the traces are the
flat vectors the caller already has (``theta`` a NumPy view of the torch parameters), so the torch policy sees
every update. The kernels are compiled on first use and cached on disk (:mod:`sb3_olpomdp.numba_cache`).

The score kernels are compiled with ``fastmath`` reassociation and contraction (sums vectorised, fused
multiply-adds): results differ from NumPy's in float32 rounding only. NaN and infinity keep their IEEE meaning
(:data:`FASTMATH`), so a non-finite score reaches :func:`sgd_step`, whose finite test sees it.
"""

from __future__ import annotations

import math
from typing import Literal, TypedDict

import numba
import numpy as np
from torch import nn

from sb3_olpomdp.numba_cache import njit_cached

#: fastmath flags of the score kernels: reassociation (vectorised sums) and contraction (fused multiply-adds).
#: Never ``nnan``/``ninf``, and never ``nsz`` with ``reassoc``: together they let LLVM fold ``x - x`` to 0, and so
#: a NaN or infinity test to "finite".
FASTMATH = {"reassoc", "contract"}
#: The update's flags: contraction only (it has no sums to vectorise, and it tests for finite numbers)
CONTRACT = {"contract"}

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


class _KernelOptions(TypedDict):
    """The ``numba.njit`` keyword arguments of :data:`_OPTIONS` (typed, as numba's stubs type ``njit``'s)."""

    fastmath: set[str]
    error_model: Literal["python", "numpy"]


#: numba's options of every kernel: IEEE division (``error_model="numpy"``: a zero divisor gives inf or NaN, not
#: an exception, whose test would keep LLVM from vectorising the loops)
_OPTIONS: _KernelOptions = dict(fastmath=FASTMATH, error_model="numpy")
#: ``1 / k!`` for k = 13 down to 2: the Taylor coefficients of ``expm1`` after ``x``, highest first
_EXPM1_TAYLOR = tuple(1.0 / math.factorial(k) for k in range(13, 1, -1))
#: Above this |x|, float32's tanh is 1 (1 - tanh 10 = 4e-9 is below half a float32 ulp of 1)
_TANH_SATURATION = 10.0


@numba.njit(**_OPTIONS)
def _tanh(x: np.float32) -> np.float32:
    """``tanh x`` (eq. 12) for a float32, computed in float64 without a library call, so that a loop of them
    vectorises: ``tanh |x| = m / (m + 2)`` with ``m = expm1(2 |x|)``, from the Taylor series of ``expm1`` at
    ``y = 2 |x| / 16`` (degree 13, |y| <= 1.25: relative error below 1e-10) squared up four times with
    ``expm1(2y) = expm1(y) (expm1(y) + 2)``; no cancellation near 0. Rounded to float32 it is the correctly rounded
    tanh (checked on ten million arguments by the tests); odd, NaN gives NaN, |x| > 10 gives +-1."""
    a = abs(np.float64(x))
    a = _TANH_SATURATION if a > _TANH_SATURATION else a
    y = a * 0.125
    p = 0.0
    for c in _EXPM1_TAYLOR:  # unrolled by numba: a tuple of constants
        p = (p + c) * y
    m = (p + 1.0) * y
    for _ in range(4):
        m = m * (m + 2.0)
    return np.float32(math.copysign(m / (m + 2.0), np.float64(x)))


@numba.njit(**_OPTIONS)
def _activate(code: int, param: np.float32, pre, out) -> None:  # noqa: ANN001
    """``out = phi(pre)`` for a hidden layer (``tanh``: eq. 12); one branch per layer, so the loops vectorise."""
    one, zero = np.float32(1.0), np.float32(0.0)
    n = pre.shape[0]
    if code == TANH:
        for j in range(n):
            out[j] = _tanh(pre[j])
    elif code == RELU:
        for j in range(n):
            out[j] = pre[j] if pre[j] > zero else zero
    elif code == LEAKY_RELU:
        for j in range(n):
            out[j] = pre[j] if pre[j] > zero else param * pre[j]
    elif code == ELU:
        for j in range(n):
            out[j] = pre[j] if pre[j] > zero else param * np.expm1(pre[j])
    elif code == SIGMOID:
        for j in range(n):
            out[j] = one / (one + np.exp(-pre[j]))
    elif code == SILU:
        for j in range(n):
            out[j] = pre[j] * (one / (one + np.exp(-pre[j])))
    else:
        for j in range(n):
            out[j] = pre[j]


@numba.njit(**_OPTIONS)
def _times_derivative(code: int, param: np.float32, pre, post, delta) -> None:  # noqa: ANN001
    """``delta *= phi'(pre)`` (eq. 6), with ``post = phi(pre)`` (``tanh' = 1 - tanh^2``)."""
    one, zero = np.float32(1.0), np.float32(0.0)
    n = pre.shape[0]
    if code == TANH:
        for m in range(n):
            delta[m] *= one - post[m] * post[m]
    elif code == RELU:
        for m in range(n):
            delta[m] *= one if pre[m] > zero else zero
    elif code == LEAKY_RELU:
        for m in range(n):
            delta[m] *= one if pre[m] > zero else param
    elif code == ELU:
        for m in range(n):
            delta[m] *= one if pre[m] > zero else post[m] + param
    elif code == SIGMOID:
        for m in range(n):
            delta[m] *= post[m] * (one - post[m])
    elif code == SILU:
        for m in range(n):
            s = one / (one + np.exp(-pre[m]))
            delta[m] *= s * (one + pre[m] * (one - s))


@numba.njit(**_OPTIONS)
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
        _activate(code, param, pre, out)
    last = layers.shape[0] - 1
    return layers[last, IN_OFF] + layers[last, N_IN]


@numba.njit(**_OPTIONS)
def _backward(theta, layers, params, acts, pres, deltas, z, beta, out):  # noqa: ANN001, ANN202
    """Eq. (5)-(6) for one env, from the output error in ``deltas`` (at the output's offset): every weight's score
    ``delta_j * y`` (eq. 2) and every bias's ``delta_j``, written as line 7's ``beta z + score`` into ``out``."""
    for k in range(layers.shape[0] - 1, -1, -1):
        w_off, b_off, n_in, n_out = layers[k, W_OFF], layers[k, B_OFF], layers[k, N_IN], layers[k, N_OUT]
        in_off = layers[k, IN_OFF]
        y = acts[in_off : in_off + n_in]
        delta = deltas[in_off + n_in : in_off + n_in + n_out]
        z_b, out_b = z[b_off : b_off + n_out], out[b_off : b_off + n_out]
        for j in range(n_out):
            out_b[j] = beta * z_b[j] + delta[j]
        for j in range(n_out):
            d = delta[j]
            z_w = z[w_off + j * n_in : w_off + (j + 1) * n_in]
            out_w = out[w_off + j * n_in : w_off + (j + 1) * n_in]
            for m in range(n_in):
                out_w[m] = beta * z_w[m] + d * y[m]
        if k > 0:  # delta of the layer below: phi'(a) * sum_j delta_j w_jm  (eq. 6)
            below = deltas[in_off : in_off + n_in]
            for m in range(n_in):
                below[m] = 0.0
            for j in range(n_out):
                d = delta[j]
                w = theta[w_off + j * n_in : w_off + (j + 1) * n_in]
                for m in range(n_in):
                    below[m] += d * w[m]
            _times_derivative(layers[k - 1, ACT], params[k - 1], pres[in_off : in_off + n_in], y, below)


@njit_cached(**_OPTIONS)
def softmax_score(theta, layers, params, x, scale, uniforms, blocks, traces, beta, out, work, actions):  # noqa: ANN001, ANN201, E501
    """
    Draw ``u ~ mu(theta, y)`` per env from one soft-max per block of outputs; ``beta z + grad log mu_u`` into ``out``.

    :param theta: The flat parameters (float32)
    :param layers: The layer table (int64, one row per linear layer, :data:`LAYER_COLUMNS`)
    :param params: Each layer's activation parameter (float32)
    :param x: The inputs, one row per env (float32)
    :param scale: Per-input factors (float32)
    :param uniforms: One uniform in [0, 1) per env and block (float32), inverted through the block's CDF
    :param blocks: The blocks' output boundaries (int64, ``[0, n]`` for a Discrete action)
    :param traces: The traces ``z``, one row per env, laid out like ``theta`` (read only)
    :param beta: The trace discount (float32)
    :param out: Out: ``beta z + score`` (Table 1, line 7), one row per env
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
        _backward(theta, layers, params, acts, pres, deltas, traces[i], beta, out[i])
    return entropy / n_envs


@njit_cached(**_OPTIONS)
def float_score(theta, layers, params, x, scale, draws, gaussian, log_std_offset, traces, beta, out, work, actions):  # noqa: ANN001, ANN201, E501
    """
    Draw a Gaussian (``Box``) or Bernoulli (``MultiBinary``) action per env; ``beta z + grad log mu_u`` into ``out``.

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
    :param traces: The traces ``z``, one row per env (read only)
    :param beta: The trace discount (float32)
    :param out: Out: ``beta z + score`` (Table 1, line 7), one row per env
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
                out[i, log_std_offset + j] = beta * traces[i, log_std_offset + j] + (standardized * standardized - one)
                deltas[o + j] = standardized / std
            else:
                p = one / (one + np.exp(-mean))
                u = one if draws[i, j] < p else np.float32(0.0)
                deltas[o + j] = u - p
                softplus = max(mean, np.float32(0.0)) + np.log1p(np.exp(-abs(mean)))
                entropy += (softplus - mean * p) / n_envs
            actions[i, j] = u
        _backward(theta, layers, params, acts, pres, deltas, traces[i], beta, out[i])
    return entropy


@njit_cached(fastmath=CONTRACT, error_model="numpy")
def sgd_step(theta, traces, signal, alpha, delta):  # noqa: ANN001, ANN201
    """
    Table 1 line 8 (eq. 7), summed over envs: ``theta += alpha sum_i signal_i z_i``, if every new entry is finite.

    ``theta`` changes only if every one of its new entries is finite, so a non-finite step (a NaN reward, an
    overflow) leaves it as it was and the caller can name the cause.

    :param theta: The flat parameters (float32, updated in place)
    :param traces: The traces ``z_{t+1}`` of line 7, one row per env (float32)
    :param signal: The reward (minus the baseline) per env (float32)
    :param alpha: The step size
    :param delta: Scratch: the step ``alpha sum_i signal_i z_i``
    :return: Whether the step was finite (and applied)
    """
    z, s = traces[0], signal[0]
    for p in range(z.shape[0]):
        delta[p] = s * z[p]
    for i in range(1, traces.shape[0]):
        z, s = traces[i], signal[i]
        for p in range(z.shape[0]):
            delta[p] += s * z[p]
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
