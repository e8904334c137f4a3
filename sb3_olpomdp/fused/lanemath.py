"""``sin``, ``cos``, ``atan2``, ``exp`` and ``tanh`` in plain float64 arithmetic, so that LLVM can vectorise them
across runs.

The fused engine compiles the URIS dynamics (``uris_auv.dynamics.rk4_step`` and ``observe``, the code the
Gymnasium env runs) with the global name ``math`` bound to this module instead of the standard library's
(:func:`uris_auv.dynamics.rebound`).  Numba compiles ``math.sin`` to a call of libm's ``sin``, and a loop
over the runs of a lock-step block that calls libm cannot be vectorised: the 4 ``sincos`` of an RK4 step,
the ``atan2`` and the ``sincos`` of the observation were most of a step's time.  The functions here have
no calls and no branches (the quadrant and interval choices are selects), so after inlining the loop over
lanes vectorises, libm's work included.

They are the kernels of fdlibm (Sun Microsystems, 1993; the code behind most libms' ``sin``/``cos``/
``atan``): the same range reduction, the same minimax polynomials, so they are within 1 ulp of the
correctly rounded result on the arguments the dynamics produce (|x| below a few pi; checked against
libm by ``tests/test_lanemath.py``).  libm is itself within 1 ulp, so the two may differ in the last
bit.  They are compiled with IEEE-754 arithmetic only (:data:`.simd.IEEE_ONLY`), as the step is.  A division
costs many times a multiplication or an addition, so :func:`atan2` and :func:`tanh` take one division each where
fdlibm's take two.

* :func:`sin`, :func:`cos` -- Cody-Waite reduction by pi/2 in three parts (fdlibm ``__ieee754_rem_pio2``'s
  medium case, exact for |x| < 2^20 pi/2), then fdlibm's ``__kernel_sin`` / ``__kernel_cos`` on
  [-pi/4, pi/4] and the quadrant's sign and swap.  Beyond 2^20 pi/2 (the dynamics never get there:
  headings are wrapped to [-pi, pi) every step) the reduction loses accuracy; infinities and NaN give NaN.
* :func:`atan2` -- the octant reduction to ``a = min(|x|, |y|) / max(|x|, |y|)`` in [0, 1], fdlibm ``atan``'s
  reduction intervals (0, 7/16, 11/16, 1] (the interval's reduced argument one quotient of ``min`` and
  ``max``, :func:`_atan_ratio`) and its degree-22 polynomial, then the octant's reflections with pi/2 and pi
  split in two parts: within 1 ulp of libm on the tests' arguments.  ``atan2(+-0, +0) = +-0`` and
  ``atan2(+-0, -0) = +-pi`` as libm; infinite arguments give NaN (libm gives multiples of pi/4).
* :func:`exp` -- fdlibm's ``exp`` with ``2^k`` built from its exponent bits (a bit cast, :func:`_pow2`; a table
  lookup would be a gather, slow across lanes).  The step does not call it (the soft-max takes :func:`expf`,
  ``tanh`` its own fraction); it stands for ``math.exp`` and its test pins the reduction that :func:`tanh`
  shares (:func:`_exp_parts`).
* :func:`tanh` -- ``(e^2x - 1)/(e^2x + 1)`` from fdlibm ``exp``'s reduction and polynomial (:func:`_exp_parts`)
  as one fraction: one division, no cancellation near 0, within 4 ulp; the hidden units' (eq. 12) ``tanh``,
  rounded to float32.
* :func:`expf` -- a float32 ``e^x`` (Cephes ``expf``: the same reduction in float32 and a degree-7 polynomial, no
  division), within 1 ulp of ``float32(e^x)``: the soft-max's (eq. 3) numerators, float32 like the SB3 path's.
* ``sqrt``, ``floor`` (as a float) and ``pi`` are the standard library's and NumPy's (LLVM vectorises
  ``sqrt`` and ``floor`` itself), so that this module can stand for ``math`` in the dynamics.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from sb3_olpomdp.fused.simd import IEEE_ONLY

pi = math.pi

# fdlibm k_sin.c: sin(x) ~ x + S1 x^3 + ... + S6 x^13 on [-pi/4, pi/4]
_S1, _S2, _S3, _S4, _S5, _S6 = (
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
)
# fdlibm k_cos.c: cos(x) ~ 1 - x^2/2 + C1 x^4 + ... + C6 x^14 on [-pi/4, pi/4]
_C1, _C2, _C3, _C4, _C5, _C6 = (
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
)
# fdlibm e_rem_pio2.c: 2/pi, and pi/2 = PIO2_1 + PIO2_2 + PIO2_2T (PIO2_1, PIO2_2: 33 significant bits)
_INVPIO2, _PIO2_1, _PIO2_2, _PIO2_2T = (
    6.36619772367581382433e-01,
    1.57079632673412561417e00,
    6.07710050630396597660e-11,
    2.02226624879595063154e-21,
)
# fdlibm s_atan.c: atan(x) ~ x - x^3 (aT0 + aT1 x^2 + ... + aT10 x^20) on |x| <= 7/16
_AT0, _AT1, _AT2, _AT3, _AT4, _AT5, _AT6, _AT7, _AT8, _AT9, _AT10 = (
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
)
# atan(1/2) and atan(1) in two parts (fdlibm's atanhi / atanlo)
_ATAN_HALF_HI, _ATAN_HALF_LO, _ATAN_ONE_HI, _ATAN_ONE_LO = (
    4.63647609000806093515e-01,
    2.26987774529616870924e-17,
    7.85398163397448278999e-01,
    3.06161699786838301793e-17,
)
# pi/2 and pi in two parts (fdlibm e_atan2.c's pi_o_2 / pi and pi_lo)
_PIO2_HI, _PIO2_LO, _PI_HI, _PI_LO = (
    1.57079632679489655800e00,
    6.12323399573676603587e-17,
    3.1415926535897931160e00,
    1.2246467991473531772e-16,
)

# fdlibm e_exp.c: ln2 in two parts (LN2_HI: 32 significant bits), 1/ln2, the Remez coefficients of e^r
_LN2_HI, _LN2_LO, _INVLN2, _P1, _P2, _P3, _P4, _P5 = (
    6.93147180369123816490e-01,
    1.90821492927058770002e-10,
    1.44269504088896338700e00,
    1.66666666666666019037e-01,
    -2.77777777770155933842e-03,
    6.61375632143793436117e-05,
    -1.65339022054652515390e-06,
    4.13813679705723846039e-08,
)
# Cephes expf.c: ln2 in two parts (C1 = 0.693359375 exact in 9 bits), log2(e), the coefficients of e^r on
# |r| <= ln2/2 in float32
_F32 = np.float32
_LN2_HI_F, _LN2_LO_F, _LOG2E_F = _F32(0.693359375), _F32(-2.12194440e-4), _F32(1.44269504088896341)
_E0, _E1, _E2, _E3, _E4, _E5 = (
    _F32(1.9875691500e-4),
    _F32(1.3981999507e-3),
    _F32(8.3334519073e-3),
    _F32(4.1665795894e-2),
    _F32(1.6666665459e-1),
    _F32(5.0000001201e-1),
)
#: expf's range: above it e^x overflows float32; below it the result would be below float32's normal range.
_EXPF_OVERFLOW, _EXPF_UNDERFLOW = _F32(88.72283), _F32(-87.0)

#: Above this, e^x overflows to inf (fdlibm's o_threshold).
_EXP_OVERFLOW = 7.09782712893383973096e02
#: Below this |x|, sin x rounds to x (fdlibm's threshold 2^-27).
_TINY = 7.450580596923828e-09

#: Compiled with IEEE-754 arithmetic only (:data:`.simd.IEEE_ONLY`), as the step that inlines them.
_jit = numba.njit(cache=True, error_model="numpy", fastmath=IEEE_ONLY)


@intrinsic
def _float_from_bits_intrinsic(typingctx, bits):  # noqa: ARG001 (numba's signature)
    """The float32 whose IEEE-754 bit pattern is the int32 ``bits`` (a bit cast)."""
    if not isinstance(bits, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(builder.trunc(args[0], ir.IntType(32)), ir.FloatType())

    return types.float32(bits), codegen


#: :func:`_float_from_bits_intrinsic` as jitted code calls it, ``_float_from_bits(bits)`` (numba supplies the typing
#: context; the cast only tells the type checker so).
_float_from_bits = cast("Callable[[int | np.integer], np.float32]", _float_from_bits_intrinsic)


@intrinsic
def _double_from_bits_intrinsic(typingctx, bits):  # noqa: ARG001 (numba's signature)
    """The float64 whose IEEE-754 bit pattern is the int64 ``bits`` (a bit cast: no instruction in a vector)."""
    if not isinstance(bits, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


#: :func:`_double_from_bits_intrinsic` as jitted code calls it, ``_double_from_bits(bits)``.
_double_from_bits = cast("Callable[[int | np.integer], np.float64]", _double_from_bits_intrinsic)


@_jit
def _pow2(k: float) -> float:
    """``2^k`` for an integral float ``k`` in [-1022, 1023], built from its exponent bits (no table gather)."""
    return _double_from_bits((np.int64(k) + 1023) << 52)


@_jit
def _reduce(x: float) -> tuple[float, float]:
    """``(q, r)``: ``x = k pi/2 + r`` with |r| <= pi/4 and ``q = k mod 4`` in {0, 1, 2, 3} (as floats)."""
    k = np.floor(x * _INVPIO2 + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_2T
    q = k - 4.0 * np.floor(0.25 * k)
    return q, r


@_jit
def _kernel_sin(r: float) -> float:
    """fdlibm ``__kernel_sin(r, 0, 0)``: sin r for |r| <= pi/4."""
    z = r * r
    v = z * r
    p = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    return r + v * (_S1 + z * p)


@_jit
def _kernel_cos(r: float) -> float:
    """fdlibm ``__kernel_cos(r, 0)``: cos r for |r| <= pi/4 (the 1 - r^2/2 split that keeps it within 1 ulp)."""
    z = r * r
    p = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + z * p)


@_jit
def _quadrant(x: float) -> tuple[float, float, float]:
    """``(q, sin r, cos r)`` for ``x = k pi/2 + r``, ``q = k mod 4`` (fdlibm's reduction and kernels)."""
    q, r = _reduce(x)
    return q, _kernel_sin(r), _kernel_cos(r)


@_jit
def sin(x: float) -> float:
    """``sin x`` within 1 ulp for |x| < 2^20 pi/2, branch-free (see the module docstring)."""
    q, s, c = _quadrant(x)
    v = c if (q == 1.0) | (q == 3.0) else s
    v = -v if q >= 2.0 else v
    return x if abs(x) < _TINY else v  # fdlibm's sin(x) = x below 2^-27: keeps the sign of -0.0


@_jit
def cos(x: float) -> float:
    """``cos x`` within 1 ulp for |x| < 2^20 pi/2, branch-free (see the module docstring)."""
    q, s, c = _quadrant(x)
    v = s if (q == 1.0) | (q == 3.0) else c
    return -v if (q == 1.0) | (q == 2.0) else v


@_jit
def _atan_ratio(small: float, big: float) -> float:
    """fdlibm ``atan(small / big)`` for 0 <= small <= big: its intervals [0, 7/16), [7/16, 11/16), [11/16, 1] of
    ``a = small / big`` as selects, each interval's reduced argument ``t`` one division of ``small`` and ``big``.

    fdlibm divides twice, ``a = small / big`` and then ``(2a - 1)/(2 + a)`` or ``(a - 1)/(a + 1)``; here the
    reduced argument is ``(2 small - big)/(2 big + small)`` or ``(small - big)/(small + big)``, whose numerators
    are exact (Sterbenz: ``2 small`` and ``small`` are within a factor of 2 of ``big`` on those intervals): one
    division (many times the cost of a multiplication) and one rounding fewer.  The interval is chosen on
    ``small`` against ``7/16 big`` and ``11/16 big``; near a boundary either interval's reduction is accurate.
    """
    mid = (small >= 0.4375 * big) & (big > 0.0)  # atan2(0, 0) is on the first interval
    high = (small >= 0.6875 * big) & (big > 0.0)
    num = (small - big) if high else ((2.0 * small - big) if mid else small)
    den = (small + big) if high else ((2.0 * big + small) if mid else big)
    hi = _ATAN_ONE_HI if high else (_ATAN_HALF_HI if mid else 0.0)
    lo = _ATAN_ONE_LO if high else (_ATAN_HALF_LO if mid else 0.0)
    t = num / (den if den > 0.0 else 1.0)
    z = t * t
    w = z * z
    s1 = z * (_AT0 + w * (_AT2 + w * (_AT4 + w * (_AT6 + w * (_AT8 + w * _AT10)))))
    s2 = w * (_AT1 + w * (_AT3 + w * (_AT5 + w * (_AT7 + w * _AT9))))
    # fdlibm: t - t (s1 + s2) on the first interval, hi - ((t (s1 + s2) - lo) - t) on the others; with
    # hi = lo = 0 the second is the first, bit for bit.
    return hi - ((t * (s1 + s2) - lo) - t)


@_jit
def atan2(y: float, x: float) -> float:
    """``atan2(y, x)`` in [-pi, pi], within 2 ulp for finite arguments, branch-free (see the module docstring)."""
    ax = abs(x)
    ay = abs(y)
    t = _atan_ratio(min(ax, ay), max(ax, ay))
    t = ((_PIO2_HI - t) + _PIO2_LO) if ay > ax else t  # the octants beyond the diagonal: pi/2 - atan(x/y)
    t = ((_PI_HI - t) + _PI_LO) if math.copysign(1.0, x) < 0.0 else t  # the left half-plane: pi - theta
    return math.copysign(t, y)


@_jit
def _exp_parts(x: float) -> tuple[float, float, float, float, float]:
    """fdlibm ``__ieee754_exp``'s reduction of ``x`` (not below -708, not above 709.79): ``(k, hi, lo, r, c)`` with
    ``x = k ln2 + r``, |r| <= ln2/2 (``r = hi - lo``, ln2 in two parts) and ``c`` the Remez remainder, so that
    ``e^r = 1 + r + r c / (2 - c) = (2 + 2r - c) / (2 - c)``."""
    k = np.floor(x * _INVLN2 + 0.5)
    hi = x - k * _LN2_HI
    lo = k * _LN2_LO
    r = hi - lo
    t = r * r
    c = r - t * (_P1 + t * (_P2 + t * (_P3 + t * (_P4 + t * _P5))))
    return k, hi, lo, r, c


@_jit
def exp(x: float) -> float:
    """``e^x`` within 1 ulp for -708 <= x <= 709.78, branch-free: fdlibm ``__ieee754_exp``.

    ``x = k ln2 + r`` (:func:`_exp_parts`), e^r from fdlibm's degree-5 Remez polynomial in the form
    ``1 - ((lo - r c / (2 - c)) - hi)``, times ``2^k`` (:func:`_pow2`, exact).
    Below -708 it gives 0 (libm: subnormals down to -745), above 709.78 ``inf``; NaN gives NaN.
    """
    k, hi, lo, r, c = _exp_parts(min(max(x, -708.0), _EXP_OVERFLOW))
    y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)
    v = y * _pow2(min(k, 1023.0)) * (2.0 if k > 1023.0 else 1.0)  # k = 1024 near the top
    v = 0.0 if x < -708.0 else v
    return math.inf if x > _EXP_OVERFLOW else v


