"""The MCAP sink lays out /tf and /state messages with numpy (``pendviz.sinks._wire``); protobuf's
own parser must read each one as the message the protobuf API builds from the same values."""

from __future__ import annotations

import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

from pendviz.sinks._mcap import (EPOCH_NS, _step_key, _timestamp_field, _timestamp_payloads, _transform_rows,
                                 state_message_class)
from pendviz.sinks._wire import varint, varints


def test_vectorized_varints_equal_the_scalar_encoding() -> None:
    values = np.array([0, 1, 127, 128, 300, 16383, 16384, 2**31 - 1, EPOCH_NS // 10**9, 999_999_999, 2**63 - 1],
                      dtype=np.uint64)
    assert varints(values) == [varint(int(v)) for v in values]


def test_frame_transforms_parse_as_the_api_builds_them() -> None:
    rng = np.random.default_rng(7)
    count = 5
    pos = rng.normal(size=(count, 3))
    quat = rng.normal(size=(count, 4))
    quat2 = rng.normal(size=(count, 4))
    moving = [(None, quat), (pos, None), (pos * 2.0, quat2)]
    parents, children = ["world", "world/plane", "world/plane"], ["world/plane", "world/plane/pivot", "world/plane/b"]
    rows = _transform_rows(parents, children, moving, count)
    for k, ns in enumerate([0, 1, 999_999_999, EPOCH_NS, EPOCH_NS + 123_456_789]):
        sec, nanos = divmod(ns, 1_000_000_000)
        stamp = _timestamp_field(_timestamp_payloads(np.array([ns]))[0])
        tag = b"\x0a"  # FrameTransforms.transforms = 1, length-delimited
        data = b"".join(tag + varint(width + len(stamp)) + body[k] + stamp for width, body in rows)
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

    from pendviz.sinks._mcap import _state_rows

    rng = np.random.default_rng(11)
    count, n = 4, 3
    piece = SimpleNamespace(t=np.linspace(0.0, 1.0, count), y=rng.normal(size=(count, 2 * n)),
                            qd=rng.normal(size=(count, n)), energy=rng.normal(size=count),
                            excitations=rng.normal(size=(count, 2)), step0=1000)
    overlay = rng.normal(size=(count, 5))
    State = state_message_class()
    for k, row in enumerate(_state_rows(piece, n, overlay)):
        data = row + _step_key() + varint(piece.step0 + k)
        api = State(t=piece.t[k], step=piece.step0 + k, q=piece.y[k, :n].tolist(), qd=piece.qd[k].tolist(),
                    y=piece.y[k].tolist(), energy=piece.energy[k], excitation=piece.excitations[k].tolist(),
                    overlay=overlay[k].tolist())
        assert State.FromString(data) == api


def test_spring_updates_parse_as_the_api_builds_them() -> None:
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

    from pendviz.sinks._mcap import McapSink, _foxglove, _LineEntities, _points_fields

    _, _, su = _foxglove()
    lines = [("world/plane/springs/a", (230, 230, 230, 255), 0.006, 0), ("world/plane/dampers/b", (1, 2, 3, 4), 0.01, 2)]
    rng = np.random.default_rng(5)
    coils, dash = rng.normal(size=(3, 49, 3)), rng.normal(size=(3, 4, 3))
    encoded = _LineEntities(su, lines)
    for k, ns in enumerate([0, EPOCH_NS + 7, EPOCH_NS + 999_999_999]):
        data = encoded.updates(_timestamp_payloads(np.array([ns])), [[_points_fields(coils)[k]], [_points_fields(dash)[k]]])[0]
        api = su.SceneUpdate()
        for (entity_id, rgba, width, kind), pts in zip(lines, (coils[k], dash[k])):
            e = api.entities.add(frame_id="world/plane", id=entity_id, frame_locked=True)
            e.timestamp.seconds, e.timestamp.nanos = divmod(ns, 1_000_000_000)
            line: LinePrimitive = e.lines.add(type=kind, thickness=width)
            line.pose.orientation.w = 1.0
            McapSink._color(line.color, rgba)
            for x, y, z in pts.tolist():
                line.points.add(x=x, y=y, z=z)
        assert su.SceneUpdate.FromString(data) == api


def test_trail_segments_with_lifetime_and_per_frame_id_parse_as_the_api_builds_them() -> None:
    """A trail segment: an entity whose id (the step) is joined in per frame and that Foxglove drops
    after its lifetime."""
    from pendviz.sinks._mcap import TRAIL_LIFETIME_NS, McapSink, _foxglove, _LineEntities, _points_fields

    _, _, su = _foxglove()
    segment = np.random.default_rng(6).normal(size=(2, 9, 3))
    encoded = _LineEntities(su, [(None, (255, 120, 80, 255), 0.003, 0)], TRAIL_LIFETIME_NS)
    for k, (ns, step) in enumerate([(EPOCH_NS, 0), (EPOCH_NS + 123_456_789_012, 2**40)]):
        entity_id = f"world/plane/trails/link3/{step}"
        data = encoded.updates(_timestamp_payloads(np.array([ns])), [[_points_fields(segment)[k]]], [[entity_id]])[0]
        api = su.SceneUpdate()
        e = api.entities.add(frame_id="world/plane", id=entity_id, frame_locked=True)
        e.timestamp.seconds, e.timestamp.nanos = divmod(ns, 1_000_000_000)
        e.lifetime.seconds, e.lifetime.nanos = divmod(TRAIL_LIFETIME_NS, 1_000_000_000)
        line = e.lines.add(type=0, thickness=0.003)
        line.pose.orientation.w = 1.0
        McapSink._color(line.color, (255, 120, 80, 255))
        for x, y, z in segment[k].tolist():
            line.points.add(x=x, y=y, z=z)
        assert su.SceneUpdate.FromString(data) == api
        assert api.entities[0].lifetime.seconds == 3
