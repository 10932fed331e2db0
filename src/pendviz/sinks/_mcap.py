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
from typing import Any

import numpy as np

from ..scene import SceneSpec, damper_segments, ghost_color, ghost_path, plane_rectangle, spring_strips_many
from . import _wire
from ._protocol import TRAIL_SECONDS, Piece, RunInfo, time_ns, trail_segments
from ._wire import varint

EPOCH_NS = 946_684_800 * 1_000_000_000
"""2000-01-01T00:00:00Z: model time 0 in every MCAP file."""
CHUNK_SIZE = 256 * 1024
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
    fields = [("t", F.TYPE_DOUBLE, F.LABEL_OPTIONAL), ("step", F.TYPE_UINT64, F.LABEL_OPTIONAL),
              ("q", F.TYPE_DOUBLE, F.LABEL_REPEATED), ("qd", F.TYPE_DOUBLE, F.LABEL_REPEATED),
              ("y", F.TYPE_DOUBLE, F.LABEL_REPEATED), ("energy", F.TYPE_DOUBLE, F.LABEL_OPTIONAL),
              ("excitation", F.TYPE_DOUBLE, F.LABEL_REPEATED), ("overlay", F.TYPE_DOUBLE, F.LABEL_REPEATED)]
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


def _points_fields(lines: Any) -> list[bytes]:
    """The wire bytes of ``LinePrimitive.points`` (repeated ``Point3``) for each line of an
    (lines, n, 3) array or a list of (n_i, 3) arrays, encoded in one pass and merged into a line
    by protobuf's own parser: building each point through the message API costs ≈ 2 µs a point,
    most of a spring's update."""
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
    from foxglove_schemas_protobuf.Point3_pb2 import Point3

    if isinstance(lines, np.ndarray):
        lengths = [lines.shape[1]] * lines.shape[0]
        pts = lines.astype(float, copy=False).reshape(-1, 3)
    else:
        lengths = [len(line) for line in lines]
        pts = np.concatenate([np.asarray(line, dtype=float).reshape(-1, 3) for line in lines]) if lengths else np.zeros((0, 3))
    xyz = _wire.doubles(Point3.DESCRIPTOR, "xyz", pts)
    field = _wire.key(LinePrimitive.DESCRIPTOR, "points", _wire.LENGTH_DELIMITED) + varint(_wire.size(xyz))
    return _wire.runs([field, *xyz], lengths)


def _transform_rows(parents: list[str], children: list[str], moving: list[tuple[Any, Any]],
                    count: int) -> list[tuple[int, list[bytes]]]:
    """Per transform of a ``FrameTransforms`` message: the length of its fixed part and each
    sample's fixed bytes (frame ids, translation where the frame moves, rotation, identity where
    it only translates). The timestamp field goes after them (a parser accepts fields in any
    order), the transform's tag and length before."""
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

    tr = FrameTransform.DESCRIPTOR
    identity = np.tile([0.0, 0.0, 0.0, 1.0], (count, 1))
    out = []
    for parent, child, (pos, quat) in zip(parents, children, moving):
        segments: list[_wire.Segment] = [_wire.delimited(tr, "parent_frame_id", parent.encode()),
                                         _wire.delimited(tr, "child_frame_id", child.encode())]
        if pos is not None:
            xyz = _wire.doubles(Vector3.DESCRIPTOR, "xyz", np.asarray(pos, dtype=float))
            segments += [_wire.key(tr, "translation", _wire.LENGTH_DELIMITED) + varint(_wire.size(xyz)), *xyz]
        xyzw = _wire.doubles(Quaternion.DESCRIPTOR, "xyzw", identity if quat is None else np.asarray(quat, dtype=float))
        segments += [_wire.key(tr, "rotation", _wire.LENGTH_DELIMITED) + varint(_wire.size(xyzw)), *xyzw]
        out.append((_wire.size(segments), _wire.rows(segments, count)))
    return out


