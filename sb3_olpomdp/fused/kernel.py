"""Numba kernels of the fused multi-run OLPOMDP engine (Table 1, eq. 2-7, on the URIS task).

One learner is one row of every array: its flat parameter vector ``theta`` (float32, laid out like
:meth:`sb3_olpomdp.policies.OLPOMDPPolicy.flatten_parameters`: per layer the weight matrix row-major
``(n_out, n_in)`` then the bias), its eligibility trace ``z`` (float32), the vehicle state
``(x, y, psi, v_x, v_psi)`` and the target (float64), the position in the current episode and a
SplitMix64 generator state.  :func:`train_runs` advances R learners in parallel (``prange`` over runs);
each learner is an independent scalar loop, so the only shared data are read-only.

The dynamics are *not* copied: ``uris_auv.dynamics.rk4_step`` and ``observe`` -- the very code objects
the Gymnasium env runs -- are compiled here with ``numba.njit``, the global name ``math`` bound to
:mod:`sb3_olpomdp.fused.lanemath` (``uris_auv.dynamics.rebound``): fdlibm's ``sin``, ``cos`` and ``atan2``
written branch-free, within 1 ulp of libm, which LLVM can vectorise where libm calls cannot be.  So the
engine's states equal the env's to ~1e-13, not bit for bit (``tests/test_fused_equivalence.py`` pins 1e-12).
``reward`` is compiled as it is.  The policy's ``tanh`` and soft-max ``exp`` use :func:`.lanemath.exp` for
the same reason (:func:`tanh32`, :func:`exp32`).

Per environment step the kernels compute, for every run (one iteration of Table 1, lines 4-8):

* line 4 -- ``y_t = float32(observe(state_t))`` (Sec. 3.3: d, e, d_dot, e_dot), times a fixed float32
  ``obs_scale`` per input (ones for the paper; the ``obs_scale`` of ``OLPOMDPPolicy``);
* line 5 -- the forward pass of Fig. 1 (tanh hidden layers, eq. 12; linear output layer), the soft-max
  of eq. (3), and ``u_t`` drawn by inverting the CDF with one float32 uniform -- exactly
  :func:`sb3_olpomdp.score_function.sample_categorical`;
* line 6 -- one RK4 step of eq. (10)-(11) and ``r(i_{t+1}) = reward(d_{t+1})``;
* line 7 / eq. (2), (4)-(6) -- the soft-max error ``e_j = d_j - Pr_j`` (eq. 4) as the output local
  gradient (eq. 5, linear outputs), back-propagated with ``delta_h = (1 - h^2) sum_k delta_k w_kj``
  (eq. 6); every weight's score is ``delta_j * y`` and ``z <- beta z + score``;
* line 8 / eq. (7) -- ``theta <- theta + alpha (r z)``.

Layout: :func:`train_blocks` (what the engine uses) cuts the runs into blocks of up to 64, one block per
``prange`` iteration, and advances a block in lock-step with a structure-of-arrays layout (parameters and
traces ``(K, B)``, vehicle states ``(5, B)``, one lane per run): every loop over lanes is independent and free of
calls and branches (the chosen action's one-hot and thrust are selects and gathers), so LLVM vectorises
the observation, the forward pass, the RK4 step with its ``sin``/``cos`` and the update across runs.
:func:`train_runs` is the one-scalar-loop-per-run layout; both give bit-identical results (pinned by a
test): vector lanes do the scalar operations.

The float32 operations are done in the same order as the SB3 path (``traces *= beta; traces += grad``,
``theta += alpha * (r * traces)``), so that from the same weights and the same uniforms both give the
same parameters to float32 rounding.

Variants (:class:`Variant`, the options of ``sb3_olpomdp.OLPOMDP``; the defaults are Table 1 as printed):
every training kernel takes one, and does what ``OLPOMDP.learn`` does for it, in the same order --

* ``baseline`` -- OLGARB (Weaver & Tao 2001): line 8 uses ``r - b`` (float32), then ``b`` (float64) takes in
  this step's reward, ``b <- b + w (r - b)`` with ``w = 1/t`` (running mean) or ``baseline_rate``;
* ``trace_reset`` -- ``z <- 0`` after the update of an episode's last step;
* ``step_rule`` -- line 8's ``alpha g`` (``g = (r - b) z``) replaced by Adam (Kingma & Ba 2015) or RMSprop
  (Tieleman & Hinton 2012), float32 moments, the per-step constants (bias corrections) in float64 as
  :mod:`sb3_olpomdp.step_rules` computes them.

The variant branches are taken once per step or per layer, outside the loops over parameters and lanes,
so the default path runs the same loops as before.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numba import prange
from uris_auv import dynamics

from sb3_olpomdp.fused import lanemath

#: The dynamics of ``uris_auv``, compiled (not copied) with ``math`` bound to :mod:`.lanemath` (branch-free
#: ``sin``/``cos``/``atan2`` within 1 ulp of libm, which LLVM vectorises across the runs of a block).
_compile_dynamics = numba.njit(cache=True, error_model="numpy")
#: eq. (10)-(11) + kinematics, one RK4 step.
rk4_step = _compile_dynamics(dynamics.rebound(dynamics.rk4_step, "lanemath", math=lanemath))
#: The four network inputs of Sec. 3.3 from the state.
observe = _compile_dynamics(dynamics.rebound(dynamics.observe, "lanemath", math=lanemath))
#: The same two, inlined into the loop over a block's lanes (:func:`run_block`) so that it vectorises; the
#: scalar kernels call the ones above (inlining everywhere doubles the compile time).  Same code, same numbers.
_inline_dynamics = numba.njit(cache=True, error_model="numpy", inline="always")
rk4_step_inline = _inline_dynamics(dynamics.rebound(dynamics.rk4_step, "lanemath_inline", math=lanemath))
observe_inline = _inline_dynamics(dynamics.rebound(dynamics.observe, "lanemath_inline", math=lanemath))
#: r(i_{t+1}) of Sec. 3.1 from the distance after the step.
reward = numba.njit(cache=True)(dynamics.reward)

#: Protocol codes used by the kernels (see ``uris_auv.protocols``).
PROTOCOL_CODES: dict[str, int] = {"random": 0, "fixed": 1, "chase": 2}

_DT = dynamics.SAMPLE_TIME
_HALF = dynamics.ARENA_HALF_WIDTH
_PI = np.pi
_N_ACTIONS = len(dynamics.DISCRETE_THRUSTS)
#: Every kernel's ``coef`` is the env's parameters: the eight coefficients of eq. (10)-(11)
#: (``URISCoefficients.as_tuple()``), then from index ``THRUSTS`` the ``(tau_x, tau_psi)`` of each discrete
#: action of the env's action set (``uris_auv.dynamics.ACTION_SETS``), so an action ``a`` applies
#: ``coef[THRUSTS + 2a]`` and ``coef[THRUSTS + 2a + 1]``.
THRUSTS = 8
#: Trace entries and soft-max numerators below this magnitude are set to 0 (see :func:`update`).
SUBNORMAL_FLUSH = np.float32(1e-30)
#: Smallest normal float32: the moments of the adaptive step rules below it are set to 0 (see :func:`adaptive_delta`).
FLT_MIN = np.float32(np.finfo(np.float32).tiny)

#: Step rules of Table 1 line 8 (``sb3_olpomdp.step_rules``): plain ascent (the paper), Adam, RMSprop.
SGD, ADAM, RMSPROP = 0, 1, 2
STEP_RULE_CODES: dict[str, int] = {"sgd": SGD, "adam": ADAM, "rmsprop": RMSPROP}


class Variant(NamedTuple):
    """The OLPOMDP variant a training kernel runs; the defaults are Table 1 as printed.

    Build it with exactly these Python types (numba compiles one specialisation per field type).

    :param step_rule: :data:`STEP_RULE_CODES` code
    :param baseline: OLGARB's reward baseline (Weaver & Tao 2001)
    :param baseline_rate: ``w`` of ``b <- b + w (r - b)``; 0.0 for the running mean (``w = 1/t``)
    :param trace_reset: ``z <- 0`` at episode ends
    :param beta1: Adam's first-moment decay (unused by RMSprop)
    :param beta2: Adam's second-moment decay, or RMSprop's ``rho``
    :param eps: the step rule's ``eps``
    """

    step_rule: int = SGD
    baseline: bool = False
    baseline_rate: float = 0.0
    trace_reset: bool = False
    beta1: float = 0.9
    beta2: float = 0.999
    eps: float = 1e-8


# ----------------------------------------------------------------------------------------------
# Per-run random numbers: SplitMix64 (Steele, Lea & Flood 2014), one 64-bit state per run.
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _next_u64(rng: np.ndarray, r: int) -> np.uint64:
    s = rng[r] + np.uint64(0x9E3779B97F4A7C15)
    rng[r] = s
    s = (s ^ (s >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    s = (s ^ (s >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return s ^ (s >> np.uint64(31))


@numba.njit(cache=True)
def uniform_f32(rng: np.ndarray, r: int) -> np.float32:
    """A float32 uniform in [0, 1) from the top 24 bits (exactly representable)."""
    return np.float32(_next_u64(rng, r) >> np.uint64(40)) * np.float32(5.9604644775390625e-08)


@numba.njit(cache=True)
def uniform_f64(rng: np.ndarray, r: int) -> float:
    """A float64 uniform in [0, 1) from the top 53 bits."""
    return float(_next_u64(rng, r) >> np.uint64(11)) * 1.1102230246251565e-16


@numba.njit(cache=True)
def draw_start(protocol: int, rng: np.ndarray, r: int, state: np.ndarray, target: np.ndarray, first: bool) -> None:
    """Start state of an episode (``uris_auv.protocols``): random (Sec. 3.1), fixed (Sec. 4), chase (Fig. 9).

    Writes ``state[r]`` (x, y, psi, 0, 0) and ``target[r]``; a chase continuation keeps ``state[r]``.
    """
    if protocol == 2 and not first:  # chase: the robot keeps its pose and velocities
        target[r, 0] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        target[r, 1] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        return
    if protocol == 1:  # fixed: target (0, 0), robot at a corner (+-20, +-20), corner order of protocols.py
        c = int(_next_u64(rng, r) >> np.uint64(62))
        state[r, 0] = _HALF if (c == 0 or c == 3) else -_HALF
        state[r, 1] = _HALF if c < 2 else -_HALF
        target[r, 0] = 0.0
        target[r, 1] = 0.0
    else:  # random (and the first chase episode): robot and target uniform in [-20, 20]^2
        state[r, 0] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        state[r, 1] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        target[r, 0] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        target[r, 1] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
    state[r, 2] = -_PI + 2.0 * _PI * uniform_f64(rng, r)  # heading uniform in [-pi, pi)
    state[r, 3] = 0.0
    state[r, 4] = 0.0


@numba.njit(cache=True, error_model="numpy", inline="always")
def tanh32(a: np.float32) -> np.float32:
    """float32 ``tanh`` (eq. 12) via a float64 ``exp``: within 1 ulp of ``np.tanh`` on float32.

    libm's ``tanhf`` costs ~90 ns here, four times the rest of a hidden unit; ``(e^2x - 1)/(e^2x + 1)``
    in float64 (odd Taylor series below 1e-3, where the subtraction would cancel; +-1 beyond 10, where
    tanh rounds to +-1 in float32) is correctly rounded to float32 but for rare double-rounding ties.
    The three cases are selects and the ``exp`` is :func:`.lanemath.exp`, so a loop over lanes vectorises.
    """
    x = float(a)
    ax = abs(x)
    x2 = x * x
    series = x * (1.0 - x2 * (1.0 / 3.0 - x2 * (2.0 / 15.0)))
    t = lanemath.exp(2.0 * min(max(x, -10.0), 10.0))
    v = series if ax < 1e-3 else (t - 1.0) / (t + 1.0)
    v = (1.0 if x > 0 else -1.0) if ax > 10.0 else v
    return np.float32(v)


@numba.njit(cache=True, error_model="numpy", inline="always")
def exp32(a: np.float32) -> np.float32:
    """float32 ``exp`` of the soft-max (eq. 3) through the float64 :func:`.lanemath.exp` (vectorisable)."""
    return np.float32(lanemath.exp(float(a)))


# ----------------------------------------------------------------------------------------------
# The policy: forward + soft-max + draw (Table 1 line 5), and the update (lines 7-8).
# ``layout[l] = (w_offset, b_offset, n_in, n_out)``; ``acts[l]`` holds the input of layer l.
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def act(theta: np.ndarray, layout: np.ndarray, acts: np.ndarray, delta: np.ndarray, u: np.float32, greedy: bool) -> int:
    """Forward pass of Fig. 1, soft-max (eq. 3) and the action drawn with uniform ``u`` (Table 1, line 5).

    ``acts[0, :n_in]`` must hold the observation.  Leaves every layer's input in ``acts`` and the
    soft-max error of eq. (4), ``e_j = d_j - Pr_j``, in ``delta[L-1]``.  With ``greedy`` the most
    probable action is taken instead (evaluation only).
    """
    n_layers = layout.shape[0]
    last = n_layers - 1
    for layer in range(n_layers):
        w_off = layout[layer, 0]
        b_off = layout[layer, 1]
        n_in = layout[layer, 2]
        n_out = layout[layer, 3]
        for j in range(n_out):
            acc = np.float32(0.0)
            row = w_off + j * n_in
            for i in range(n_in):
                acc += theta[row + i] * acts[layer, i]
            acc += theta[b_off + j]
            if layer < last:
                acts[layer + 1, j] = tanh32(acc)  # hidden layers: tanh, eq. (12)
            else:
                delta[last, j] = acc  # linear output layer (Sec. 3.3): the logits o_j
    n_act = layout[last, 3]
    # soft-max, eq. (3), stabilised by the max like the SB3 path
    m = delta[last, 0]
    for j in range(1, n_act):
        m = max(m, delta[last, j])
    total = np.float32(0.0)
    for j in range(n_act):
        e = exp32(delta[last, j] - m)
        if e < SUBNORMAL_FLUSH:  # a probability below 1e-30 is never drawn; keep it out of the subnormals
            e = np.float32(0.0)
        delta[last, j] = e
        total += e
    # inverse CDF: count of cumsum(probs) <= u, clipped to n-1 (sample_categorical)
    a = 0
    a_greedy = 0
    best = np.float32(-1.0)
    cum = np.float32(0.0)
    for j in range(n_act):
        p = delta[last, j] / total
        delta[last, j] = -p  # eq. (4) with d_j = 0 ...
        cum += p
        if cum <= u:
            a += 1
        if p > best:
            best = p
            if greedy:
                a_greedy = j
    if greedy:
        a = a_greedy
    a = min(a, n_act - 1)
    delta[last, a] += np.float32(1.0)  # ... and d_j = 1 for the chosen action
    return a


@numba.njit(cache=True)
def update(
    theta: np.ndarray,
    z: np.ndarray,
    layout: np.ndarray,
    acts: np.ndarray,
    delta: np.ndarray,
    r: np.float32,
    alpha: np.float32,
    beta: np.float32,
) -> None:
    """Table 1 lines 7-8: back-propagate the local gradients (eq. 5-6), ``z <- beta z + delta y`` (eq. 2),
    ``theta <- theta + alpha (r z)`` (eq. 7).  Layers go output to input; the hidden local gradient of
    eq. (6) is computed with the weights *before* this step's update, as the score is taken at theta_t.

    A trace entry whose score stays 0 (a saturated tanh unit, a soft-max probability of 0) decays as
    ``beta^t`` into float32's subnormal range (below 1.2e-38, after ~9e4 steps at beta = 0.999) and then
    sticks there, because ``beta * z`` rounds back to the same subnormal.  Arithmetic on subnormals costs
    ~100 cycles on x86, which made long runs 5x slower than short ones.  Entries below
    :data:`SUBNORMAL_FLUSH` (1e-30) are therefore set to 0: their contribution ``alpha r z`` to theta is
    below 1e-30 alpha, under float32 resolution of any parameter larger than ~1e-23.
    """
    n_layers = layout.shape[0]
    for layer in range(n_layers - 1, -1, -1):
        w_off = layout[layer, 0]
        b_off = layout[layer, 1]
        n_in = layout[layer, 2]
        n_out = layout[layer, 3]
        if layer > 0:  # eq. (6): delta_i = phi'(o_i) sum_j delta_j w_ji, with tanh' = 1 - h^2
            for i in range(n_in):
                acc = np.float32(0.0)
                for j in range(n_out):
                    acc += delta[layer, j] * theta[w_off + j * n_in + i]
                h = acts[layer, i]
                delta[layer - 1, i] = (np.float32(1.0) - h * h) * acc
        for j in range(n_out):
            dj = delta[layer, j]
            row = w_off + j * n_in
            for i in range(n_in):
                k = row + i
                zk = z[k] * beta + dj * acts[layer, i]  # eq. (2): z <- beta z + delta_j y_i
                if abs(zk) < SUBNORMAL_FLUSH:
                    zk = np.float32(0.0)
                z[k] = zk
                theta[k] += (r * zk) * alpha  # eq. (7)
            k = b_off + j
            zk = z[k] * beta + dj
            if abs(zk) < SUBNORMAL_FLUSH:
                zk = np.float32(0.0)
            z[k] = zk
            theta[k] += (r * zk) * alpha


@numba.njit(cache=True)
def rule_coefficients(opts: Variant, alpha: float, t: int) -> tuple:
    """Per-step float32 constants ``(d1, c1, d2, c2, eps_t, step)`` of the adaptive step rule at update ``t``.

    Adam (Kingma & Ba 2015, Algorithm 1, with the bias corrections folded into the step as in their Sec. 2):
    ``m <- d1 m + c1 g``, ``v <- d2 v + c2 g^2``, ``delta = step m / (sqrt(v) + eps_t)`` with
    ``step = alpha sqrt(1 - beta2^t) / (1 - beta1^t)`` and ``eps_t = eps sqrt(1 - beta2^t)``; RMSprop:
    ``v <- d2 v + c2 g^2``, ``delta = alpha g / (sqrt(v) + eps)``.  The powers, square roots and products are
    float64 and rounded to float32 at the end, as ``sb3_olpomdp.step_rules`` computes them
    (``math.pow`` is the libm ``pow`` that Python's ``**`` calls).
    """
    if opts.step_rule == ADAM:
        bc2 = math.sqrt(1.0 - math.pow(opts.beta2, float(t)))
        step = alpha * bc2 / (1.0 - math.pow(opts.beta1, float(t)))
        return (
            np.float32(opts.beta1), np.float32(1.0 - opts.beta1), np.float32(opts.beta2),
            np.float32(1.0 - opts.beta2), np.float32(opts.eps * bc2), np.float32(step),
        )  # fmt: skip
    return (
        np.float32(0.0), np.float32(0.0), np.float32(opts.beta2), np.float32(1.0 - opts.beta2),
        np.float32(opts.eps), np.float32(alpha),
    )  # fmt: skip


@numba.njit(cache=True)
def adaptive_delta(
    m1: np.ndarray, m2: np.ndarray, k: int, g: np.float32, adam: bool, d1: np.float32, c1: np.float32,
    d2: np.float32, c2: np.float32, eps_t: np.float32, step: np.float32,
) -> np.float32:  # fmt: skip
    """The change of parameter ``k`` under Adam or RMSprop (see :func:`rule_coefficients`); moments in place.

    float32 operations in the order of ``sb3_olpomdp.step_rules``.  Like the traces, a moment whose
    direction stays 0 would decay into the subnormals and stick there (``0.999 v`` rounds back to ``v``),
    so moments below :data:`FLT_MIN` (1.2e-38) are set to 0: ``sqrt(v) < 1.1e-19`` is below half an ulp of
    ``eps_t >= eps sqrt(1 - beta2)``, so the denominator's float32 value is unchanged for any
    ``eps sqrt(1 - beta2) > 2e-12`` (the defaults: 3e-10), and ``m``'s change of the step is below
    ``alpha 1e-29``.
    """
    vk = m2[k] * d2 + (g * g) * c2  # v <- beta2 v + (1 - beta2) g^2
    if vk < FLT_MIN:
        vk = np.float32(0.0)
    m2[k] = vk
    if adam:
        mk = m1[k] * d1 + c1 * g  # m <- beta1 m + (1 - beta1) g
        if abs(mk) < FLT_MIN:
            mk = np.float32(0.0)
        m1[k] = mk
        return (mk / (np.sqrt(vk) + eps_t)) * step
    return (g / (np.sqrt(vk) + eps_t)) * step


@numba.njit(cache=True)
def update_adaptive(
    theta: np.ndarray, z: np.ndarray, m1: np.ndarray, m2: np.ndarray, layout: np.ndarray, acts: np.ndarray,
    delta: np.ndarray, r: np.float32, beta: np.float32, adam: bool, d1: np.float32, c1: np.float32,
    d2: np.float32, c2: np.float32, eps_t: np.float32, step: np.float32,
) -> None:  # fmt: skip
    """:func:`update` with line 8's step ``alpha (r z)`` replaced by Adam's or RMSprop's (:func:`adaptive_delta`).

    :param r: the signal of eq. (7), ``r`` or OLGARB's ``r - b``
    :param m1: (P,) Adam's first moments ((0,) for RMSprop); ``m2``: (P,) second moments
    """
    n_layers = layout.shape[0]
    for layer in range(n_layers - 1, -1, -1):
        w_off = layout[layer, 0]
        b_off = layout[layer, 1]
        n_in = layout[layer, 2]
        n_out = layout[layer, 3]
        if layer > 0:  # eq. (6), with the weights before this step's update
            for i in range(n_in):
                acc = np.float32(0.0)
                for j in range(n_out):
                    acc += delta[layer, j] * theta[w_off + j * n_in + i]
                h = acts[layer, i]
                delta[layer - 1, i] = (np.float32(1.0) - h * h) * acc
        for j in range(n_out):
            dj = delta[layer, j]
            row = w_off + j * n_in
            for i in range(n_in):
                k = row + i
                zk = z[k] * beta + dj * acts[layer, i]  # eq. (2)
                if abs(zk) < SUBNORMAL_FLUSH:
                    zk = np.float32(0.0)
                z[k] = zk
                theta[k] += adaptive_delta(m1, m2, k, r * zk, adam, d1, c1, d2, c2, eps_t, step)
            k = b_off + j
            zk = z[k] * beta + dj
            if abs(zk) < SUBNORMAL_FLUSH:
                zk = np.float32(0.0)
            z[k] = zk
            theta[k] += adaptive_delta(m1, m2, k, r * zk, adam, d1, c1, d2, c2, eps_t, step)


@numba.njit(cache=True)
def learn_step(
    theta: np.ndarray, z: np.ndarray, m1: np.ndarray, m2: np.ndarray, bl: np.ndarray, layout: np.ndarray,
    acts: np.ndarray, delta: np.ndarray, rew: float, alpha: float, a32: np.float32, b32: np.float32,
    opts: Variant, t: int,
) -> None:  # fmt: skip
    """Table 1 lines 7-8 for one learner at its update ``t`` (1-based), with the variant ``opts``.

    :param bl: (1,) float64 OLGARB baseline ``b`` (read and updated only with ``opts.baseline``)
    """
    sig = np.float32(rew)
    if opts.baseline:  # OLGARB (Weaver & Tao 2001): eq. (7) with r - b; then b takes in this step's r
        r32 = sig
        sig = r32 - np.float32(bl[0])
        rate = opts.baseline_rate if opts.baseline_rate > 0.0 else 1.0 / t
        bl[0] += rate * (float(r32) - bl[0])
    if opts.step_rule == SGD:
        update(theta, z, layout, acts, delta, sig, a32, b32)
    else:
        d1, c1, d2, c2, eps_t, step = rule_coefficients(opts, alpha, t)
        update_adaptive(theta, z, m1, m2, layout, acts, delta, sig, b32, opts.step_rule == ADAM, d1, c1, d2, c2,
                        eps_t, step)  # fmt: skip


@numba.njit(cache=True)
def env_step(state: np.ndarray, target: np.ndarray, r: int, a: int, coef: np.ndarray) -> float:
    """Apply action ``a`` for one sample (RK4 of eq. 10-11) to ``state[r]``; return the distance after it.

    The distance is ``observe``'s ``d`` (same formula), needed for ``r(i_{t+1})`` before the next
    observation overwrites the layer-0 input that the update still uses.
    """
    x, y, psi, vx, vpsi = rk4_step(
        state[r, 0], state[r, 1], state[r, 2], state[r, 3], state[r, 4],
        coef[THRUSTS + 2 * a], coef[THRUSTS + 2 * a + 1], _DT,
        coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7],
    )  # fmt: skip
    state[r, 0] = x
    state[r, 1] = y
    state[r, 2] = psi
    state[r, 3] = vx
    state[r, 4] = vpsi
    dx = target[r, 0] - x
    dy = target[r, 1] - y
    return np.sqrt(dx * dx + dy * dy)


@numba.njit(cache=True)
def load_obs(state: np.ndarray, target: np.ndarray, r: int, acts: np.ndarray, obs_scale: np.ndarray) -> None:
    """Table 1 line 4: ``y_t = float32(observe(state)) * obs_scale`` into ``acts[0]`` (float32 product, as
    ``OLPOMDPPolicy.extract_features``; ``obs_scale`` is all ones for the paper's unscaled inputs)."""
    d, e, d_dot, e_dot = observe(
        state[r, 0], state[r, 1], state[r, 2], state[r, 3], state[r, 4], target[r, 0], target[r, 1]
    )
    acts[0, 0] = np.float32(d) * obs_scale[0]
    acts[0, 1] = np.float32(e) * obs_scale[1]
    acts[0, 2] = np.float32(d_dot) * obs_scale[2]
    acts[0, 3] = np.float32(e_dot) * obs_scale[3]


# ----------------------------------------------------------------------------------------------
# Entry points
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def run_learner(
    th: np.ndarray,
    zr: np.ndarray,
    m1: np.ndarray,
    m2: np.ndarray,
    bl: np.ndarray,
    st: np.ndarray,
    tg: np.ndarray,
    gen: np.ndarray,
    counters: np.ndarray,
    ret_acc: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    obs_scale: np.ndarray,
    alpha: float,
    b32: np.float32,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_row: np.ndarray,
    opts: Variant,
    t0: int,
) -> None:
    """``n_steps`` steps of Table 1 for one learner (serial); the body of :func:`train_runs`.

    :param th: (P,) float32 parameters; ``zr``: (P,) float32 trace (updated in place)
    :param m1: (P,) float32 Adam first moments, ``m2``: (P,) second moments (Adam, RMSprop); (0,) if unused
    :param bl: (1,) float64 OLGARB baseline
    :param st: (1, 5) state; ``tg``: (1, 2) target; ``gen``: (1,) generator state
    :param counters: int64 ``[steps in the episode, started (0/1), episodes finished]``
    :param ret_acc: (1,) float64 return of the current episode so far
    :param returns_row: (E,) float32 returns of the finished episodes (by ``counters[2]``, up to E)
    :param opts: the variant; ``t0``: updates done before this call (the step count of the running-mean
        baseline and of Adam's bias correction)
    """
    a32 = np.float32(alpha)
    t = t0
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width), dtype=np.float32)
    delta = np.zeros((n_layers, width), dtype=np.float32)
    cap = returns_row.shape[0]
    # the env state lives in registers during the loop (written back at episode starts and at the end)
    x, y, psi, vx, vpsi = st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4]
    tx, ty = tg[0, 0], tg[0, 1]
    es = counters[0]
    ret = ret_acc[0]
    for _ in range(n_steps):
        if es == 0:
            st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4] = x, y, psi, vx, vpsi
            draw_start(protocol, gen, 0, st, tg, counters[1] == 0)
            counters[1] = 1
            x, y, psi, vx, vpsi = st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4]
            tx, ty = tg[0, 0], tg[0, 1]
            ret = 0.0
        # line 4: y_t
        d, e, d_dot, e_dot = observe(x, y, psi, vx, vpsi, tx, ty)
        acts[0, 0] = np.float32(d) * obs_scale[0]
        acts[0, 1] = np.float32(e) * obs_scale[1]
        acts[0, 2] = np.float32(d_dot) * obs_scale[2]
        acts[0, 3] = np.float32(e_dot) * obs_scale[3]
        # line 5: u_t ~ mu(theta, y_t)
        a = act(th, layout, acts, delta, uniform_f32(gen, 0), False)
        # line 6: one RK4 sample of eq. (10)-(11); r(i_{t+1}) from the distance after it
        x, y, psi, vx, vpsi = rk4_step(
            x, y, psi, vx, vpsi, coef[THRUSTS + 2 * a], coef[THRUSTS + 2 * a + 1], _DT,
            coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7],
        )  # fmt: skip
        ddx = tx - x
        ddy = ty - y
        rew = reward(np.sqrt(ddx * ddx + ddy * ddy))
        # lines 7-8
        t += 1
        learn_step(th, zr, m1, m2, bl, layout, acts, delta, rew, alpha, a32, b32, opts, t)
        ret += rew
        es += 1
        if es >= episode_steps:
            es = 0
            if opts.trace_reset:
                zr[:] = np.float32(0.0)
            if counters[2] < cap:
                returns_row[counters[2]] = ret
            counters[2] += 1
    st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4] = x, y, psi, vx, vpsi
    counters[0] = es
    ret_acc[0] = ret


