"""Protobuf wire bytes of many messages of one fixed layout at once, with numpy.

The MCAP sink writes hundreds of thousands of small messages whose layout is the same from sample
to sample (the same transforms, the same number of coordinates): building each through the
protobuf message API costs ≈ 0.5 µs per field set, most of a recording's time. Here a message is
described once as a list of segments — constant bytes (tags, strings, lengths) and float64 columns
— and all samples are laid out as one structured numpy array. Field numbers and types come from
the schemas' descriptors; the bytes parse, with protobuf's own parser, into the messages the API
would build (tests check this field by field).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

FIXED64 = 1
LENGTH_DELIMITED = 2
VARINT = 0


@functools.lru_cache(maxsize=4096)  # called with lengths: a few distinct values
def varint(value: int) -> bytes:
    """Base-128 varint of a non-negative integer."""
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def varint_table(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`varint` of every non-negative integer of an array (below 2⁶³), with numpy: an
    (n, 10) uint8 table holding each left-aligned, and each one's length in bytes."""
    v = np.asarray(values, dtype=np.uint64).reshape(-1)
    groups = np.stack([(v >> np.uint64(7 * i)) & np.uint64(0x7F) for i in range(10)], axis=1).astype(np.uint8)
    length = np.maximum(1, 10 - np.argmax(groups[:, ::-1] != 0, axis=1))
    length[~groups.any(axis=1)] = 1
    more = np.arange(10)[None, :] < (length - 1)[:, None]
    return groups | (more * 0x80).astype(np.uint8), length


def varints(values: np.ndarray) -> list[bytes]:
    """:func:`varint` of every non-negative integer of an array (below 2⁶³)."""
    table, length = varint_table(values)
    rows = table.tobytes()
    return [rows[10 * k : 10 * k + n] for k, n in enumerate(length.tolist())]


