"""A run's evaluation scalars straight from its TensorBoard event files, in one pass that also checks each file is
whole.

An event file is a sequence of TFRecords: a little-endian uint64 length, the masked CRC-32C of those 8 bytes, the
payload (a serialised ``Event`` protocol buffer) and the masked CRC-32C of the payload. :func:`read_scalars`
walks the records with ``struct``, checks both CRCs of every record (a file cut short or with a flipped bit is
reported, never half read), and parses with TensorBoard's own ``Event`` protocol buffer only the records whose
payload holds one of the wanted tags -- the evaluation scalars are a small part of what SB3 logs, so most records
are never decoded. CRC-32C is computed by ``google-crc32c`` (C, with the CPU's CRC instruction) when installed,
else by TensorBoard's pure-Python one (the same numbers, ~100x slower).

Scalars are read as TensorBoard's own loaders read them: a ``simple_value``, or a scalar ``tensor`` (the TF2
summary form); for a tag logged twice at one step, the later record wins (as ``report`` has always kept it).
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
import pandas as pd

_LENGTH = struct.Struct("<Q")
_CRC = struct.Struct("<I")
_MASK_DELTA = 0xA282EAD8


def _crc32c() -> Callable[[bytes], int]:
    try:
        import google_crc32c

        return google_crc32c.value
    except ImportError:  # the pure-Python CRC of TensorBoard's TensorFlow stub
        from tensorboard.compat.tensorflow_stub.pywrap_tensorflow import crc32c

        return crc32c


_crc = _crc32c()


def masked_crc32c(data: bytes) -> int:
    """TFRecord's masked CRC-32C of ``data`` (as TensorFlow writes it)."""
    x = _crc(data) & 0xFFFFFFFF
    return (((x >> 15) | (x << 17)) + _MASK_DELTA) & 0xFFFFFFFF


def records(data: bytes, name: str) -> tuple[list[tuple[int, int]], str | None]:
    """The ``(start, end)`` of every record's payload in ``data``, and why the file is not whole (or ``None``).

    :param data: the file's bytes
    :param name: the file's name (for the reason)
    """
    if not data:
        return [], f"event file {name} is empty"
    size, pos = len(data), 0
    out: list[tuple[int, int]] = []
    while pos < size:
        if size - pos < 12:
            return out, f"event file {name} is truncated (a record at byte {pos} of {size} is cut off)"
        (length,) = _LENGTH.unpack_from(data, pos)
        (length_crc,) = _CRC.unpack_from(data, pos + 8)
        if masked_crc32c(data[pos : pos + 8]) != length_crc:
            return out, f"event file {name} is corrupt (bad CRC in the record at byte {pos})"
        end = pos + 12 + length + 4
        if end > size:
            return out, f"event file {name} is truncated (a record at byte {pos} of {size} is cut off)"
        (payload_crc,) = _CRC.unpack_from(data, end - 4)
        if masked_crc32c(data[pos + 12 : end - 4]) != payload_crc:
            return out, f"event file {name} is corrupt (bad CRC in the record at byte {pos})"
        out.append((pos + 12, end - 4))
        pos = end
    return out, None


def _value(v: object) -> float | None:
    if v.HasField("simple_value"):  # type: ignore[attr-defined]
        return float(v.simple_value)  # type: ignore[attr-defined]
    if v.HasField("tensor"):  # type: ignore[attr-defined]
        from tensorboard.util import tensor_util

        array = tensor_util.make_ndarray(v.tensor)  # type: ignore[attr-defined]
        return float(array) if array.size == 1 else None
    return None


def read_scalars(path: Path, tags: Iterable[str]) -> tuple[list[tuple[int, str, float, int]], str | None]:
    """Every ``(step, tag, value, order)`` of the wanted scalar ``tags`` in the event file ``path``, and why the
    file is not whole (``None`` if it is: then every record was read).

    :param path: an ``events.out.tfevents.*`` file
    :param tags: the scalar tags to read
    """
    from tensorboard.compat.proto import event_pb2

    wanted = set(tags)
    needles = [t.encode() for t in wanted]
    data = Path(path).read_bytes()
    spans, problem = records(data, Path(path).name)
    out: list[tuple[int, str, float, int]] = []
    if problem is not None:
        return out, problem
    for order, (start, end) in enumerate(spans):
        payload = data[start:end]
        if not any(n in payload for n in needles):
            continue
        event = event_pb2.Event.FromString(payload)
        for v in event.summary.value:
            if v.tag in wanted:
                value = _value(v)
                if value is not None:
                    out.append((int(event.step), v.tag, value, order))
    return out, None


def read_run_scalars(run_dir: Path, tags: dict[str, str]) -> tuple[pd.DataFrame, str | None]:
    """The wanted scalars of every event file under ``run_dir`` as one frame (``step`` and a column per tag,
    renamed by ``tags``), and why a file is not whole (the first such, then an empty frame).

    The tags are ones a run writes together at each of its steps. A file that ends between the records of its
    last steps (cut at a record boundary) is whole, but those steps are not: they are left out, so the curve
    ends at the last step with every tag written. A step before it without one of them is a problem, named; a
    tag never written is left for the caller to name (no column).

    :param run_dir: a run's folder
    :param tags: tag -> column name, for tags written together at each step
    """
    rows = []
    for n, path in enumerate(sorted(Path(run_dir).rglob("events.out.tfevents.*"))):
        found, problem = read_scalars(path, tags)
        if problem is not None:
            return pd.DataFrame(), problem
        rows += [(step, tag, value, n, order) for step, tag, value, order in found]
    if not rows:
        return pd.DataFrame(), None
    df = pd.DataFrame(rows, columns=["step", "tag", "value", "file", "order"]).sort_values(["file", "order"])
    df = df.drop_duplicates(["step", "tag"], keep="last")
    wide = df.pivot(index="step", columns="tag", values="value")
    present = df.assign(n=1).pivot(index="step", columns="tag", values="n").notna()  # a tag never written: absent
    whole = present.all(axis=1).to_numpy()
    if not whole.any():
        return pd.DataFrame(), None
    last_whole = int(np.flatnonzero(whole)[-1])
    gaps = ~present.iloc[: last_whole + 1]
    if gaps.to_numpy().any():
        step, tag = gaps.stack()[lambda s: s].index[0]
        return pd.DataFrame(), f"its event files have no {tag} at step {int(step)}, which has the other tags"
    wide = wide.iloc[: last_whole + 1].rename(columns=tags).reset_index()
    wide.columns.name = None
    wide["step"] = wide["step"].astype(np.int64)
    return wide, None
