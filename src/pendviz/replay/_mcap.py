"""Reading pendviz .mcap files back with the mcap library (recovers files without a footer)."""

from __future__ import annotations

import json
import struct
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..solve import Trajectory
from ._common import ReplayError, trajectory
from ._mcap_chunks import decoded_columns, messages, pendviz_metadata, state_columns, summary


def _decoders() -> list[Any]:
    from mcap_protobuf.decoder import DecoderFactory

    return [DecoderFactory()]


def read_mcap(
    path: str | Path, topics: list[str] | None = None
) -> tuple[dict[str, str], list[tuple[str, int, Any]], bool, dict[str, int]]:
    """(pendviz metadata, [(topic, log_time, decoded message)], recovered, topic → count)."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, make_reader

    path = Path(path)
    messages: list[tuple[str, int, Any]] = []
    meta: dict[str, str] = {}
    counts: dict[str, int] = {}
    recovered = False
    try:
        with open(path, "rb") as f:
            reader = make_reader(f, decoder_factories=_decoders())
            reader.get_summary()
            meta = pendviz_metadata(reader.iter_metadata())
            for _, channel, message, decoded in reader.iter_decoded_messages(topics=topics, log_time_order=True):
                messages.append((channel.topic, message.log_time, decoded))
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
    except Exception:
        recovered = True
        messages, counts = [], {}
        try:
            with open(path, "rb") as f:
                magic = f.read(8)
                if magic != b"\x89MCAP0\r\n":
                    raise ReplayError(f"{path}: not an MCAP file (bad magic bytes)")
                f.seek(0)
                reader = NonSeekingReader(f, decoder_factories=_decoders(), record_size_limit=64 * 1024 * 1024)
                try:
                    for _, channel, message, decoded in reader.iter_decoded_messages(
                        topics=topics, log_time_order=False
                    ):
                        messages.append((channel.topic, message.log_time, decoded))
                        counts[channel.topic] = counts.get(channel.topic, 0) + 1
                except (McapError, EOFError, ValueError, Exception):
                    pass
            with open(path, "rb") as f:
                from mcap.records import Metadata
                from mcap.stream_reader import StreamReader

                found: list[Any] = []
                try:
                    for record in StreamReader(f, record_size_limit=64 * 1024 * 1024).records:
                        if isinstance(record, Metadata):
                            found.append(record)
                except Exception:
                    pass
                meta = pendviz_metadata(found)
        except ReplayError:
            raise
        except OSError as e:
            raise ReplayError(f"{path}: cannot be read ({e.strerror})") from None
        messages.sort(key=lambda m: m[1])
    _check_pendviz(path, meta)
    return meta, messages, recovered, counts


def _check_pendviz(path: Path, meta: dict[str, str]) -> None:
    if "model" not in meta:
        raise ReplayError(f"{path}: not a pendviz recording (no pendviz metadata record)")


def mcap_counts(path: str | Path) -> dict[str, int]:
    """Topic → messages, from the summary's statistics where the file has them (no message read)."""
    path = Path(path)
    indexed = summary(path)
    stats = indexed[0].statistics if indexed is not None else None
    if indexed is not None and stats is not None and stats.channel_message_counts:
        found, meta = indexed
        _check_pendviz(path, meta)
        counts: dict[str, int] = {}
        for cid, count in stats.channel_message_counts.items():
            topic = found.channels[cid].topic
            counts[topic] = counts.get(topic, 0) + count
        return counts
    return read_mcap(path)[3]


