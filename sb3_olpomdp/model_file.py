"""The ``data`` entry of an OLPOMDP model zip as plain JSON, and the check that refuses pickles in it.

SB3's ``save`` writes every attribute that is not JSON as a ``:serialized:`` entry, a base64 cloudpickle, and its
``load`` unpickles them: a zip from someone else can run any code on load. OLPOMDP's own values -- NumPy arrays
(the traces ``z``, the last observations), the action generator, the step rule's statistics, the spaces, the
policy class, ``policy_kwargs`` with torch activations and optimizers, SB3's schedule classes, the episode
buffers -- are written by :func:`encode_data` as tagged JSON (``{":olpomdp:": kind, ...}``) that
:func:`decode_data` turns back into the objects by calling only the constructors listed here, never an importer
or unpickler. What is left (a schedule that is a plain function, a custom policy or features extractor class)
SB3 still pickles; :func:`pickled_entries` finds those entries in the JSON *before* anything is unpickled, so
``OLPOMDP.load`` can refuse them unless the caller trusts the file.
"""

from __future__ import annotations

import base64
import io
import json
import math
import pathlib
import re
import zipfile
from collections import deque
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common import utils as sb3_utils
from stable_baselines3.common.save_util import open_path
from stable_baselines3.common.sb2_compat.rmsprop_tf_like import RMSpropTFLike
from stable_baselines3.common.torch_layers import CombinedExtractor, FlattenExtractor, NatureCNN
from torch import nn

from sb3_olpomdp.options import STEP_RULE_KWARGS
from sb3_olpomdp.policies import CnnPolicy, MultiInputPolicy, OLPOMDPPolicy
from sb3_olpomdp.step_rules import STEP_RULES, StepRule, make_step_rule

TAG = ":olpomdp:"
#: NumPy's bit generators a saved action generator may name
BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")
#: NumPy dtype kinds an array may have: booleans and numbers (never objects)
_ARRAY_KINDS = "biufc"


def _named(classes: list[type]) -> dict[str, type]:
    return {f"{c.__module__}.{c.__qualname__}": c for c in classes}


def _subclasses_in(module: Any, base: type) -> list[type]:
    return [v for v in vars(module).values() if isinstance(v, type) and issubclass(v, base)]


#: The classes a saved entry may name: OLPOMDP's policies, torch's activations and optimizers, SB3's features
#: extractors and RMSpropTFLike. A name is looked up here, never imported.
CLASSES: dict[str, type] = _named(
    [
        OLPOMDPPolicy,
        CnnPolicy,
        MultiInputPolicy,
        FlattenExtractor,
        NatureCNN,
        CombinedExtractor,
        RMSpropTFLike,
        nn.Identity,
        *_subclasses_in(nn.modules.activation, nn.Module),
        *_subclasses_in(th.optim, th.optim.Optimizer),
    ]
)
#: SB3's schedule classes (``learning_rate`` may be one) and their float fields
_SCHEDULES: dict[str, tuple[type, tuple[str, ...]]] = {
    name: (getattr(sb3_utils, name), fields)
    for name, fields in (("ConstantSchedule", ("val",)), ("LinearSchedule", ("start", "end", "end_fraction")))
    if hasattr(sb3_utils, name)
}


class _NotEncodable(Exception):
    """A value with no JSON form here: SB3 pickles it."""


class ModelFileError(ValueError):
    """A saved entry that does not decode into what it claims to be."""


def encode_data(data: dict[str, Any]) -> dict[str, Any]:
    """
    ``data`` with every value this module knows as tagged JSON; the others are left for SB3 to pickle.

    :param data: The attributes SB3's ``save`` is about to write
    :return: A new dict
    """
    out = {}
    for key, value in data.items():
        try:
            out[key] = _encode(value)
        except _NotEncodable:
            out[key] = value
    return out


