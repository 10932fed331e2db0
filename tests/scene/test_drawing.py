"""How a machine is drawn, for every output from one scene: rods as capsules of visible
thickness with pins at their joints, a rod for a rigid body declared without a shape (from its
points), dashpots whose piston slides in their cup, a hatched support under a fixed pivot only, and
a scale bar of a round length in the model's unit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.scene import DASHPOT_SEGMENTS, build_scene, compute_frames, damper_segments, scale_bar

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("model_id", ["triple-pendulum", "trbp", "spring-pendulum"])
def test_rods_are_capsules_at_least_seven_percent_of_the_machine_thick(model_id: str) -> None:
    """Every rod is a capsule whose axis spans its two joints (the pins at its ends), however thin
    its declared width (spring-pendulum's is 2 % of its size)."""
    spec = build_scene(pendviz.load_model(model_id))
    capsules = [(b, s) for b in spec.bodies for s in b.shapes if s.kind == "capsule"]
    assert len(capsules) == sum(1 for b in spec.bodies if any(s.kind == "capsule" for s in b.shapes)) > 0
    for body, capsule in capsules:
        assert 2 * capsule.radius >= 0.07 * spec.length - 1e-12
        pins = [s for s in body.shapes if s.kind == "sphere" and s.radius > capsule.radius]
        assert sorted(p.center for p in pins) == sorted(capsule.ends)


def test_a_rigid_body_without_a_shape_is_drawn_between_its_joints() -> None:
    """A double pendulum declared without shapes: each rod spans the points fixed on its axis
    (pivot to elbow, elbow to tip: 1 m each), not a dot at its centre."""
    spec = build_scene(pendviz.load_model(str(DATA / "no_shapes.py")))
    for body in spec.bodies:
        (capsule,) = [s for s in body.shapes if s.kind == "capsule"]
        assert abs(2 * capsule.half_sizes[2] - 1.0) < 1e-9 and np.allclose(capsule.center, 0.0, atol=1e-9)


def test_a_dashpots_piston_slides_in_its_cup() -> None:
    """spring-pendulum's axial damper at two lengths: the cup (segments 2-5) keeps its place from
    the start, the piston (plate and rod) keeps its from the end; both lie in the plane (y = 0),
    beside the line joining the ends."""
    model = pendviz.load_model("spring-pendulum")
    spec = build_scene(model)
    (damper,) = [d for d in spec.dampers if d.name == "c1"]
    y = np.array([model.default_initial_state(), model.default_initial_state()])
    y[1, 0] += 0.2  # stretched by 0.2
    frames = compute_frames(model, spec, np.zeros(2), y)
    (seg,) = [s for d, s in zip(spec.dampers, damper_segments(spec, frames, np.arange(2))) if d is damper]
    assert seg.shape == (2, 2 * DASHPOT_SEGMENTS, 3) and np.abs(seg[:, :, 1]).max() == 0.0
    start, end = frames.points[damper.start], frames.points[damper.end]
    cup = seg[:, 2:10] - start[:, None, :]
    piston = seg[:, 10:14] - end[:, None, :]
    assert np.allclose(cup[0], cup[1], atol=1e-12) and np.allclose(piston[0], piston[1], atol=1e-12)
    assert np.linalg.norm(end[1] - end[0]) > 0.19


def test_only_a_fixed_pivot_has_a_support() -> None:
    """trbp hangs from a fixed pivot (a hatch above it); triple-pendulum's pivot runs on a circle
    (its path is drawn instead)."""
    fixed, moving = build_scene(pendviz.load_model("trbp")), build_scene(pendviz.load_model("triple-pendulum"))
    assert len(fixed.support) > 2 and len(moving.support) == 0
    assert fixed.support[:-1, :, 2].min() > fixed.pivot_path[0, 2]  # edge and hatch above the pivot (z up)


@pytest.mark.parametrize(
    ("extent", "unit", "value", "label"),
    [(2.3, "m", 0.5, "0.5 m"), (0.98, "m", 0.2, "0.2 m"), (4.8, "display", 1.0, "1 (display units)"),
     (1.0, "dimensionless", 0.2, "0.2"), (37.0, "m", 5.0, "5 m")],
)  # fmt: skip
def test_the_scale_bar_is_a_round_quarter_of_the_machine(extent: float, unit: str, value: float, label: str) -> None:
    assert scale_bar(extent, unit) == (value, label)