@_jit
def tanh(x: float) -> float:
    """``tanh x`` within a few ulp (float64), branch-free and with one division: for the hidden units (eq. 12).

    With ``e^{2|x|} = 2^k (2 + 2r - c) / (2 - c)`` (fdlibm's exp, :func:`_exp_parts`), ``tanh|x| = (e^{2|x|} - 1) /
    (e^{2|x|} + 1)`` is one fraction, ``((2^k - 1)(2 - c) + 2^{k+1} r) / (2^k (2 + 2r - c) + (2 - c))``: one
    division where ``exp`` and the quotient take two (a division costs many multiplications), and no cancellation
    near 0 (``k = 0``: the numerator is ``2r``, exact), so no series is needed there.  |x| is clamped to 20, where
    tanh rounds to 1; the sign is copied back (odd); NaN gives NaN.
    """
    ax = abs(x)
    ax = 20.0 if ax > 20.0 else ax
    k, _, _, r, c = _exp_parts(2.0 * ax)
    p = _pow2(k)
    d = 2.0 - c
    v = ((p - 1.0) * d + 2.0 * p * r) / (p * (d + 2.0 * r) + d)
    return math.copysign(v, x)


@_jit
def expf(x: np.float32) -> np.float32:
    """float32 ``e^x`` within 1 ulp of ``float32(e^x)`` for -87 <= x <= 88.72, branch-free: Cephes ``expf``.

    ``x = k ln2 + r`` (|r| <= ln2/2, ln2 in two parts, float32), ``e^r = 1 + r + r^2 P(r)`` with P of degree 5,
    times ``2^k`` from its exponent bits.  Below -87 it gives 0 (float32's subnormals, and the soft-max flushes
    anything below 1e-30 anyway), above 88.72 ``inf``; NaN gives NaN.
    """
    xc = min(max(x, _EXPF_UNDERFLOW), _EXPF_OVERFLOW)
    k = np.floor(xc * _LOG2E_F + _F32(0.5))
    r = (xc - k * _LN2_HI_F) - k * _LN2_LO_F
    p = ((((_E0 * r + _E1) * r + _E2) * r + _E3) * r + _E4) * r + _E5
    y = p * (r * r) + r + _F32(1.0)
    ki = np.int64(k)
    v = y * _float_from_bits((min(ki, 127) + 127) << 23) * (_F32(2.0) if ki > 127 else _F32(1.0))
    v = _F32(0.0) if x < _EXPF_UNDERFLOW else v
    v = _F32(np.inf) if x > _EXPF_OVERFLOW else v
    return x if x != x else v  # NaN stays NaN


@_jit
def sqrt(x: float) -> float:
    """The standard library's ``sqrt`` (an LLVM intrinsic, vectorised as it is)."""
    return math.sqrt(x)


@_jit
def floor(x: float) -> float:
    """``floor`` as a float (the standard library's returns an int; the dynamics use it in float arithmetic)."""
    return np.floor(x)
