"""The atlas of a periodic curve (``periodic --rrd``): every orbit of the walk is the machine's
motion over one period, closed, starting at the pose shown; its excursion is the curve's amplitude
(an integration of the full equations against the continuation's excursions); the budget walks a
longer curve at every k-th orbit and says so; the .rrd verifies and holds one cursor per orbit on
the ``orbit`` timeline, at the orbit's value."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.periodic import periodic
from pendviz.record import periodic_atlas
from pendviz.sinks import write_periodic_rrd
from tests.components import rerun_cli


@pytest.fixture(scope="module")
def duffing():  # type: ignore[no-untyped-def]
    model = pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.03)
    return model, periodic(model, "Omega", np.linspace(0.9, 1.15, 60))


def test_each_orbit_is_one_closed_period_with_the_curves_amplitude(duffing) -> None:  # type: ignore[no-untyped-def]
    model, curve = duffing
    atlas = periodic_atlas(model, curve, "x")
    assert atlas.orbits and atlas.stride == 1 and not atlas.notes()
    assert len(atlas.orbits) == sum(len(b.points) for b in curve.branches)
    for o in atlas.orbits:
        assert np.allclose(o.paths[:, 0], o.body_pos) and np.allclose(o.paths[:, -1], o.paths[:, 0])
        x = o.paths[0, :-1, 0]  # the mass's x in the plane frame is its coordinate
        assert abs((x.max() - x.min()) / 2 - o.amplitude) < 2e-3 * max(o.amplitude, 1e-3) + 1e-4


def test_a_long_curve_is_walked_at_every_kth_orbit_and_says_so(duffing) -> None:  # type: ignore[no-untyped-def]
    model, curve = duffing
    total = sum(len(b.points) for b in curve.branches)
    atlas = periodic_atlas(model, curve, "x", max_orbits=10)
    assert len(atlas.orbits) <= 10 + len(curve.branches) and atlas.stride == -(-total // 10)
    assert atlas.notes() and f"every {atlas.stride}th orbit" in atlas.notes()[0]


def test_the_rrd_walks_the_branch(duffing, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from rerun.chunk import RrdReader

    model, curve = duffing
    atlas = periodic_atlas(model, curve, "x", max_orbits=25)
    path = tmp_path / "atlas.rrd"
    write_periodic_rrd(path, curve, "x", curve.to_dict(), atlas)
    assert subprocess.run([rerun_cli(), "rrd", "verify", str(path)], capture_output=True).returncode == 0
    cursor = []
    for chunk in RrdReader(path).stream().to_chunks():
        if chunk.entity_path == "/periodic/cursor":
            batch = chunk.to_record_batch()
            cursor += [p[0][0] for p in batch.column("Points2D:positions").to_pylist()]
    assert sorted(cursor) == pytest.approx(sorted(o.value for o in atlas.orbits))
