"""The atlas of a periodic curve (``periodic --rrd``): every orbit of the walk is the machine's
motion over one period, closed, starting at the pose shown; its excursion is the curve's amplitude
(an integration of the full equations against the continuation's excursions); the budget walks a
longer curve at every k-th orbit and says so; the .rrd verifies and holds one cursor per orbit on
the ``orbit`` timeline, at the orbit's value."""

from __future__ import annotations

import subprocess
import sys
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
    assert atlas.notes() and f"one orbit in every {atlas.stride}" in atlas.notes()[0]


def test_the_rrd_walks_the_branch(duffing, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from rerun.chunk import RrdReader

    model, curve = duffing
    atlas = periodic_atlas(model, curve, "x", max_orbits=25)
    path = tmp_path / "atlas.rrd"
    write_periodic_rrd(path, curve, "x", curve.to_dict(), atlas)
    assert subprocess.run([rerun_cli(), "rrd", "verify", str(path)], capture_output=True).returncode == 0
    cursor = []
    for chunk in RrdReader(path).stream().to_chunks():
        batch = chunk.to_record_batch()
        if chunk.entity_path == "/periodic/cursor" and "Points2D:positions" in batch.schema.names:
            cursor += [p[0][0] for p in batch.column("Points2D:positions").to_pylist()]
    assert sorted(cursor) == pytest.approx(sorted(o.value for o in atlas.orbits))


def test_a_response_curves_walk_shows_each_steady_states_multiple_scales_motion(tmp_path: Path) -> None:
    """`frequency-response --rrd`: at each steady state walked, the machine moves on the
    multiple-scales motion, closed after one forcing period (to 1 % of its excursion, the
    reconstruction's own drift), with the x excursion the curve's amplitude a1 (to 1 %: a1 is the
    first harmonic, the motion has its small higher harmonics); unstable states are walked too; the
    .rrd verifies, with its cursor in the amplitude's view."""
    from pendviz.asymptotics import asymptotic
    from pendviz.record import response_atlas
    from pendviz.steady import frequency_response

    model = pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02)
    res = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    curve = frequency_response(res, "Omega", (0.95, 1.08), points=80)

    def at(v: float):  # type: ignore[no-untyped-def]
        return asymptotic(model.with_parameters(Omega=v), resonances=res.used, order=res.order, ordering=res.ordering)

    atlas = response_atlas(model, curve, at, "a1", max_orbits=40)
    assert len(atlas.orbits) >= 20 and not atlas.failed and {o.stable for o in atlas.orbits} == {True, False}
    for o in atlas.orbits:
        path = o.paths[0]  # the mass: its x is the coordinate (plane frame)
        swing = (path[:, 0].max() - path[:, 0].min()) / 2
        assert np.max(np.abs(path[-2] - path[0])) < 0.02 * swing + 1e-9
        assert abs(swing / o.amplitude - 1) < 0.01, (o.value, swing, o.amplitude)
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "frequency-response", "duffing", "--set=alpha=0.1", "--set=mu=0.01",
         "--set=F=0.02", "-r", "Omega ≈ ω[x]", "--vary", "Omega", "--range", "0.95:1.08:60", "--rrd", str(tmp_path / "r.rrd")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    verify = subprocess.run([rerun_cli(), "rrd", "verify", str(tmp_path / "r.rrd")], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    from rerun.chunk import RrdReader

    entities = {ch.entity_path for ch in RrdReader(str(tmp_path / "r.rrd")).stream()}
    assert {"/response/a1/cursor", "/world/plane/orbits", "/atlas/orbit"} <= entities, entities
