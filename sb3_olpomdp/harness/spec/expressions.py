"""Hyperparameter strings as data: a restricted parser for the Python expressions rl-zoo3 files carry.

rl-zoo3 writes some hyperparameters as Python source (``policy_kwargs: "dict(net_arch=[64], activation_fn=nn.ReLU)"``,
``normalize: "{'norm_obs': True}"``, ``--hyperparams learning_rate:1e-3``) and ``eval``\\ s them, so a spec or
config file someone sends you could run any code. :func:`parse_expression` accepts only

* literals: numbers, strings, ``True``/``False``/``None``, lists, tuples, dicts (and ``-x``, ``+x``, and
  ``+ - * /`` between numbers, e.g. ``1/20``);
* ``dict(key=value, ...)`` (and ``list(...)``/``tuple(...)`` of a literal);
* names from :data:`ALLOWED_NAMES` and classes reached through :data:`ALLOWED_MODULES` (``nn.ReLU``,
  ``th.nn.Tanh``, ``th.optim.Adam``): a ``torch.nn.Module`` subclass under ``nn``, a
  ``torch.optim.Optimizer`` subclass under ``optim``;

and raises :class:`~sb3_olpomdp.errors.UsageError` naming the key for anything else (calls of other
functions, attribute access outside the allow-list, comprehensions, lambdas, imports, dunder names), and for an
expression longer than :data:`MAX_CHARS` characters or nested deeper than :data:`MAX_DEPTH` (the longest string of
rl-zoo3's hyperparameter files has 126 characters and depth 5).
"""

from __future__ import annotations

import ast
import importlib
import operator
from collections.abc import Callable
from typing import Any

from sb3_olpomdp.errors import UsageError