@numba.njit(parallel=True, cache=True)
def train_runs(
    theta: np.ndarray,
    z: np.ndarray,
    state: np.ndarray,
    target: np.ndarray,
    ep_step: np.ndarray,
    ep_return: np.ndarray,
    started: np.ndarray,
    rng: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    obs_scale: np.ndarray,
    alpha: float,
    beta: float,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_out: np.ndarray,
    n_done: np.ndarray,
    moment1: np.ndarray,
    moment2: np.ndarray,
    baseline: np.ndarray,
    opts: Variant,
    t0: int,
) -> None:
    """Advance every run by ``n_steps`` steps of Table 1, in parallel over runs (all arrays updated in place).

    :param theta: (R, P) float32 parameters
    :param z: (R, P) float32 eligibility traces
    :param state: (R, 5) float64 vehicle states; ``target``: (R, 2) float64
    :param ep_step: (R,) int64 steps taken in the current episode (0: draw a start first)
    :param ep_return: (R,) float64 return of the current episode so far
    :param started: (R,) bool, False until the first episode started (chase places the robot then)
    :param rng: (R,) uint64 SplitMix64 states
    :param layout: (L, 4) int64 ``(w_offset, b_offset, n_in, n_out)`` per layer
    :param width: the widest layer (scratch size)
    :param coef: (16,) float64 env parameters: ``URISCoefficients.as_tuple()`` then the action set's thrusts
        (see :data:`THRUSTS`)
    :param obs_scale: (4,) float32 factors of the inputs (``OLPOMDPPolicy``'s ``obs_scale``; ones: unscaled)
    :param alpha: step size of Table 1 line 8; ``beta``: trace discount of line 7
    :param protocol: code from :data:`PROTOCOL_CODES`
    :param episode_steps: reset period (500 steps = 50 s, Sec. 3.1)
    :param n_steps: steps to take per run
    :param returns_out: (R, E) float32; each finished episode's return goes to ``returns_out[r, n_done[r]]``
        (ignored once ``n_done[r] == E``)
    :param n_done: (R,) int64 episodes finished so far into ``returns_out``
    :param moment1: (R, P) float32 Adam first moments; ``moment2``: (R, P) Adam / RMSprop second moments
        ((R, 0) when the step rule does not use them)
    :param baseline: (R,) float64 OLGARB baselines ``b``
    :param opts: the :class:`Variant`; ``t0``: updates done so far (the same for every run)
    """
    b32 = np.float32(beta)
    for r in prange(theta.shape[0]):
        # private copies of the run's rows: no false sharing of cache lines between threads
        th = theta[r].copy()
        zr = z[r].copy()
        m1 = moment1[r].copy()
        m2 = moment2[r].copy()
        bl = baseline[r : r + 1].copy()
        st = state[r : r + 1].copy()
        tg = target[r : r + 1].copy()
        gen = rng[r : r + 1].copy()
        counters = np.array([ep_step[r], 1 if started[r] else 0, n_done[r]], dtype=np.int64)
        ret_acc = ep_return[r : r + 1].copy()
        row = returns_out[r]
        run_learner(th, zr, m1, m2, bl, st, tg, gen, counters, ret_acc, layout, width, coef, obs_scale, alpha, b32,
                    protocol,
                    episode_steps, n_steps, row, opts, t0)  # fmt: skip
        theta[r] = th
        z[r] = zr
        moment1[r] = m1
        moment2[r] = m2
        baseline[r] = bl[0]
        state[r] = st[0]
        target[r] = tg[0]
        rng[r] = gen[0]
        ep_step[r] = counters[0]
        started[r] = counters[1] == 1
        n_done[r] = counters[2]
        ep_return[r] = ret_acc[0]


