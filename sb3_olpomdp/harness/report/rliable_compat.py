"""Make rliable 1.x work with arch >= 8.

rliable's bootstrap classes call ``arch.bootstrap.IIDBootstrap.__init__(..., random_state=rs)``; arch 8
renamed that keyword to ``seed`` (and arch 7, the last version with ``random_state``, does not import
under pandas 3). :func:`patch` translates the old keyword to the new one, once, if needed.
"""

from __future__ import annotations

import functools
import inspect
from typing import Any


def patch() -> None:
    """Accept ``random_state=`` on arch's bootstrap constructors (no-op on an arch that still does)."""
    import arch.bootstrap as arch_bs

    for cls in (arch_bs.IIDBootstrap, arch_bs.IndependentSamplesBootstrap):
        init = cls.__init__
        if getattr(init, "_sb3_olpomdp_compat", False) or "random_state" in inspect.signature(init).parameters:
            continue

        @functools.wraps(init)
        def __init__(self: Any, *args: Any, _init: Any = init, random_state: Any = None, **kwargs: Any) -> None:
            if random_state is not None and "seed" not in kwargs:
                kwargs["seed"] = random_state
            _init(self, *args, **kwargs)

        __init__._sb3_olpomdp_compat = True  # type: ignore[attr-defined]
        cls.__init__ = __init__  # type: ignore[method-assign]