#: module prefixes (as written in rl-zoo3 files) -> (importable module, base class every name must subclass)
ALLOWED_MODULES: dict[str, tuple[str, str]] = {
    "nn": ("torch.nn", "torch.nn:Module"),
    "th.nn": ("torch.nn", "torch.nn:Module"),
    "torch.nn": ("torch.nn", "torch.nn:Module"),
    "th.optim": ("torch.optim", "torch.optim:Optimizer"),
    "torch.optim": ("torch.optim", "torch.optim:Optimizer"),
}
#: bare names rl-zoo3's own hyperparameter files use -> "module:attribute"
ALLOWED_NAMES: dict[str, str] = {
    "RMSpropTFLike": "stable_baselines3.common.sb2_compat.rmsprop_tf_like:RMSpropTFLike",
    "HerReplayBuffer": "stable_baselines3:HerReplayBuffer",
    "ReplayBuffer": "stable_baselines3.common.buffers:ReplayBuffer",
    "DictReplayBuffer": "stable_baselines3.common.buffers:DictReplayBuffer",
}
#: longest expression parsed (characters)
MAX_CHARS = 10_000
#: deepest syntax tree parsed (``1+1+...`` nests one level per term)
MAX_DEPTH = 50
_BUILTIN_CALLS: dict[str, Callable[..., Any]] = {"dict": dict, "list": list, "tuple": tuple}
_BIN_OPS: dict[type[ast.operator], Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_UNARY_OPS: dict[type[ast.unaryop], Callable[[Any], Any]] = {ast.USub: operator.neg, ast.UAdd: operator.pos}


class _Rejected(Exception):
    """An expression outside the allowed grammar (the message says which part)."""


def _import(spec: str) -> Any:
    module, attr = spec.split(":")
    return getattr(importlib.import_module(module), attr)


def _dotted(node: ast.AST) -> str | None:
    """``a.b.c`` for a chain of attributes on a name, else ``None``."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    parts.append(node.id)
    return ".".join(reversed(parts))


def _resolve_name(dotted: str) -> Any:
    if dotted in ALLOWED_NAMES:
        return _import(ALLOWED_NAMES[dotted])
    prefix, _, name = dotted.rpartition(".")
    if prefix in ALLOWED_MODULES and name and not name.startswith("_"):
        module, base = ALLOWED_MODULES[prefix]
        value = getattr(importlib.import_module(module), name, None)
        if isinstance(value, type) and issubclass(value, _import(base)):
            return value
    allowed = ", ".join([*ALLOWED_NAMES, *(f"{p}.<class>" for p in ALLOWED_MODULES)])
    raise _Rejected(f"name {dotted!r} is not allowed (allowed: literals, dict(...), {allowed})")


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _value(node: ast.AST) -> Any:  # noqa: C901, PLR0911 - one branch per allowed node type
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_value(e) for e in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Dict):
        keys = [k for k in node.keys if k is not None]
        if len(keys) != len(node.keys):
            raise _Rejected("'**' in a dict literal is not allowed")
        return {_value(k): _value(v) for k, v in zip(keys, node.values)}
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY_OPS:
        operand = _value(node.operand)
        if _number(operand):
            return _UNARY_OPS[type(node.op)](operand)
    if isinstance(node, ast.BinOp) and type(node.op) in _BIN_OPS:
        left, right = _value(node.left), _value(node.right)
        if _number(left) and _number(right):
            return _BIN_OPS[type(node.op)](left, right)
    if isinstance(node, ast.Call):
        return _call(node)
    dotted = _dotted(node) if isinstance(node, (ast.Name, ast.Attribute)) else None
    if dotted is not None:
        return _resolve_name(dotted)
    raise _Rejected(f"{ast.unparse(node)!r} is not allowed (only literals, dict(...) and allow-listed names)")


def _call(node: ast.Call) -> Any:
    name = node.func.id if isinstance(node.func, ast.Name) else None
    if name not in _BUILTIN_CALLS:
        raise _Rejected(f"calling {ast.unparse(node.func)!r} is not allowed (only {', '.join(_BUILTIN_CALLS)})")
    kwargs = [(kw.arg, kw.value) for kw in node.keywords if kw.arg is not None]
    if len(kwargs) != len(node.keywords):
        raise _Rejected("'**' in a call is not allowed")
    args = [_value(a) for a in node.args]
    if len(args) > 1 or (name != "dict" and node.keywords):
        raise _Rejected(f"{ast.unparse(node)!r} is not allowed: {name}() takes one literal")
    return _BUILTIN_CALLS[name](*args, **{arg: _value(value) for arg, value in kwargs})


def _short(text: str, limit: int = 80) -> str:
    """``repr(text)``, cut to ``limit`` characters for an error message."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f"... ({len(text):,} characters)"


def _check_bounds(key: str, text: str) -> ast.Expression:
    """The syntax tree of ``text`` if it is within :data:`MAX_CHARS` and :data:`MAX_DEPTH`, else ``UsageError``."""
    too_big = f"hyperparameter {key!r}: the expression is too large ({{}}); a hyperparameter is a short value"
    if len(text) > MAX_CHARS:
        raise UsageError(too_big.format(f"{len(text):,} characters, at most {MAX_CHARS:,}"))
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (RecursionError, MemoryError):
        raise UsageError(too_big.format(f"nested deeper than {MAX_DEPTH}")) from None
    stack: list[tuple[ast.AST, int]] = [(tree.body, 1)]
    while stack:  # iterative, so that the check itself cannot overflow the stack
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise UsageError(too_big.format(f"nested deeper than {MAX_DEPTH}"))
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))
    return tree


def parse_expression(key: str, text: str) -> Any:
    """The value of the hyperparameter string ``text`` (see the module docstring for what is allowed).

    :param key: the hyperparameter's name, for the error message
    :param text: the Python-expression string, e.g. ``"dict(net_arch=[64], activation_fn=nn.ReLU)"``
    :raises UsageError: ``text`` is not a valid expression, is too large or uses anything outside the allow-list
    """
    try:
        tree = _check_bounds(key, text)
    except SyntaxError as err:
        raise UsageError(f"hyperparameter {key!r}: {_short(text)} is not a valid expression ({err.msg})") from None
    try:
        return _value(tree.body)
    except _Rejected as err:
        raise UsageError(f"hyperparameter {key!r}: {err}; a spec is data, not code") from None
    except (TypeError, ValueError, ZeroDivisionError, OverflowError) as err:
        raise UsageError(f"hyperparameter {key!r}: cannot evaluate {_short(text)} ({err})") from None
