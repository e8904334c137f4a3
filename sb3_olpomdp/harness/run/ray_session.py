"""Ray for a sweep: connect to a cluster or start a local one, without Ray's start-up talk on the terminal.

``ray.init`` writes to the process's standard error from Python (``INFO worker.py -- Started a local Ray
instance``) and from its C++ core (on a machine's first start, ``Generated new authentication token and
saved to ~/.ray/auth_token``). A sweep promises its own lines only, so :func:`ray_session` sends file
descriptor 2 to a file while Ray starts and stops, and keeps Ray's Python logger at warnings in between.
What Ray said is kept in ``driver_start.log`` in the session's log folder, beside Ray's own logs
(``/tmp/ray/session_latest/logs`` by default).
"""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

DRIVER_LOG = "driver_start.log"


@contextlib.contextmanager
def _standard_error_to(sink: int) -> Iterator[None]:
    """File descriptor 2 (what C++ code and Python's ``sys.stderr`` write to) goes to ``sink`` in the block."""
    sys.stderr.flush()
    saved = os.dup(2)
    os.dup2(sink, 2)
    try:
        yield
    finally:
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)


def _logs_dir() -> Path | None:
    """The log folder of the Ray session this process is connected to (``None`` if Ray does not say)."""
    try:
        from ray._private.worker import global_worker

        return Path(global_worker.node.get_logs_dir_path())
    except Exception:  # noqa: BLE001 - a Ray without this attribute: the talk is kept in the temp folder
        return None


@contextlib.contextmanager
def ray_session(jobs: int, address: str | None) -> Iterator[None]:
    """Ray connected (``address``) or started here with ``jobs`` CPUs, shut down on exit if started here."""
    import ray

    if ray.is_initialized():
        yield
        return
    talk = tempfile.NamedTemporaryFile("w+b", prefix="sb3-olpomdp-ray-", suffix=".log", delete=False)
    logger = logging.getLogger("ray")
    level, logs = logger.level, None
    try:
        with _standard_error_to(talk.fileno()):
            kwargs = {"address": address} if address else {"num_cpus": max(jobs, 1)}
            ray.init(include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING, **kwargs)
        logs = _logs_dir()
        logger.setLevel(logging.WARNING)
        yield
    finally:
        if address is None and ray.is_initialized():
            with _standard_error_to(talk.fileno()):
                ray.shutdown()
        logger.setLevel(level)
        talk.close()
        kept = Path(talk.name)
        if logs is not None and logs.is_dir():
            shutil.move(kept, logs / DRIVER_LOG)
        elif kept.stat().st_size == 0:
            kept.unlink()
