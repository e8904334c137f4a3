"""The fused multi-run OLPOMDP engine for the URIS task (numba), and the paper's Sec. 4 reproduction.

Importing this package compiles nothing (it imports numba to register the kernels' cache stamps, :mod:`.cache`);
numba compiles (or loads from its cache) on first use of the kernels.

* :class:`FusedOLPOMDP` -- R independent learners of Table 1 in one parallel kernel;
* :func:`evaluate` -- roll out given weights; :func:`replay` -- the kernel driven by given draws;
* ``sb3-olpomdp reproduce`` -- :mod:`sb3_olpomdp.fused.reproduce`;
* ``engine: fused`` in comparison specs -- :func:`sb3_olpomdp.fused.comparison.train_fused`.
"""

from __future__ import annotations

from typing import Any

try:  # before any kernel is defined: numba's cache of the kernels is stale when any of their files changes
    from sb3_olpomdp.fused.cache import install_engine_cache
except ImportError:  # numba (the 'fused' extra) is not installed: nothing to cache
    pass
else:
    install_engine_cache()

__all__ = ["FusedOLPOMDP", "evaluate", "net_layout", "replay"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from sb3_olpomdp.fused import engine

        return getattr(engine, name)
    raise AttributeError(f"module 'sb3_olpomdp.fused' has no attribute {name!r}")
