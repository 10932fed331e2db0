"""MCAP read at the pace of the .rrd reader: the chunks the summary indexes are decompressed whole
and their message records split with ``struct`` (the mcap library's reader orders every message
through a heap of Python objects: 15 s for a 90,001-sample trbp file), and the ``/state``
messages decoded as columns: messages of one layout (the same tags and lengths, which a
pendviz writer gives every sample with the same non-zero fields) are one byte matrix whose
double fields are read with numpy at their offsets."""

from __future__ import annotations

import struct
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

MESSAGE = 0x05
CHUNK = 0x06


def summary(path: Path) -> tuple[Any, dict[str, str]] | None:
    """The file's summary (channels, schemas, statistics, chunk indexes) and its pendviz metadata,
    read in one pass over the footer, or None without a summary (a killed writer: the caller
    recovers)."""
    from mcap.reader import make_reader

    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            found = reader.get_summary()
            return (found, pendviz_metadata(reader.iter_metadata())) if found is not None else None
    except Exception:  # no footer or summary
        return None


def pendviz_metadata(records: Iterable[Any]) -> dict[str, str]:
    """The ``pendviz`` metadata record's entries, and ``accuracy`` from ``pendviz.accuracy``."""
    meta: dict[str, str] = {}
    for m in records:
        if m.name == "pendviz":
            meta = {**dict(m.metadata), **meta}
        elif m.name == "pendviz.accuracy":
            meta["accuracy"] = m.metadata["json"]
    return meta


def decoded_columns(messages: list[Any]) -> dict[str, np.ndarray]:
    """:func:`state_columns` of messages protobuf has decoded already (the recovery path)."""
    return _joined([(np.array([i]), _decoded(m)) for i, m in enumerate(messages)], len(messages))


def messages(path: Path, summary: Any, topics: set[str]) -> dict[str, tuple[np.ndarray, list[bytes]]]:
    """Per topic of ``topics``: (log times (N,) ns, message payloads), in log-time order."""
    wanted = {cid: ch.topic for cid, ch in summary.channels.items() if ch.topic in topics}
    found: dict[str, tuple[list[int], list[bytes]]] = {t: ([], []) for t in wanted.values()}
    with open(path, "rb") as f:
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            if not set(index.message_index_offsets) & set(wanted):
                continue
            f.seek(index.chunk_start_offset)
            for cid, log_time, data in _records(_chunk_records(f.read(index.chunk_length), index)):
                topic = wanted.get(cid)
                if topic is not None:
                    found[topic][0].append(log_time)
                    found[topic][1].append(data)
    out = {}
    for topic, (times, datas) in found.items():
        ns = np.array(times, dtype=np.int64)
        order = np.argsort(ns, kind="stable")
        if np.any(np.diff(order) != 1):
            datas = [datas[i] for i in order]
        out[topic] = (ns[order], datas)
    return out


def _chunk_records(record: bytes, index: Any) -> bytes:
    """The uncompressed records of a Chunk record (opcode, length, then start and end times,
    uncompressed size and CRC, compression, records)."""
    if record[0] != CHUNK:
        raise ValueError("not a chunk record")
    pos = 1 + 8 + 8 + 8 + 8 + 4
    (name_length,) = struct.unpack_from("<I", record, pos)
    pos += 4
    compression = record[pos : pos + name_length].decode()
    pos += name_length
    (size,) = struct.unpack_from("<Q", record, pos)
    data = record[pos + 8 : pos + 8 + size]
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(data, max_output_size=index.uncompressed_size)
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.decompress(data)
    if compression == "":
        return data
    raise ValueError(f"unknown chunk compression {compression!r}")


def _records(buffer: bytes) -> Iterator[tuple[int, int, bytes]]:
    """(channel id, log time, payload) of each Message record in a chunk's records."""
    view = memoryview(buffer)
    pos, end = 0, len(buffer)
    unpack = struct.unpack_from
    while pos + 9 <= end:
        op = buffer[pos]
        (length,) = unpack("<Q", buffer, pos + 1)
        start = pos + 9
        if op == MESSAGE:
            cid, _, log_time = unpack("<HIQ", buffer, start)
            yield cid, log_time, bytes(view[start + 22 : start + length])
        pos = start + length


