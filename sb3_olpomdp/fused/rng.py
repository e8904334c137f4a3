"""Per-run random numbers of the fused engine: SplitMix64 (Steele, Lea & Flood 2014), one 64-bit state per run.

``rng[b]`` is run ``b``'s generator state; every draw advances it by one.  A run draws, in this order, its
episode starts (:func:`sb3_olpomdp.fused.task.draw_start`) and one float32 uniform per step for the action
(Table 1 line 5), so a run's numbers depend on its own seed only.
"""

from __future__ import annotations

import numba
import numpy as np

#: float32 uniforms take the top 24 bits of a draw, float64 uniforms the top 53.
_F32_ULP = np.float32(5.9604644775390625e-08)
_F64_ULP = 1.1102230246251565e-16


@numba.njit(cache=True, error_model="numpy")
def next_u64(rng: np.ndarray, b: int) -> np.uint64:
    """The next 64-bit output of generator ``rng[b]`` (advanced in place)."""
    s = rng[b] + np.uint64(0x9E3779B97F4A7C15)
    rng[b] = s
    s = (s ^ (s >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    s = (s ^ (s >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return s ^ (s >> np.uint64(31))


@numba.njit(cache=True, error_model="numpy")
def uniform_f32(rng: np.ndarray, b: int) -> np.float32:
    """A float32 uniform in [0, 1) from the top 24 bits (exactly representable)."""
    return np.float32(next_u64(rng, b) >> np.uint64(40)) * _F32_ULP


@numba.njit(cache=True, error_model="numpy")
def uniform_f64(rng: np.ndarray, b: int) -> float:
    """A float64 uniform in [0, 1) from the top 53 bits."""
    return float(next_u64(rng, b) >> np.uint64(11)) * _F64_ULP
