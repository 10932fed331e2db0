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

import json
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..scene import (
    STYLE,
    Coils,
    SceneSpec,
    damper_segments,
    ghost_color,
    ghost_path,
    plane_rectangle,
    spring_coils_many,
)
from . import _wire
from ._protocol import TRAIL_SECONDS, Piece, RunInfo, time_ns, trail_segments
from ._wire import varint

EPOCH_NS = 946_684_800 * 1_000_000_000
"""2000-01-01T00:00:00Z: model time 0 in every MCAP file."""
CHUNK_SIZE = 256 * 1024
ZSTD_LEVEL = 1
STATE_SCHEMA = "pendviz.State"
TRAIL_LIFETIME_NS = int(TRAIL_SECONDS * 1e9)
"""How long a trail segment stays in Foxglove's 3D panel (3 model time units)."""


@lru_cache(maxsize=1)
def state_message_class() -> Any:
    """The ``pendviz.State`` protobuf message class, built at run time (no protoc step)."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    fdp = descriptor_pb2.FileDescriptorProto(name="pendviz/State.proto", package="pendviz", syntax="proto3")
    msg = fdp.message_type.add(name="State")
    F = descriptor_pb2.FieldDescriptorProto
    fields = [
        ("t", F.TYPE_DOUBLE, F.LABEL_OPTIONAL),
        ("step", F.TYPE_UINT64, F.LABEL_OPTIONAL),
        ("q", F.TYPE_DOUBLE, F.LABEL_REPEATED),
        ("qd", F.TYPE_DOUBLE, F.LABEL_REPEATED),
        ("y", F.TYPE_DOUBLE, F.LABEL_REPEATED),
        ("energy", F.TYPE_DOUBLE, F.LABEL_OPTIONAL),
        ("excitation", F.TYPE_DOUBLE, F.LABEL_REPEATED),
        ("overlay", F.TYPE_DOUBLE, F.LABEL_REPEATED),
    ]
    for number, (name, kind, label) in enumerate(fields, start=1):
        msg.field.add(name=name, number=number, type=kind, label=label)
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fdp)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(STATE_SCHEMA))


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


def _float32(values: np.ndarray) -> np.ndarray:
    """Display coordinates rounded to float32, the precision Rerun draws the same lines with:
    their doubles end in 29 zero bits, which zstd compresses in about half the time and space."""
    with np.errstate(over="ignore"):  # beyond float32's range (a diverging run): ±inf
        return np.asarray(values).astype(np.float32).astype(float)


def _point_segments(pts: np.ndarray) -> list[_wire.Segment]:
    """One ``LinePrimitive.points`` field (a ``Point3``, x y z in this order) per row of an
    (n, 3) array, rounded by :func:`_float32`."""
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
    from foxglove_schemas_protobuf.Point3_pb2 import Point3

    xyz = _wire.doubles(Point3.DESCRIPTOR, "xyz", _float32(pts))
    return _wire.nested(LinePrimitive.DESCRIPTOR, "points", xyz)


def _coil_column(coils: Coils) -> np.ndarray:
    """:func:`_points_column` of coils in their own frames, whose x, y are the same in every
    frame: one frame's bytes copied to every row and only z (each point's last 8 bytes) written."""
    count, n = coils.z.shape
    one = _point_segments(np.column_stack([coils.xy, np.zeros(n)]))
    template = np.frombuffer(_wire.table(one, n), dtype=np.uint8)
    width = _wire.size(one)
    rows = np.empty((count, template.size), dtype=np.uint8)
    rows[:] = template
    last = np.dtype({"names": ["z"], "formats": ["<f8"], "offsets": [width - 8], "itemsize": width})
    rows.reshape(-1).view(last)["z"] = _float32(coils.z).reshape(-1)
    return _wire.bytes_column(rows)


def _points_column(lines: np.ndarray) -> np.ndarray:
    """The wire bytes of ``LinePrimitive.points`` (repeated ``Point3``) of each line of an
    (lines, n, 3) array, as a per-row bytes segment (:func:`_point_segments`): encoded in one pass
    with numpy, where building each point through the message API costs ≈ 2 µs a point."""
    lines = np.asarray(lines, dtype=float)
    count, n = lines.shape[0], lines.shape[1]
    segments = _point_segments(lines.reshape(-1, 3))
    data = np.frombuffer(_wire.table(segments, count * n), dtype=np.uint8)
    return _wire.bytes_column(data.reshape(count, n * _wire.size(segments)))


def _points_fields(lines: list[np.ndarray]) -> list[bytes]:
    """As :func:`_points_column`, for lines of different lengths: the bytes of each."""
    lengths = [len(line) for line in lines]
    if not lengths:
        return []
    pts = np.concatenate([np.asarray(line, dtype=float).reshape(-1, 3) for line in lines])
    return _wire.runs(_point_segments(pts), lengths)


def _pose_segments(origin: np.ndarray, rotation: np.ndarray) -> list[_wire.Segment]:
    """``LinePrimitive.pose`` of each row: position (N, 3) and quaternion (N, 4), (x, y, z, w)."""
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
    from foxglove_schemas_protobuf.Pose_pb2 import Pose
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

    pose = [
        *_wire.nested(Pose.DESCRIPTOR, "position", _wire.doubles(Vector3.DESCRIPTOR, "xyz", origin)),
        *_wire.nested(Pose.DESCRIPTOR, "orientation", _wire.doubles(Quaternion.DESCRIPTOR, "xyzw", rotation)),
    ]
    return _wire.nested(LinePrimitive.DESCRIPTOR, "pose", pose)


def _transform_segments(
    parents: list[str], children: list[str], moving: list[tuple[Any, Any]], count: int
) -> list[list[_wire.Segment]]:
    """Per transform of a ``FrameTransforms`` message, the segments of its fields but the
    timestamp: frame ids, translation where the frame moves, rotation (identity where it only
    translates), for ``count`` samples."""
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

    tr = FrameTransform.DESCRIPTOR
    identity = np.tile([0.0, 0.0, 0.0, 1.0], (count, 1))
    out = []
    for parent, child, (pos, quat) in zip(parents, children, moving):
        segments: list[_wire.Segment] = [
            _wire.delimited(tr, "parent_frame_id", parent.encode()),
            _wire.delimited(tr, "child_frame_id", child.encode()),
        ]
        if pos is not None:
            segments += _wire.nested(
                tr, "translation", _wire.doubles(Vector3.DESCRIPTOR, "xyz", np.asarray(pos, dtype=float))
            )
        rotation = identity if quat is None else np.asarray(quat, dtype=float)
        segments += _wire.nested(tr, "rotation", _wire.doubles(Quaternion.DESCRIPTOR, "xyzw", rotation))
        out.append(segments)
    return out


def _frame_transforms(transforms: list[list[_wire.Segment]], stamps: _Stamps) -> list[bytes]:
    """Each sample's ``FrameTransforms`` bytes: the transforms of :func:`_transform_segments`,
    each stamped with the sample's time."""
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    def build(index: np.ndarray) -> list[_wire.Segment]:
        stamp = stamps.field(FrameTransform.DESCRIPTOR, index)
        out: list[_wire.Segment] = []
        for segments in transforms:
            out += _wire.nested(FrameTransforms.DESCRIPTOR, "transforms", [*_wire.take(segments, index), *stamp])
        return out

    return _wire.grouped_rows(stamps.keys, build)


