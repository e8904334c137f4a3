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


#: Trains a block and a single run with an empty numba cache (so that the compiled IR is at hand), then prints
#: how many functions of the step there are and how many of them count references.
_NRT_PROBE = """
import sys
sys.path.insert(0, {tests!r})
from test_fused_simd import _function_bodies
from sb3_olpomdp.fused import FusedOLPOMDP, drivers
FusedOLPOMDP(n_runs=1).learn_steps(2)
FusedOLPOMDP(n_runs=32).learn_steps(2)
ir = drivers.run_block.inspect_llvm(drivers.run_block.signatures[0])
steps = _function_bodies(ir, "step7advance")
(block,) = _function_bodies(ir, "drivers9run_block")
print(len(steps), sum("NRT_incref" in b or "NRT_decref" in b for b in steps), int("NRT_decref" in block))
"""


def _function_bodies(ir: str, name: str) -> list[str]:
    """The LLVM IR bodies of every function whose ``define`` line names ``name`` (not its CPython wrapper)."""
    bodies: list[list[str]] = []
    current = None
    for line in ir.splitlines():
        if line.startswith("define"):
            current = [] if (name in line and "cpython" not in line and "cfunc" not in line) else None
            if current is not None:
                bodies.append(current)
        if current is not None:
            current.append(line)
    return ["\n".join(b) for b in bodies]


def test_the_step_counts_no_references(tmp_path):
    """The step is compiled without NRT: no atomic reference count of the block's arrays at every step (they were
    a third of a 32-lane step), in the block and in the single-run specialisation; the driver, which allocates
    the lanes, does count."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = _NRT_PROBE.format(tests=str(Path(__file__).parent))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    n_steps, counting, driver_counts = map(int, out.stdout.split())
    assert n_steps == 2  # the block (any width) and the single run (width 1)
    assert counting == 0
    assert driver_counts == 1