def _array(value: np.ndarray) -> dict[str, Any]:
    if value.dtype.kind not in _ARRAY_KINDS or value.dtype.hasobject:
        raise _NotEncodable
    data = base64.b64encode(np.ascontiguousarray(value).tobytes()).decode()
    return {TAG: "ndarray", "dtype": value.dtype.str, "shape": list(value.shape), "data": data}


def _encode(value: Any) -> Any:  # noqa: C901, PLR0911 (one branch per kind)
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)) and type(value) in (int, float):
        return value
    if isinstance(value, np.ndarray):
        return _array(value)
    if isinstance(value, np.generic):
        return {**_array(np.asarray(value)), TAG: "npscalar"}
    if isinstance(value, type):
        name = f"{value.__module__}.{value.__qualname__}"
        if CLASSES.get(name) is not value:
            raise _NotEncodable
        return {TAG: "class", "name": name}
    if isinstance(value, spaces.Space):
        return _encode_space(value)
    if isinstance(value, np.random.Generator):
        return {TAG: "generator", "state": _encode(value.bit_generator.state)}
    if isinstance(value, StepRule):
        return _encode_step_rule(value)
    if isinstance(value, deque):
        return {TAG: "deque", "maxlen": value.maxlen, "items": [_encode(v) for v in value]}
    if isinstance(value, tuple):
        return {TAG: "tuple", "items": [_encode(v) for v in value]}
    if isinstance(value, list):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        if TAG in value or not all(isinstance(k, str) for k in value):
            raise _NotEncodable
        return {k: _encode(v) for k, v in value.items()}
    return _encode_schedule(value)


def _encode_space(space: spaces.Space) -> dict[str, Any]:
    if type(space) is spaces.Box:
        return {TAG: "Box", "low": _array(space.low), "high": _array(space.high), "dtype": np.dtype(space.dtype).str}
    if type(space) is spaces.Discrete:
        return {TAG: "Discrete", "n": int(space.n), "start": int(space.start)}
    if type(space) is spaces.MultiDiscrete:
        return {
            TAG: "MultiDiscrete",
            "nvec": _array(space.nvec),
            "start": _array(space.start),
            "dtype": np.dtype(space.dtype).str,
        }
    if type(space) is spaces.MultiBinary:
        return {TAG: "MultiBinary", "n": _encode(space.n)}
    if type(space) is spaces.Dict:
        return {TAG: "Dict", "spaces": {str(k): _encode_space(v) for k, v in space.spaces.items()}}
    raise _NotEncodable


def _encode_step_rule(rule: StepRule) -> dict[str, Any] | None:
    if type(rule) is not STEP_RULES.get(rule.name):
        raise _NotEncodable
    state = rule.__getstate__()
    return {
        TAG: "step_rule",
        "name": rule.name,
        "kwargs": {k: float(state[k]) for k in STEP_RULE_KWARGS[rule.name]},
        "arrays": {k: _array(v) for k, v in state.items() if isinstance(v, np.ndarray)},
        "t": int(state.get("t", 0)),
    }


def _encode_schedule(value: Any) -> dict[str, Any]:
    float_schedule = getattr(sb3_utils, "FloatSchedule", None)
    if float_schedule is not None and type(value) is float_schedule:
        return {TAG: "FloatSchedule", "value_schedule": _encode_schedule(value.value_schedule)}
    for name, (cls, fields) in _SCHEDULES.items():
        if type(value) is cls:
            return {TAG: name, **{f: float(getattr(value, f)) for f in fields}}
    raise _NotEncodable


