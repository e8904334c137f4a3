"""The fused multi-run OLPOMDP engine for the URIS task (numba): the kernels and their drivers.

Importing this package compiles nothing (it imports numba to register the kernels' cache stamps, :mod:`.cache`);
numba compiles (or loads from its cache) on first use of the kernels.

* :class:`FusedOLPOMDP` -- R independent learners of Table 1 in one parallel kernel;
* :func:`evaluate` -- roll out given weights; :func:`replay` -- the kernel driven by given draws.

The harness runs it (``sb3-olpomdp reproduce``, ``engine: fused`` in comparison specs: :mod:`sb3_olpomdp.harness.run`);
the engine knows nothing of the harness.
"""

from __future__ import annotations

from typing import Any

try:  # before any kernel is defined: numba's cache of the kernels is stale when any of their files changes
    from sb3_olpomdp.fused.cache import install_engine_cache
except ImportError:  # numba (the 'fused' extra) is not installed: nothing to cache
    pass
else:
    install_engine_cache()

__all__ = ["EngineConfig", "FusedOLPOMDP", "URISTask", "evaluate", "net_layout", "replay"]
#: where each public name lives (imported on first use)
_HOMES = {"EngineConfig": "config", "URISTask": "config"}


def __getattr__(name: str) -> Any:
    if name in __all__:
        import importlib

        return getattr(importlib.import_module(f"sb3_olpomdp.fused.{_HOMES.get(name, 'engine')}"), name)
    raise AttributeError(f"module 'sb3_olpomdp.fused' has no attribute {name!r}")
