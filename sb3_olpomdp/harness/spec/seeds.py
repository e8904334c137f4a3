"""Seeds as every run takes them: ints in NumPy's seed range (SB3's ``set_random_seed`` seeds
``np.random.seed``, which takes 0 .. 2**32 - 1), checked before a sweep starts instead of failing each run."""

from __future__ import annotations

from typing import Any

from sb3_olpomdp.errors import UsageError

#: the largest seed (``np.random.seed``'s limit)
SEED_MAX = 2**32 - 1
#: most seeds of a spec (``seeds: N`` means 0..N-1)
MAX_SEEDS = 10_000


def check_seed(where: str, value: Any) -> int:
    """``value`` if it is an int in 0..:data:`SEED_MAX` (not a bool), else :class:`UsageError` naming ``where``.

    :param where: the spec key or flag (``"spec key 'seeds'"``, ``"--seed"``)
    :param value: the seed
    """
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= SEED_MAX:
        kind = type(value).__name__
        raise UsageError(f"{where} must be an int in 0..{SEED_MAX} (NumPy's seed range), got {kind} {value!r}")
    return int(value)


def check_seed_count(where: str, value: int) -> int:
    """``value`` if 1 <= value <= :data:`MAX_SEEDS`, else :class:`UsageError`."""
    if not 1 <= value <= MAX_SEEDS:
        raise UsageError(f"{where} must be a number of seeds in 1..{MAX_SEEDS:,}, got {value!r}")
    return value
