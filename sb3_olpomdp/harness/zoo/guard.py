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
* ``get_model_path`` of ``rl_zoo3.enjoy`` by one whose "no trained model" errors are ``UsageError``\\ s;
* ``get_callback_list``, ``get_wrapper_class`` (of ``rl_zoo3.utils`` and ``rl_zoo3.exp_manager``) and the
  ``get_class_by_name`` that ``rl_zoo3.exp_manager`` resolves a dotted ``policy`` with by ones that first resolve
  every name from the allow-list of :mod:`~sb3_olpomdp.harness.zoo.allowlist` (and the ``--trust-module``
  modules), so a hyperparameter file or string names no code to run;
* the module ``yaml`` of ``rl_zoo3.utils``, ``rl_zoo3.enjoy`` and ``rl_zoo3.exp_manager`` by
  :data:`~sb3_olpomdp.harness.zoo.log_folder.GUARDED_YAML` (a log folder's ``config.yml``/``args.yml`` and the
  ``--conf-file`` read as bounded data, never with PyYAML's unsafe loader), and ``VecNormalize.load`` by
  :func:`~sb3_olpomdp.harness.zoo.log_folder.load_vec_normalize` (a ``vecnormalize.pkl`` unpickles only
  statistics).
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator, Sequence
from typing import Any

from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.harness.spec.expressions import parse_expression
from sb3_olpomdp.harness.zoo.allowlist import check_hyperparams, resolve
from sb3_olpomdp.harness.zoo.log_folder import GUARDED_YAML, load_vec_normalize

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


def _checked_wrapper_class(original: Any, trusted: Sequence[str]) -> Any:
    def get_wrapper_class(hyperparams: dict[str, Any], key: str = "env_wrapper") -> Any:
        check_hyperparams(hyperparams, trusted, keys=(key,))
        return original(hyperparams, key)

    return get_wrapper_class


def _checked_callback_list(original: Any, trusted: Sequence[str]) -> Any:
    def get_callback_list(hyperparams: dict[str, Any]) -> Any:
        check_hyperparams(hyperparams, trusted, keys=("callback",))
        return original(hyperparams)

    return get_callback_list


def _policy_class(trusted: Sequence[str]) -> Any:
    def get_class_by_name(name: str) -> Any:
        return resolve("policy", name, trusted)

    return get_class_by_name


def _allow_listed(stack: contextlib.ExitStack, trusted: Sequence[str]) -> None:
    """Enter the patches that resolve names from the allow-list and read log folders as data."""
    import rl_zoo3.enjoy
    import rl_zoo3.exp_manager
    import rl_zoo3.utils
    from stable_baselines3.common.vec_env import VecNormalize

    for module in (rl_zoo3.utils, rl_zoo3.exp_manager):
        wrapper, callbacks = module.get_wrapper_class, module.get_callback_list
        stack.enter_context(_patched(module, "get_wrapper_class", _checked_wrapper_class(wrapper, trusted)))
        stack.enter_context(_patched(module, "get_callback_list", _checked_callback_list(callbacks, trusted)))
    stack.enter_context(_patched(rl_zoo3.exp_manager, "get_class_by_name", _policy_class(trusted)))
    for module in (rl_zoo3.utils, rl_zoo3.enjoy, rl_zoo3.exp_manager):
        stack.enter_context(_patched(module, "yaml", GUARDED_YAML))
    stack.enter_context(_patched(VecNormalize, "load", staticmethod(load_vec_normalize)))


@contextlib.contextmanager
def guarded_zoo(trusted_modules: Sequence[str] = ()) -> Iterator[None]:
    """Run rl-zoo3 inside: strings parsed, never executed; names resolved from the allow-list; log folders read
    as data; user errors as :class:`UsageError`.

    :param trusted_modules: modules the user named with ``--trust-module``: any callable in them (or their
        submodules) may be named as a callback, wrapper or policy
    """
    import rl_zoo3.enjoy
    import rl_zoo3.exp_manager
    import rl_zoo3.utils

    manager = rl_zoo3.exp_manager.ExperimentManager
    with contextlib.ExitStack() as stack:
        _allow_listed(stack, tuple(trusted_modules))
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
