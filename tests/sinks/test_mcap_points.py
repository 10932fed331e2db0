"""The MCAP sink encodes line points with numpy; protobuf's own parser must read them back as
the points the message API would have built from the float32-rounded values, bit for bit."""

from __future__ import annotations

import numpy as np
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

from pendviz.sinks._mcap_encoding import points_column, points_fields


def test_encoded_points_equal_the_message_api() -> None:
    rng = np.random.default_rng(3)
    lines = rng.normal(size=(4, 37, 3)) * 10.0 ** rng.integers(-40, 40, size=(4, 37, 3))
    lines[0, 0] = (0.0, -0.0, np.inf)
    column = points_column(lines)
    assert [bytes(row) for row in column] == points_fields(list(lines))
    for points, data in zip(lines, points_fields(list(lines))):
        ours = LinePrimitive(type=0, thickness=0.5)
        ours.MergeFromString(data)
        api = LinePrimitive(type=0, thickness=0.5)
        with np.errstate(over="ignore"):
            rounded = points.astype(np.float32).astype(float)  # beyond float32's range: ±inf, ±0
        for x, y, z in rounded.tolist():
            api.points.add(x=x, y=y, z=z)
        assert LinePrimitive.FromString(api.SerializeToString()) == ours
        got = np.array([[p.x, p.y, p.z] for p in ours.points])
        assert got.tobytes() == rounded.tobytes()


def test_coil_column_equals_the_general_encoding() -> None:
    """A coil in its own frame (x, y fixed, z per frame) encodes as the same points would."""
    from pendviz.scene import coils
    from pendviz.sinks._mcap_encoding import coil_column

    rng = np.random.default_rng(4)
    start, end = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    start[:, 1] = end[:, 1] = 0.0
    c = coils(start, end, turns=4, radius=0.2)
    assert [bytes(r) for r in coil_column(c)] == [bytes(r) for r in points_column(c.points)]
