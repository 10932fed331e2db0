"""Response curves to a Rerun recording: one 2D view per modal amplitude, stable branches solid
(blue), unstable (red), folds / Hopf / branch points as labelled points, numerical sweep points
(green up, orange down). Entity paths ``response/<a_j>/branch<i>/stable|unstable``,
``response/<a_j>/points``, ``response/<a_j>/numerical/<up|down>``; the document as property."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..files import json_text


class ResponseShape(Protocol):
    """What the response-curve writer draws (a ``pendviz.steady.ResponseCurve``: the analyses sit
    upstream of the sinks, which name only its shape): the amplitude names, branches with
    ``values``, ``amplitudes`` per name and ``stable``, special points with ``kind``, ``value``,
    ``amplitudes``."""

    @property
    def amplitude_names(self) -> Sequence[str]: ...
    @property
    def branches(self) -> Sequence[Any]: ...
    @property
    def points(self) -> Sequence[Any]: ...


class OrbitCurve(Protocol):
    """What the periodic-orbit writer draws (a ``pendviz.periodic.PeriodicCurve``; periodic sits
    downstream of the sinks, so only its shape is named here)."""

    @property
    def vary(self) -> str: ...
    @property
    def branches(self) -> Sequence[Any]: ...
    @property
    def bifurcations(self) -> Sequence[Any]: ...


def _segments(x: np.ndarray, y: np.ndarray, mask: np.ndarray) -> list[np.ndarray]:
    out, start = [], None
    for i, m in enumerate(list(mask) + [False]):
        if m and start is None:
            start = i
        elif not m and start is not None:
            if i - start >= 2:
                out.append(np.column_stack([x[start:i], y[start:i]]))
            start = None
    return out


def _log_branch(rec: Any, path: str, values: np.ndarray, amplitudes: np.ndarray, stable: np.ndarray) -> None:
    """A branch as line strips: ``PATH/stable`` in blue, ``PATH/unstable`` in red."""
    import rerun as rr

    for is_stable, color in ((True, (40, 110, 220)), (False, (220, 50, 50))):
        segs = _segments(values, amplitudes, stable == is_stable)
        if segs:
            rec.log(
                f"{path}/{'stable' if is_stable else 'unstable'}",
                rr.LineStrips2D(segs, colors=[color], radii=rr.Radius.ui_points(1.5)),
                static=True,
            )


def write_response_rrd(
    path: Path, curve: ResponseShape, mode_names: list[str], numerical: Any, doc: dict[str, Any]
) -> None:
    import rerun as rr
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("pendviz", send_properties=False)
    views = [
        rrb.Spatial2DView(origin=f"/response/{a}", name=f"{a} ({m})") for a, m in zip(curve.amplitude_names, mode_names)
    ]
    bp = rrb.Blueprint(rrb.Vertical(*views))
    rec.save(str(path), default_blueprint=bp)
    rec.send_property("pendviz", rr.AnyValues(kind="frequency-response", json=json_text(doc, indent=None)))
    for j, a in enumerate(curve.amplitude_names):
        for i, b in enumerate(curve.branches):
            _log_branch(rec, f"response/{a}/branch{i}", b.values, b.amplitudes[a], b.stable)
        if curve.points:
            rec.log(
                f"response/{a}/points",
                rr.Points2D(
                    [[p.value, p.amplitudes[a]] for p in curve.points],
                    labels=[p.kind for p in curve.points],
                    radii=rr.Radius.ui_points(4.0),
                    colors=[(0, 0, 0)],
                ),
                static=True,
            )
        if numerical is not None:
            coord = mode_names[j]
            for sweep, color in zip(numerical, ((40, 170, 60), (240, 140, 30))):
                pts = np.column_stack([sweep.values, sweep.harmonic[coord]])
                rec.log(
                    f"response/{a}/numerical/{sweep.direction}",
                    rr.Points2D(pts[np.all(np.isfinite(pts), axis=1)], colors=[color], radii=rr.Radius.ui_points(2.5)),
                    static=True,
                )
    rec.flush()
    rec.disconnect()


def write_periodic_rrd(path: Path, curve: OrbitCurve, coordinate: str, doc: dict[str, Any]) -> None:
    """Periodic orbits' amplitudes of ``coordinate`` against the varied parameter in one 2D view:
    ``periodic/branch<i>/stable|unstable`` line strips and ``periodic/bifurcations`` labelled
    points; the document as the ``pendviz`` property."""
    import rerun as rr
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("pendviz", send_properties=False)
    bp = rrb.Blueprint(rrb.Spatial2DView(origin="/periodic", name=f"{coordinate} amplitude against {curve.vary}"))
    rec.save(str(path), default_blueprint=bp)
    rec.send_property("pendviz", rr.AnyValues(kind="periodic", json=json_text(doc, indent=None)))
    for i, b in enumerate(curve.branches):
        _log_branch(rec, f"periodic/branch{i}", b.values, b.amplitudes[coordinate], b.stable)
    if curve.bifurcations:
        points = []
        for p in curve.bifurcations:
            b = curve.branches[p.branch]
            k = int(np.argmin(np.abs(b.values - p.value)))
            points.append([p.value, float(b.amplitudes[coordinate][k])])
        rec.log(
            "periodic/bifurcations",
            rr.Points2D(points, labels=[p.kind for p in curve.bifurcations], radii=rr.Radius.ui_points(4.0)),
            static=True,
        )
    rec.flush()
    rec.disconnect()