def read_data(path: str | pathlib.Path | io.BufferedIOBase) -> tuple[dict[str, Any], io.BytesIO]:
    """
    The raw JSON of a model zip's ``data`` (nothing decoded, nothing unpickled), and the zip's bytes to load from.

    :param path: A path (``.zip`` added if missing, as SB3 does) or a file-like
    :return: ``(the JSON object, a BytesIO of the whole zip)``
    """
    file = open_path(path, "r", suffix="zip")
    try:
        content = io.BytesIO(file.read())
    finally:
        if isinstance(path, (str, pathlib.Path)):
            file.close()
    try:
        with zipfile.ZipFile(content) as archive:
            raw = json.loads(archive.read("data").decode()) if "data" in archive.namelist() else {}
    except (zipfile.BadZipFile, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ModelFileError(f"it is not a model zip ({err})") from None
    if not isinstance(raw, dict):
        raise ModelFileError("its data entry is not a JSON object")
    content.seek(0)
    return raw, content


def pickled_entries(raw: Mapping[str, Any], custom_objects: Mapping[str, Any] | None) -> list[str]:
    """The entries of ``raw`` that SB3 would unpickle: ``:serialized:`` ones not replaced by ``custom_objects``."""
    given = custom_objects or {}
    return [k for k, v in raw.items() if isinstance(v, dict) and ":serialized:" in v and k not in given]


def foreign_policy(raw: Mapping[str, Any]) -> str | None:
    """
    The policy class a pickled ``policy_class`` entry says it is, when that is SB3's or sb3-contrib's (a zip
    saved by PPO, A2C, ...), read from the description SB3 writes beside the pickle; None otherwise.
    """
    entry = raw.get("policy_class")
    if not (isinstance(entry, dict) and ":serialized:" in entry):
        return None
    module = entry.get("__module__")
    if not (isinstance(module, str) and module.startswith(("stable_baselines3.", "sb3_contrib."))):
        return None
    match = re.match(r"<function (\w+)\.__init__", str(entry.get("__init__", "")))
    return f"{module}.{match.group(1) if match else '?'}"


def decode_data(raw: Mapping[str, Any], skip: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """
    The entries of ``raw`` that hold tagged JSON, decoded (plain JSON entries and pickles are left to SB3).

    :param raw: The JSON of the zip's ``data``
    :param skip: Entries not to decode (those the caller replaces with ``custom_objects``)
    :return: ``{entry: object}``, to be handed to SB3's ``load`` as ``custom_objects``
    :raises ModelFileError: An entry that does not decode (naming it)
    """
    out = {}
    for key, value in raw.items():
        if (skip and key in skip) or not _tagged(value):
            continue
        try:
            out[key] = _decode(value)
        except (ModelFileError, KeyError, TypeError, ValueError, OverflowError) as err:
            raise ModelFileError(f"its entry {key!r} does not decode: {err}") from None
    return out


def _tagged(value: Any) -> bool:
    if isinstance(value, dict):
        return TAG in value or any(_tagged(v) for v in value.values())
    if isinstance(value, list):
        return any(_tagged(v) for v in value)
    return False


def _decode(value: Any) -> Any:  # noqa: C901, PLR0911 (one branch per kind)
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if not isinstance(value, dict):
        return value
    if TAG not in value:
        return {k: _decode(v) for k, v in value.items()}
    kind = value[TAG]
    if kind == "ndarray":
        return _decode_array(value)
    if kind == "npscalar":
        return _decode_array(value)[()]
    if kind == "class":
        if value["name"] not in CLASSES:
            raise ModelFileError(f"class {value['name']!r} is not one a saved model may name")
        return CLASSES[value["name"]]
    if kind == "generator":
        return _decode_generator(_decode(value["state"]))
    if kind == "step_rule":
        return _decode_step_rule(value)
    if kind == "deque":
        maxlen = value["maxlen"]
        if maxlen is not None and not (isinstance(maxlen, int) and maxlen >= 0):
            raise ModelFileError(f"deque maxlen={maxlen!r}")
        return deque((_decode(v) for v in value["items"]), maxlen=maxlen)
    if kind == "tuple":
        return tuple(_decode(v) for v in value["items"])
    if kind in ("Box", "Discrete", "MultiDiscrete", "MultiBinary", "Dict"):
        return _decode_space(value)
    if kind == "FloatSchedule":
        inner = value["value_schedule"]
        if not (isinstance(inner, dict) and inner.get(TAG) in _SCHEDULES):
            raise ModelFileError(f"FloatSchedule of {inner!r}: it must wrap one of {list(_SCHEDULES)}")
        return sb3_utils.FloatSchedule(_decode(inner))
    if kind in _SCHEDULES:
        cls, fields = _SCHEDULES[kind]
        return cls(*(_float(value[f]) for f in fields))
    raise ModelFileError(f"unknown kind {kind!r}")


def _float(value: Any) -> float:
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)):
        raise ModelFileError(f"{value!r} is not a finite number")
    return float(value)


