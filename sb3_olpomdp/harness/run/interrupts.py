"""Interrupts of a sweep: SIGINT (Ctrl-C) and SIGTERM stop the whole sweep, children included.

``compare`` runs its backend inside :func:`stop_on_signals`: the first SIGINT or SIGTERM raises
:class:`SweepInterrupted` in the main thread (later ones are ignored while the sweep winds down). The
backends then start no further run and end the running ones with :func:`end_process` (SIGTERM to the
run's process group, SIGKILL after a grace period); a run process that gets SIGTERM records
``status: interrupted`` in its ``result.json`` (written atomically) and exits with 143.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
from collections.abc import Iterator
from types import FrameType

#: seconds a run process gets to write its ``result.json`` after SIGTERM before it is killed
GRACE_SECONDS = 10.0
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class SweepInterrupted(BaseException):
    """SIGINT or SIGTERM arrived during a sweep (a ``BaseException``, like ``KeyboardInterrupt``)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        """The shell's convention: 128 + the signal number (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum


class _Handler:
    """Raises :class:`SweepInterrupted` once; later signals are ignored (the sweep is already stopping).
    While :attr:`deferred`, it only records the signal (for :func:`check` to raise)."""

    def __init__(self) -> None:
        self.received: int | None = None
        self.deferred = False

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        if self.received is None:
            self.received = signum
            if not self.deferred:
                raise SweepInterrupted(signum)


_active: list[_Handler] = []


def _install(handler: _Handler) -> None:
    for sig in SIGNALS:
        signal.signal(sig, handler)


def reinstall() -> None:
    """Install the active sweep's handlers again (after a library such as Ray replaced them)."""
    if _active and threading.current_thread() is threading.main_thread():
        _install(_active[-1])


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGINT/SIGTERM raise :class:`SweepInterrupted` inside (main thread only; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {sig: signal.getsignal(sig) for sig in SIGNALS}
    handler = _Handler()
    _active.append(handler)
    _install(handler)
    try:
        yield
    finally:
        _active.remove(handler)
        for sig, previous in saved.items():
            signal.signal(sig, previous)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Inside, a signal is only recorded, and :func:`check` raises it: for loops around C calls (Ray's
    ``ray.wait``) that cannot propagate an exception raised by a signal handler."""
    handler = _active[-1] if _active else None
    if handler is None:
        yield
        return
    handler.deferred = True
    try:
        yield
    finally:
        handler.deferred = False


def check() -> None:
    """Raise :class:`SweepInterrupted` if a signal arrived while :func:`deferred`."""
    if _active and _active[-1].received is not None and _active[-1].deferred:
        raise SweepInterrupted(_active[-1].received)


def end_process(proc: subprocess.Popen, grace: float = GRACE_SECONDS) -> int:
    """SIGTERM to ``proc``'s process group (it was started with ``start_new_session=True``), then SIGKILL if
    it has not exited after ``grace`` seconds; return its exit code."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, sig)
        try:
            return proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            continue
    return proc.wait()
