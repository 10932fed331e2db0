"""MCAP sink (Foxglove conventions): static ``foxglove.SceneUpdate`` shapes frame-locked to frames
moved by ``foxglove.FrameTransforms`` at the full rate; springs, trails and load arrows as scene
updates at the display rate; a ``/state`` channel (``pendviz.State``, protobuf) with t, q, q', the
state, the energy and the excitations; ``foxglove.Log`` events; a ``pendviz`` metadata record.
log_time = publish_time = :data:`EPOCH_NS` + model time (ns); zstd chunks of at most 256 KiB.
With an asymptotic overlay: ``State.overlay`` holds the approximate state (the state layout),
then the modal amplitudes and phases (names in the ``/state`` channel's ``overlay`` metadata);
ghost bodies are translucent copies in the frames ``world/plane/ghost/<body>``; the accuracy
report is the metadata record ``pendviz.accuracy``.
"""

from __future__ import annotations

import contextlib
import io
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..scene import (
    STYLE,
    Extent,
    LineStyle,
    SceneSpec,
    Shape,
    damper_segments,
    framing,
    ghost_color,
    ghost_path,
    plane_rectangle,
    spring_coils_many,
)
from ._file import CheckedFile, quiet_foxglove_write_errors
from ._foxglove_layout import foxglove_layout
from ._live import FoxgloveServer
from ._mcap_encoding import (
    Line,
    LineEntities,
    Stamps,
    coil_column,
    frame_transforms,
    points_column,
    points_fields,
    pose_segments,
    set_color,
    state_message_class,
    state_rows,
    transform_segments,
)
from ._protocol import TRAIL_SECONDS, Piece, RunInfo, time_ns, trail_segments

EPOCH_NS = 946_684_800 * 1_000_000_000
"""2000-01-01T00:00:00Z: model time 0 in every MCAP file."""
CHUNK_SIZE = 256 * 1024
ZSTD_LEVEL = 1
FLUSH_SAMPLES = 256
FLUSH_SECONDS = 1.0
"""Each piece's messages are flushed to the file (a killed writer keeps them) when it holds this
many samples, else at most once this many wall seconds (a live stream's thirtieth-of-a-second pieces)."""
TRAIL_LIFETIME_NS = int(TRAIL_SECONDS * 1e9)
"""How long a trail segment stays in Foxglove's 3D panel (3 model time units)."""


def _foxglove() -> Any:
    from types import SimpleNamespace

    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from foxglove_schemas_protobuf.Log_pb2 import Log
    from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    ft = SimpleNamespace(FrameTransforms=FrameTransforms)
    lg = SimpleNamespace(Log=Log)
    su = SimpleNamespace(SceneUpdate=SceneUpdate, SceneEntity=SceneEntity)
    return ft, lg, su


def _metadata(info: RunInfo) -> dict[str, str]:
    """The ``pendviz`` metadata record: the run's description as strings (JSON where structured)."""
    return {
        "model": info.model_id,
        "title": info.title,
        "version": info.version,
        "time_unit": info.time_unit,
        "parameters": json.dumps(info.parameters),
        "initial_state": json.dumps(list(info.initial_state)),
        "solver": json.dumps(info.solver),
        "state_names": json.dumps(list(info.state_names)),
        "coordinates": json.dumps(list(info.coordinates)),
        "excitations": json.dumps(list(info.excitations)),
        "epoch_ns": str(EPOCH_NS),
        "extra": json.dumps(info.extra),
    }


