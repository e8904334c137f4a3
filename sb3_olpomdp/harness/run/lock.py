"""One sweep per output folder: ``compare`` and ``reproduce`` hold ``OUT/.lock`` while they decide what to run
and run it, so a second one on the same ``--out`` (a second ``--resume``, say) is refused instead of training the
same runs again beside the first.

The lock is ``fcntl.flock`` on the file: the kernel releases it when its holder's process ends, however it ends
(SIGKILL, a crash, a lost session), so a killed holder never leaves the folder locked. The holder writes its pid,
host, start time and command into the file for the refusal to name. ``flock`` is advisory: it keeps this
harness' commands apart, not other programs. Where ``fcntl`` does not exist (Windows) no lock is taken.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from sb3_olpomdp.errors import UsageError

LOCK_FILE = ".lock"


def _holder(fd: int) -> str:
    """The holder's record in the lock file, in words."""
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        info = json.loads(os.read(fd, 65536).decode("utf-8", "replace") or "{}")
    except (OSError, ValueError):
        info = {}
    if not isinstance(info, dict) or "pid" not in info:
        return "a process that has not written its name yet"
    started = info.get("started")
    when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(started)) if isinstance(started, (int, float)) else "?"
    return f"pid {info.get('pid')} on host {info.get('host')}, started {when} ({info.get('command', '?')})"


@contextlib.contextmanager
def sweep_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.lock`` for the duration; :class:`UsageError` naming the holder if another process holds it.

    :param out: the output folder (created if missing)
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(out / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        raise UsageError(f"--out {str(out)!r} cannot be written: {err.strerror or err}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise UsageError(
                f"--out {str(out)!r} is in use by another sweep: {_holder(fd)}; wait for it to end (or "
                "stop it), or choose another --out"
            ) from None
        command = " ".join(getattr(sys, "orig_argv", sys.argv))[:1000]
        record = {"pid": os.getpid(), "host": socket.gethostname(), "started": time.time(), "command": command}
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, json.dumps(record).encode())
        try:
            yield
        finally:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)  # released: no holder to name
    finally:
        os.close(fd)  # releases the lock
