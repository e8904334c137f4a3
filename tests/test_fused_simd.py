"""The code-generation hints of the fused step (``sb3_olpomdp.fused.simd``) reach LLVM, and only for blocks."""

from __future__ import annotations

import numba
import numpy as np

from sb3_olpomdp.fused.simd import PREFER_WIDE, arrays_do_not_overlap, prefer_wide_vectors


@numba.njit
def _saxpy(out, x, n_b):
    prefer_wide_vectors(n_b)
    arrays_do_not_overlap(n_b)
    for b in range(n_b):
        out[b] += np.float32(2.0) * x[b]


@numba.njit
def _single(out, x):
    _saxpy(out, x, 1)  # a literal width of 1: the single-run step


def _definition(dispatcher, signature) -> str:
    """The ``define`` line of the compiled function's own LLVM IR, with its attribute group."""
    ir = dispatcher.inspect_llvm(signature)
    line = next(s for s in ir.splitlines() if s.startswith("define") and "_saxpy" in s and "cpython" not in s)
    group = line.rsplit("#", 1)[-1].split()[0]
    attributes = next(s for s in ir.splitlines() if s.startswith(f"attributes #{group} "))
    return line + "\n" + attributes


def test_blocks_get_wide_vectors_and_noalias_arrays_and_the_same_numbers():
    out, x = np.ones(40, dtype=np.float32), np.arange(40, dtype=np.float32)
    _saxpy(out, x, 40)
    np.testing.assert_array_equal(out, 1 + 2 * np.arange(40, dtype=np.float32))
    text = _definition(_saxpy, _saxpy.signatures[0])
    assert PREFER_WIDE in text
    assert "noalias" in text.split("\n")[0].split("excinfo")[-1]  # on the array arguments, not only excinfo


def test_a_literal_width_of_one_gets_neither_hint():
    out, x = np.ones(1, dtype=np.float32), np.full(1, 3.0, dtype=np.float32)
    _single(out, x)
    assert out[0] == 7.0
    literal = [sig for sig in _saxpy.signatures if isinstance(sig[2], numba.types.IntegerLiteral)]
    assert literal, _saxpy.signatures
    text = _definition(_saxpy, literal[0])
    assert PREFER_WIDE not in text
    assert "noalias" not in text.split("\n")[0].split("excinfo")[-1]
