"""Table 1 lines 7-8 on the lanes of a block: the trace (eq. 2) and the step of eq. (7), with OLPOMDP's variants.

Per parameter ``k`` and lane ``b``: ``z <- beta z + score`` (the score ``delta_j y_i`` of the back-propagation,
:mod:`.policy`) and ``theta <- theta + alpha (g)`` with ``g = (r - b) z``, in float32 and in the order of the
SB3 path (``traces *= beta; traces += grad``, ``theta += alpha * (r * traces)``), so that from the same weights
and the same uniforms both give the same parameters to float32 rounding.

The variants (:class:`Options`, the options of ``sb3_olpomdp.OLPOMDP``; the defaults are Table 1 as printed):

* ``baseline`` -- OLGARB (Weaver & Tao 2001): line 8 uses ``r - b`` (float32), then ``b`` (float64) takes in
  this step's reward, ``b <- b + w (r - b)`` with ``w = 1/t`` (running mean) or ``baseline_rate``;
* ``trace_reset`` -- ``z <- 0`` after the update of an episode's last step (:mod:`.drivers`);
* ``step_rule`` -- line 8's ``alpha g`` replaced by Adam (Kingma & Ba 2015) or RMSprop (Tieleman & Hinton
  2012), float32 moments, the per-step constants (bias corrections) in float64 as
  :mod:`sb3_olpomdp.step_rules` computes them.

The variant branches are taken once per step or per parameter, outside the loops over lanes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from sb3_olpomdp.fused.policy import SUBNORMAL_FLUSH, param_index
from sb3_olpomdp.fused.state import Lanes, Scratch

#: Smallest normal float32: the moments of the adaptive step rules below it are set to 0 (see :func:`adaptive_step`).
FLT_MIN = np.float32(np.finfo(np.float32).tiny)
#: Step rules of Table 1 line 8 (``sb3_olpomdp.step_rules``): plain ascent (the paper), Adam, RMSprop.
SGD, ADAM, RMSPROP = 0, 1, 2
STEP_RULE_CODES: dict[str, int] = {"sgd": SGD, "adam": ADAM, "rmsprop": RMSPROP}

#: The lane functions are inlined into the step (numba IR; see :mod:`.step`).
_jit = numba.njit(cache=True, error_model="numpy", inline="always")


class Options(NamedTuple):
    """The learning rule a kernel runs: Table 1's alpha and beta and OLPOMDP's variant (the defaults: Table 1).

    Build it with exactly these Python types (numba compiles one specialisation per field type).

    :param alpha: step size of Table 1 line 8 (gamma of eq. 7)
    :param beta: trace discount of line 7
    :param step_rule: :data:`STEP_RULE_CODES` code
    :param baseline: OLGARB's reward baseline (Weaver & Tao 2001)
    :param baseline_rate: ``w`` of ``b <- b + w (r - b)``; 0.0 for the running mean (``w = 1/t``)
    :param trace_reset: ``z <- 0`` at episode ends
    :param beta1: Adam's first-moment decay (unused by RMSprop)
    :param beta2: Adam's second-moment decay, or RMSprop's ``rho``
    :param eps: the step rule's ``eps``
    """

    alpha: float = 0.0
    beta: float = 0.0
    step_rule: int = SGD
    baseline: bool = False
    baseline_rate: float = 0.0
    trace_reset: bool = False
    beta1: float = 0.9
    beta2: float = 0.999
    eps: float = 1e-8


@_jit
def rule_coefficients(opts: Options, t: int) -> tuple:
    """Per-step float32 constants ``(d1, c1, d2, c2, eps_t, step)`` of the step rule at update ``t`` (1-based).

    SGD: ``step = alpha``.  Adam (Kingma & Ba 2015, Algorithm 1, with the bias corrections folded into the step
    as in their Sec. 2): ``m <- d1 m + c1 g``, ``v <- d2 v + c2 g^2``, ``delta = step m / (sqrt(v) + eps_t)`` with
    ``step = alpha sqrt(1 - beta2^t) / (1 - beta1^t)`` and ``eps_t = eps sqrt(1 - beta2^t)``; RMSprop:
    ``v <- d2 v + c2 g^2``, ``delta = alpha g / (sqrt(v) + eps)``.  The powers, square roots and products are
    float64 and rounded to float32 at the end, as ``sb3_olpomdp.step_rules`` computes them (``math.pow`` is the
    libm ``pow`` that Python's ``**`` calls).
    """
    zero = np.float32(0.0)
    if opts.step_rule == SGD:
        return zero, zero, zero, zero, zero, np.float32(opts.alpha)
    d2, c2 = np.float32(opts.beta2), np.float32(1.0 - opts.beta2)
    if opts.step_rule == ADAM:
        bc2 = math.sqrt(1.0 - math.pow(opts.beta2, float(t)))
        step = opts.alpha * bc2 / (1.0 - math.pow(opts.beta1, float(t)))
        d1, c1 = np.float32(opts.beta1), np.float32(1.0 - opts.beta1)
        return d1, c1, d2, c2, np.float32(opts.eps * bc2), np.float32(step)
    return zero, zero, d2, c2, np.float32(opts.eps), np.float32(opts.alpha)


@numba.njit(cache=True, error_model="numpy", inline="always")
def adaptive_step(
    m1: np.ndarray, m2: np.ndarray, k: np.uint64, b: int, g: np.float32, adam: bool, c: tuple
) -> np.float32:
    """The change of parameter ``k`` of lane ``b`` under Adam or RMSprop (``c``: :func:`rule_coefficients`);
    the moments in place, float32 operations in the order of ``sb3_olpomdp.step_rules``.

    Like the traces, a moment whose direction stays 0 would decay into the subnormals and stick there
    (``0.999 v`` rounds back to ``v``), so moments below :data:`FLT_MIN` (1.2e-38) are set to 0:
    ``sqrt(v) < 1.1e-19`` is below half an ulp of ``eps_t >= eps sqrt(1 - beta2)``, so the denominator's float32
    value is unchanged for any ``eps sqrt(1 - beta2) > 2e-12`` (the defaults: 3e-10), and ``m``'s change of the
    step is below ``alpha 1e-29``.
    """
    d1, c1, d2, c2, eps_t, step = c
    vk = m2[k, b] * d2 + (g * g) * c2  # v <- beta2 v + (1 - beta2) g^2
    if vk < FLT_MIN:
        vk = np.float32(0.0)
    m2[k, b] = vk
    if adam:
        mk = m1[k, b] * d1 + c1 * g  # m <- beta1 m + (1 - beta1) g
        if abs(mk) < FLT_MIN:
            mk = np.float32(0.0)
        m1[k, b] = mk
        return (mk / (np.sqrt(vk) + eps_t)) * step
    return (g / (np.sqrt(vk) + eps_t)) * step


@numba.njit(cache=True, error_model="numpy", inline="always")
def trace(z: np.ndarray, k: np.uint64, b: int, beta: np.float32, score: np.float32) -> np.float32:
    """eq. (2): ``z <- beta z + score`` for parameter ``k`` of lane ``b``; returns the new entry.

    A trace entry whose score stays 0 (a saturated tanh unit, a soft-max probability of 0) decays as ``beta^t``
    into float32's subnormal range (below 1.2e-38, after ~9e4 steps at beta = 0.999) and then sticks there,
    because ``beta * z`` rounds back to the same subnormal.  Arithmetic on subnormals is many times slower than
    on normal numbers on x86, so long runs would slow down several-fold.  Entries below :data:`SUBNORMAL_FLUSH`
    (1e-30) are therefore set to 0: their contribution ``alpha r z`` to theta is below 1e-30 alpha, under float32
    resolution of any parameter larger than ~1e-23.
    """
    zk = z[k, b] * beta + score
    if abs(zk) < SUBNORMAL_FLUSH:
        zk = np.float32(0.0)
    z[k, b] = zk
    return zk


@_jit
def signal(baseline: np.ndarray, work: Scratch, opts: Options, t: int, n_b: int) -> None:
    """The reward of eq. (7) as float32 into ``work.sig``; with OLGARB ``r - b``, then ``b`` takes in this step's
    ``r``."""
    r, sig = work.reward, work.sig
    for b in range(n_b):
        sig[b] = np.float32(r[b])
    if opts.baseline:
        rate = opts.baseline_rate if opts.baseline_rate > 0.0 else 1.0 / t
        for b in range(n_b):
            r32 = sig[b]
            sig[b] = r32 - np.float32(baseline[b])
            baseline[b] += rate * (float(r32) - baseline[b])


@_jit
def ascend(lanes: Lanes, layout: np.ndarray, work: Scratch, opts: Options, c: tuple, layer: int, n_b: int) -> None:
    """eq. (2) and (7) for the parameters of layer ``layer``: ``z_k <- beta z_k + delta_j y_i`` (``y_i = 1`` for
    the bias), then ``theta_k <- theta_k + step (sig z_k)`` (SGD) or Adam's / RMSprop's change of ``sig z_k``.

    :param lanes: the block (``theta``, ``z`` and the moments change)
    """
    theta, z, m1, m2 = lanes.theta, lanes.z, lanes.m1, lanes.m2
    acts, delta, sig = work.acts, work.delta, work.sig
    w_off, b_off, n_in, n_out = layout[layer, 0], layout[layer, 1], layout[layer, 2], layout[layer, 3]
    beta, step = np.float32(opts.beta), c[5]
    sgd, adam = opts.step_rule == SGD, opts.step_rule == ADAM
    if sgd:  # Table 1 line 8, eq. (7)
        for j in range(n_out):
            for i in range(n_in + 1):
                k = param_index(w_off, b_off, n_in, j, i)
                for b in range(n_b):
                    zk = trace(z, k, b, beta, delta[layer, j, b] * acts[layer, i, b])
                    theta[k, b] += (sig[b] * zk) * step
        return
    for j in range(n_out):  # Adam (Kingma & Ba 2015) / RMSprop on g = (r - b) z
        for i in range(n_in + 1):
            k = param_index(w_off, b_off, n_in, j, i)
            for b in range(n_b):
                zk = trace(z, k, b, beta, delta[layer, j, b] * acts[layer, i, b])
                theta[k, b] += adaptive_step(m1, m2, k, b, sig[b] * zk, adam, c)
