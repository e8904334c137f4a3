"""Numba kernels of the fused multi-run OLPOMDP engine (Table 1, eq. 2-7, on the URIS task): their public names.

The kernels are modules of one concept each:

* :mod:`.rng` -- per-run random numbers (SplitMix64);
* :mod:`.task` -- the URIS task on a block's lanes: episode starts, the inputs of Sec. 3.3, the env's own
  ``rk4_step`` of eq. (10)-(11) compiled with :mod:`.lanemath`, the reward;
* :mod:`.policy` -- the soft-max MLP of Fig. 1: forward pass, soft-max (eq. 3), draw, back-propagation (eq. 4-6);
* :mod:`.update` -- the trace (eq. 2) and the step (eq. 7) with OLPOMDP's variants (:class:`Options`);
* :mod:`.state` -- the learner state as data (:class:`Runs`, :class:`Lanes`) and a step's work arrays;
* :mod:`.step` -- :func:`advance`, the steps of Table 1 for a block of any width: the only place where they meet;
* :mod:`.simd` -- the code-generation hints of the block step (512-bit vectors, arrays that do not overlap);
* :mod:`.drivers` -- :func:`run_blocks`: training, evaluation and replay, in parallel blocks.
"""

from __future__ import annotations

from sb3_olpomdp.fused.drivers import LANE_MULTIPLE, padded_width, run_blocks
from sb3_olpomdp.fused.policy import SUBNORMAL_FLUSH, exp32, tanh32
from sb3_olpomdp.fused.rng import uniform_f32, uniform_f64
from sb3_olpomdp.fused.state import Given, Lanes, Runs, Scratch, nothing_given
from sb3_olpomdp.fused.step import advance
from sb3_olpomdp.fused.task import PROTOCOL_CODES, THRUSTS, Task, draw_start, observe, reward, rk4_step
from sb3_olpomdp.fused.update import ADAM, FLT_MIN, RMSPROP, SGD, STEP_RULE_CODES, Options

__all__ = [
    "ADAM",
    "FLT_MIN",
    "LANE_MULTIPLE",
    "PROTOCOL_CODES",
    "RMSPROP",
    "SGD",
    "STEP_RULE_CODES",
    "SUBNORMAL_FLUSH",
    "THRUSTS",
    "Given",
    "Lanes",
    "Options",
    "Runs",
    "Scratch",
    "Task",
    "draw_start",
    "exp32",
    "observe",
    "padded_width",
    "advance",
    "nothing_given",
    "reward",
    "rk4_step",
    "run_blocks",
    "tanh32",
    "uniform_f32",
    "uniform_f64",
]
