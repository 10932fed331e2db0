"""Periodic curves own their files: ``save`` writes a versioned JSON document that ``load`` reads
back, and any orbit of it animates as a ghost."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import pendviz
from pendviz.periodic import OrbitOverlay, PeriodicCurve, orbit_from_json, periodic
from pendviz.record import record


def test_a_periodic_curve_saved_from_the_api_loads_back_and_animates(tmp_path: Path) -> None:
    """A PeriodicCurve saved from the API (it once lacked "parameters", so it did not load back)
    loads with its orbits, multipliers and bifurcations, and `record --orbit FILE:0:K` animates
    an orbit of it."""
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    curve = periodic(model, "Omega", np.linspace(0.95, 1.12, 60), seeds="simulation")
    path = curve.save(tmp_path / "p.json")
    assert json.loads(path.read_text())["schema"] == "pendviz.periodic-curve/1"
    back = PeriodicCurve.load(path)
    assert back.parameters == model.parameters and len(back.branches) == len(curve.branches)
    for a, b in zip(curve.branches, back.branches):
        np.testing.assert_array_equal(a.values, b.values)
        np.testing.assert_array_equal(a.stable, b.stable)
        for p, q in zip(a.points, b.points):
            np.testing.assert_array_equal(p.state, q.state)
            np.testing.assert_array_equal(p.multipliers, q.multipliers)
            assert p.period == q.period
    assert [(b.kind, b.value) for b in back.bifurcations] == [(b.kind, b.value) for b in curve.bifurcations]
    parameters, state, period, label = orbit_from_json(json.loads(path.read_text()), 0, 10)
    bound = pendviz.load_model("duffing", **parameters)
    result = record(bound, t_end=5.0, out=tmp_path / "o", overlay=OrbitOverlay(bound, state, period, label))
    assert result.status == pendviz.solve.SUCCESS
