"""Encoding of the MCAP sink's messages as bytes, laid out for whole chunks with numpy: float32
points, poses, frame transforms, time stamps, scene entities of lines, and ``pendviz.State`` rows
(see :mod:`._wire` for the protobuf wire format)."""

from __future__ import annotations

from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from ..scene import Coils
from . import _wire
from ._protocol import Piece
from ._wire import varint

STATE_SCHEMA = "pendviz.State"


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


def set_color(msg: Any, rgba: tuple[int, int, int, int]) -> None:
    """A Foxglove ``Color`` from RGBA bytes."""
    msg.r, msg.g, msg.b, msg.a = (c / 255 for c in rgba)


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


def coil_column(coils: Coils) -> np.ndarray:
    """:func:`points_column` of coils in their own frames, whose x, y are the same in every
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


def points_column(lines: np.ndarray) -> np.ndarray:
    """The wire bytes of ``LinePrimitive.points`` (repeated ``Point3``) of each line of an
    (lines, n, 3) array, as a per-row bytes segment (:func:`_point_segments`): encoded in one pass
    with numpy, where building each point through the message API costs ≈ 2 µs a point."""
    lines = np.asarray(lines, dtype=float)
    count, n = lines.shape[0], lines.shape[1]
    segments = _point_segments(lines.reshape(-1, 3))
    data = np.frombuffer(_wire.table(segments, count * n), dtype=np.uint8)
    return _wire.bytes_column(data.reshape(count, n * _wire.size(segments)))


def points_fields(lines: list[np.ndarray]) -> list[bytes]:
    """As :func:`points_column`, for lines of different lengths: the bytes of each."""
    lengths = [len(line) for line in lines]
    if not lengths:
        return []
    pts = np.concatenate([np.asarray(line, dtype=float).reshape(-1, 3) for line in lines])
    return _wire.runs(_point_segments(pts), lengths)


def pose_segments(origin: np.ndarray, rotation: np.ndarray) -> list[_wire.Segment]:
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


def transform_segments(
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


def frame_transforms(transforms: list[list[_wire.Segment]], stamps: Stamps) -> list[bytes]:
    """Each sample's ``FrameTransforms`` bytes: the transforms of :func:`transform_segments`,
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


class Stamps:
    """``google.protobuf.Timestamp`` payloads of samples (integer ns since the Unix epoch), as
    varint columns; samples whose seconds and nanos have the same byte lengths share a layout
    (``keys``)."""

    def __init__(self, ns: np.ndarray) -> None:
        seconds, nanos = np.divmod(np.asarray(ns, dtype=np.int64), 1_000_000_000)
        self._seconds, self._nanos = _wire.varint_table(seconds), _wire.varint_table(nanos)
        self.keys = np.column_stack([self._seconds[1], self._nanos[1]])

    def __len__(self) -> int:
        return len(self.keys)

    def subset(self, index: Any) -> Stamps:
        out = object.__new__(Stamps)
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


class Line(NamedTuple):
    entity_id: str | None
    """``None``: the id is given per frame."""
    rgba: tuple[int, int, int, int]
    width: float
    kind: int
    """``LinePrimitive.Type``: 0 line strip, 2 line list."""
    posed: bool = False
    """The line's pose is given per frame (a spring's coil in its own frame)."""


class LineEntities:
    """``SceneUpdate`` bytes of entities that each hold one line whose points change from frame to
    frame (springs, dampers, trail segments, load arrows), in the frame ``world/plane``: every
    constant part serialized once by the protobuf API; the timestamp, the points, the pose (posed
    lines) and the entity id (lines declared without one) laid out per frame with numpy.
    ``lifetime_ns`` > 0 gives every entity that lifetime (Foxglove drops it after)."""

    def __init__(self, su: Any, lines: list[Line], lifetime_ns: int = 0) -> None:
        from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

        self._entity, self._update = su.SceneEntity.DESCRIPTOR, su.SceneUpdate.DESCRIPTOR
        self._lines = [Line(*line) for line in lines]
        self._heads = []
        for line in self._lines:
            e = su.SceneEntity(frame_id="world/plane", frame_locked=True)
            if line.entity_id is not None:
                e.id = line.entity_id
            if lifetime_ns:
                e.lifetime.seconds, e.lifetime.nanos = divmod(lifetime_ns, 1_000_000_000)
            primitive = LinePrimitive(type=line.kind, thickness=line.width)  # pyright: ignore[reportArgumentType]  (protobuf enum as int)
            if not line.posed:
                primitive.pose.orientation.w = 1.0
            set_color(primitive.color, line.rgba)
            self._heads.append((e.SerializeToString(), primitive.SerializeToString()))

    def updates(
        self,
        stamps: Stamps,
        points: list[np.ndarray | list[bytes]],
        poses: list[list[_wire.Segment]] | None = None,
        ids: list[list[str]] | None = None,
    ) -> list[bytes]:
        """One ``SceneUpdate`` per frame: ``stamps`` the frames' times, ``points[j]`` line j's
        encoded points in each frame (a :func:`points_column`, or :func:`points_fields` when
        their number varies), ``poses[j]`` the posed lines' :func:`pose_segments` in order,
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


def state_rows(piece: Piece, ncoord: int, overlay: np.ndarray) -> list[bytes]:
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