def _timestamp_payloads(ns: np.ndarray) -> list[bytes]:
    """``google.protobuf.Timestamp`` messages of integer nanoseconds since the Unix epoch."""
    from google.protobuf.timestamp_pb2 import Timestamp

    ts = Timestamp.DESCRIPTOR
    seconds, nanos = np.divmod(np.asarray(ns, dtype=np.int64), 1_000_000_000)
    k_s, k_n = _wire.key(ts, "seconds", _wire.VARINT), _wire.key(ts, "nanos", _wire.VARINT)
    return [k_s + s + k_n + n for s, n in zip(_wire.varints(seconds), _wire.varints(nanos))]


def _timestamp_field(payload: bytes) -> bytes:
    """``FrameTransform.timestamp`` as a field."""
    return _timestamp_key() + varint(len(payload)) + payload


@lru_cache(maxsize=1)
def _timestamp_key() -> bytes:
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform

    return _wire.key(FrameTransform.DESCRIPTOR, "timestamp", _wire.LENGTH_DELIMITED)


class _LineEntities:
    """``SceneUpdate`` bytes of entities that each hold one line whose points change from frame to
    frame (springs, dampers, trail segments, load arrows): every constant part serialized once by
    the protobuf API, the timestamp, the points (from :func:`_points_fields`) and, for lines
    declared without an id, the entity id joined in per frame. ``lifetime_ns`` > 0 gives every
    entity that lifetime (Foxglove drops it after)."""

    def __init__(self, su: Any, lines: list[tuple[str | None, tuple[int, int, int, int], float, int]],
                 lifetime_ns: int = 0) -> None:
        from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

        entity, update = su.SceneEntity.DESCRIPTOR, su.SceneUpdate.DESCRIPTOR
        self._entity_key = _wire.key(update, "entities", _wire.LENGTH_DELIMITED)
        self._line_key = _wire.key(entity, "lines", _wire.LENGTH_DELIMITED)
        self._id = lambda entity_id: _wire.delimited(entity, "id", entity_id.encode())
        self._heads = []
        for entity_id, rgba, width, kind in lines:
            e = su.SceneEntity(frame_id="world/plane", frame_locked=True)
            if entity_id is not None:
                e.id = entity_id
            if lifetime_ns:
                e.lifetime.seconds, e.lifetime.nanos = divmod(lifetime_ns, 1_000_000_000)
            line = LinePrimitive(type=kind, thickness=width)
            line.pose.orientation.w = 1.0
            McapSink._color(line.color, rgba)
            self._heads.append((e.SerializeToString(), line.SerializeToString()))
        self._stamp_key = _wire.key(entity, "timestamp", _wire.LENGTH_DELIMITED)

    def updates(self, stamps: list[bytes], points: list[list[bytes]], ids: list[list[str]] | None = None) -> list[bytes]:
        """One ``SceneUpdate`` per frame of a chunk: ``stamps`` the frames' Timestamp messages,
        ``points[j][i]`` line j's encoded points in frame i, ``ids[j][i]`` (for lines declared
        without an id) its entity id."""
        stamp_fields = [self._stamp_key + varint(len(s)) + s for s in stamps]
        entities = []
        for j, (head, line_head) in enumerate(self._heads):
            line_key = self._line_key
            bodies = [head + stamp + line_key + varint(len(line_head) + len(pts)) + line_head + pts
                      for stamp, pts in zip(stamp_fields, points[j])]
            if ids is not None:
                bodies = [body + self._id(entity_id) for body, entity_id in zip(bodies, ids[j])]
            entity_key = self._entity_key
            entities.append([entity_key + varint(len(body)) + body for body in bodies])
        return [b"".join(frame) for frame in zip(*entities)]


