"""Env ids as a spec or a command line names them, and the env packages behind them.

An id is known when it is registered with Gymnasium by:

* this project's env packages (:func:`register_project_envs`: ``uris_auv``'s ``URIS/*``, ``aliased_tasks``'
  ``Aliased/*`` when installed, and the ``DropIn/*`` envs);
* a module the user named on the command line with ``--gym-packages NAME ...`` (rl-zoo3's flag:
  :func:`import_gym_packages` imports each before any env id is resolved, as rl-zoo3's ``train`` does);
* or Gymnasium itself.

Gymnasium's ``module:EnvId`` form (``gym.make("minigrid:MiniGrid-Empty-5x5-v0")`` imports ``minigrid`` first) is
accepted for a module named with ``--gym-packages`` or already imported: a spec is data, so an id in it never
imports a module the user did not name on the command line (:func:`check_env_id`).

The modules named in this process are kept (:func:`gym_packages`), so that a run in its own process imports
them too.
"""

from __future__ import annotations

import difflib
import importlib
import sys
from collections.abc import Sequence

from sb3_olpomdp.errors import UsageError

#: the modules named with ``--gym-packages`` in this process, in the order given
_NAMED: list[str] = []


def import_gym_packages(names: Sequence[str] | None) -> tuple[str, ...]:
    """Import every module of ``--gym-packages`` (so that it registers its env ids) and remember it.

    :param names: module names as given on the command line (``None``: none)
    :return: every module named so far in this process
    :raises UsageError: a module that does not import (one line naming it and why)
    """
    for name in names or ():
        if not isinstance(name, str) or not name or any(not part.isidentifier() for part in name.split(".")):
            raise UsageError(f"--gym-packages {name!r} is not a module name (e.g. minigrid or my_pkg.envs)")
        try:
            importlib.import_module(name)
        except Exception as err:  # noqa: BLE001 - any import failure is the user's module: one line
            message = str(err).strip().splitlines()[0] if str(err).strip() else ""
            raise UsageError(
                f"--gym-packages {name!r} cannot be imported: {type(err).__name__}"
                + (f": {message}" if message else "")
            ) from None
        if name not in _NAMED:
            _NAMED.append(name)
    return tuple(_NAMED)


def gym_packages() -> tuple[str, ...]:
    """The modules named with ``--gym-packages`` in this process (what a run process must import too)."""
    return tuple(_NAMED)


def register_project_envs() -> None:
    """Register this project's env ids: ``URIS/*``, ``Aliased/*`` (when ``aliased_tasks`` is installed) and
    ``DropIn/*`` (idempotent)."""
    import uris_auv  # noqa: F401  (registers URIS/* ids)

    from sb3_olpomdp.harness.zoo.dropin_envs import register_dropin_envs

    try:
        import aliased_tasks  # noqa: F401  (registers Aliased/* ids)
    except ImportError:
        pass
    register_dropin_envs()


def project_env_ids() -> list[str]:
    """The ids of this project's env packages (for error messages)."""
    import uris_auv

    ids = list(uris_auv.ENV_IDS)
    if "aliased_tasks" in sys.modules:
        ids += list(sys.modules["aliased_tasks"].ENV_IDS)
    return ids


def check_env_id(env_id: object, key: str = "env") -> str:
    """``env_id`` if Gymnasium can make it here, else :class:`UsageError` naming ``key`` and what is allowed.

    :param env_id: a registered id, or ``module:EnvId`` for a module named with ``--gym-packages`` (or already
        imported)
    :param key: the spec key or option the id comes from
    """
    import gymnasium as gym

    register_project_envs()
    if not isinstance(env_id, str) or not env_id:
        raise UsageError(f"{key} must be a Gymnasium env id (a string), got {env_id!r}")
    registry = gym.envs.registry
    if ":" in env_id:
        module, _, name = env_id.partition(":")
        if module not in _NAMED and module not in sys.modules:
            raise UsageError(
                f"{key} {env_id!r} names the module {module!r}, which a spec may not import; name it on the command "
                f"line: --gym-packages {module}"
            )
        if name not in registry:
            raise UsageError(f"{key} {env_id!r}: module {module!r} registers no env {name!r}{_closest(name)}")
        return env_id
    if env_id not in registry:
        hint = "; a third-party package's ids need --gym-packages MODULE"
        raise UsageError(
            f"unknown env {env_id!r} ({key}){_closest(env_id)}; this project's ids: {', '.join(project_env_ids())} "
            f"(or any Gymnasium id{hint})"
        )
    return env_id


def registered_id(env_id: str) -> str:
    """The registry id of ``env_id`` (``module:EnvId`` -> ``EnvId``)."""
    return env_id.partition(":")[2] if ":" in env_id else env_id


def _closest(env_id: str) -> str:
    import gymnasium as gym

    match = difflib.get_close_matches(env_id, list(gym.envs.registry), n=1)
    return f" (did you mean {match[0]!r}?)" if match else ""