def varint_column(table: np.ndarray, length: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The varints of rows ``index`` of a :func:`varint_table`, all of one length, as a
    per-row bytes segment."""
    n = int(length[index[0]])
    return bytes_column(table[index, :n])


def bytes_column(data: np.ndarray | Sequence[bytes]) -> np.ndarray:
    """A segment of bytes that differ from row to row: from a (rows, k) uint8 array or a sequence
    of byte strings of one length."""
    if isinstance(data, np.ndarray):
        return np.ascontiguousarray(data, dtype=np.uint8).view(f"V{data.shape[1]}").reshape(-1)
    return np.frombuffer(b"".join(data), dtype=f"V{len(data[0])}")


@functools.lru_cache(maxsize=256)
def key(descriptor: Any, name: str, wire_type: int) -> bytes:
    """The tag of field ``name`` of a message ``descriptor``."""
    return varint((descriptor.fields_by_name[name].number << 3) | wire_type)


def delimited(descriptor: Any, name: str, payload: bytes) -> bytes:
    """A length-delimited field (string, bytes or submessage) with a constant payload."""
    return key(descriptor, name, LENGTH_DELIMITED) + varint(len(payload)) + payload


Segment = bytes | np.ndarray
"""Constant bytes; a (rows, n) float64 column block written as n little-endian doubles; or a
(rows,) array of a void dtype ``V<k>`` (:func:`bytes_column`): k bytes that differ from row to row."""


def doubles(descriptor: Any, names: Sequence[str], values: np.ndarray) -> list[Segment]:
    """Segments of the double fields ``names`` (one column of ``values`` each), every field
    written explicitly (a parser reads an explicit 0.0 as the unset default)."""
    out: list[Segment] = []
    for j, name in enumerate(names):
        out += [key(descriptor, name, FIXED64), values[:, j : j + 1]]
    return out


def packed(descriptor: Any, name: str, values: np.ndarray) -> list[Segment]:
    """A packed repeated double field with the columns of ``values`` (omitted when empty, as
    the serializer does)."""
    n = values.shape[1]
    if n == 0:
        return []
    return [key(descriptor, name, LENGTH_DELIMITED) + varint(8 * n), values]


def nested(descriptor: Any, name: str, segments: Sequence[Segment]) -> list[Segment]:
    """A length-delimited field (a submessage) whose payload is laid out by ``segments``; its
    length is the same in every row."""
    return [key(descriptor, name, LENGTH_DELIMITED) + varint(size(segments)), *segments]


def _width(s: Segment) -> int:
    if isinstance(s, bytes):
        return len(s)
    return s.dtype.itemsize if s.dtype.kind == "V" else 8 * s.shape[1]


def size(segments: Sequence[Segment]) -> int:
    """Bytes per row."""
    return sum(_width(s) for s in segments)


def take(segments: Sequence[Segment], index: np.ndarray) -> list[Segment]:
    """The segments of rows ``index`` (ascending, distinct) only."""
    return [s if isinstance(s, bytes) or len(s) == len(index) else s[index] for s in segments]


def table(segments: Sequence[Segment], count: int) -> bytes:
    """``count`` rows of the segments laid out side by side (a structured array's bytes)."""
    merged: list[Segment] = []
    for s in segments:  # adjacent constants as one field
        if isinstance(s, bytes) and merged and isinstance(merged[-1], bytes):
            merged[-1] += s
        elif not (isinstance(s, bytes) and not s):
            merged.append(s)
    layout = tuple(s if isinstance(s, bytes) else (s.dtype.str if s.dtype.kind == "V" else s.shape[1]) for s in merged)
    dtype, constants = _layout(layout)
    rows_ = np.empty(count, dtype=dtype)
    for name, value in constants:
        rows_[name] = value
    for i, s in enumerate(merged):
        if not isinstance(s, bytes):
            rows_[f"f{i}"] = s if s.dtype.kind == "V" else s.reshape(count, -1)
    return rows_.tobytes()


@functools.lru_cache(maxsize=256)
def _layout(layout: tuple[bytes | int | str, ...]) -> tuple[np.dtype, list[tuple[str, np.void]]]:
    fields: list[tuple[Any, ...]] = []
    constants = []
    for i, s in enumerate(layout):
        if isinstance(s, bytes):
            fields.append((f"f{i}", f"V{len(s)}"))
            constants.append((f"f{i}", np.frombuffer(s, dtype=f"V{len(s)}")[0]))
        elif isinstance(s, str):
            fields.append((f"f{i}", s))
        else:
            fields.append((f"f{i}", "<f8", (s,)))
    return np.dtype(fields), constants


def rows(segments: Sequence[Segment], count: int, group: int = 1) -> list[bytes]:
    """The bytes of each run of ``group`` consecutive rows (``count`` a multiple of it)."""
    data = table(segments, count)
    width = size(segments) * group
    return [data[k * width : (k + 1) * width] for k in range(count // group)]


def runs(segments: Sequence[Segment], lengths: Sequence[int]) -> list[bytes]:
    """The bytes of consecutive runs of rows of the given lengths."""
    data = table(segments, int(sum(lengths)))
    width = size(segments)
    ends = np.cumsum([0, *lengths]) * width
    return [data[a:b] for a, b in zip(ends[:-1].tolist(), ends[1:].tolist())]


def grouped_rows(keys: np.ndarray, build: Callable[[np.ndarray], Sequence[Segment]]) -> list[bytes]:
    """The bytes of each row of messages whose layout depends on a per-row key (the byte lengths
    of their varints, strings or point lists): ``build(index)`` lays out the rows ``index``, which
    share a key, as segments; one table per distinct key."""
    keys = np.asarray(keys, dtype=np.int64)
    count = len(keys)
    if not count:  # no row (a piece with no display or trail frame)
        return []
    keys = keys.reshape(count, -1)
    if (keys == keys[0]).all():
        return rows(build(np.arange(count)), count)
    code = np.zeros(count, dtype=np.int64)
    for column in keys.T:  # one integer per distinct key (lengths are far below 2⁶³ in product)
        code = code * (int(column.max()) + 1) + column
    distinct, inverse = np.unique(code, return_inverse=True)
    out: list[bytes] = [b""] * count
    for g in range(len(distinct)):
        index = np.flatnonzero(inverse == g)
        for i, row in zip(index.tolist(), rows(build(index), index.size)):
            out[i] = row
    return out
