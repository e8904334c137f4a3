"""Code-generation hints for the step's loops over lanes: 512-bit vectors where the CPU has them, and no aliasing.

LLVM's tuning for Intel's AVX-512 cores prefers 256-bit vectors ("prefer-256-bit": on the first of them 512-bit
instructions lowered the clock), so the loops over a block's lanes took 4 doubles or 8 floats at a time.  They
are long runs of independent arithmetic, for which 8 doubles or 16 floats at a time are faster on this
project's machines (about 10%, ``benchmarks/fused_throughput.py``).  :func:`prefer_wide_vectors`, called in a
jitted function, gives that function LLVM's ``"prefer-vector-width"="512"`` attribute (what clang's
``-mprefer-vector-width=512`` does); on a CPU without AVX-512 it changes nothing.  A lane's arithmetic is the
same at any vector width (the step is compiled without fast-math, see below), so no number changes.

llvmlite's ``FunctionAttributes`` only admits LLVM's enumerated attributes, so the string attribute is added to
the underlying set (it is printed into the function's definition as it is).

:func:`arrays_do_not_overlap` gives every pointer argument of the calling function LLVM's ``noalias``: a promise
that no two of its arrays share memory that one of them writes.  Without it LLVM checks at run time, before every
vectorised loop over lanes, that the arrays the loop reads and writes do not overlap (about a hundred loops per
step), and it keeps reloading values that a store to another array might have changed; the step of a 32-lane
block is ~10% faster with it.  The step's arrays are private copies (:func:`.state.lanes_of`,
:func:`.state.scratch`) and the task's are read only, so the promise holds; for the single-run step, which has
no loops over lanes, both hints are left out (``noalias`` made it slower).

:data:`IEEE_ONLY` is numba's ``fastmath`` flag set of the step and of :mod:`.lanemath`: none.  Every ``+``, ``-``,
``*``, ``/`` and ``sqrt`` is one correctly rounded IEEE-754 operation, which no CPU and no code shape can change:
LLVM may not contract a product and the sum it feeds into a fused multiply-add (one rounding where there were
two), because whether it does depends on the shape of the code around them (a vector body, a scalar remainder,
the single-run step) and on the target, so a lane of a block and a single run could differ in the last bit.
Without it they cannot, on any machine, and the engine's arithmetic is the Gymnasium env's (Python floats).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import cast

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

#: numba's ``fastmath`` flags of the step and of :mod:`.lanemath`: none, IEEE-754 arithmetic only (see above).
IEEE_ONLY: set[str] = set()
#: LLVM's string attribute for the preferred vector width, in bits.
PREFER_WIDE = '"prefer-vector-width"="512"'


def _width_one(n_b: types.Type) -> bool:
    """Whether the numba type ``n_b`` is the literal width 1 (the single-run step, which has no loops over lanes)."""
    return isinstance(n_b, types.IntegerLiteral) and n_b.literal_value == 1


@intrinsic(prefer_literal=True)
def _prefer_wide_vectors_intrinsic(typingctx, n_b):  # noqa: ARG001 (numba's signature)
    """Mark the calling jitted function to vectorise with 512-bit vectors where the target has them (nothing for
    a literal width ``n_b`` of 1)."""
    one = _width_one(n_b)

    def codegen(context, builder, signature, args):
        if not one:
            try:
                set.add(builder.function.attributes, PREFER_WIDE)
            except TypeError:  # an llvmlite whose attributes are not a set: no hint, the same numbers, slower
                pass
        return context.get_dummy_value()

    return types.none(n_b), codegen


#: :func:`_prefer_wide_vectors_intrinsic` as jitted code calls it, ``prefer_wide_vectors(n_b)`` (numba supplies the
#: typing context; the cast only tells the type checker so).
prefer_wide_vectors = cast("Callable[[int], None]", _prefer_wide_vectors_intrinsic)


@intrinsic(prefer_literal=True)
def _arrays_do_not_overlap_intrinsic(typingctx, n_b):  # noqa: ARG001 (numba's signature)
    """Promise LLVM that no two array arguments of the calling jitted function share memory that either writes
    (``noalias`` on every pointer argument), for a block of ``n_b`` lanes (nothing for a literal 1)."""
    one = _width_one(n_b)

    def codegen(context, builder, signature, args):
        if not one:
            for arg in builder.function.args:
                if isinstance(arg.type, ir.PointerType):
                    arg.add_attribute("noalias")
        return context.get_dummy_value()

    return types.none(n_b), codegen


#: :func:`_arrays_do_not_overlap_intrinsic` as jitted code calls it, ``arrays_do_not_overlap(n_b)``.
arrays_do_not_overlap = cast("Callable[[int], None]", _arrays_do_not_overlap_intrinsic)
