"""Where numba caches compiled kernels when none of its own places is writable.

numba caches a ``cache=True`` function next to its source (``__pycache__``), else in the user-wide cache
(``~/.cache/numba``), and raises ``RuntimeError`` when it defines the function if neither is writable: a
read-only install (a container image, a shared site-packages) run with ``HOME`` empty or unwritable. numba's
``NUMBA_CACHE_DIR``, when set, comes first and wins. :class:`TempDirCacheLocator` is tried after numba's own
locators: a directory of this user's under the system's temporary directory (``tempfile.gettempdir()``,
i.e. ``TMPDIR``). numba loads pickled code from its cache, so the directory is used only if this user owns
it and nobody else can write to it.

:func:`njit_cached` defines a kernel with the cache on, and without it (with a warning) when no place at all
is writable. Both the algorithm's kernels (:mod:`sb3_olpomdp.kernels`) and the fused engine's use this module.
"""

from __future__ import annotations

import os
import stat
import tempfile
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numba
from numba.core import caching

#: numba's cache implementation (``CacheImpl`` since numba 0.61, ``_CacheImpl`` before; typed as
#: the numba of constraints.txt names it)
if TYPE_CHECKING:
    _CACHE_IMPL = caching.CacheImpl
else:
    _CACHE_IMPL = getattr(caching, "CacheImpl", None) or caching._CacheImpl


def cache_root() -> str:
    """This user's numba cache directory under the system's temporary directory."""
    user = os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
    return os.path.join(tempfile.gettempdir(), f"sb3_olpomdp-numba-cache-{user}")


class TempDirCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba's user-wide locator with :func:`cache_root` in place of ``~/.cache/numba``.

    :param py_func: The function to cache
    :param py_file: Its source file
    """

    def __init__(self, py_func: Callable, py_file: str) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = os.path.join(cache_root(), self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self) -> str:
        return self._cache_path

    def ensure_cache_path(self) -> None:
        """Create the directory, private to this user; an ``OSError`` (numba then declines this locator) if the
        root exists but belongs to someone else or is writable by others."""
        root = cache_root()
        os.makedirs(root, mode=0o700, exist_ok=True)
        info = os.lstat(root)
        owned = not hasattr(os, "getuid") or info.st_uid == os.getuid()
        if not stat.S_ISDIR(info.st_mode) or not owned or info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            raise PermissionError(f"{root} is not a directory of this user's alone")
        super().ensure_cache_path()


def install_fallback_locator() -> None:
    """Try :class:`TempDirCacheLocator` after numba's own locators (idempotent)."""
    if TempDirCacheLocator not in _CACHE_IMPL._locator_classes:
        _CACHE_IMPL._locator_classes.append(TempDirCacheLocator)


def njit_cached(**options: Any) -> Callable[[Callable], Callable]:
    """``numba.njit(cache=True, **options)``, uncached with a warning when no cache location is writable.

    :param options: numba's ``njit`` options (``fastmath``, ...)
    :return: The decorator
    """
    install_fallback_locator()

    def decorate(func: Callable) -> Callable:
        try:
            return numba.njit(cache=True, **options)(func)
        except RuntimeError as err:  # numba: "cannot cache function ...: no locator available"
            warnings.warn(f"{func.__qualname__} is compiled on every start: {err}", RuntimeWarning)
            return numba.njit(**options)(func)

    return decorate
