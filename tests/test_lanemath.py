"""The fused engine's branch-free sin/cos/atan2 (``sb3_olpomdp.fused.lanemath``) against libm."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("numba")

import numba  # noqa: E402
from uris_auv import dynamics  # noqa: E402

from sb3_olpomdp.fused import kernel, lanemath  # noqa: E402


@numba.njit(error_model="numpy")
def _map(f, xs: np.ndarray) -> np.ndarray:
    """``f`` (a jitted scalar function) on every element, compiled as the kernels call it."""
    out = np.empty_like(xs)
    for i in range(xs.size):
        out[i] = f(xs[i])
    return out


def _sin_cos(xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return _map(lanemath.sin, xs), _map(lanemath.cos, xs)


def _exp(xs: np.ndarray) -> np.ndarray:
    return _map(lanemath.exp, xs)


def _tanh32(xs: np.ndarray) -> np.ndarray:
    return _map(kernel.tanh32, xs)


@numba.njit(error_model="numpy")
def _atan2(ys: np.ndarray, xs: np.ndarray) -> np.ndarray:
    out = np.empty_like(xs)
    for i in range(xs.size):
        out[i] = lanemath.atan2(ys[i], xs[i])
    return out


def _ulps(got: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(got - ref) / np.spacing(np.abs(ref))))


@pytest.mark.parametrize(("half_width", "max_ulps"), [(4.0, 1.0), (1e-6, 0.0), (1e5, 2.0)])
def test_sin_cos_within_an_ulp_or_two_of_libm(half_width, max_ulps):
    xs = np.random.default_rng(0).uniform(-half_width, half_width, 100_000)
    xs = np.r_[xs, [0.0, math.pi / 4, -math.pi / 4, math.pi / 2, math.pi, -math.pi, 3 * math.pi / 4]]
    s, c = _sin_cos(xs)
    ref_s = np.array([math.sin(v) for v in xs])
    ref_c = np.array([math.cos(v) for v in xs])
    assert _ulps(s, ref_s) <= max_ulps
    assert _ulps(c, ref_c) <= max_ulps
    if max_ulps > 0:  # they are not libm: some last bits differ
        assert 0.0 < np.mean(s != ref_s) < 0.5


def test_sin_cos_special_values():
    s, c = _sin_cos(np.array([0.0, -0.0, 1e-300, np.inf, -np.inf, np.nan]))
    assert np.signbit(s[1]) and not np.signbit(s[0])  # sin(-0) = -0, as libm
    assert s[2] == 1e-300 and c[2] == 1.0
    assert np.isnan(s[3:]).all() and np.isnan(c[3:]).all()
    np.testing.assert_array_equal(c[:2], [1.0, 1.0])


@pytest.mark.parametrize("scale", [1.0, 1e-8, 1e3])
def test_atan2_within_two_ulps_of_libm_in_every_octant(scale):
    rng = np.random.default_rng(1)
    ys, xs = rng.normal(size=(2, 100_000)) * scale
    got = _atan2(ys, xs)
    ref = np.array([math.atan2(a, b) for a, b in zip(ys, xs)])
    assert _ulps(got, ref) <= 2.0
    for sy in (1, -1):  # every octant was hit, and gives libm's sign and range
        for sx in (1, -1):
            quad = (np.sign(ys) == sy) & (np.sign(xs) == sx)
            assert quad.sum() > 1000
            assert (np.sign(got[quad]) == sy).all()


def test_atan2_axes_and_zeros_as_libm():
    pairs = [
        (0.0, 0.0),
        (-0.0, 0.0),
        (0.0, -0.0),
        (-0.0, -0.0),
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, -1.0),
        (-0.0, -1.0),
        (1.0, 1.0),
        (-1.0, -1.0),
        (2.0, -2.0),
        (1e-310, 1.0),
    ]
    ys, xs = np.array(pairs).T
    got = _atan2(ys, xs)
    ref = np.array([math.atan2(a, b) for a, b in pairs])
    np.testing.assert_array_equal(got, ref)
    np.testing.assert_array_equal(np.signbit(got), np.signbit(ref))


def test_exp_within_an_ulp_of_libm():
    rng = np.random.default_rng(2)
    xs = np.r_[rng.uniform(-708, 709, 100_000), rng.uniform(-30, 30, 100_000), [0.0, 1.0, -1.0, 709.78, -708.0]]
    got = _exp(xs)
    ref = np.exp(xs)
    assert _ulps(got, ref) <= 1.0
    assert 0.0 < np.mean(got != ref) < 0.5
    edges = _exp(np.array([-708.5, 709.8, np.inf, -np.inf, np.nan, 1e-300]))
    np.testing.assert_array_equal(edges[:4], [0.0, np.inf, np.inf, 0.0])
    assert np.isnan(edges[4]) and edges[5] == 1.0


def test_tanh_within_four_ulps_of_libm():
    """The hidden units' float64 tanh (one division: e^2x and the quotient as one fraction)."""
    rng = np.random.default_rng(5)
    xs = np.r_[rng.normal(size=100_000) * 4, rng.uniform(-30, 30, 100_000), np.geomspace(1e-300, 1e-3, 1000)]
    got = _map(lanemath.tanh, xs)
    assert _ulps(got, np.tanh(xs)) <= 4.0
    edges = _map(lanemath.tanh, np.array([0.0, -0.0, 1e-300, -1e-300, 20.0, -25.0, 1e300, np.inf, -np.inf, np.nan]))
    np.testing.assert_array_equal(edges[:9], [0.0, -0.0, 1e-300, -1e-300, 1.0, -1.0, 1.0, 1.0, -1.0])
    assert np.signbit(edges[1]) and np.isnan(edges[9])