@numba.njit(cache=True)
def replay(
    theta: np.ndarray,
    z: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    obs_scale: np.ndarray,
    alpha: float,
    beta: float,
    starts: np.ndarray,
    uniforms: np.ndarray,
    episode_steps: int,
    states_out: np.ndarray,
    actions_out: np.ndarray,
    rewards_out: np.ndarray,
    m1: np.ndarray,
    m2: np.ndarray,
    bl: np.ndarray,
    opts: Variant,
) -> None:
    """The same per-step math as :func:`train_runs` for one learner, driven by given draws (for tests).

    :param theta: (P,) float32 initial parameters, updated in place; ``z``: (P,) float32 traces
    :param m1, m2, bl: the step rule's moments and the baseline (see :func:`run_learner`), updated in place
    :param opts: the :class:`Variant` (a fresh learner: the update count starts at 0)
    :param starts: (n_episodes, 7) float64 episode start states ``(x, y, psi, v_x, v_psi, tx, ty)``
    :param uniforms: (k,) float32 action uniforms, one per step
    :param states_out: (k, 5) float64 state after each step; ``actions_out``: (k,) int64;
        ``rewards_out``: (k,) float64
    """
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width), dtype=np.float32)
    delta = np.zeros((n_layers, width), dtype=np.float32)
    state = np.zeros((1, 5))
    target = np.zeros((1, 2))
    a32 = np.float32(alpha)
    b32 = np.float32(beta)
    for t in range(uniforms.shape[0]):
        if t % episode_steps == 0:
            ep = t // episode_steps
            for i in range(5):
                state[0, i] = starts[ep, i]
            target[0, 0] = starts[ep, 5]
            target[0, 1] = starts[ep, 6]
        load_obs(state, target, 0, acts, obs_scale)
        a = act(theta, layout, acts, delta, uniforms[t], False)
        d = env_step(state, target, 0, a, coef)
        rew = reward(d)
        learn_step(theta, z, m1, m2, bl, layout, acts, delta, rew, alpha, a32, b32, opts, t + 1)
        if opts.trace_reset and (t + 1) % episode_steps == 0:
            z[:] = np.float32(0.0)
        for i in range(5):
            states_out[t, i] = state[0, i]
        actions_out[t] = a
        rewards_out[t] = rew


