"""rl-zoo3's ``train`` and ``enjoy`` under this project's input rules: hyperparameter strings are parsed,
never executed, and a user error is a :class:`~sb3_olpomdp.errors.UsageError` (one line, exit 2).

rl-zoo3 ``eval``\\ s ``--hyperparams``/``--env-kwargs`` values (``StoreDict``) and the ``policy_kwargs``,
``replay_buffer_class``, ``replay_buffer_kwargs``, ``normalize`` and ``monitor_kwargs`` strings of its
hyperparameter files. :func:`guarded_zoo` (a context manager) replaces, for its duration:

* ``StoreDict.__call__`` by one that parses each ``key:value`` with
  :func:`~sb3_olpomdp.harness.spec.expressions.parse_expression` (the error names the key);
* ``ExperimentManager._preprocess_hyperparams`` by one that parses those strings first (so rl-zoo3 finds
  values, not source, and evaluates nothing), and turns a ``ValueError``/``TypeError`` of building the
  model (``learning_rate:-1``, a keyword the algorithm does not take) into a ``UsageError``;
* the name ``eval`` in ``rl_zoo3.utils`` and ``rl_zoo3.exp_manager`` by the restricted parser, so no string
  reaches Python's ``eval`` on any path left;
* ``get_model_path`` of ``rl_zoo3.enjoy`` by one whose "no trained model" errors are ``UsageError``\\ s.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.expressions import parse_expression

#: keys of an rl-zoo3 hyperparameter section that rl-zoo3 evaluates when they are strings
ZOO_EXPRESSION_KEYS = ("policy_kwargs", "replay_buffer_class", "replay_buffer_kwargs", "normalize", "monitor_kwargs")


def _zoo_eval(source: str, *_: Any, **__: Any) -> Any:
    """Stand-in for ``eval`` inside rl-zoo3's modules."""
    return parse_expression("(rl-zoo3 expression)", source)


def _store_dict_call(
    self: argparse.Action, parser: Any, namespace: Any, values: Any, option_string: str | None = None
) -> None:
    """``StoreDict``'s ``KEY:VALUE`` pairs, each value parsed by :func:`parse_expression`."""
    out = {}
    for argument in values:
        key, sep, value = argument.partition(":")
        if not sep:
            raise UsageError(f"{option_string} {argument!r}: expected KEY:VALUE, e.g. learning_rate:1e-3")
        out[key] = parse_expression(key, value)
    setattr(namespace, self.dest, out)


def parse_section_strings(hyperparams: dict[str, Any]) -> dict[str, Any]:
    """``hyperparams`` with the strings rl-zoo3 would ``eval`` (:data:`ZOO_EXPRESSION_KEYS`) parsed."""
    out = dict(hyperparams)
    for key in ZOO_EXPRESSION_KEYS:
        if isinstance(out.get(key), str):
            out[key] = parse_expression(key, out[key])
    return out


def _wrap_preprocess(original: Any) -> Any:
    def preprocess(self: Any, hyperparams: dict[str, Any]) -> Any:
        return original(self, parse_section_strings(hyperparams))

    return preprocess


def _wrap_setup(original: Any) -> Any:
    def setup_experiment(self: Any) -> Any:
        try:
            return original(self)
        except (ValueError, TypeError) as err:
            first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise UsageError(f"{self.algo} on {self.env_name}: {first}") from None

    return setup_experiment


def _wrap_model_path(original: Any) -> Any:
    def get_model_path(*args: Any, **kwargs: Any) -> Any:
        try:
            return original(*args, **kwargs)
        except (AssertionError, ValueError) as err:
            hint = "train one with 'sb3-olpomdp train', or pass -f FOLDER"
            raise UsageError(f"no trained model to load: {err} ({hint})") from None

    return get_model_path


@contextlib.contextmanager
def _patched(obj: Any, name: str, value: Any) -> Iterator[None]:
    missing = object()
    saved = obj.__dict__.get(name, missing) if isinstance(obj, type) else getattr(obj, name, missing)
    setattr(obj, name, value)
    try:
        yield
    finally:
        if saved is missing:
            delattr(obj, name)
        else:
            setattr(obj, name, saved)


@contextlib.contextmanager
def guarded_zoo() -> Iterator[None]:
    """Run rl-zoo3 inside: strings parsed, never executed; user errors as :class:`UsageError`."""
    import rl_zoo3.enjoy
    import rl_zoo3.exp_manager
    import rl_zoo3.utils

    manager = rl_zoo3.exp_manager.ExperimentManager
    with contextlib.ExitStack() as stack:
        stack.enter_context(_patched(rl_zoo3.utils.StoreDict, "__call__", _store_dict_call))
        stack.enter_context(_patched(rl_zoo3.utils, "eval", _zoo_eval))
        stack.enter_context(_patched(rl_zoo3.exp_manager, "eval", _zoo_eval))
        stack.enter_context(
            _patched(manager, "_preprocess_hyperparams", _wrap_preprocess(manager._preprocess_hyperparams))
        )
        stack.enter_context(_patched(manager, "setup_experiment", _wrap_setup(manager.setup_experiment)))
        for module in (rl_zoo3.enjoy, rl_zoo3.utils):  # enjoy imported its own reference; gif.py uses utils'
            stack.enter_context(_patched(module, "get_model_path", _wrap_model_path(module.get_model_path)))
        yield
