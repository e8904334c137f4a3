"""Argument checks shared by the aliased-state envs."""

from __future__ import annotations

from typing import Any

import numpy as np


def check_action(action: Any, n: int, allowed: str) -> int:
    """``action`` as an int in ``0..n-1`` (a Python or NumPy integer, or a one-element integer array).

    :param action: the action passed to ``step``
    :param n: the number of actions
    :param allowed: how the error message describes the allowed actions
    :raises ValueError: naming the action and what is allowed
    """
    array = np.asarray(action)
    if array.size != 1 or array.dtype.kind not in "iu" or not 0 <= int(array.reshape(())) < n:
        raise ValueError(f"action must be {allowed}, got {action!r}")
    return int(array.reshape(()))


def check_render_mode(render_mode: str | None, render_modes: list[str]) -> str | None:
    """``render_mode`` if it is ``None`` or one of ``render_modes``, else ``ValueError`` naming the allowed ones."""
    if render_mode is not None and render_mode not in render_modes:
        raise ValueError(f"Unknown render_mode {render_mode!r}; allowed are {render_modes} or None")
    return render_mode