class _Stamps:
    """``google.protobuf.Timestamp`` payloads of samples (integer ns since the Unix epoch), as
    varint columns; samples whose seconds and nanos have the same byte lengths share a layout
    (``keys``)."""

    def __init__(self, ns: np.ndarray) -> None:
        seconds, nanos = np.divmod(np.asarray(ns, dtype=np.int64), 1_000_000_000)
        self._seconds, self._nanos = _wire.varint_table(seconds), _wire.varint_table(nanos)
        self.keys = np.column_stack([self._seconds[1], self._nanos[1]])

    def __len__(self) -> int:
        return len(self.keys)

    def subset(self, index: Any) -> _Stamps:
        out = object.__new__(_Stamps)
        index = np.asarray(index, dtype=np.int64)
        out._seconds = (self._seconds[0][index], self._seconds[1][index])
        out._nanos = (self._nanos[0][index], self._nanos[1][index])
        out.keys = self.keys[index]
        return out

    def field(self, descriptor: Any, index: np.ndarray) -> list[_wire.Segment]:
        """The ``timestamp`` field of message ``descriptor`` for rows ``index`` (one layout)."""
        from google.protobuf.timestamp_pb2 import Timestamp

        ts = Timestamp.DESCRIPTOR
        payload = [
            _wire.key(ts, "seconds", _wire.VARINT),
            _wire.varint_column(*self._seconds, index),
            _wire.key(ts, "nanos", _wire.VARINT),
            _wire.varint_column(*self._nanos, index),
        ]
        return _wire.nested(descriptor, "timestamp", payload)


