"""Rerun sink: a .rrd file with the 3D scene, the series, phase planes, properties and a blueprint.

Entity paths: ``world/plane`` (rotating frame), ``world/plane/pivot``, ``world/plane/<body>``,
``world/plane/springs/<name>``, ``world/plane/trails/<body>``, ``world/plane/loads/<name>``,
``world/plane/paths/pivot``; series ``plots/<name>/numeric``; phase planes ``phase/<coordinate>``.
With an asymptotic overlay: ``plots/<coordinate>/asymptotic``, ``plots/<coordinate>/error``,
``plots/amplitudes/<mode>``, ``plots/phases/<mode>`` and the ghost bodies ``world/plane/ghost/<body>``;
the accuracy report is the property ``accuracy``.
Timelines ``time`` (duration, exact ns of model time) and ``step`` (sample index).
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path
from typing import Any

import numpy as np

from ..scene import (
    DASHPOT_STRIPS,
    STYLE,
    Extent,
    SceneSpec,
    damper_segments,
    drawn_points,
    framing,
    ghost_path,
    plane_rectangle,
    spring_strips_many,
)
from ._blueprint import APP_ID, blueprint, recording_id, series_names
from ._bodies import log_bodies
from ._file import WriteFailed
from ._protocol import LAG_FACTOR, OverlayPiece, Piece, RunInfo, drawn_bytes, time_ns, trail_segments


def _strips(strips: list[np.ndarray]) -> np.ndarray | list[np.ndarray]:
    """Line strips as one (strips, points, 3) array where they have equal lengths: rerun converts
    that in one piece, a list strip by strip (≈ 20 µs each)."""
    if strips and all(s.shape == strips[0].shape for s in strips):
        return np.stack(strips)
    return strips


PHASE_HISTORY_EVERY = 4
"""The phase planes' faint whole portrait joins every this many display samples (its bright last
stretch joins all of them)."""

LIVE_CLOSE = 0.5
"""Seconds a live stream's last pieces may take to reach the viewer when it ends (Ctrl-C ends a
stream within a second)."""
FLUSH_STALL = 10.0
"""Seconds a flush may go without the file growing before the writer is taken to be dead: rerun's
file thread can die on a full disk, and a flush queued as it dies then waits for ever."""


class RerunSink:
    """Write a run to ``path`` (.rrd), or stream it live: to the Rerun viewer or proxy at ``url``
    (gRPC, ``rerun+http://HOST:PORT/proxy``), or with ``spawn`` to a native viewer started for it.
    A live stream is its own recording (a fresh id: two streams of the same run are two entries in
    the viewer); its layout is sent at once and each piece is flushed as it is written.

    Parameters
    ----------
    path : Path, optional
        The .rrd to write.
    url : str, optional
        A Rerun viewer or proxy to stream to, ``rerun+http://HOST:PORT/proxy``.
    spawn : bool
        Start a native Rerun viewer and stream to it. Exactly one of the three is given.
    """

    def __init__(self, path: Path | None = None, *, url: str | None = None, spawn: bool = False) -> None:
        if sum((path is not None, url is not None, spawn)) != 1:
            raise ValueError("a Rerun sink writes one of: a path, a url, a spawned viewer")
        self.path = Path(path) if path is not None else None
        self.url, self.spawn = url, spawn
        self._rec: Any = None
        self._extent: Extent | None = None
        self._unsynced = 0
        self._drawn = 0

    def begin(self, spec: SceneSpec, info: RunInfo) -> None:
        import rerun as rr

        self.spec, self.info = spec, info
        self._phase_last: dict[str, np.ndarray] = {}
        self._phase_seen: dict[str, int] = {}
        self._drawn = drawn_points(spec)
        live = self.path is None
        # live: Rerun's low-latency batching (8 ms ticks; at most 100 MB in flight to a slow viewer)
        rec = rr.RecordingStream(
            APP_ID,
            recording_id=uuid.uuid4() if live else recording_id(info),
            send_properties=False,
            batcher_config=rr.ChunkBatcherConfig.LOW_LATENCY() if live else None,
        )
        rec.set_log_time_enabled(False)
        if self.path is not None:
            rec.save(str(self.path))  # the layout at close, its eye on the whole run (see close)
        elif self.url is not None:
            rec.connect_grpc(self.url)
        else:
            rec.spawn(connect=True, hide_welcome_screen=True)
        if live:  # a viewer shows the run as it comes: the layout now, on the machine at rest
            rec.send_blueprint(blueprint(spec, info), make_active=True, make_default=True)
        rec.send_recording_name(f"{info.model_id}")
        rec.send_property(
            "pendviz",
            rr.AnyValues(
                model=info.model_id,
                title=info.title,
                version=info.version,
                time_unit=info.time_unit,
                parameters=json.dumps(info.parameters),
                initial_state=json.dumps(list(info.initial_state)),
                solver=json.dumps(info.solver),
                state_names=json.dumps(list(info.state_names)),
                coordinates=json.dumps(list(info.coordinates)),
                excitations=json.dumps(list(info.excitations)),
                extra=json.dumps(info.extra),
            ),
        )
        self._rec = rec
        self._log_static(rr)
        if not live:
            self._flush()  # properties and static geometry on disk before any data: a killed writer keeps them

    def _log_static(self, rr) -> None:  # type: ignore[no-untyped-def]
        rec, spec = self._rec, self.spec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log(
            "world/plane/paths/pivot",
            rr.LineStrips3D(
                [spec.pivot_path], radii=STYLE.pivot_path.radius(spec.length), colors=[STYLE.pivot_path.color]
            ),
            static=True,
        )
        rec.log(
            "world/plane/pivot/marker",
            rr.Ellipsoids3D(
                centers=[(0, 0, 0)],
                half_sizes=[[STYLE.pivot_marker_radius * spec.length] * 3],
                colors=[STYLE.pivot_marker_color],
                fill_mode="solid",
            ),
            static=True,
        )
        for path, segments, style in (
            ("world/plane/support", spec.support, STYLE.support),
            ("world/plane/scale", spec.scale_bar, STYLE.scale_bar),
        ):
            if len(segments):
                rec.log(
                    path,
                    rr.LineStrips3D(list(segments), radii=style.radius(spec.length), colors=[style.color]),
                    static=True,
                )
        if len(spec.scale_bar):
            rec.log(
                "world/plane/scale/label",
                rr.Points3D([spec.scale_bar[0].mean(axis=0)], radii=0.0, labels=[spec.scale_label]),
                static=True,
            )
        if spec.rotating:
            rect = plane_rectangle(spec)
            rec.log(
                "world/plane/surface",
                rr.Boxes3D(
                    centers=[rect[:4].mean(axis=0)],
                    half_sizes=[
                        [
                            spec.plane_half_size[0],
                            STYLE.plane_thickness / 2 * spec.length,
                            (rect[0, 2] - rect[2, 2]) / 2,
                        ]
                    ],
                    colors=[STYLE.plane_color],
                    fill_mode="solid",
                ),
                static=True,
            )
        L = spec.length
        lines = [(s.path, STYLE.spring) for s in spec.springs] + [(d.path, STYLE.damper) for d in spec.dampers]
        lines.append((f"world/plane/trails/{spec.trail_body}", STYLE.trail))
        for path, style in lines:
            rec.log(path, rr.LineStrips3D.from_fields(colors=[style.color], radii=[style.radius(L)]), static=True)
        for load in spec.loads:
            rec.log(
                load.path, rr.Arrows3D.from_fields(colors=[STYLE.load.color], radii=[STYLE.load.radius(L)]), static=True
            )
        log_bodies(self._rec, self.spec)
        self._log_series_styles(rr)

    def _log_series_styles(self, rr) -> None:  # type: ignore[no-untyped-def]
        rec = self._rec
        for c in self.info.coordinates:
            value, rate = series_names(self.info, c)
            rec.log(f"plots/{c}/numeric", rr.SeriesLines(names=value, widths=1.5), static=True)
            rec.log(f"plots/{c}_dot/numeric", rr.SeriesLines(names=rate, widths=1.0), static=True)
            rec.log(f"phase/{c}/history", rr.LineStrips2D.from_fields(colors=[STYLE.phase_history.color],
                    radii=[-STYLE.phase_history.width]), static=True)  # fmt: skip
            rec.log(f"phase/{c}", rr.LineStrips2D.from_fields(colors=[STYLE.phase_recent.color],
                    radii=[-STYLE.phase_recent.width]), static=True)  # fmt: skip
        for name in self.info.state_names:
            if name not in self.info.coordinates and not name.endswith("_dot"):
                rec.log(f"plots/{name}/numeric", rr.SeriesLines(names=name), static=True)
        rec.log("plots/energy/numeric", rr.SeriesLines(names="energy"), static=True)
        overlay = self.info.extra.get("asymptotic")
        if overlay:
            label = overlay.get("label") or f"asymptotic, order {overlay['order']}"
            log_bodies(self._rec, self.spec, ghost=True)
            for c in self.info.coordinates:
                rec.log(
                    f"plots/{c}/asymptotic",
                    rr.SeriesLines(names=f"{c} ({label})", colors=[STYLE.asymptotic_series], widths=1.5),
                    static=True,
                )
                rec.log(
                    f"plots/{c}/error",
                    rr.SeriesLines(names=f"{c} error (asymptotic − numeric)", colors=[STYLE.error_series], widths=1.0),
                    static=True,
                )
            for mode in overlay["modes"]:
                rec.log(f"plots/amplitudes/{mode}", rr.SeriesLines(names=f"a[{mode}]"), static=True)
                rec.log(f"plots/phases/{mode}", rr.SeriesLines(names=f"β[{mode}]"), static=True)

    def write(self, piece: Piece) -> None:
        import rerun as rr

        rec, spec, info = self._rec, self.spec, self.info
        n = piece.t.size
        if n == 0:
            return
        self._unsynced += LAG_FACTOR * drawn_bytes(piece, self._drawn)
        ns = time_ns(piece.t).astype("timedelta64[ns]")
        steps = np.arange(piece.step0, piece.step0 + n)
        idx = [rr.TimeColumn("time", duration=ns), rr.TimeColumn("step", sequence=steps)]
        f = piece.frames
        if piece.extent is not None:
            self._extent = piece.extent
        if spec.rotating:
            rec.send_columns("world/plane", indexes=idx, columns=rr.Transform3D.columns(quaternion=f.plane_quat))
        rec.send_columns(
            "world/plane/pivot",
            indexes=idx,
            columns=rr.Transform3D.columns(
                translation=f.points["pivot"] if "pivot" in f.points else f.points["origin"]
            ),
        )
        for j, body in enumerate(spec.bodies):
            rec.send_columns(
                body.path,
                indexes=idx,
                columns=rr.Transform3D.columns(translation=f.body_pos[j], quaternion=f.body_quat[j]),
            )
        for k, name in enumerate(info.state_names):
            rec.send_columns(f"plots/{name}/numeric", indexes=idx, columns=rr.Scalars.columns(scalars=piece.y[:, k]))
        for k, name in enumerate(info.coordinates):
            if f"{name}_dot" not in info.state_names:
                rec.send_columns(
                    f"plots/{name}_dot/numeric", indexes=idx, columns=rr.Scalars.columns(scalars=piece.qd[:, k])
                )
        rec.send_columns("plots/energy/numeric", indexes=idx, columns=rr.Scalars.columns(scalars=piece.energy))
        for k, name in enumerate(info.excitations):
            rec.send_columns(
                f"plots/excitations/{name.replace(' ', '_')}",
                indexes=idx,
                columns=rr.Scalars.columns(scalars=piece.excitations[:, k]),
            )
        self._write_phase(rr, piece, ns, steps)
        if piece.overlay is not None:
            self._write_overlay(rr, piece.overlay, idx)
        if piece.display.size:
            self._write_display(rr, piece, ns, steps)

    def _write_phase(self, rr, piece: Piece, ns: np.ndarray, steps: np.ndarray) -> None:  # type: ignore[no-untyped-def]
        """Each phase plane as line segments: its last stretch bright (``phase/<c>``, between
        consecutive display samples) over the whole portrait so far, faint (``phase/<c>/history``,
        between every :data:`PHASE_HISTORY_EVERY`-th display sample: a record's cost)."""
        n, d = len(self.info.coordinates), piece.display
        if not d.size:
            return
        for layer, every in (("", 1), ("/history", PHASE_HISTORY_EVERY)):
            seen = self._phase_seen.get(layer, 0)
            pick = d[(np.arange(seen, seen + d.size) % every) == 0]
            self._phase_seen[layer] = seen + d.size
            if not pick.size:
                continue
            pts = np.stack([piece.y[pick, :n], piece.qd[pick, :n]], axis=-1)  # (D, n, 2)
            last = self._phase_last.get(layer)
            before = last if last is not None else pts[0]
            segments = np.stack([np.concatenate([before[None], pts[:-1]]), pts], axis=2)  # (D, n, 2 ends, 2)
            self._phase_last[layer] = pts[-1].copy()
            idx = [rr.TimeColumn("time", duration=ns[pick]), rr.TimeColumn("step", sequence=steps[pick])]
            ones = np.ones(pick.size, dtype=np.int32)
            for k, name in enumerate(self.info.coordinates):
                columns = rr.LineStrips2D.columns(strips=segments[:, k]).partition(ones)
                self._rec.send_columns(f"phase/{name}{layer}", indexes=idx, columns=columns)

    def _write_overlay(self, rr, ov: OverlayPiece, idx: list) -> None:  # type: ignore[no-untyped-def, type-arg]
        rec, spec, info = self._rec, self.spec, self.info
        for j, body in enumerate(spec.bodies):
            rec.send_columns(
                ghost_path(body.path),
                indexes=idx,
                columns=rr.Transform3D.columns(translation=ov.body_pos[j], quaternion=ov.body_quat[j]),
            )
        for k, name in enumerate(info.coordinates):
            rec.send_columns(f"plots/{name}/asymptotic", indexes=idx, columns=rr.Scalars.columns(scalars=ov.y[:, k]))
            rec.send_columns(f"plots/{name}/error", indexes=idx, columns=rr.Scalars.columns(scalars=ov.error[:, k]))
        for j, mode in enumerate(info.extra["asymptotic"]["modes"]):
            rec.send_columns(
                f"plots/amplitudes/{mode}", indexes=idx, columns=rr.Scalars.columns(scalars=ov.amplitudes[:, j])
            )
            rec.send_columns(f"plots/phases/{mode}", indexes=idx, columns=rr.Scalars.columns(scalars=ov.phases[:, j]))

    def _write_display(self, rr, piece: Piece, ns: np.ndarray, steps: np.ndarray) -> None:  # type: ignore[no-untyped-def]
        """Springs, dampers, trails and load arrows at the display samples."""
        rec, spec, f, d = self._rec, self.spec, piece.frames, piece.display
        didx = [rr.TimeColumn("time", duration=ns[d]), rr.TimeColumn("step", sequence=steps[d])]
        for damper, seg in zip(spec.dampers, damper_segments(spec, f, d)):
            strips = seg[:, DASHPOT_STRIPS]  # (N, 2 strips, 8 points, 3): two polylines, not eight segments
            rec.send_columns(
                damper.path,
                indexes=didx,
                columns=rr.LineStrips3D.columns(strips=strips.reshape(-1, strips.shape[2], 3)).partition(
                    np.full(d.size, strips.shape[1], dtype=np.int32)
                ),
            )
        for spring, coils in zip(spec.springs, spring_strips_many(spec, f, d)):
            rec.send_columns(
                spring.path,
                indexes=didx,
                columns=rr.LineStrips3D.columns(strips=np.asarray(coils)).partition(np.ones(d.size, dtype=np.int32)),
            )
        segments = trail_segments(piece)
        if segments:  # shown for TRAIL_SECONDS by the blueprint's visible time range
            sk = np.array([k for k, _ in segments])
            sidx = [rr.TimeColumn("time", duration=ns[sk]), rr.TimeColumn("step", sequence=steps[sk])]
            rec.send_columns(
                f"world/plane/trails/{spec.trail_body}",
                indexes=sidx,
                columns=rr.LineStrips3D.columns(strips=_strips([p for _, p in segments])).partition(
                    np.ones(sk.size, dtype=np.int32)
                ),
            )
        if piece.trail:
            tk = np.array(sorted(piece.trail))
            tidx = [rr.TimeColumn("time", duration=ns[tk]), rr.TimeColumn("step", sequence=steps[tk])]
            for j, load in enumerate(spec.loads):
                rec.send_columns(
                    load.path,
                    indexes=tidx,
                    columns=rr.Arrows3D.columns(origins=f.load_origin[j][tk], vectors=f.load_vector[j][tk]),
                )

    def event(self, t: float, level: str, text: str) -> None:
        import rerun as rr

        if self._rec is None:
            return
        self._rec.set_time("time", duration=np.timedelta64(int(time_ns(np.array([t]))[0]), "ns"))
        self._rec.log("events", rr.TextLog(text, level=level.upper()))

    def annotate(self, name: str, data: dict) -> None:  # type: ignore[type-arg]
        import rerun as rr

        if self._rec is not None:
            self._rec.send_property(name, rr.AnyValues(json=json.dumps(data)))

    def _flush(self, rec: Any = None) -> None:
        """``rec.flush()``; :class:`WriteFailed` if rerun's writer failed, or if the file stops
        growing for :data:`FLUSH_STALL` seconds before the flush is done."""
        rec = rec or self._rec
        path = self.path
        assert path is not None  # a file sink's
        size = -1
        while True:
            try:
                rec.flush(timeout_sec=FLUSH_STALL)
                return
            except RuntimeError as e:
                if "timed out" not in str(e):
                    raise WriteFailed(path, OSError(str(e).splitlines()[0] if str(e) else "flush failed")) from None
            grown = path.stat().st_size if path.exists() else 0
            if grown == size:
                raise WriteFailed(path, OSError(f"the Rerun file writer wrote nothing for {FLUSH_STALL:g} s"))
            size = grown

    def unsynced(self) -> int:
        return self._unsynced

    def sync(self) -> None:
        """Wait until rerun's writer thread has put every call so far in the file."""
        if self._rec is not None and self.path is not None:
            self._flush()
        self._unsynced = 0

    def close(self) -> None:
        """The layout (its eye on the whole run's extent, else on the machine at rest), then the
        file closed. The layout is written here only, not also at ``begin``: building it takes
        0.02–0.03 s of the writer's path that a first picture waits for, and every end of a
        writer closes here (the end of its input too, when the command was killed); only a writer
        killed itself leaves a file without it (the viewer's own layout then)."""
        if self._rec is not None:
            rec, self._rec = self._rec, None
            if self.path is None:  # live: the viewer keeps the user's layout; what was sent goes out
                try:
                    rec.flush(timeout_sec=LIVE_CLOSE)
                except RuntimeError:
                    pass  # the viewer is gone: nothing to lose that a file would hold
                finally:
                    rec.disconnect()
                return
            camera = framing(self._extent) if self._extent is not None else None
            rec.send_blueprint(blueprint(self.spec, self.info, camera), make_active=True, make_default=True)
            try:
                self._flush(rec)
            finally:
                rec.disconnect()
