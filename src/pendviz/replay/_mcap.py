"""Reading pendviz .mcap files back with the mcap library (recovers files without a footer)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..solve import Trajectory
from ._common import ReplayError, trajectory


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
            for m in reader.iter_metadata():
                if m.name == "pendviz":
                    meta = {**dict(m.metadata), **meta}
                elif m.name == "pendviz.accuracy":
                    meta["accuracy"] = m.metadata["json"]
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

                try:
                    for record in StreamReader(f, record_size_limit=64 * 1024 * 1024).records:
                        if isinstance(record, Metadata) and record.name == "pendviz":
                            meta = {**dict(record.metadata), **meta}
                        elif isinstance(record, Metadata) and record.name == "pendviz.accuracy":
                            meta["accuracy"] = record.metadata["json"]
                except Exception:
                    pass
        except ReplayError:
            raise
        except OSError as e:
            raise ReplayError(f"{path}: cannot be read ({e.strerror})") from None
        messages.sort(key=lambda m: m[1])
    if "model" not in meta:
        raise ReplayError(f"{path}: not a pendviz recording (no pendviz metadata record)")
    return meta, messages, recovered, counts


def load_mcap(path: str | Path) -> Trajectory:
    """A pendviz .mcap as a :class:`Trajectory` (t and states bit-exact from ``/state``)."""
    meta, messages, recovered, _ = read_mcap(path, topics=["/state", "/tf"])
    states = [m for topic, _, m in messages if topic == "/state"]
    names = json.loads(meta["state_names"])
    coords = json.loads(meta["coordinates"])
    t = np.array([s.t for s in states], dtype=float)
    y = np.array([list(s.y) for s in states], dtype=float).reshape(-1, len(names))
    qd = np.array([list(s.qd) for s in states], dtype=float).reshape(-1, len(coords))
    ns = np.array([lt for topic, lt, _ in messages if topic == "/state"], dtype=np.int64) - int(meta.get("epoch_ns", 0))
    pivot = np.array(
        [
            [tr.translation.x, tr.translation.y, tr.translation.z]
            for topic, _, m in messages
            if topic == "/tf"
            for tr in m.transforms
            if tr.child_frame_id == "world/plane/pivot"
        ]
    ).reshape(-1, 3)[: len(t)]
    notes = []
    if recovered:
        notes.append("the file has no footer (writer killed?): recovered the complete chunks")
        warnings.warn(f"{path}: {notes[-1]}", stacklevel=2)
    extra = {"time_ns": ns, "format": "mcap", "pivot": pivot}
    overlay = json.loads(meta.get("extra", "{}") or "{}").get("asymptotic")
    if overlay:
        n, r, ns = len(coords), len(overlay["modes"]), len(names)
        rows = np.array([list(s.overlay) for s in states], dtype=float).reshape(-1, ns + 2 * r)
        extra["overlay"] = {
            "q": rows[:, :n],
            "amplitudes": rows[:, ns : ns + r],
            "info": overlay,
            "accuracy": json.loads(meta["accuracy"]) if "accuracy" in meta else None,
        }
    return trajectory(meta, t, y, qd, path=str(path), recovered=recovered, warnings=notes, extra=extra)