def state_columns(datas: list[bytes], message_class: Any) -> dict[str, np.ndarray]:
    """The ``pendviz.State`` fields of every message as arrays (N, width): ``t``, ``energy`` (N,),
    ``q``, ``qd``, ``y``, ``excitation``, ``overlay`` (N, k); bit for bit as protobuf decodes them.
    ``message_class()`` gives the protobuf class for a message the layout of the others does not
    fit (called only then: building it imports protobuf)."""
    by_length: dict[int, list[int]] = {}
    for i, d in enumerate(datas):
        by_length.setdefault(len(d), []).append(i)
    parts: list[tuple[np.ndarray, dict[str, np.ndarray]]] = []
    for length, rows in by_length.items():
        layout = _layout(datas[rows[0]])
        matrix = np.frombuffer(b"".join(datas[i] for i in rows), dtype=np.uint8).reshape(len(rows), length)
        structure = np.ones(length, dtype=bool)
        for kind, offset, count in layout.values():
            structure[offset : offset + (count if kind == "varint" else 8 * count)] = False
        same = np.all(matrix[:, structure] == matrix[0, structure], axis=1) if length else np.ones(len(rows), bool)
        idx = np.asarray(rows)
        if same.all():
            parts.append((idx, _columns(matrix, layout)))
            continue
        parts.append((idx[same], _columns(matrix[same], layout)))
        cls = message_class()
        parts.extend((np.array([i]), _decoded(cls.FromString(datas[i]))) for i in idx[~same])
    return _joined(parts, len(datas))


FIELDS = {1: "t", 3: "q", 4: "qd", 5: "y", 6: "energy", 7: "excitation", 8: "overlay"}
"""``pendviz.State``'s double fields by number (2 is the varint ``step``)."""


def _layout(data: bytes) -> dict[str, tuple[str, int, int]]:
    """Field name → (kind, byte offset of its first double, count) in one State message."""
    out: dict[str, tuple[str, int, int]] = {}
    pos = 0
    while pos < len(data):
        key, pos = _varint(data, pos)
        number, wire = key >> 3, key & 7
        if wire == 1:  # a 64-bit scalar
            out[FIELDS[number]] = ("scalar", pos, 1)
            pos += 8
        elif wire == 2:  # packed doubles
            size, pos = _varint(data, pos)
            out[FIELDS[number]] = ("packed", pos, size // 8)
            pos += size
        elif wire == 0:  # the varint step: its value differs from message to message
            _, end = _varint(data, pos)
            out[f"varint{number}"] = ("varint", pos, end - pos)  # its bytes, not doubles
            pos = end
        else:
            raise ValueError(f"unexpected wire type {wire}")
    return out


def _varint(data: bytes, pos: int) -> tuple[int, int]:
    value, shift = 0, 0
    while True:
        b = data[pos]
        pos += 1
        value |= (b & 0x7F) << shift
        if not b & 0x80:
            return value, pos
        shift += 7


def _columns(matrix: np.ndarray, layout: dict[str, tuple[str, int, int]]) -> dict[str, np.ndarray]:
    out = {}
    for name, (kind, offset, count) in layout.items():
        if kind == "varint":
            continue
        block = np.ascontiguousarray(matrix[:, offset : offset + 8 * count]).view("<f8").astype(float)
        out[name] = block[:, 0] if kind == "scalar" else block
    return out


def _decoded(msg: Any) -> dict[str, np.ndarray]:
    """One State message the layout of the others does not fit (e.g. a step varint of another
    length), decoded by protobuf."""
    out: dict[str, np.ndarray] = {"t": np.array([msg.t]), "energy": np.array([msg.energy])}
    for name in ("q", "qd", "y", "excitation", "overlay"):
        out[name] = np.array([list(getattr(msg, name))], dtype=float).reshape(1, -1)
    return out


def _joined(parts: list[tuple[np.ndarray, dict[str, np.ndarray]]], n: int) -> dict[str, np.ndarray]:
    """The parts' columns in the messages' order; a field a part lacks (proto3 leaves zero
    scalars and empty lists out) is zero there."""
    widths: dict[str, int] = {}
    for _, cols in parts:
        for name, a in cols.items():
            widths[name] = max(widths.get(name, 0), 1 if a.ndim == 1 else a.shape[1])
    out = {}
    for name in FIELDS.values():
        scalar = name in ("t", "energy")
        width = widths.get(name, 0)
        column = np.zeros(n) if scalar else np.zeros((n, width))
        for idx, cols in parts:
            if name in cols and (scalar or cols[name].shape[1] == width):
                column[idx] = cols[name]
        out[name] = column
    return out
