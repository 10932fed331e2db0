"""The MCAP sink lays out /tf and /state messages with numpy (``pendviz.sinks._wire``); protobuf's
own parser must read each one as the message the protobuf API builds from the same values."""

from __future__ import annotations

import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

from pendviz.sinks._mcap import EPOCH_NS
from pendviz.sinks._mcap_encoding import Line, Stamps, frame_transforms, state_message_class, transform_segments
from pendviz.sinks._wire import varint, varints

STAMPS = [0, 1, 127, 128, 999_999_999, EPOCH_NS, EPOCH_NS + 7, EPOCH_NS + 123_456_789, EPOCH_NS + 123_456_789_012]
"""Times (ns) whose seconds and nanos have every varint length from 1 to 5 bytes: rows of
different layouts in one chunk."""


def test_vectorized_varints_equal_the_scalar_encoding() -> None:
    values = np.array(
        [0, 1, 127, 128, 300, 16383, 16384, 2**31 - 1, EPOCH_NS // 10**9, 999_999_999, 2**63 - 1], dtype=np.uint64
    )
    assert varints(values) == [varint(int(v)) for v in values]


def test_frame_transforms_parse_as_the_api_builds_them() -> None:
    rng = np.random.default_rng(7)
    count = len(STAMPS)
    pos = rng.normal(size=(count, 3))
    quat = rng.normal(size=(count, 4))
    quat2 = rng.normal(size=(count, 4))
    moving = [(None, quat), (pos, None), (pos * 2.0, quat2)]
    parents, children = ["world", "world/plane", "world/plane"], ["world/plane", "world/plane/pivot", "world/plane/b"]
    rows = frame_transforms(transform_segments(parents, children, moving, count), Stamps(np.array(STAMPS)))
    for k, (ns, data) in enumerate(zip(STAMPS, rows)):
        sec, nanos = divmod(ns, 1_000_000_000)
        api = FrameTransforms()
        for p_, c, (tl, q) in zip(parents, children, moving):
            tr = api.transforms.add(parent_frame_id=p_, child_frame_id=c)
            tr.timestamp.seconds, tr.timestamp.nanos = sec, nanos
            if tl is not None:
                tr.translation.x, tr.translation.y, tr.translation.z = tl[k].tolist()
            tr.rotation.w = 1.0
            if q is not None:
                tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w = q[k].tolist()
        assert FrameTransforms.FromString(data) == api


def test_state_messages_parse_as_the_api_builds_them() -> None:
    from types import SimpleNamespace

    from pendviz.sinks._mcap_encoding import state_rows

    rng = np.random.default_rng(11)
    count, n = 300, 3  # steps 16 300 … 16 599: varints of 2 and 3 bytes in one chunk
    piece = SimpleNamespace(
        t=np.linspace(0.0, 1.0, count),
        y=rng.normal(size=(count, 2 * n)),
        qd=rng.normal(size=(count, n)),
        energy=rng.normal(size=count),
        excitations=rng.normal(size=(count, 2)),
        step0=16_300,
    )
    overlay = rng.normal(size=(count, 5))
    State = state_message_class()
    for k, data in enumerate(state_rows(piece, n, overlay)):
        api = State(
            t=piece.t[k],
            step=piece.step0 + k,
            q=piece.y[k, :n].tolist(),
            qd=piece.qd[k].tolist(),
            y=piece.y[k].tolist(),
            energy=piece.energy[k],
            excitation=piece.excitations[k].tolist(),
            overlay=overlay[k].tolist(),
        )
        assert State.FromString(data) == api


def test_spring_updates_parse_as_the_api_builds_them() -> None:
    """A spring's coil (posed in its own frame), a damper and a plain strip; points rounded to
    float32, the precision Rerun draws them with."""
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

    from pendviz.sinks._mcap import McapSink, _foxglove
    from pendviz.sinks._mcap_encoding import LineEntities, points_column, pose_segments

    _, _, su = _foxglove()
    lines = [
        Line("world/plane/springs/a", (230, 230, 230, 255), 0.006, 0, posed=True),
        Line("world/plane/dampers/b", (1, 2, 3, 4), 0.01, 2),
    ]
    rng = np.random.default_rng(5)
    count = len(STAMPS)
    coils, dash = rng.normal(size=(count, 49, 3)), rng.normal(size=(count, 4, 3))
    origin, rotation = rng.normal(size=(count, 3)), rng.normal(size=(count, 4))
    encoded = LineEntities(su, lines)
    rows = encoded.updates(
        Stamps(np.array(STAMPS)), [points_column(coils), points_column(dash)], poses=[pose_segments(origin, rotation)]
    )
    for k, (ns, data) in enumerate(zip(STAMPS, rows)):
        api = su.SceneUpdate()
        for line, pts in zip(lines, (coils[k], dash[k])):
            e = api.entities.add(frame_id="world/plane", id=line.entity_id, frame_locked=True)
            e.timestamp.seconds, e.timestamp.nanos = divmod(ns, 1_000_000_000)
            primitive: LinePrimitive = e.lines.add(type=line.kind, thickness=line.width)
            if line.posed:
                primitive.pose.position.x, primitive.pose.position.y, primitive.pose.position.z = origin[k].tolist()
                o = primitive.pose.orientation
                o.x, o.y, o.z, o.w = rotation[k].tolist()
            else:
                primitive.pose.orientation.w = 1.0
            McapSink._color(primitive.color, line.rgba)
            for x, y, z in pts.astype(np.float32).astype(float).tolist():
                primitive.points.add(x=x, y=y, z=z)
        assert su.SceneUpdate.FromString(data) == api


def test_trail_segments_with_lifetime_and_per_frame_id_parse_as_the_api_builds_them() -> None:
    """Trail segments: entities whose id (the step) is joined in per frame, whose number of points
    varies, and that Foxglove drops after their lifetime."""
    from pendviz.sinks._mcap import TRAIL_LIFETIME_NS, McapSink, _foxglove
    from pendviz.sinks._mcap_encoding import LineEntities, points_fields

    _, _, su = _foxglove()
    rng = np.random.default_rng(6)
    stamps, steps = [EPOCH_NS, EPOCH_NS + 123_456_789_012, EPOCH_NS + 5], [0, 2**40, 99]
    segments = [rng.normal(size=(9, 3)), rng.normal(size=(2, 3)), rng.normal(size=(9, 3))]
    ids = [f"world/plane/trails/link3/{step}" for step in steps]
    encoded = LineEntities(su, [Line(None, (255, 120, 80, 255), 0.003, 0)], TRAIL_LIFETIME_NS)
    rows = encoded.updates(Stamps(np.array(stamps)), [points_fields(segments)], ids=[ids])
    for ns, entity_id, segment, data in zip(stamps, ids, segments, rows):
        api = su.SceneUpdate()
        e = api.entities.add(frame_id="world/plane", id=entity_id, frame_locked=True)
        e.timestamp.seconds, e.timestamp.nanos = divmod(ns, 1_000_000_000)
        e.lifetime.seconds, e.lifetime.nanos = divmod(TRAIL_LIFETIME_NS, 1_000_000_000)
        line = e.lines.add(type=0, thickness=0.003)
        line.pose.orientation.w = 1.0
        McapSink._color(line.color, (255, 120, 80, 255))
        for x, y, z in segment.astype(np.float32).astype(float).tolist():
            line.points.add(x=x, y=y, z=z)
        assert su.SceneUpdate.FromString(data) == api
        assert api.entities[0].lifetime.seconds == 3
