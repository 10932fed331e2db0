"""Curves in Rerun's 2D views read as on paper: a view keeps one unit for both axes and points y
down, so each plotted entity carries the transform that maps its data box into the frame, larger
values up; the frame's ticks are round numbers labelled with their own data values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.periodic import periodic
from pendviz.sinks._curves import write_periodic_rrd
from pendviz.sinks._plot import HEIGHT, WIDTH, PlotBox, nice_ticks


@pytest.mark.parametrize(
    ("lo", "hi", "expected"),
    [(0.89, 1.16, [0.9, 1.0, 1.1]), (0.0, 1.37, [0.0, 0.5, 1.0]), (-3.2, 2.9, [-2.0, 0.0, 2.0]), (0.001, 0.05, [0.01, 0.02, 0.03, 0.04, 0.05])],
)  # fmt: skip
def test_ticks_are_round_values_inside_the_range(lo: float, hi: float, expected: list[float]) -> None:
    assert nice_ticks(lo, hi) == pytest.approx(expected)


def test_the_box_maps_its_corners_to_the_frame_with_y_up() -> None:
    """(x_lo, y_lo) to the frame's bottom-left (0, 0) and (x_hi, y_hi) to its top-right (W, −H): in a
    view whose y points down, larger values are higher."""
    box = PlotBox.around([[0.9, 1.15]], [[0.0, 1.3]], y_from_zero=True)
    assert box.y_range[0] == 0.0 and box.x_range[0] < 0.9 and box.x_range[1] > 1.15
    sx, sy = box.scale
    for (x, y), frame in (
        ((box.x_range[0], box.y_range[0]), (0.0, 0.0)),
        ((box.x_range[1], box.y_range[1]), (WIDTH, -HEIGHT)),
    ):
        assert (x * sx - box.x_range[0] * sx, -(y * sy) + box.y_range[0] * sy) == pytest.approx(frame)


def test_a_periodic_curve_fills_its_frame_upright_with_labelled_ticks(tmp_path: Path) -> None:
    """Duffing's resonance curve (Ω over 0.25, amplitudes over 1.3: drawn as data it was a sliver
    four times taller than wide, upside down): every branch is mapped into the frame, its peak near
    the top and its ends on either side; each tick's label is the data value it sits at."""
    from rerun.chunk import RrdReader

    model = pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.03)
    curve = periodic(model, "Omega", np.linspace(0.9, 1.15, 30))
    path = tmp_path / "p.rrd"
    write_periodic_rrd(path, curve, "x", curve.to_dict())
    transforms: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    strips: dict[str, list[np.ndarray]] = {}
    ticks: dict[str, tuple[list[list[float]], list[str]]] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        batch, entity = chunk.to_record_batch(), chunk.entity_path
        names = batch.schema.names
        if "Transform3D:scale" in names:
            transforms[entity] = tuple(  # type: ignore[assignment]
                np.array(batch.column(c).to_pylist()[0][0], dtype=float)
                for c in ("Transform3D:translation", "Transform3D:scale")
            )
        if "LineStrips2D:strips" in names:
            strips[entity] = [np.array(s, dtype=float) for s in batch.column("LineStrips2D:strips").to_pylist()[0]]
        if entity.startswith("/periodic/ticks/") and "Points2D:labels" in names:
            ticks[entity] = (
                batch.column("Points2D:positions").to_pylist()[0],
                batch.column("Points2D:labels").to_pylist()[0],
            )
    drawn = []
    for entity, parts in strips.items():
        if entity == "/periodic/frame":
            continue
        (tx, ty, _), (sx, sy, _) = transforms[entity.rsplit("/", 1)[0]]
        assert sy < 0 < sx  # y up
        drawn += [np.column_stack([p[:, 0] * sx + tx, p[:, 1] * sy + ty]) for p in parts]
    xy = np.concatenate(drawn)
    assert 0 <= xy[:, 0].min() < 0.1 * WIDTH and 0.9 * WIDTH < xy[:, 0].max() <= WIDTH
    assert -HEIGHT <= xy[:, 1].min() < -0.9 * HEIGHT and xy[:, 1].max() <= 0  # the peak near the top
    for axis in ("x", "y"):
        positions, labels = ticks[f"/periodic/ticks/{axis}"]
        values = [p[0] if axis == "x" else p[1] for p in positions]
        assert len(labels) >= 3 and [float(s) for s in labels] == pytest.approx(values, rel=1e-6)  # float32 positions
