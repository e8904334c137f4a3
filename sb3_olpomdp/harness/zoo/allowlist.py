"""Callbacks, env wrappers, VecEnv wrappers and policies named in rl-zoo3 hyperparameters, resolved from an
allow-list.

rl-zoo3 turns the names under ``callback``, ``env_wrapper``, ``vec_env_wrapper`` and a dotted ``policy`` into
objects with ``importlib`` (``rl_zoo3.utils.get_callback_list``, ``get_wrapper_class``, ``get_class_by_name``)
and calls them with the keyword arguments the file gives: any importable callable runs, e.g.
``callback: [{subprocess.run: {args: "touch pwned", shell: true}}]``. :func:`resolve` accepts a name only

* from :data:`ALLOWED_MODULES` (SB3's and sb3-contrib's modules, rl-zoo3's ``callbacks`` and ``wrappers``,
  ``gymnasium.wrappers``, this project's packages), and there only a class derived from the role's base class
  (:data:`ROLE_BASES`: ``BaseCallback``, ``gymnasium.Wrapper``, ``VecEnvWrapper``, ``BasePolicy``) that is
  defined in those modules;
* or from a module the user names on the command line with ``--trust-module MODULE`` (it and its submodules,
  any callable: the user said its code is theirs to run).

Anything else is a :class:`~sb3_olpomdp.errors.UsageError` of one line, raised before rl-zoo3 writes or runs
anything (the module of a refused name is not even imported). Objects rather than names (a ``.py`` conf file's
classes) pass: a ``.py`` conf file is code by name.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Iterator, Sequence
from typing import Any

from sb3_olpomdp.errors import UsageError

#: module prefixes whose role classes a hyperparameter file may name (imports of them have no side effects)
ALLOWED_MODULES = (
    "stable_baselines3",
    "sb3_contrib",
    "rl_zoo3.callbacks",
    "rl_zoo3.wrappers",
    "gymnasium.wrappers",
    "sb3_olpomdp",
    "uris_auv",
)
#: hyperparameter key -> "module:Class" every allow-listed object under it must derive from
ROLE_BASES = {
    "callback": "stable_baselines3.common.callbacks:BaseCallback",
    "env_wrapper": "gymnasium:Wrapper",
    "vec_env_wrapper": "stable_baselines3.common.vec_env:VecEnvWrapper",
    "policy": "stable_baselines3.common.policies:BasePolicy",
}
#: the keys whose value is one name or a list of names / {name: kwargs}
LIST_KEYS = ("callback", "env_wrapper", "vec_env_wrapper")
_MODULE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def check_module_name(name: str) -> str:
    """``name`` if it is a dotted Python module name, else :class:`UsageError` (for ``--trust-module``)."""
    if not _MODULE_NAME.match(name):
        raise UsageError(f"--trust-module {name!r} is not a Python module name (e.g. mypkg or mypkg.callbacks)")
    return name


def _under(module: str, prefixes: Sequence[str]) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def _base(key: str) -> type:
    module, cls = ROLE_BASES[key].split(":")
    return getattr(importlib.import_module(module), cls)


def _import(key: str, name: str, module: str, attr: str) -> Any:
    try:
        return getattr(importlib.import_module(module), attr)
    except ImportError as err:
        raise UsageError(f"hyperparameter {key!r}: cannot import {module!r} for {name!r} ({err})") from None
    except AttributeError:
        raise UsageError(f"hyperparameter {key!r}: module {module!r} has no {attr!r}") from None


def resolve(key: str, name: Any, trusted: Sequence[str] = ()) -> Any:
    """The object ``name`` names under hyperparameter ``key``, if the allow-list has it (see the module docstring).

    :param key: ``callback``, ``env_wrapper``, ``vec_env_wrapper`` or ``policy``
    :param name: ``"package.module.Class"`` (or an object, which is returned as it is)
    :param trusted: the modules named with ``--trust-module``
    :raises UsageError: not allowed, not importable, or not of the role's base class
    """
    if not isinstance(name, str):
        if isinstance(name, type) or (key == "callback" and isinstance(name, _base(key))):
            return name  # an object, not a name: it came from code (a .py conf file)
        raise UsageError(f"hyperparameter {key!r}: expected a name like package.module.Class, got {name!r}")
    module, _, attr = name.rpartition(".")
    if not module or not _MODULE_NAME.match(name):
        raise UsageError(f"hyperparameter {key!r}: {name!r} is not a name like package.module.Class")
    if _under(module, trusted):
        return _import(key, name, module, attr)
    base = _base(key)
    refused = (
        f"hyperparameter {key!r}: {name!r} is not allowed: names resolve only to {base.__name__} classes of "
        f"{', '.join(ALLOWED_MODULES)}, or to anything in a module named with --trust-module (a hyperparameter "
        f"file is data, not code; pass --trust-module {module} if you trust that code)"
    )
    if not _under(module, ALLOWED_MODULES):
        raise UsageError(refused)
    value = _import(key, name, module, attr)
    defined_in = getattr(value, "__module__", "") or ""
    if not (isinstance(value, type) and issubclass(value, base) and _under(defined_in, ALLOWED_MODULES)):
        raise UsageError(refused)
    return value


def entry_names(key: str, value: Any) -> Iterator[Any]:
    """The names of ``value`` as rl-zoo3 reads ``key``: one entry or a list, each ``NAME`` or ``{NAME: kwargs}``."""
    for item in value if isinstance(value, list) else [value]:
        if isinstance(item, dict):
            if len(item) != 1:
                raise UsageError(
                    f"hyperparameter {key!r}: each entry is NAME or {{NAME: {{keyword: value}}}}, got {item!r}"
                )
            ((name, kwargs),) = item.items()
            if kwargs is not None and not isinstance(kwargs, dict):
                raise UsageError(f"hyperparameter {key!r}: the keyword arguments of {name!r} must be a mapping")
            yield name
        else:
            yield item


def check_hyperparams(
    hyperparams: dict[str, Any], trusted: Sequence[str] = (), keys: Sequence[str] = LIST_KEYS
) -> None:
    """:func:`resolve` every name under ``keys`` of an rl-zoo3 section.

    :param hyperparams: the section
    :param trusted: the modules named with ``--trust-module``
    :param keys: which of :data:`LIST_KEYS` to check
    """
    for key in keys:
        if hyperparams.get(key) is not None:
            for name in entry_names(key, hyperparams[key]):
                resolve(key, name, trusted)