class _Line(NamedTuple):
    entity_id: str | None
    """``None``: the id is given per frame."""
    rgba: tuple[int, int, int, int]
    width: float
    kind: int
    """``LinePrimitive.Type``: 0 line strip, 2 line list."""
    posed: bool = False
    """The line's pose is given per frame (a spring's coil in its own frame)."""


class _LineEntities:
    """``SceneUpdate`` bytes of entities that each hold one line whose points change from frame to
    frame (springs, dampers, trail segments, load arrows), in the frame ``world/plane``: every
    constant part serialized once by the protobuf API; the timestamp, the points, the pose (posed
    lines) and the entity id (lines declared without one) laid out per frame with numpy.
    ``lifetime_ns`` > 0 gives every entity that lifetime (Foxglove drops it after)."""

    def __init__(self, su: Any, lines: list[_Line], lifetime_ns: int = 0) -> None:
        from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

        self._entity, self._update = su.SceneEntity.DESCRIPTOR, su.SceneUpdate.DESCRIPTOR
        self._lines = [_Line(*line) for line in lines]
        self._heads = []
        for line in self._lines:
            e = su.SceneEntity(frame_id="world/plane", frame_locked=True)
            if line.entity_id is not None:
                e.id = line.entity_id
            if lifetime_ns:
                e.lifetime.seconds, e.lifetime.nanos = divmod(lifetime_ns, 1_000_000_000)
            primitive = LinePrimitive(type=line.kind, thickness=line.width)
            if not line.posed:
                primitive.pose.orientation.w = 1.0
            McapSink._color(primitive.color, line.rgba)
            self._heads.append((e.SerializeToString(), primitive.SerializeToString()))

    def updates(
        self,
        stamps: _Stamps,
        points: list[np.ndarray | list[bytes]],
        poses: list[list[_wire.Segment]] | None = None,
        ids: list[list[str]] | None = None,
    ) -> list[bytes]:
        """One ``SceneUpdate`` per frame: ``stamps`` the frames' times, ``points[j]`` line j's
        encoded points in each frame (a :func:`_points_column`, or :func:`_points_fields` when
        their number varies), ``poses[j]`` the posed lines' :func:`_pose_segments` in order,
        ``ids[j]`` the entity ids of the lines declared without one, in order."""
        keys = [stamps.keys]
        keys += [np.array([len(p) for p in pts]) for pts in points if not isinstance(pts, np.ndarray)]
        encoded = [[i.encode() for i in line_ids] for line_ids in ids or []]
        keys += [np.array([len(i) for i in line_ids]) for line_ids in encoded]
        entity, update = self._entity, self._update
        id_key = _wire.key(entity, "id", _wire.LENGTH_DELIMITED)

        def build(index: np.ndarray) -> list[_wire.Segment]:
            stamp = stamps.field(entity, index)
            out: list[_wire.Segment] = []
            pose_iter, id_iter = iter(poses or []), iter(encoded)
            for (head, line_head), line, pts in zip(self._heads, self._lines, points):
                column = (
                    _wire.take([pts], index)[0]
                    if isinstance(pts, np.ndarray)
                    else _wire.bytes_column([pts[i] for i in index])
                )
                primitive = [line_head, *(_wire.take(next(pose_iter), index) if line.posed else []), column]
                body = [head, *stamp, *_wire.nested(entity, "lines", primitive)]
                if line.entity_id is None:
                    line_ids = next(id_iter)
                    body += [id_key + varint(len(line_ids[index[0]])), _wire.bytes_column([line_ids[i] for i in index])]
                out += _wire.nested(update, "entities", body)
            return out

        return _wire.grouped_rows(np.column_stack(keys), build)


