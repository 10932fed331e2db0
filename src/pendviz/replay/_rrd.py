"""Reading pendviz .rrd files back with Rerun's chunk reader (works without a footer)."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..solve import Trajectory
from ._common import ReplayError, trajectory


def _has_footer(path: Path) -> bool:
    """Whether the writer closed the file: Rerun's reader warns of a missing footer when it opens
    a killed file (and then usually refuses ``store()``, but not always: a kill between two
    messages leaves a file it can index)."""
    import warnings

    from rerun.chunk import RrdReader

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            RrdReader(str(path)).store()
        except Exception:
            return False
    return not any("no footer" in str(w.message) for w in caught)


def _columns(batch: Any, component: str) -> tuple[np.ndarray, np.ndarray]:
    import pyarrow as pa

    ns = batch.column("time").cast(pa.int64()).to_numpy(zero_copy_only=False)
    values = batch.column(component)
    flat = values.flatten()
    while isinstance(flat.type, (pa.ListType, pa.FixedSizeListType, pa.LargeListType)):
        flat = flat.flatten()
    arr = flat.to_numpy(zero_copy_only=False).astype(float)
    return ns, arr.reshape(len(ns), -1) if len(ns) else arr.reshape(0, 1)


def read_rrd(path: str | Path) -> tuple[dict[str, Any], dict[str, tuple[np.ndarray, np.ndarray]], bool, dict[str, int]]:
    """(properties, entity → (ns, values), recovered, entity → row count) of a pendviz .rrd."""

    path = Path(path)
    try:
        chunks, cut = _chunks(path)
    except Exception as e:
        raise ReplayError(
            f"{path}: not a readable Rerun recording ({str(e).splitlines()[0] if str(e) else type(e).__name__})"
        ) from None
    props: dict[str, Any] = {}
    series: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    rows: dict[str, int] = {}
    for ch in chunks:
        batch = ch.to_record_batch()
        rows[ch.entity_path] = rows.get(ch.entity_path, 0) + ch.num_rows
        if ch.entity_path == "/__properties/accuracy":
            for name in batch.schema.names:
                if name != "rerun.controls.RowId":
                    value = batch.column(name).to_pylist()[0]
                    props["accuracy"] = value[0] if isinstance(value, list) else value
        elif ch.entity_path == "/__properties/pendviz":
            for name in batch.schema.names:
                if name != "rerun.controls.RowId":
                    value = batch.column(name).to_pylist()[0]
                    props[name] = value[0] if isinstance(value, list) else value
        elif "Scalars:scalars" in batch.schema.names and "time" in batch.schema.names:
            series.setdefault(ch.entity_path, []).append(_columns(batch, "Scalars:scalars"))
        elif ch.entity_path == "/world/plane/pivot" and "Transform3D:translation" in batch.schema.names:
            series.setdefault(ch.entity_path, []).append(_columns(batch, "Transform3D:translation"))
    if "model" not in props:
        raise ReplayError(f"{path}: a Rerun file, but not a pendviz recording (no pendviz properties)")
    joined = {}
    for entity, parts in series.items():
        ns = np.concatenate([p[0] for p in parts])
        vals = np.concatenate([p[1] for p in parts])
        order = np.argsort(ns, kind="stable")
        joined[entity] = (ns[order], vals[order])
    return props, joined, cut or not _has_footer(path), rows


_CUT = re.compile(r"Message payload \(start (\d+), length \d+\) exceeds file size")
HEADER = 16
"""Bytes of an RRD message header (kind and length, two u64) before its payload."""


def _chunks(path: Path) -> tuple[list[Any], bool]:
    """Every chunk of the file; a writer killed in the middle of a message leaves it cut short,
    which Rerun's reader refuses whole: then the complete messages before it are read from a
    copy ending where the cut message begins (``True``: recovered so)."""
    import tempfile

    from rerun.chunk import RrdReader

    try:
        return list(RrdReader(str(path)).stream()), False
    except Exception as e:
        match = _CUT.search(str(e))
        if match is None:
            raise
        end = int(match.group(1)) - HEADER
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / path.name
        with open(path, "rb") as src, open(copy, "wb") as dst:
            dst.write(src.read(end))
        return list(RrdReader(str(copy)).stream()), True


def load_rrd(path: str | Path) -> Trajectory:
    """A pendviz .rrd as a :class:`Trajectory` (t to the nanosecond, states bit-exact)."""
    props, series, recovered, _ = read_rrd(path)
    names = json.loads(props["state_names"])
    coords = json.loads(props["coordinates"])
    columns = []
    ns_ref = None
    for name in names:
        key = f"/plots/{name}/numeric"
        if key not in series:
            raise ReplayError(f"{path}: the series {key} is missing")
        ns, vals = series[key]
        columns.append(vals[:, 0])
        ns_ref = ns if ns_ref is None else ns_ref
    n = min(len(c) for c in columns) if columns else 0
    y = np.column_stack([c[:n] for c in columns]) if columns else np.zeros((0, len(names)))
    qd_cols = []
    for c in coords:
        key = f"/plots/{c}_dot/numeric"
        qd_cols.append(series[key][1][:n, 0] if key in series else np.full(n, np.nan))
    qd = np.column_stack(qd_cols) if qd_cols else np.zeros((n, 0))
    t = ns_ref[:n] / 1e9 if ns_ref is not None else np.zeros(0)
    notes = []
    if recovered:
        notes.append("the file has no footer (writer killed?): recovered what was flushed")
        warnings.warn(f"{path}: {notes[-1]}", stacklevel=2)
    extra = {
        "time_ns": ns_ref[:n] if ns_ref is not None else np.zeros(0, dtype=np.int64),
        "format": "rrd",
        "pivot": series.get("/world/plane/pivot", (None, np.zeros((0, 3))))[1][:n],
    }
    overlay = json.loads(props.get("extra", "{}") or "{}").get("asymptotic")
    if overlay:
        q = [series.get(f"/plots/{c}/asymptotic", (None, np.zeros((0, 1))))[1][:n, 0] for c in coords]
        amps = [series.get(f"/plots/amplitudes/{m}", (None, np.zeros((0, 1))))[1][:n, 0] for m in overlay["modes"]]
        extra["overlay"] = {
            "q": np.column_stack(q),
            "amplitudes": np.column_stack(amps) if amps else np.zeros((len(q[0]) if q else 0, 0)),
            "info": overlay,
            "accuracy": json.loads(props["accuracy"]) if "accuracy" in props else None,
        }
    return trajectory(props, t, y, qd, path=str(path), recovered=recovered, warnings=notes, extra=extra)
