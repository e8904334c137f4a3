"""numba's on-disk cache of the engine's kernels, made stale by a change to any file they are compiled from.

numba keys a cached function on its own source file alone (modification time and size). The engine's step
(:func:`sb3_olpomdp.fused.step.advance`) inlines functions of seven other modules and the env's dynamics
(numba IR, see :mod:`.step`), so after an edit of, say, :mod:`.policy` alone -- a ``git pull`` into the
README's editable install is enough -- numba alone would load the step compiled before it, with the old
arithmetic, and say nothing. :class:`SourceTreeLocator` is numba's own locator for a function (the cache stays where
numba puts it: ``NUMBA_CACHE_DIR`` or ``__pycache__``) with one change: the source stamp of a function of a
registered tree is the stamp of every file of the tree, so a change to any of them makes every cached kernel
of the tree stale once (the next call recompiles and caches it again).

:func:`install_engine_cache` registers the engine's tree, :data:`engine_sources`: every module of
``sb3_olpomdp.fused`` and ``uris_auv/dynamics.py``. It runs when ``sb3_olpomdp.fused`` is imported, before
any kernel is defined.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from numba.core import caching

#: numba's cache implementation (``CacheImpl`` since numba 0.61, ``_CacheImpl`` before: looked up by name, as a
#: type checker knows only the numba it runs with).
_CACHE_IMPL = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")  # noqa: B009
#: The registered trees: for each file of a tree, all the files of that tree.
_TREES: dict[str, tuple[str, ...]] = {}


def _key(path: str | os.PathLike) -> str:
    return os.path.realpath(os.fspath(path))


def tree_stamp(files: Iterable[str]) -> tuple[tuple[str, float, int], ...]:
    """``(path, modification time, size)`` of every file, as numba stamps one source file (a missing file: 0, -1).

    :param files: the paths
    """
    stamps = []
    for f in files:
        try:
            st = os.stat(f)
            stamps.append((f, st.st_mtime, st.st_size))
        except OSError:
            stamps.append((f, 0.0, -1))
    return tuple(stamps)


class SourceTreeLocator(caching._CacheLocator):
    """numba's locator of a function of a registered tree (:func:`register_tree`), with the tree's stamp.

    :param inner: the locator numba would have used
    :param tree: the files of the function's tree
    """

    #: Marks the tree locators (those of other copies of this module too, e.g. a benchmark's renamed baseline
    #: package): each leaves the others out when it looks for numba's own locator.
    tree_locator = True

    def __init__(self, inner: caching._CacheLocator, tree: tuple[str, ...]) -> None:
        self._inner = inner
        self._tree = tree

    def ensure_cache_path(self) -> None:
        self._inner.ensure_cache_path()

    def get_cache_path(self) -> str:
        return self._inner.get_cache_path()

    def get_disambiguator(self) -> str:
        return self._inner.get_disambiguator()

    def get_source_stamp(self) -> tuple:
        """The function's own file's stamp and that of every file of its tree."""
        return self._inner.get_source_stamp(), tree_stamp(self._tree)

    @classmethod
    def from_function(cls, py_func, py_file):  # noqa: ANN001, ANN206 (numba's signature)
        tree = _TREES.get(_key(py_file))
        if tree is None:
            return None
        for other in _CACHE_IMPL._locator_classes:
            if not getattr(other, "tree_locator", False):
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner, tree)
        return None


def register_tree(files: Iterable[str | os.PathLike]) -> tuple[str, ...]:
    """Make every cached numba function defined in one of ``files`` stale when any of ``files`` changes.

    :param files: the tree: the files the functions are compiled from (their own, and those they inline)
    :return: the tree's files as registered (real paths)
    """
    tree = tuple(sorted({_key(f) for f in files}))
    for f in tree:
        _TREES[f] = tree
    if SourceTreeLocator not in _CACHE_IMPL._locator_classes:
        _CACHE_IMPL._locator_classes.insert(0, SourceTreeLocator)
    return tree


def engine_sources() -> list[Path]:
    """The files the engine's kernels are compiled from: the modules of ``sb3_olpomdp.fused`` and the dynamics."""
    from uris_auv import dynamics

    return sorted(Path(__file__).resolve().parent.glob("*.py")) + [Path(dynamics.__file__).resolve()]


def install_engine_cache() -> tuple[str, ...]:
    """Register the engine's tree (:func:`engine_sources`), and the temp-dir fallback for read-only installs
    (:mod:`sb3_olpomdp.numba_cache`, which numba's own locators wrapped here then include)."""
    from sb3_olpomdp.numba_cache import install_fallback_locator

    install_fallback_locator()
    return register_tree(engine_sources())