def _state_rows(piece: Piece, ncoord: int, overlay: np.ndarray) -> list[bytes]:
    """Each sample's ``pendviz.State`` bytes (``step`` = ``piece.step0`` + its index)."""
    d = state_message_class().DESCRIPTOR
    y = np.asarray(piece.y, dtype=float)
    count = y.shape[0]
    segments = [
        *_wire.doubles(d, ["t"], piece.t[:, None]),
        *_wire.packed(d, "q", y[:, :ncoord]),
        *_wire.packed(d, "qd", np.asarray(piece.qd, dtype=float)),
        *_wire.packed(d, "y", y),
        *_wire.doubles(d, ["energy"], np.asarray(piece.energy, dtype=float)[:, None]),
        *_wire.packed(d, "excitation", np.asarray(piece.excitations, dtype=float).reshape(count, -1)),
        *_wire.packed(d, "overlay", overlay),
    ]
    steps = _wire.varint_table(np.arange(piece.step0, piece.step0 + count))
    step_key = _wire.key(d, "step", _wire.VARINT)
    return _wire.grouped_rows(
        steps[1], lambda index: [*_wire.take(segments, index), step_key, _wire.varint_column(*steps, index)]
    )


class McapSink:
    """Write a run to ``path`` (.mcap) through the Foxglove SDK's MCAP writer (Rust; about ten
    times the message rate of the pure-Python writer). Messages are protobuf, serialized here."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._writer: Any = None

    # --- setup ----------------------------------------------------------------------------
    def begin(self, spec: SceneSpec, info: RunInfo) -> None:
        import foxglove
        from foxglove.mcap import MCAPCompression, MCAPWriteOptions
        from mcap_protobuf.schema import build_file_descriptor_set

        ft, lg, su = _foxglove()
        self.spec, self.info = spec, info
        self._ft, self._lg, self._su = ft, lg, su
        self._springs = _LineEntities(
            su,
            [
                _Line(s.path, STYLE.spring.color, STYLE.spring.thickness(spec.length), 0, posed=True)
                for s in spec.springs
            ]
            + [_Line(d.path, STYLE.damper.color, STYLE.damper.thickness(spec.length), 2) for d in spec.dampers],
        )
        # Each trail segment is a separate entity that lives TRAIL_LIFETIME_NS: the 3D panel shows
        # the recent path.
        self._trail = _LineEntities(
            su, [_Line(None, STYLE.trail.color, STYLE.trail.thickness(spec.length), 0)], TRAIL_LIFETIME_NS
        )
        self._loads = _LineEntities(
            su, [_Line("world/plane/loads", STYLE.load.color, STYLE.load.thickness(spec.length), 2)]
        )
        context = foxglove.Context()
        self._context = context  # the channels close when their context is collected
        # zstd level 1: on these chunks (doubles) faster than the default level 3 and as small
        options = MCAPWriteOptions(
            compression=MCAPCompression.Zstd, compression_level=ZSTD_LEVEL, chunk_size=CHUNK_SIZE
        )
        self._writer = foxglove.open_mcap(str(self.path), allow_overwrite=True, writer_options=options, context=context)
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
                names = [f"{c} (asymptotic)" for c in info.state_names]
                names += [f"a[{m}]" for m in overlay["modes"]] + [f"beta[{m}]" for m in overlay["modes"]]
                meta["overlay"] = json.dumps(names)
            self._channels[topic] = foxglove.Channel(
                topic, schema=schema, message_encoding="protobuf", context=context, metadata=meta
            )
        self._writer.write_metadata(
            "pendviz",
            {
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
            },
        )
        t0 = float(info.solver.get("t0", 0.0))
        self._put("/scene", self._static_scene(t0), t0)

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
        msg.r, msg.g, msg.b, msg.a = (c / 255 for c in rgba)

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
                    prim = e.cubes.add() if s.kind == "box" else e.spheres.add()
                    prim.pose.position.x, prim.pose.position.y, prim.pose.position.z = s.center
                    prim.pose.orientation.w = 1.0
                    size = [2 * h for h in s.half_sizes] if s.kind == "box" else [2 * s.radius] * 3
                    prim.size.x, prim.size.y, prim.size.z = size
                    self._color(prim.color, color(s.color) if color else s.color)
                update.entities.append(e)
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
        stamps = _Stamps(ns_array)
        transforms = _frame_transforms(_transform_segments(parents, children, moving, piece.t.size), stamps)
        overlay = np.hstack([ov.y, ov.amplitudes, ov.phases]) if ov is not None else np.zeros((piece.t.size, 0))
        states = _state_rows(piece, len(info.coordinates), overlay)
        # Channel.base.log: the SDK's own call, without the wrapper's per-message type dispatch
        log_tf, log_state = self._channels["/tf"].base.log, self._channels["/state"].base.log
        for tf, state, ns in zip(transforms, states, ns_all):
            log_tf(tf, ns)
            log_state(state, ns)
        display = piece.display.tolist()
        springs: list[bytes] = []
        if spec.springs:
            coils = spring_coils_many(spec, f, piece.display)
            dashpots = [_points_column(d) for d in damper_segments(spec, f, piece.display)]
            springs = self._springs.updates(
                stamps.subset(piece.display),
                [*(_coil_column(c) for c in coils), *dashpots],
                poses=[_pose_segments(c.origin, c.rotation) for c in coils],
            )
        trail_frames = [k for k in display if k in piece.trail]
        pieces = trail_segments(piece)
        trail_keys = [k for k, _ in pieces]
        trail_ids = [f"world/plane/trails/{spec.trail_body}/{piece.step0 + k}" for k in trail_keys]
        trails = dict(
            zip(
                trail_keys,
                self._trail.updates(
                    stamps.subset(trail_keys), [_points_fields([p for _, p in pieces])], ids=[trail_ids]
                ),
            )
        )
        loads: dict[int, bytes] = {}
        if spec.loads and trail_frames:
            tk = np.array(trail_frames)
            ends = np.empty((tk.size, 2 * len(spec.loads), 3))  # LINE_LIST: one arrow a pair
            ends[:, 0::2] = f.load_origin[:, tk].transpose(1, 0, 2)
            ends[:, 1::2] = (f.load_origin[:, tk] + f.load_vector[:, tk]).transpose(1, 0, 2)
            loads = dict(zip(trail_frames, self._loads.updates(stamps.subset(tk), [_points_column(ends)])))
        log_springs, log_trails, log_loads = (self._channels[c].base.log for c in ("/springs", "/trails", "/loads"))
        for i, k in enumerate(display):
            ns = ns_all[k]
            if springs:
                log_springs(springs[i], ns)
            if k in trails:
                log_trails(trails[k], ns)
            if k in loads:
                log_loads(loads[k], ns)
        self._writer.flush()

    def event(self, t: float, level: str, text: str) -> None:
        if self._writer is None:
            return
        lg = self._lg
        msg = lg.Log(level=getattr(lg.Log, level.upper(), lg.Log.INFO), message=text, name="pendviz")
        self._stamp(msg.timestamp, t)
        self._put("/events", msg, t)

    def annotate(self, name: str, data: dict[str, Any]) -> None:
        if self._writer is not None:
            self._writer.write_metadata(f"pendviz.{name}", {"json": json.dumps(data)})

    def close(self) -> None:
        if self._writer is not None:
            w, self._writer = self._writer, None
            w.close()
