"""Both sinks draw the trail as segments that join into the recent path: consecutive segments
share their end points and, put together, are the trail body's positions without a gap — also
when trail frames are hundreds of samples apart (a fine dt) and across chunk boundaries."""

from __future__ import annotations

import numpy as np
import pytest

from pendviz.record._pump import _Trail
from pendviz.sinks._protocol import trail_segments


class _Piece:
    def __init__(self, step0: int, trail: dict[int, np.ndarray]) -> None:
        self.step0, self.trail = step0, trail


@pytest.mark.parametrize(("spacing", "chunk"), [(7, 256), (300, 512), (1000, 256)])
def test_segments_join_into_the_body_path_across_chunks(spacing: int, chunk: int) -> None:
    positions = np.random.default_rng(2).normal(size=(3000, 3))
    history, joined, last = _Trail(), [positions[0]], 0
    for start in range(0, len(positions), chunk):
        part = positions[start : start + chunk]
        ends = [k for k in range(len(part)) if (start + k) % spacing == 0]
        for k, segment in trail_segments(_Piece(start, history.segments(part, ends))):
            np.testing.assert_array_equal(segment[0], joined[-1])
            np.testing.assert_array_equal(segment[-1], positions[start + k])
            joined.extend(segment[1:])
            last = start + k
    assert last == (len(positions) - 1) // spacing * spacing
    np.testing.assert_array_equal(np.array(joined), positions[: last + 1])
