"""A cap on the CPU time of one optuna trial of rl-zoo3's ``-optimize``: a trial still learning when it is reached
is pruned, whatever the algorithm.

``sb3-olpomdp tune`` gives every trial of every cell the same cap (a tuning spec's ``trial_cpu_seconds``) through
rl-zoo3's own ``callback`` hyperparameter: rl-zoo3 builds the named callbacks afresh for each trial and runs them
beside its ``TrialEvalCallback``; optuna records a trial that raises :class:`optuna.TrialPruned` as pruned. The
clock is the process's CPU time, so other work on the machine does not prune a trial.
"""

from __future__ import annotations

import time

import optuna
from stable_baselines3.common.callbacks import BaseCallback


class TrialCPULimit(BaseCallback):
    """Prune the running optuna trial once its ``learn`` has used ``seconds`` of this process's CPU time.

    :param seconds: the cap, CPU seconds from the start of ``learn``
    :param verbose: verbosity (SB3's)
    """

    def __init__(self, seconds: float, verbose: int = 0) -> None:
        super().__init__(verbose)
        if not seconds > 0:
            raise ValueError(f"TrialCPULimit needs seconds > 0, got {seconds!r}")
        self.seconds = float(seconds)
        self._start = 0.0

    def _on_training_start(self) -> None:
        self._start = time.process_time()

    def _on_step(self) -> bool:
        used = time.process_time() - self._start
        if used > self.seconds:
            raise optuna.TrialPruned(
                f"CPU time cap of {self.seconds:g} s reached after {self.num_timesteps} env steps ({used:.0f} s)"
            )
        return True