@numba.njit(cache=True)
def evaluate_learner(
    th: np.ndarray, gen: np.ndarray, layout: np.ndarray, width: int, coef: np.ndarray, obs_scale: np.ndarray,
    protocol: int,
    episode_steps: int, greedy: bool, returns_row: np.ndarray,
) -> None:  # fmt: skip
    """Returns of ``len(returns_row)`` fresh episodes of fixed weights ``th`` (no learning), generator ``gen``."""
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width), dtype=np.float32)
    delta = np.zeros((n_layers, width), dtype=np.float32)
    state = np.zeros((1, 5))
    target = np.zeros((1, 2))
    for e in range(returns_row.shape[0]):
        draw_start(protocol, gen, 0, state, target, e == 0)
        total = 0.0
        for _ in range(episode_steps):
            load_obs(state, target, 0, acts, obs_scale)
            a = act(th, layout, acts, delta, uniform_f32(gen, 0), greedy)
            total += reward(env_step(state, target, 0, a, coef))
        returns_row[e] = total


@numba.njit(cache=True)
def evaluate_runs(
    theta: np.ndarray,
    rng: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    obs_scale: np.ndarray,
    protocol: int,
    episode_steps: int,
    greedy: bool,
    returns_out: np.ndarray,
) -> None:
    """Roll out fixed weights (no learning): ``returns_out[r, e]`` is run r's return in evaluation episode e.

    :param theta: (R, P) float32 parameters; ``rng``: (R,) uint64 states of the evaluation generators
    :param greedy: take the most probable action instead of sampling
    """
    for r in range(theta.shape[0]):  # serial: evaluations are short, and a parfor costs ~10 s to compile
        gen = rng[r : r + 1].copy()
        evaluate_learner(
            theta[r].copy(), gen, layout, width, coef, obs_scale, protocol, episode_steps, greedy, returns_out[r]
        )


