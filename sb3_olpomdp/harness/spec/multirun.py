"""The ``multirun:`` section of a spec: every cell is R independent OLPOMDP runs in one fused engine.

Example (the paper's protocol, Sec. 4)::

    multirun:
      runs: 20              # runs per cell (a cell may override it: cells: {a1e-05_b0.999: {runs: 100}})
      episodes: 100000      # episodes per run (of the env's max_episode_steps, 500 for URIS)
      bin: 50               # episodes per curve point (the mean return of each bin)
      eval_protocol: null   # or fixed|random|chase: the points are --bin evaluation episodes of that protocol
      eval_every: 1000      # with eval_protocol: training episodes between two points
      chunk: 500            # episodes per engine call (checkpoint and progress granularity; same numbers)
      checkpoint_seconds: 60  # a cell being trained is checkpointed this often (and when interrupted)

Run r of a cell with seed s starts from ``SeedSequence(s).spawn(R)[r]``; with a multi-run section the spec
takes no ``n_timesteps``, ``eval``, ``eval_env_kwargs`` or ``threshold`` (the budget is ``episodes``, the
curves are the training returns or the evaluations above) and its algos run on ``engine: fused``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sb3_olpomdp.errors import UsageError

KEYS = ("runs", "episodes", "bin", "eval_protocol", "eval_every", "chunk", "checkpoint_seconds")
PROTOCOLS = ("fixed", "random", "chase")
#: top-level keys a multi-run spec does not take (what replaces them)
NOT_WITH_MULTIRUN = {
    "n_timesteps": "multirun.episodes",
    "eval": "multirun.bin / multirun.eval_protocol",
    "eval_env_kwargs": "multirun.eval_protocol",
    "threshold": "the fixed -150 / -120 of the summary",
}
#: the keys that do not change a cell's numbers (kept out of the settings hash: see ``RunTask.runtime``)
RUNTIME_KEYS = ("chunk", "checkpoint_seconds")


@dataclass(frozen=True)
class MultirunSpec:
    """A validated ``multirun`` section (see the module docstring)."""

    runs: int
    episodes: int
    bin: int = 50
    eval_protocol: str | None = None
    eval_every: int | None = None
    chunk: int = 500
    checkpoint_seconds: float = 60.0

    def cell_settings(self, runs: int) -> dict[str, Any]:
        """What shapes a cell's numbers (with its own number of runs).

        :param runs: the cell's runs
        """
        return {
            "runs": int(runs),
            "episodes": self.episodes,
            "bin": self.bin,
            "eval_protocol": self.eval_protocol,
            "eval_every": self.eval_every,
        }

    def runtime(self) -> dict[str, Any]:
        """What does not change a cell's numbers: engine call size and checkpoint period."""
        return {"chunk": self.chunk, "checkpoint_seconds": self.checkpoint_seconds}


def _positive_int(key: str, value: Any) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise UsageError(f"spec key 'multirun.{key}' must be a positive int, got {value!r}")
    return int(value)


def parse_multirun(raw: Any, top: dict[str, Any]) -> MultirunSpec:
    """Validate the ``multirun`` section (and that the spec has none of the keys it replaces).

    :param raw: the section as read from YAML
    :param top: the whole spec (to refuse ``n_timesteps``, ``eval`` ...)
    :raises UsageError: naming the key and what is allowed
    """
    for key, instead in NOT_WITH_MULTIRUN.items():
        if key in top:
            raise UsageError(f"spec key {key!r} is not used with 'multirun'; use {instead}")
    if not isinstance(raw, dict):
        raise UsageError(f"spec key 'multirun' must be a mapping with keys {', '.join(KEYS)}, got {raw!r}")
    for key in raw:
        if key not in KEYS:
            raise UsageError(f"unknown key 'multirun.{key}' in spec; allowed: {', '.join(KEYS)}")
    for key in ("runs", "episodes"):
        if key not in raw:
            raise UsageError(f"missing key 'multirun.{key}' in spec; required: runs, episodes")
    runs, episodes = _positive_int("runs", raw["runs"]), _positive_int("episodes", raw["episodes"])
    bin_ = _positive_int("bin", raw.get("bin", 50))
    if episodes % bin_:
        raise UsageError(f"spec key 'multirun.episodes' ({episodes}) must be a multiple of multirun.bin ({bin_})")
    protocol = raw.get("eval_protocol")
    if protocol is not None and protocol not in PROTOCOLS:
        allowed = ", ".join(PROTOCOLS)
        raise UsageError(f"spec key 'multirun.eval_protocol' must be one of {allowed} or null, got {protocol!r}")
    every = raw.get("eval_every")
    if protocol is None and every is not None:
        raise UsageError("spec key 'multirun.eval_every' needs multirun.eval_protocol")
    if protocol is not None:
        every = _positive_int("eval_every", 1000 if every is None else every)
        if episodes % every:
            raise UsageError(
                f"spec key 'multirun.episodes' ({episodes}) must be a multiple of multirun.eval_every ({every})"
            )
    seconds = raw.get("checkpoint_seconds", 60.0)
    if not isinstance(seconds, (int, float)) or isinstance(seconds, bool) or seconds < 0:
        raise UsageError(f"spec key 'multirun.checkpoint_seconds' must be a number >= 0, got {seconds!r}")
    chunk = _positive_int("chunk", raw.get("chunk", 500))
    return MultirunSpec(
        runs=runs,
        episodes=episodes,
        bin=bin_,
        eval_protocol=protocol,
        eval_every=every,
        chunk=chunk,
        checkpoint_seconds=float(seconds),
    )