def _decode_array(value: Mapping[str, Any]) -> np.ndarray:
    dtype = np.dtype(str(value["dtype"]))
    shape = value["shape"]
    if dtype.kind not in _ARRAY_KINDS or dtype.hasobject:
        raise ModelFileError(f"array dtype {dtype} is not allowed")
    if not (isinstance(shape, list) and all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape)):
        raise ModelFileError(f"array shape {shape!r} is not a list of sizes")
    data = base64.b64decode(str(value["data"]).encode(), validate=True)
    if len(data) != math.prod(shape) * dtype.itemsize:  # checked before any array is made
        raise ModelFileError(f"array of shape {shape} and dtype {dtype} holds {len(data)} bytes")
    return np.frombuffer(data, dtype=dtype).reshape(shape).copy()


def _decode_generator(state: Any) -> np.random.Generator:
    name = state.get("bit_generator") if isinstance(state, dict) else None
    if name not in BIT_GENERATORS:
        raise ModelFileError(f"bit generator {name!r} is not one of {list(BIT_GENERATORS)}")
    bit_generator = getattr(np.random, name)()
    bit_generator.state = state  # NumPy checks the state
    return np.random.Generator(bit_generator)


def _decode_step_rule(value: Mapping[str, Any]) -> StepRule | None:
    name, arrays = value["name"], {k: _decode_array(v) for k, v in value["arrays"].items()}
    if name not in STEP_RULES:
        raise ModelFileError(f"step rule {name!r} is not one of {list(STEP_RULES)}")
    expected = {"adam": {"m", "v"}, "rmsprop": {"v"}}.get(name, set())
    if set(arrays) != expected:
        raise ModelFileError(f"step rule {name!r} keeps {sorted(expected)}, the file has {sorted(arrays)}")
    if not arrays:
        return None  # a stateless rule: the model makes a fresh one
    n_params = {a.shape for a in arrays.values()}
    if len(n_params) != 1 or len(next(iter(n_params))) != 1 or any(a.dtype != np.float32 for a in arrays.values()):
        raise ModelFileError(f"step rule {name!r}: its statistics must be float32 vectors of one length")
    t = value["t"]
    if not (isinstance(t, int) and not isinstance(t, bool) and t >= 0):
        raise ModelFileError(f"step rule {name!r}: step count t={t!r}")
    rule = make_step_rule(name, len(next(iter(arrays.values()))), {k: _float(v) for k, v in value["kwargs"].items()})
    for key, array in arrays.items():
        setattr(rule, key, array)
    if hasattr(rule, "t"):
        rule.t = t
    return rule


def _decode_space(value: Mapping[str, Any]) -> spaces.Space:
    kind = value[TAG]
    if kind == "Box":
        return spaces.Box(_decode_array(value["low"]), _decode_array(value["high"]), dtype=np.dtype(value["dtype"]))
    if kind == "Discrete":
        return spaces.Discrete(int(value["n"]), start=int(value["start"]))
    if kind == "MultiDiscrete":
        return spaces.MultiDiscrete(
            _decode_array(value["nvec"]), dtype=np.dtype(value["dtype"]), start=_decode_array(value["start"])
        )
    if kind == "MultiBinary":
        n = _decode(value["n"])
        return spaces.MultiBinary(n.tolist() if isinstance(n, np.ndarray) else n)
    return spaces.Dict({k: _decode_space(v) for k, v in value["spaces"].items()})