class McapSink:
    """Write a run to ``path`` (.mcap) through the Foxglove SDK's MCAP writer (Rust; about ten
    times the message rate of the pure-Python writer) and/or, with ``live``, to the clients of a
    Foxglove WebSocket server: one set of channels feeds both, so the live topics and schemas are
    the file's. Messages are protobuf, serialized here.

    Parameters
    ----------
    path : Path or None
        The .mcap to write; None for a live stream only.
    live : FoxgloveServer, optional
        A server whose clients receive the same messages as they are written.
    """

    def __init__(self, path: Path | None, *, live: FoxgloveServer | None = None) -> None:
        if path is None and live is None:
            raise ValueError("an MCAP sink needs a path or a live server")
        self.path = Path(path) if path is not None else None
        self._live = live
        self._flushed = 0.0
        self._writer: Any = None
        self._file: CheckedFile | None = None
        self._extent: Extent | None = None
        self._layout: str | None = None

    # --- setup ----------------------------------------------------------------------------
    def begin(self, spec: SceneSpec, info: RunInfo) -> None:
        import foxglove

        ft, lg, su = _foxglove()
        self.spec, self.info = spec, info
        self._ft, self._lg, self._su = ft, lg, su
        self._springs = LineEntities(
            su,
            [Line(s.path, STYLE.spring.color, STYLE.spring.thickness(spec.length), 0, posed=True) for s in spec.springs]
            + [Line(d.path, STYLE.damper.color, STYLE.damper.thickness(spec.length), 2) for d in spec.dampers],
        )
        # Each trail segment is a separate entity that lives TRAIL_LIFETIME_NS: the 3D panel shows
        # the recent path.
        self._trail = LineEntities(
            su, [Line(None, STYLE.trail.color, STYLE.trail.thickness(spec.length), 0)], TRAIL_LIFETIME_NS
        )
        self._loads = LineEntities(
            su, [Line("world/plane/loads", STYLE.load.color, STYLE.load.thickness(spec.length), 2)]
        )
        self._open(foxglove, info)
        if self._writer is not None:
            self._writer.write_metadata("pendviz", _metadata(info))
        t0 = float(info.solver.get("t0", 0.0))
        self._put("/scene", self._static_scene(t0), t0)

    def _open(self, foxglove: Any, info: RunInfo) -> None:
        """The writer and its channels, each with its schema (``/state`` also with the state's
        names and the overlay's)."""
        from foxglove.mcap import MCAPCompression, MCAPWriteOptions
        from mcap_protobuf.schema import build_file_descriptor_set

        ft, lg, su = self._ft, self._lg, self._su
        context = self._live.context if self._live is not None else foxglove.Context()
        self._context = context  # the channels close when their context is collected
        if self.path is not None:
            # zstd level 1: on these chunks (doubles) faster than the default level 3 and as small
            options = MCAPWriteOptions(
                compression=MCAPCompression.Zstd, compression_level=ZSTD_LEVEL, chunk_size=CHUNK_SIZE
            )
            quiet_foxglove_write_errors()
            self._file = CheckedFile(self.path)
            self._writer = foxglove.open_mcap(self._file, writer_options=options, context=context)
        self._channels: dict[str, Any] = {}
        for topic, cls in (
            ("/tf", ft.FrameTransforms),
            ("/scene", su.SceneUpdate),
            ("/springs", su.SceneUpdate),
            ("/trails", su.SceneUpdate),
            ("/loads", su.SceneUpdate),
            ("/events", lg.Log),
            ("/state", state_message_class()),
        ):
            schema = foxglove.Schema(
                name=cls.DESCRIPTOR.full_name,
                encoding="protobuf",
                data=build_file_descriptor_set(cls).SerializeToString(),
            )
            meta = (
                {
                    "names": json.dumps(list(info.state_names)),
                    "coordinates": json.dumps(list(info.coordinates)),
                    "excitations": json.dumps(list(info.excitations)),
                }
                if topic == "/state"
                else {}
            )
            overlay = info.extra.get("asymptotic")
            if topic == "/state" and overlay:
                names = [f"{c} ({overlay.get('label', 'asymptotic')})" for c in info.state_names]
                names += [f"a[{m}]" for m in overlay["modes"]] + [f"beta[{m}]" for m in overlay["modes"]]
                meta["overlay"] = json.dumps(names)
            self._channels[topic] = foxglove.Channel(
                topic, schema=schema, message_encoding="protobuf", context=context, metadata=meta
            )

    def _stamp(self, msg: Any, t: float) -> None:
        ns = EPOCH_NS + int(time_ns(np.array([t]))[0])
        msg.seconds, msg.nanos = divmod(ns, 1_000_000_000)

    def _put(self, topic: str, message: Any, t: float, ns: int | None = None) -> None:
        if ns is None:
            ns = EPOCH_NS + int(time_ns(np.array([t]))[0])
        self._channels[topic].log(message.SerializeToString(), log_time=ns)

    def _entity(self, su: Any, t: float, frame: str, entity_id: str) -> Any:
        e = su.SceneEntity(frame_id=frame, id=entity_id, frame_locked=True)
        self._stamp(e.timestamp, t)
        return e

    @staticmethod
    def _color(msg: Any, rgba: tuple[int, int, int, int]) -> None:
        set_color(msg, rgba)

    def _shape(self, entity: Any, s: Shape, rgba: tuple[int, int, int, int]) -> None:
        """One body shape as Foxglove primitives: a cube, a sphere, or a capsule's cylinder (along
        z, as Foxglove's) and its two caps."""
        parts: list[tuple[Any, tuple[float, float, float], list[float]]] = []
        if s.kind == "box":
            parts.append((entity.cubes, s.center, [2 * h for h in s.half_sizes]))
        elif s.kind == "capsule":
            parts.append((entity.cylinders, s.center, [2 * s.radius, 2 * s.radius, 2 * s.half_sizes[2]]))
            parts += [(entity.spheres, end, [2 * s.radius] * 3) for end in s.ends]
        else:
            parts.append((entity.spheres, s.center, [2 * s.radius] * 3))
        for primitives, center, size in parts:
            prim = primitives.add()
            prim.pose.position.x, prim.pose.position.y, prim.pose.position.z = center
            prim.pose.orientation.w = 1.0
            prim.size.x, prim.size.y, prim.size.z = size
            self._color(prim.color, rgba)

    def _segments(self, t: float, entity_id: str, segments: np.ndarray, style: LineStyle) -> Any:
        """A static entity of line segments in the plane frame (Foxglove's LINE_LIST)."""
        e = self._entity(self._su, t, "world/plane", entity_id)
        line = e.lines.add(type=2, thickness=style.thickness(self.spec.length))  # LINE_LIST
        line.pose.orientation.w = 1.0
        for p in np.asarray(segments, dtype=float).reshape(-1, 3):
            pt = line.points.add()
            pt.x, pt.y, pt.z = (float(v) for v in p)
        self._color(line.color, style.color)
        return e

    def _static_scene(self, t: float) -> Any:
        su, spec = self._su, self.spec
        update = su.SceneUpdate()
        ghosts = bool(self.info.extra.get("asymptotic"))
        for body in spec.bodies:
            for path, color in (
                ((body.path, None), (ghost_path(body.path), ghost_color)) if ghosts else ((body.path, None),)
            ):
                e = self._entity(su, t, path, path)
                for s in body.shapes:
                    self._shape(e, s, color(s.color) if color else s.color)
                update.entities.append(e)
        for name, segments, style in (
            ("support", spec.support, STYLE.support),
            ("scale", spec.scale_bar, STYLE.scale_bar),
        ):
            if len(segments):
                update.entities.append(self._segments(t, f"world/plane/{name}", segments, style))
        if len(spec.scale_bar):
            label = update.entities[-1].texts.add(text=spec.scale_label, billboard=True, font_size=14.0)
            label.pose.orientation.w = 1.0
            label.pose.position.x, label.pose.position.y, label.pose.position.z = spec.scale_bar[0].mean(axis=0)
            label.pose.position.z -= 0.08 * spec.length
            self._color(label.color, STYLE.scale_bar.color)
        path = self._entity(su, t, "world/plane", "world/plane/paths/pivot")
        line = path.lines.add(type=0, thickness=STYLE.pivot_path.thickness(spec.length))  # LINE_STRIP
        line.pose.orientation.w = 1.0
        for p in spec.pivot_path:
            pt = line.points.add()
            pt.x, pt.y, pt.z = (float(v) for v in p)
        self._color(line.color, STYLE.pivot_path.color)
        update.entities.append(path)
        marker = self._entity(su, t, "world/plane/pivot", "world/plane/pivot/marker")
        sphere = marker.spheres.add()
        sphere.pose.orientation.w = 1.0
        sphere.size.x = sphere.size.y = sphere.size.z = 2 * STYLE.pivot_marker_radius * spec.length
        self._color(sphere.color, STYLE.pivot_marker_color)
        update.entities.append(marker)
        if spec.rotating:
            rect = plane_rectangle(spec)
            surf = self._entity(su, t, "world/plane", "world/plane/surface")
            cube = surf.cubes.add()
            c = rect[:4].mean(axis=0)
            cube.pose.position.x, cube.pose.position.y, cube.pose.position.z = (float(v) for v in c)
            cube.pose.orientation.w = 1.0
            cube.size.x, cube.size.y, cube.size.z = (
                2 * spec.plane_half_size[0],
                STYLE.plane_thickness * spec.length,
                float(rect[0, 2] - rect[2, 2]),
            )
            self._color(cube.color, STYLE.plane_color)
            update.entities.append(surf)
        return update

    # --- streaming --------------------------------------------------------------------------
    def write(self, piece: Piece) -> None:
        """Write the piece; :class:`WriteFailed` when the file could not take it."""
        self._check()
        if self._live is not None and self._live.listener.scene_wanted.is_set() and piece.t.size:
            self._live.listener.scene_wanted.clear()  # a client subscribed since: it gets the bodies
            t = float(piece.t[0])
            self._put("/scene", self._static_scene(t), t)
        self._write(piece)
        self._check()
        if piece.extent is not None:
            self._extent = piece.extent

    def layout(self) -> str | None:
        """The Foxglove layout of the run written (:func:`foxglove_layout`), its 3D camera on the
        machine over the whole run; None before any sample. Made once, at ``close`` (while a
        writer in another process may still be writing)."""
        if self._extent is None:
            return None
        if self._layout is None:
            self._layout = foxglove_layout(self.info, framing(self._extent))
        return self._layout

    def _check(self) -> None:
        if self._file is not None:
            self._file.check()

    def _write(self, piece: Piece) -> None:
        spec, info = self.spec, self.info
        f = piece.frames
        ns_array = EPOCH_NS + time_ns(piece.t)
        ns_all = ns_array.tolist()
        pivot = f.points["pivot"] if "pivot" in f.points else f.points["origin"]
        moving = [(None, f.plane_quat), (pivot, None)]
        moving += [(f.body_pos[j], f.body_quat[j]) for j in range(len(spec.bodies))]
        ov = piece.overlay
        if ov is not None:
            moving += [(ov.body_pos[j], ov.body_quat[j]) for j in range(len(spec.bodies))]
        children = ["world/plane", "world/plane/pivot"] + [b.path for b in spec.bodies]
        if ov is not None:
            children += [ghost_path(b.path) for b in spec.bodies]
        parents = ["world"] + ["world/plane"] * (len(children) - 1)
        stamps = Stamps(ns_array)
        transforms = frame_transforms(transform_segments(parents, children, moving, piece.t.size), stamps)
        overlay = np.hstack([ov.y, ov.amplitudes, ov.phases]) if ov is not None else np.zeros((piece.t.size, 0))
        states = state_rows(piece, len(info.coordinates), overlay)
        # Channel.base.log: the SDK's own call, without the wrapper's per-message type dispatch
        log_tf, log_state = self._channels["/tf"].base.log, self._channels["/state"].base.log
        for tf, state, ns in zip(transforms, states, ns_all):
            log_tf(tf, ns)
            log_state(state, ns)
        display = piece.display.tolist()
        springs: list[bytes] = []
        if spec.springs:
            coils = spring_coils_many(spec, f, piece.display)
            dashpots = [points_column(d) for d in damper_segments(spec, f, piece.display)]
            springs = self._springs.updates(
                stamps.subset(piece.display),
                [*(coil_column(c) for c in coils), *dashpots],
                poses=[pose_segments(c.origin, c.rotation) for c in coils],
            )
        trail_frames = [k for k in display if k in piece.trail]
        pieces = trail_segments(piece)
        trail_keys = [k for k, _ in pieces]
        trail_ids = [f"world/plane/trails/{spec.trail_body}/{piece.step0 + k}" for k in trail_keys]
        trails = dict(
            zip(
                trail_keys,
                self._trail.updates(
                    stamps.subset(trail_keys), [points_fields([p for _, p in pieces])], ids=[trail_ids]
                ),
            )
        )
        loads: dict[int, bytes] = {}
        if spec.loads and trail_frames:
            tk = np.array(trail_frames)
            ends = np.empty((tk.size, 2 * len(spec.loads), 3))  # LINE_LIST: one arrow a pair
            ends[:, 0::2] = f.load_origin[:, tk].transpose(1, 0, 2)
            ends[:, 1::2] = (f.load_origin[:, tk] + f.load_vector[:, tk]).transpose(1, 0, 2)
            loads = dict(zip(trail_frames, self._loads.updates(stamps.subset(tk), [points_column(ends)])))
        log_springs, log_trails, log_loads = (self._channels[c].base.log for c in ("/springs", "/trails", "/loads"))
        for i, k in enumerate(display):
            ns = ns_all[k]
            if springs:
                log_springs(springs[i], ns)
            if k in trails:
                log_trails(trails[k], ns)
            if k in loads:
                log_loads(loads[k], ns)
        if self._writer is None:
            return
        if piece.t.size < FLUSH_SAMPLES and time.monotonic() - self._flushed < FLUSH_SECONDS:
            return  # a live stream's small pieces: one chunk a second compresses, one a piece does not
        self._flushed = time.monotonic()
        try:
            self._writer.flush()
        except RuntimeError:  # the file failed: _check() raises its error
            self._check()
            raise

    def event(self, t: float, level: str, text: str) -> None:
        if not hasattr(self, "_channels") or (self._file is not None and self._file.failed):
            return
        lg = self._lg
        msg = lg.Log(level=getattr(lg.Log, level.upper(), lg.Log.INFO), message=text, name="pendviz")
        self._stamp(msg.timestamp, t)
        self._put("/events", msg, t)

    def annotate(self, name: str, data: dict[str, Any]) -> None:
        if self._writer is not None and not (self._file is not None and self._file.failed):
            self._writer.write_metadata(f"pendviz.{name}", {"json": json.dumps(data)})

    def unsynced(self) -> int:
        """At most the open chunk (:data:`CHUNK_SIZE`) and the file's buffer are not in the file."""
        return CHUNK_SIZE + io.DEFAULT_BUFFER_SIZE if self._writer is not None else 0

    def sync(self) -> None:
        """Put the buffered bytes in the file (the MCAP writer keeps at most its open chunk,
        256 KiB, to itself)."""
        if self._writer is not None and self._file is not None and not self._file.failed:
            with contextlib.suppress(OSError):
                self._file.flush()
            self._check()

    def close(self) -> None:
        """Finish the file (its summary and footer); after a write failure only close it (it holds
        the complete chunks written before, which a reader recovers)."""
        file = self._file
        if self._writer is not None and file is not None:
            w, self._writer = self._writer, None
            if file.failed is None:
                with contextlib.suppress(RuntimeError):  # the summary could not be written: check() says why
                    w.close()
            file.close()
        if file is not None:
            file.check()
            self.layout()