def test_expf_within_an_ulp_of_float32_exp():
    """The soft-max's float32 exp (``kernel.exp32``) on its range, the soft-max's arguments o - max <= 0 most."""
    rng = np.random.default_rng(4)
    xs = np.r_[-rng.exponential(8.0, 200_000), rng.uniform(-87, 88.7, 100_000), [0.0, -1e-8, 1.0, -87.0, 88.7]]
    xs = xs.astype(np.float32)
    xs = xs[xs >= -87.0]  # below: 0 (the edges below), where float32 has only subnormals left
    got = _map(kernel.exp32, xs)
    assert got.dtype == np.float32
    ref = np.exp(xs.astype(np.float64)).astype(np.float32)  # e^x of the float32 input, rounded once
    bits = np.abs(got.view(np.int32).astype(np.int64) - ref.view(np.int32).astype(np.int64))
    assert bits.max() <= 1 and 0.0 < np.mean(bits > 0) < 0.2  # within an ulp, most of them exact
    edges = _map(kernel.exp32, np.array([-87.5, -1e4, 88.8, np.inf, -np.inf, np.nan], dtype=np.float32))
    np.testing.assert_array_equal(edges[:5], [0.0, 0.0, np.inf, np.inf, 0.0])
    assert np.isnan(edges[5])


def test_tanh32_is_float32_tanh_correctly_rounded():
    rng = np.random.default_rng(3)
    xs = np.r_[rng.normal(size=200_000) * 4, [0.0, -0.0, 1e-4, -5e-4, 1e-3, 9.99, 10.0, 11.0, -11.0, 80.0]]
    xs = xs.astype(np.float32)
    got = _tanh32(xs)
    assert got.dtype == np.float32
    ref = np.tanh(xs.astype(np.float64)).astype(np.float32)  # tanh of the float32 input, rounded once
    assert np.mean(got != ref) < 1e-4  # only double-rounding ties may differ ...
    assert _ulps(got.astype(np.float64), ref.astype(np.float64)) <= 1.0  # ... by an ulp
    assert np.signbit(got[-9]) and got[-3] == 1.0 and got[-2] == -1.0


def test_engine_dynamics_are_the_env_code_with_lanemath():
    """The engine compiles the env's own code objects, only ``math`` rebound (no copy of the dynamics)."""
    for compiled, original in ((kernel.rk4_step, dynamics.rk4_step), (kernel.observe, dynamics.observe)):
        assert compiled.py_func.__code__ is original.__code__
        assert compiled.py_func.__globals__["math"] is lanemath
        assert compiled.py_func.__qualname__ == f"{original.__qualname__}_lanemath"
    args = (3.0, -4.0, 2.5, 1.2, -0.7, 0.0, 1.0, dynamics.SAMPLE_TIME, *dynamics.URISCoefficients().as_tuple())
    np.testing.assert_allclose(kernel.rk4_step(*args), dynamics.rk4_step(*args), rtol=1e-15, atol=1e-15)
    obs = (3.0, -4.0, 2.5, 1.2, -0.7, -10.0, 7.0)
    np.testing.assert_allclose(kernel.observe(*obs), dynamics.observe(*obs), rtol=1e-15, atol=1e-15)


def test_rebound_rejects_a_name_the_kernel_does_not_use():
    with pytest.raises(ValueError, match="rk4_step uses no global named numpy"):
        dynamics.rebound(dynamics.rk4_step, "x", numpy=np)