# ----------------------------------------------------------------------------------------------
# Lock-step blocks: B learners advanced together, laid out structure-of-arrays (lane = run).
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def adaptive_delta_lane(
    m1: np.ndarray, m2: np.ndarray, k: int, b: int, g: np.float32, adam: bool, d1: np.float32, c1: np.float32,
    d2: np.float32, c2: np.float32, eps_t: np.float32, step: np.float32,
) -> np.float32:  # fmt: skip
    """:func:`adaptive_delta` for lane ``b`` of (K, B) moments (the same float32 operations)."""
    vk = m2[k, b] * d2 + (g * g) * c2
    if vk < FLT_MIN:
        vk = np.float32(0.0)
    m2[k, b] = vk
    if adam:
        mk = m1[k, b] * d1 + c1 * g
        if abs(mk) < FLT_MIN:
            mk = np.float32(0.0)
        m1[k, b] = mk
        return (mk / (np.sqrt(vk) + eps_t)) * step
    return (g / (np.sqrt(vk) + eps_t)) * step


@numba.njit(cache=True, error_model="numpy")
def run_block(
    th: np.ndarray,
    zr: np.ndarray,
    st: np.ndarray,
    tg: np.ndarray,
    gen: np.ndarray,
    started: np.ndarray,
    n_done: np.ndarray,
    ret: np.ndarray,
    es0: int,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    obs_scale: np.ndarray,
    alpha: float,
    b32: np.float32,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_blk: np.ndarray,
    m1: np.ndarray,
    m2: np.ndarray,
    bl: np.ndarray,
    opts: Variant,
    t0: int,
) -> int:
    """``n_steps`` steps of Table 1 for a block of B learners in lock-step; same math as :func:`run_learner`.

    The learners of a block are at the same step of their episodes (episodes all last ``episode_steps``),
    so they reset together, and every per-learner quantity is a length-B lane array; each loop over
    ``b`` is independent across lanes, which lets LLVM vectorise the forward pass and the update (the
    float32 operations of one lane are those of :func:`act` / :func:`update`, in the same order, so a
    block gives bit-identical results to B separate :func:`run_learner` calls).

    :param th: (K, B) float32 parameters, one column per learner; ``zr``: (K, B) float32 traces
    :param st: (B, 5) states; ``tg``: (B, 2) targets; ``gen``: (B,) generator states
    :param started: (B,) int64 0/1; ``n_done``: (B,) int64 episodes finished; ``ret``: (B,) float64
    :param es0: the block's step in the current episode
    :param returns_blk: (B, E) float32 returns of finished episodes
    :param m1: (K, B) float32 Adam first moments, ``m2``: (K, B) second moments ((0, B) if unused)
    :param bl: (B,) float64 OLGARB baselines
    :param opts: the :class:`Variant`; ``t0``: updates done before this call
    :return: the block's step in the current episode after the call
    """
    a32 = np.float32(alpha)
    rule = opts.step_rule
    adam = rule == ADAM
    use_baseline = opts.baseline
    kappa = opts.baseline_rate
    d1 = c1 = d2 = c2 = eps_t = step = np.float32(0.0)
    t = t0
    n_b = th.shape[1]
    n_layers = layout.shape[0]
    last = n_layers - 1
    n_act = layout[last, 3]
    cap = returns_blk.shape[1]
    acts = np.zeros((n_layers + 1, width, n_b), dtype=np.float32)
    delta = np.zeros((n_layers, width, n_b), dtype=np.float32)
    acc = np.zeros(n_b, dtype=np.float32)
    mx = np.zeros(n_b, dtype=np.float32)
    total = np.zeros(n_b, dtype=np.float32)
    cum = np.zeros(n_b, dtype=np.float32)
    u = np.zeros(n_b, dtype=np.float32)
    sig = np.zeros(n_b, dtype=np.float32)
    action = np.zeros(n_b, dtype=np.int64)
    tau_x = np.zeros(n_b, dtype=np.float64)
    tau_psi = np.zeros(n_b, dtype=np.float64)
    # the states and targets lane-major, (5, B) and (2, B), so that the loops over lanes read them contiguously
    sv = np.ascontiguousarray(st.T)
    tv = np.ascontiguousarray(tg.T)
    es = es0
    for _ in range(n_steps):
        if es == 0:
            st[:, :] = sv.T
            for b in range(n_b):
                draw_start(protocol, gen, b, st, tg, started[b] == 0)
                started[b] = 1
                ret[b] = 0.0
            sv[:, :] = st.T
            tv[:, :] = tg.T
        # line 4: y_t (Sec. 3.3)
        for b in range(n_b):
            d, e, d_dot, e_dot = observe_inline(sv[0, b], sv[1, b], sv[2, b], sv[3, b], sv[4, b], tv[0, b], tv[1, b])
            acts[0, 0, b] = np.float32(d) * obs_scale[0]
            acts[0, 1, b] = np.float32(e) * obs_scale[1]
            acts[0, 2, b] = np.float32(d_dot) * obs_scale[2]
            acts[0, 3, b] = np.float32(e_dot) * obs_scale[3]
            u[b] = uniform_f32(gen, b)
        # line 5: forward pass of Fig. 1 (tanh hidden layers, eq. 12; linear outputs)
        for layer in range(n_layers):
            w_off = layout[layer, 0]
            b_off = layout[layer, 1]
            n_in = layout[layer, 2]
            n_out = layout[layer, 3]
            for j in range(n_out):
                row = w_off + j * n_in
                for b in range(n_b):
                    acc[b] = np.float32(0.0)
                for i in range(n_in):
                    for b in range(n_b):
                        acc[b] += th[row + i, b] * acts[layer, i, b]
                for b in range(n_b):
                    acc[b] += th[b_off + j, b]
                if layer < last:
                    for b in range(n_b):
                        acts[layer + 1, j, b] = tanh32(acc[b])
                else:
                    for b in range(n_b):
                        delta[last, j, b] = acc[b]
        # soft-max of eq. (3), stabilised by the max, and the inverse-CDF draw (as in :func:`act`)
        for b in range(n_b):
            mx[b] = delta[last, 0, b]
            total[b] = np.float32(0.0)
            cum[b] = np.float32(0.0)
            action[b] = 0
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
        for j in range(n_act):
            for b in range(n_b):
                p = delta[last, j, b] / total[b]
                delta[last, j, b] = -p  # eq. (4), d_j = 0 ...
                cum[b] += p
                if cum[b] <= u[b]:
                    action[b] += 1
        for b in range(n_b):
            a = min(action[b], n_act - 1)
            action[b] = a
            tau_x[b] = coef[THRUSTS + 2 * a]
            tau_psi[b] = coef[THRUSTS + 2 * a + 1]
        for j in range(n_act):  # ... d_j = 1 for the chosen action (a select, so that the loop vectorises)
            for b in range(n_b):
                dj = delta[last, j, b]
                delta[last, j, b] = (dj + np.float32(1.0)) if action[b] == j else dj
        # line 6: one RK4 sample of eq. (10)-(11), r(i_{t+1}) from the distance after it
        for b in range(n_b):
            x, y, psi, vx, vpsi = rk4_step_inline(
                sv[0, b], sv[1, b], sv[2, b], sv[3, b], sv[4, b], tau_x[b], tau_psi[b], _DT,
                coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7],
            )  # fmt: skip
            sv[0, b] = x
            sv[1, b] = y
            sv[2, b] = psi
            sv[3, b] = vx
            sv[4, b] = vpsi
            ddx = tv[0, b] - x
            ddy = tv[1, b] - y
            r = reward(np.sqrt(ddx * ddx + ddy * ddy))
            sig[b] = np.float32(r)
            ret[b] += r
        t += 1
        if use_baseline:  # OLGARB (Weaver & Tao 2001): eq. (7) with r - b; then b takes in r (as :func:`learn_step`)
            rate = kappa if kappa > 0.0 else 1.0 / t
            for b in range(n_b):
                r32 = sig[b]
                sig[b] = r32 - np.float32(bl[b])
                bl[b] += rate * (float(r32) - bl[b])
        if rule != SGD:
            d1, c1, d2, c2, eps_t, step = rule_coefficients(opts, alpha, t)
        # lines 7-8: eq. (5)-(6) back-propagation, eq. (2) trace, eq. (7) step (as in :func:`update`)
        for layer in range(n_layers - 1, -1, -1):
            w_off = layout[layer, 0]
            b_off = layout[layer, 1]
            n_in = layout[layer, 2]
            n_out = layout[layer, 3]
            if layer > 0:
                for i in range(n_in):
                    for b in range(n_b):
                        acc[b] = np.float32(0.0)
                    for j in range(n_out):
                        k = w_off + j * n_in + i
                        for b in range(n_b):
                            acc[b] += delta[layer, j, b] * th[k, b]
                    for b in range(n_b):
                        h = acts[layer, i, b]
                        delta[layer - 1, i, b] = (np.float32(1.0) - h * h) * acc[b]
            if rule == SGD:  # Table 1 line 8, eq. (7)
                for j in range(n_out):
                    row = w_off + j * n_in
                    for i in range(n_in):
                        k = row + i
                        for b in range(n_b):
                            zk = zr[k, b] * b32 + delta[layer, j, b] * acts[layer, i, b]
                            if abs(zk) < SUBNORMAL_FLUSH:
                                zk = np.float32(0.0)
                            zr[k, b] = zk
                            th[k, b] += (sig[b] * zk) * a32
                    k = b_off + j
                    for b in range(n_b):
                        zk = zr[k, b] * b32 + delta[layer, j, b]
                        if abs(zk) < SUBNORMAL_FLUSH:
                            zk = np.float32(0.0)
                        zr[k, b] = zk
                        th[k, b] += (sig[b] * zk) * a32
            else:  # Adam (Kingma & Ba 2015) / RMSprop on g = (r - b) z, as :func:`update_adaptive`
                for j in range(n_out):
                    row = w_off + j * n_in
                    for i in range(n_in):
                        k = row + i
                        for b in range(n_b):
                            zk = zr[k, b] * b32 + delta[layer, j, b] * acts[layer, i, b]
                            if abs(zk) < SUBNORMAL_FLUSH:
                                zk = np.float32(0.0)
                            zr[k, b] = zk
                            th[k, b] += adaptive_delta_lane(m1, m2, k, b, sig[b] * zk, adam, d1, c1, d2, c2, eps_t,
                                                            step)  # fmt: skip
                    k = b_off + j
                    for b in range(n_b):
                        zk = zr[k, b] * b32 + delta[layer, j, b]
                        if abs(zk) < SUBNORMAL_FLUSH:
                            zk = np.float32(0.0)
                        zr[k, b] = zk
                        th[k, b] += adaptive_delta_lane(m1, m2, k, b, sig[b] * zk, adam, d1, c1, d2, c2, eps_t,
                                                        step)  # fmt: skip
        es += 1
        if es >= episode_steps:
            es = 0
            if opts.trace_reset:
                zr[:, :] = np.float32(0.0)
            for b in range(n_b):
                if n_done[b] < cap:
                    returns_blk[b, n_done[b]] = ret[b]
                n_done[b] += 1
    st[:, :] = sv.T
    return es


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


