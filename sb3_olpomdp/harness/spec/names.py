"""Names that become paths: a spec's ``name`` (the default ``--out`` is ``runs/<name>``), its algorithm labels
and grid cells (``OUT/<label>/seed-<k>/``, ``settings/<label>.npz``, ``report/tb/mean/<label>/``) and any other
spec name the harness files something under. A name is one path component inside ``--out``, never a path:
:func:`check_path_name` refuses ``/``, ``\\``, ``.``, ``..``, the empty name, control (and other non-printing)
characters, and names longer than the file system takes with :data:`SUFFIX_ROOM` bytes to spare;
:func:`check_names_fit` checks the length against the ``--out`` folder's own file system
(``os.pathconf(out, "PC_NAME_MAX")``). Every refusal is a :class:`~sb3_olpomdp.errors.UsageError` of one line.
"""

from __future__ import annotations

import os
import unicodedata
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from sb3_olpomdp.errors import UsageError

#: bytes of a file name kept free for what the harness appends to a name (``_seed<k>.npz``; an atomic write's
#: temporary ``.<name>.<8 random characters>.tmp.npz``)
SUFFIX_ROOM = 40
#: the longest file name of Linux's and macOS' common file systems (ext4, XFS, btrfs, APFS), in bytes
DEFAULT_NAME_MAX = 255


def _shown(name: str) -> str:
    return repr(name) if len(name) <= 40 else repr(name[:40]) + f"... ({len(name)} characters)"


def _problem(name: str, name_max: int) -> str | None:
    """Why ``name`` cannot be one path component (None if it can)."""
    if not name:
        return "is empty"
    if name in (".", ".."):
        return f"is {name!r}, a folder's own or its parent's name"
    for sep in ("/", "\\"):
        if sep in name:
            return f"contains {sep!r}, a path separator"
    for ch in name:
        if unicodedata.category(ch).startswith("C"):  # Cc control, Cf format, Cs surrogate, Co/Cn
            return f"contains the non-printing character U+{ord(ch):04X}"
    length = len(name.encode("utf-8"))
    if length > name_max - SUFFIX_ROOM:
        return (
            f"is {length} bytes long, more than {name_max - SUFFIX_ROOM} (names of up to {name_max} bytes, of "
            f"which the harness keeps {SUFFIX_ROOM} for its suffixes)"
        )
    return None


def check_path_name(where: str, name: Any, name_max: int = DEFAULT_NAME_MAX) -> str:
    """``name`` if it can be one folder or file name inside ``--out``, else :class:`UsageError`.

    :param where: the spec key it comes from (e.g. ``"algos"``, ``"name"``, ``"grid cell"``)
    :param name: the name
    :param name_max: the longest name (bytes) of the file system it is checked for
    """
    if not isinstance(name, str):
        raise UsageError(f"spec key {where!r} must name things with strings, got {type(name).__name__} {name!r}")
    problem = _problem(name, name_max)
    if problem is not None:
        raise UsageError(
            f"spec key {where!r}: the name {_shown(name)} {problem}; it names a folder in --out, so "
            "it must be a name, not a path"
        )
    return name


def name_max(folder: Path) -> int:
    """The longest file name (bytes) of the file system ``folder`` is (or would be created) on."""
    path = Path(folder).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    try:
        return int(os.pathconf(path, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):  # no pathconf (Windows) or no such limit
        return DEFAULT_NAME_MAX


def check_names_fit(out: Path, names: Iterable[tuple[str, str]]) -> None:
    """:class:`UsageError` unless every ``(where, name)`` can be a folder name on ``out``'s file system.

    :param out: the ``--out`` folder (need not exist yet)
    :param names: ``(spec key, name)`` pairs
    """
    limit = name_max(out)
    for where, name in names:
        check_path_name(where, name, limit)


def inside(root: Path, path: Path) -> bool:
    """Whether ``path``, with symlinks and ``..`` resolved, is ``root`` or under it."""
    root, path = Path(root).resolve(), Path(path).resolve()
    return path == root or root in path.parents
