"""Atomic file writes: a reader (or a kill) sees the old file or the new one, never half of one.

The one writer of ``result.json``/``task.json`` (the runner), the spec copy (``compare``), the multi-run cells'
arrays and checkpoints, and the tables of the reports.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np


def _replace_from_temp(path: Path, write: Any, suffix: str = ".tmp") -> None:
    """Call ``write(tmp_path)`` for a temporary file beside ``path``, then :func:`os.replace` it onto ``path``.

    :param path: the destination
    :param write: writes the whole content to the temporary path it is given
    :param suffix: the temporary file's suffix (``np.savez`` needs ``.npz``)
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and :func:`os.replace`.

    :param path: the destination
    :param text: the whole content
    """

    def write(tmp: str) -> None:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())

    _replace_from_temp(Path(path), write)


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` as indented JSON to ``path`` atomically.

    :param path: the destination
    :param data: JSON-serialisable (other values are written as their ``str``)
    """
    write_text_atomic(path, json.dumps(data, indent=2, default=str))


def write_npz_atomic(path: Path, compressed: bool = False, **arrays: Any) -> None:
    """``np.savez`` (or ``np.savez_compressed``) to ``path`` atomically.

    :param path: the destination (ends in ``.npz``)
    :param compressed: ``np.savez_compressed`` instead of ``np.savez``
    :param arrays: the arrays, by name
    """
    save = np.savez_compressed if compressed else np.savez
    _replace_from_temp(Path(path), lambda tmp: save(tmp, **arrays), suffix=".tmp.npz")