@numba.njit(cache=True)
def padded_rows(rows: np.ndarray, width: int) -> np.ndarray:
    """A copy of ``rows`` (n, ...) with ``width`` rows, rows ``n ..`` copies of row 0."""
    n = rows.shape[0]
    out = np.empty((width,) + rows.shape[1:], dtype=rows.dtype)
    out[:n] = rows
    for b in range(n, width):
        out[b] = rows[0]
    return out


@numba.njit(parallel=True, cache=True)
def train_blocks(
    theta: np.ndarray,
    z: np.ndarray,
    state: np.ndarray,
    target: np.ndarray,
    ep_step: np.ndarray,
    ep_return: np.ndarray,
    started: np.ndarray,
    rng: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    obs_scale: np.ndarray,
    alpha: float,
    beta: float,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_out: np.ndarray,
    n_done: np.ndarray,
    block: int,
    lanes: int,
    moment1: np.ndarray,
    moment2: np.ndarray,
    baseline: np.ndarray,
    opts: Variant,
    t0: int,
) -> None:
    """:func:`train_runs` with the runs cut into lock-step blocks of up to ``block`` learners (parallel over
    blocks); the arguments are those of :func:`train_runs`, and every run must be at the same ``ep_step``.
    A block's lanes are padded as :func:`padded_width` says for ``lanes`` (:data:`LANE_MULTIPLE`; 1: never).
    """
    b32 = np.float32(beta)
    n_runs = theta.shape[0]
    n_blocks = (n_runs + block - 1) // block
    for blk in prange(n_blocks):
        lo = blk * block
        hi = min(n_runs, lo + block)
        n = hi - lo
        w = padded_width(n, lanes)  # private, lane-major copies of the block's rows (padded lanes are discarded)
        th = np.ascontiguousarray(padded_rows(theta[lo:hi], w).T)
        zr = np.ascontiguousarray(padded_rows(z[lo:hi], w).T)
        m1 = np.ascontiguousarray(padded_rows(moment1[lo:hi], w).T)
        m2 = np.ascontiguousarray(padded_rows(moment2[lo:hi], w).T)
        bl = padded_rows(baseline[lo:hi], w)
        st = padded_rows(state[lo:hi], w)
        tg = padded_rows(target[lo:hi], w)
        gen = padded_rows(rng[lo:hi], w)
        stb = padded_rows(started[lo:hi], w).astype(np.int64)
        nd = padded_rows(n_done[lo:hi], w)
        ret = padded_rows(ep_return[lo:hi], w)
        rows = padded_rows(returns_out[lo:hi], w)
        es = run_block(th, zr, st, tg, gen, stb, nd, ret, ep_step[lo], layout, width, coef, obs_scale, alpha, b32,
                       protocol, episode_steps, n_steps, rows, m1, m2, bl, opts, t0)  # fmt: skip
        theta[lo:hi] = th[:, :n].T
        z[lo:hi] = zr[:, :n].T
        moment1[lo:hi] = m1[:, :n].T
        moment2[lo:hi] = m2[:, :n].T
        baseline[lo:hi] = bl[:n]
        state[lo:hi] = st[:n]
        target[lo:hi] = tg[:n]
        rng[lo:hi] = gen[:n]
        for b in range(n):
            started[lo + b] = stb[b] == 1
            ep_step[lo + b] = es
        n_done[lo:hi] = nd[:n]
        ep_return[lo:hi] = ret[:n]
        returns_out[lo:hi] = rows[:n]