def load_mcap(path: str | Path) -> Trajectory:
    """A pendviz .mcap as a :class:`Trajectory` (t and states bit-exact from ``/state``)."""
    path = Path(path)
    indexed = summary(path)
    if indexed is not None and indexed[0].chunk_indexes:
        found, meta = indexed
        _check_pendviz(path, meta)
        read = messages(path, found, {"/state", "/tf"})
        ns_state, states = read.get("/state", (np.zeros(0, dtype=np.int64), []))
        columns = state_columns(states, _state_class)
        tf = read.get("/tf", (None, []))[1]
        return _trajectory(path, meta, columns, ns_state, _pivot(tf), recovered=False)
    meta, messages_, recovered, _ = read_mcap(path, topics=["/state", "/tf"])
    columns = decoded_columns([m for topic, _, m in messages_ if topic == "/state"])
    ns_state = np.array([lt for topic, lt, _ in messages_ if topic == "/state"], dtype=np.int64)
    transforms = [m for topic, _, m in messages_ if topic == "/tf"]
    return _trajectory(path, meta, columns, ns_state, _pivot_decoded(transforms), recovered=recovered)


PIVOT_FRAME = b"\x1a\x11world/plane/pivot"
"""``FrameTransform.child_frame_id`` (field 3, 17 bytes) of the pivot's transform; its
``translation`` (field 4, a ``Vector3``) follows it in every message pendviz writes."""


def _state_class() -> Any:
    from ..sinks import state_message_class

    return state_message_class()


def _pivot(datas: list[bytes]) -> np.ndarray:
    """The pivot frame's translation in each ``/tf`` message (N, 3): read where the pivot's frame
    id is followed by its translation (a few µs a message), else by protobuf's decoding."""
    out = np.zeros((len(datas), 3))
    unpack = struct.unpack_from
    decode = None
    for k, data in enumerate(datas):
        at = data.find(PIVOT_FRAME)
        pos = at + len(PIVOT_FRAME)
        if at >= 0 and pos + 2 <= len(data) and data[pos] == 0x22 and data[pos + 1] < 0x80:
            end, pos = pos + 2 + data[pos + 1], pos + 2
            while pos < end and data[pos] in (0x09, 0x11, 0x19):  # x, y, z doubles; a zero may be left out
                out[k, (data[pos] >> 3) - 1] = unpack("<d", data, pos + 1)[0]
                pos += 9
            if pos == end:
                continue
        if decode is None:
            from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

            decode = FrameTransforms.FromString
        found = _pivot_decoded([decode(data)])
        out[k] = found[0] if len(found) else 0.0
    return out


def _pivot_decoded(transforms: list[Any]) -> np.ndarray:
    return np.array(
        [
            [tr.translation.x, tr.translation.y, tr.translation.z]
            for m in transforms
            for tr in m.transforms
            if tr.child_frame_id == "world/plane/pivot"
        ]
    ).reshape(-1, 3)


def _trajectory(
    path: Path, meta: dict[str, str], columns: dict[str, np.ndarray], ns_state: np.ndarray, pivot: np.ndarray,
    *, recovered: bool,
) -> Trajectory:  # fmt: skip
    names = json.loads(meta["state_names"])
    coords = json.loads(meta["coordinates"])
    n_samples = len(columns["t"])
    t = np.asarray(columns["t"], dtype=float)
    y = np.asarray(columns["y"], dtype=float).reshape(n_samples, len(names))
    qd = np.asarray(columns["qd"], dtype=float).reshape(n_samples, len(coords))
    ns = ns_state - int(meta.get("epoch_ns", 0))
    pivot = pivot[: len(t)]
    notes = []
    if recovered:
        notes.append("the file has no footer (writer killed?): recovered the complete chunks")
        warnings.warn(f"{path}: {notes[-1]}", stacklevel=2)
    extra = {"time_ns": ns, "format": "mcap", "pivot": pivot}
    overlay = json.loads(meta.get("extra", "{}") or "{}").get("asymptotic")
    if overlay:
        n, r, width = len(coords), len(overlay["modes"]), len(names)
        rows = np.asarray(columns["overlay"], dtype=float).reshape(n_samples, width + 2 * r)
        extra["overlay"] = {
            "q": rows[:, :n],
            "amplitudes": rows[:, width : width + r],
            "info": overlay,
            "accuracy": json.loads(meta["accuracy"]) if "accuracy" in meta else None,
        }
    return trajectory(meta, t, y, qd, path=str(path), recovered=recovered, warnings=notes, extra=extra)