def _state_rows(piece: Piece, ncoord: int, overlay: np.ndarray) -> list[bytes]:
    """Each sample's ``pendviz.State`` bytes but its ``step`` (a varint, appended per sample)."""
    d = state_message_class().DESCRIPTOR
    y = np.asarray(piece.y, dtype=float)
    segments = [*_wire.doubles(d, ["t"], piece.t[:, None]), *_wire.packed(d, "q", y[:, :ncoord]),
                *_wire.packed(d, "qd", np.asarray(piece.qd, dtype=float)), *_wire.packed(d, "y", y),
                *_wire.doubles(d, ["energy"], np.asarray(piece.energy, dtype=float)[:, None]),
                *_wire.packed(d, "excitation", np.asarray(piece.excitations, dtype=float).reshape(y.shape[0], -1)),
                *_wire.packed(d, "overlay", overlay)]
    return _wire.rows(segments, y.shape[0])


@lru_cache(maxsize=1)
def _step_key() -> bytes:
    return _wire.key(state_message_class().DESCRIPTOR, "step", _wire.VARINT)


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
        self._springs = _LineEntities(su, [(s.path, (230, 230, 230, 255), 0.006 * spec.length, 0) for s in spec.springs]
                                      + [(d.path, (120, 120, 140, 255), 0.012 * spec.length, 2) for d in spec.dampers])
        # Each trail segment is a separate entity that lives TRAIL_LIFETIME_NS: the 3D panel shows
        # the recent path.
        self._trail = _LineEntities(su, [(None, (255, 120, 80, 255), 0.003 * spec.length, 0)], TRAIL_LIFETIME_NS)
        self._loads = _LineEntities(su, [("world/plane/loads", (80, 200, 120, 255), 0.01 * spec.length, 2)])
        context = foxglove.Context()
        self._context = context  # the channels close when their context is collected
        options = MCAPWriteOptions(compression=MCAPCompression.Zstd, chunk_size=CHUNK_SIZE)
        self._writer = foxglove.open_mcap(str(self.path), allow_overwrite=True, writer_options=options, context=context)
        self._channels: dict[str, Any] = {}
        for topic, cls in (("/tf", ft.FrameTransforms), ("/scene", su.SceneUpdate), ("/springs", su.SceneUpdate),
                           ("/trails", su.SceneUpdate), ("/loads", su.SceneUpdate), ("/events", lg.Log),
                           ("/state", state_message_class())):
            schema = foxglove.Schema(name=cls.DESCRIPTOR.full_name, encoding="protobuf",
                                     data=build_file_descriptor_set(cls).SerializeToString())
            meta = {"names": json.dumps(list(info.state_names)), "coordinates": json.dumps(list(info.coordinates)),
                    "excitations": json.dumps(list(info.excitations))} if topic == "/state" else {}
            overlay = info.extra.get("asymptotic")
            if topic == "/state" and overlay:
                names = [f"{c} (asymptotic)" for c in info.state_names]
                names += [f"a[{m}]" for m in overlay["modes"]] + [f"beta[{m}]" for m in overlay["modes"]]
                meta["overlay"] = json.dumps(names)
            self._channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="protobuf",
                                                     context=context, metadata=meta)
        self._writer.write_metadata("pendviz", {
            "model": info.model_id, "title": info.title, "version": info.version, "time_unit": info.time_unit,
            "parameters": json.dumps(info.parameters), "initial_state": json.dumps(list(info.initial_state)),
            "solver": json.dumps(info.solver), "state_names": json.dumps(list(info.state_names)),
            "coordinates": json.dumps(list(info.coordinates)), "excitations": json.dumps(list(info.excitations)),
            "epoch_ns": str(EPOCH_NS), "extra": json.dumps(info.extra),
        })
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
            for path, color in ((body.path, None), (ghost_path(body.path), ghost_color)) if ghosts else ((body.path, None),):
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
        line = path.lines.add(type=0, thickness=0.004 * spec.length)  # LINE_STRIP
        line.pose.orientation.w = 1.0
        for p in spec.pivot_path:
            pt = line.points.add()
            pt.x, pt.y, pt.z = (float(v) for v in p)
        self._color(line.color, (200, 200, 80, 255))
        update.entities.append(path)
        marker = self._entity(su, t, "world/plane/pivot", "world/plane/pivot/marker")
        sphere = marker.spheres.add()
        sphere.pose.orientation.w = 1.0
        sphere.size.x = sphere.size.y = sphere.size.z = 0.06 * spec.length
        self._color(sphere.color, (60, 60, 60, 255))
        update.entities.append(marker)
        if spec.rotating:
            rect = plane_rectangle(spec)
            surf = self._entity(su, t, "world/plane", "world/plane/surface")
            cube = surf.cubes.add()
            c = rect[:4].mean(axis=0)
            cube.pose.position.x, cube.pose.position.y, cube.pose.position.z = (float(v) for v in c)
            cube.pose.orientation.w = 1.0
            cube.size.x, cube.size.y, cube.size.z = 2 * spec.plane_half_size[0], 0.004 * spec.length, float(rect[0, 2] - rect[2, 2])
            self._color(cube.color, (120, 160, 255, 50))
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
        count = piece.t.size
        stamps = _timestamp_payloads(ns_array)
        steps = _wire.varints(np.arange(piece.step0, piece.step0 + count))
        transforms = _transform_rows(parents, children, moving, count)
        overlay = np.hstack([ov.y, ov.amplitudes, ov.phases]) if ov is not None else np.zeros((count, 0))
        states = _state_rows(piece, len(info.coordinates), overlay)
        log_tf, log_state = self._channels["/tf"].log, self._channels["/state"].log
        tag = _wire.key(self._ft.FrameTransforms.DESCRIPTOR, "transforms", _wire.LENGTH_DELIMITED)
        step_key = _step_key()
        heads: list[bytes] = []
        stamp_size = -1
        for k in range(count):
            ns = ns_all[k]
            stamp = _timestamp_field(stamps[k])
            if len(stamp) != stamp_size:  # each transform's tag and length, for this timestamp length
                stamp_size = len(stamp)
                heads = [tag + varint(width + stamp_size) for width, _ in transforms]
            log_tf(b"".join([head + body[k] + stamp for head, (_, body) in zip(heads, transforms)]), log_time=ns)
            log_state(states[k] + step_key + steps[k], log_time=ns)
        coils = [_points_fields(c) for c in spring_strips_many(spec, f, piece.display)]
        dashpots = [_points_fields(np.asarray(d).reshape(piece.display.size, -1, 3))
                    for d in damper_segments(spec, f, piece.display)]
        display = piece.display.tolist()
        springs = self._springs.updates([stamps[k] for k in display], [*coils, *dashpots]) if spec.springs else []
        trail_frames = [k for k in display if k in piece.trail]
        pieces = trail_segments(piece)
        trail_keys = [k for k, _ in pieces]
        trail_ids = [f"world/plane/trails/{spec.trail_body}/{piece.step0 + k}" for k in trail_keys]
        trails = dict(zip(trail_keys, self._trail.updates([stamps[k] for k in trail_keys],
                                                          [_points_fields([p for _, p in pieces])], [trail_ids])))
        loads: dict[int, bytes] = {}
        if spec.loads and trail_frames:
            tk = np.array(trail_frames)
            ends = np.empty((tk.size, 2 * len(spec.loads), 3))  # LINE_LIST: one arrow a pair
            ends[:, 0::2] = f.load_origin[:, tk].transpose(1, 0, 2)
            ends[:, 1::2] = (f.load_origin[:, tk] + f.load_vector[:, tk]).transpose(1, 0, 2)
            loads = dict(zip(trail_frames, self._loads.updates([stamps[k] for k in trail_frames], [_points_fields(ends)])))
        log_springs, log_trails, log_loads = (self._channels[c].log for c in ("/springs", "/trails", "/loads"))
        for i, k in enumerate(display):
            ns = ns_all[k]
            if springs:
                log_springs(springs[i], log_time=ns)
            if k in trails:
                log_trails(trails[k], log_time=ns)
            if k in loads:
                log_loads(loads[k], log_time=ns)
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
