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
from ._plot import PlotBox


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


def _log_branch(
    rec: Any, path: str, values: np.ndarray, amplitudes: np.ndarray, stable: np.ndarray, box: PlotBox
) -> None:
    """A branch as line strips: ``PATH/stable`` in blue, ``PATH/unstable`` in red, in ``box``'s frame."""
    import rerun as rr

    rec.log(path, box.transform(), static=True)
    for is_stable, color in ((True, (40, 110, 220)), (False, (220, 50, 50))):
        segs = _segments(values, amplitudes, stable == is_stable)
        if segs:
            rec.log(
                f"{path}/{'stable' if is_stable else 'unstable'}",
                rr.LineStrips2D(segs, colors=[color], radii=rr.Radius.ui_points(1.5)),
                static=True,
            )


def write_response_rrd(
    path: Path,
    curve: ResponseShape,
    mode_names: list[str],
    numerical: Any,
    doc: dict[str, Any],
    atlas: AtlasShape | None = None,
) -> None:
    """A response curve as a Rerun recording: one 2D view per modal amplitude, each branch's stable
    and unstable parts as line strips, the special points labelled and the numerical sweeps as
    points; the document as the ``pendviz`` property.

    Parameters
    ----------
    path : Path
        The .rrd written.
    curve : ResponseCurve
        The curve (anything of its shape).
    mode_names : list of str
        The modes' names.
    numerical : sequence of sweeps, optional
        Numerical sweeps drawn as points.
    doc : dict
        The curve's JSON document.
    atlas : optional
        The steady states' motions (:func:`pendviz.record.response_atlas`): walked in 3D on the
        ``orbit`` timeline, a cursor in the view of its amplitude.

    Returns
    -------
    None
    """
    import rerun as rr
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("pendviz", send_properties=False)
    views = [
        rrb.Spatial2DView(origin=f"/response/{a}", name=f"{a} ({m})") for a, m in zip(curve.amplitude_names, mode_names)
    ]
    bp = rrb.Blueprint(rrb.Vertical(*views)) if atlas is None else _atlas_blueprint(atlas, rrb.Vertical(*views))
    rec.save(str(path), default_blueprint=bp)
    rec.send_property("pendviz", rr.AnyValues(kind="frequency-response", json=json_text(doc, indent=None)))
    boxes = {}
    for j, a in enumerate(curve.amplitude_names):
        box = boxes[a] = PlotBox.around([b.values for b in curve.branches], [b.amplitudes[a] for b in curve.branches],
                                        y_from_zero=True)  # fmt: skip
        box.log_frame(rec, f"response/{a}", str(doc.get("vary", "value")), a)
        for i, b in enumerate(curve.branches):
            _log_branch(rec, f"response/{a}/branch{i}", b.values, b.amplitudes[a], b.stable, box)
        if curve.points:
            rec.log(
                f"response/{a}/points",
                box.transform(),
                rr.Points2D(
                    [[p.value, p.amplitudes[a]] for p in curve.points],
                    labels=[p.kind for p in curve.points],
                    radii=rr.Radius.ui_points(4.0),
                    colors=[(0, 0, 0)],
                ),
                static=True,
            )
        if numerical is not None:
            rec.log(f"response/{a}/numerical", box.transform(), static=True)
            coord = mode_names[j]
            for sweep, color in zip(numerical, ((40, 170, 60), (240, 140, 30))):
                pts = np.column_stack([sweep.values, sweep.harmonic[coord]])
                rec.log(
                    f"response/{a}/numerical/{sweep.direction}",
                    rr.Points2D(pts[np.all(np.isfinite(pts), axis=1)], colors=[color], radii=rr.Radius.ui_points(2.5)),
                    static=True,
                )
    if atlas is not None:
        cursor = f"response/{atlas.coordinate}/cursor"
        rec.log(cursor, boxes[atlas.coordinate].transform(), static=True)
        _log_atlas(rec, atlas, doc.get("vary", "value"), (cursor,))
    rec.flush()
    rec.disconnect()


class AtlasShape(Protocol):
    """What the periodic-orbit writer walks in 3D (a ``pendviz.record.Atlas``): the scene, and the
    orbits with ``branch``, ``index``, ``value``, ``amplitude``, ``stable``, ``period``,
    ``multipliers``, ``paths``, ``body_pos``, ``body_quat``, ``springs``."""

    @property
    def spec(self) -> Any: ...
    @property
    def orbits(self) -> Sequence[Any]: ...
    @property
    def coordinate(self) -> str: ...
    @property
    def spectrum(self) -> str: ...
    def notes(self) -> list[str]: ...


def write_periodic_rrd(
    path: Path, curve: OrbitCurve, coordinate: str, doc: dict[str, Any], atlas: AtlasShape | None = None
) -> None:
    """Periodic orbits' amplitudes of ``coordinate`` against the varied parameter in one 2D view:
    ``periodic/branch<i>/stable|unstable`` line strips and ``periodic/bifurcations`` labelled
    points; the document as the ``pendviz`` property. With ``atlas``, also the walk along the
    branches on the ``orbit`` timeline: at each orbit the machine at phase 0 and each body's path
    over the period in 3D (``world/plane/...``, ``world/plane/orbits``), the cursor on the curve
    (``periodic/cursor``) and the orbit's value, stability and multipliers (``atlas/orbit``).

    Parameters
    ----------
    path : Path
        The .rrd written.
    curve : PeriodicCurve
        The orbits (anything of its shape).
    coordinate : str
        The coordinate whose amplitude is drawn.
    doc : dict
        The curve's JSON document.
    atlas : optional
        The machine's poses along the branches.

    Returns
    -------
    None
    """
    import rerun as rr

    rec = rr.RecordingStream("pendviz", send_properties=False)
    rec.save(str(path), default_blueprint=_periodic_blueprint(curve, coordinate, atlas))
    rec.send_property("pendviz", rr.AnyValues(kind="periodic", json=json_text(doc, indent=None)))
    box = PlotBox.around([b.values for b in curve.branches], [b.amplitudes[coordinate] for b in curve.branches],
                         y_from_zero=True)  # fmt: skip
    box.log_frame(rec, "periodic", curve.vary, f"{coordinate} amplitude")
    for i, b in enumerate(curve.branches):
        _log_branch(rec, f"periodic/branch{i}", b.values, b.amplitudes[coordinate], b.stable, box)
    if curve.bifurcations:
        points = []
        for p in curve.bifurcations:
            b = curve.branches[p.branch]
            k = int(np.argmin(np.abs(b.values - p.value)))
            points.append([p.value, float(b.amplitudes[coordinate][k])])
        rec.log(
            "periodic/bifurcations",
            box.transform(),
            rr.Points2D(points, labels=[p.kind for p in curve.bifurcations], radii=rr.Radius.ui_points(4.0)),
            static=True,
        )
    if atlas is not None:
        rec.log("periodic/cursor", box.transform(), static=True)
        _log_atlas(rec, atlas, curve.vary)
    rec.flush()
    rec.disconnect()


def _periodic_blueprint(curve: OrbitCurve, coordinate: str, atlas: AtlasShape | None) -> Any:
    import rerun.blueprint as rrb

    plane = rrb.Spatial2DView(origin="/periodic", name=f"{coordinate} amplitude against {curve.vary}")
    if atlas is None:
        return rrb.Blueprint(plane)
    return _atlas_blueprint(atlas, plane)


def _atlas_blueprint(atlas: AtlasShape, plane: Any) -> Any:
    """The 3D view of the walk beside ``plane`` (the curve's view or views) and the orbit's card."""
    import rerun.blueprint as rrb

    from ..scene import framing, points_extent

    extent = points_extent(atlas.spec, [o.paths.reshape(-1, 3) for o in atlas.orbits])
    camera = framing(extent)
    view = rrb.Spatial3DView(
        origin="/world",
        name="the orbit in 3D (phase 0, and each body's path over the period)",
        eye_controls=rrb.EyeControls3D(position=camera.position, look_target=camera.look_at, eye_up=camera.up),
    )
    info = rrb.TextDocumentView(origin="/atlas", name="orbit")
    return rrb.Blueprint(
        rrb.Horizontal(view, rrb.Vertical(plane, info, row_shares=[3, 1]), column_shares=[1, 1]),
        rrb.TimePanel(state="expanded"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


def _log_atlas(rec: Any, atlas: AtlasShape, vary: str, cursors: Sequence[str] = ("periodic/cursor",)) -> None:
    """The walk: static bodies, then per orbit (``orbit`` timeline) their poses, paths, springs,
    the cursor and the orbit's card."""
    import rerun as rr

    from ..scene import STYLE
    from ._bodies import log_bodies

    spec = atlas.spec
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    log_bodies(rec, spec)
    if len(spec.support):
        rec.log("world/plane/support", rr.LineStrips3D(list(spec.support), colors=[STYLE.support.color],
                radii=STYLE.support.radius(spec.length)), static=True)  # fmt: skip
    notes = atlas.notes()
    for n, o in enumerate(atlas.orbits):
        rec.set_time("orbit", sequence=n)
        for j, body in enumerate(spec.bodies):
            rec.log(body.path, rr.Transform3D(translation=o.body_pos[j], quaternion=o.body_quat[j]))
        color = (40, 110, 220) if o.stable else (220, 50, 50)
        rec.log(
            "world/plane/orbits", rr.LineStrips3D(list(o.paths), colors=[color], radii=STYLE.trail.radius(spec.length))
        )
        for s, coil in zip(spec.springs, o.springs):
            rec.log(
                s.path, rr.LineStrips3D([coil], colors=[STYLE.spring.color], radii=STYLE.spring.radius(spec.length))
            )
        for cursor in cursors:
            rec.log(cursor, rr.Points2D([[o.value, o.amplitude]], colors=[(0, 0, 0)], radii=rr.Radius.ui_points(6.0)))
        spectrum = atlas.spectrum
        if spectrum == "|multipliers|":
            numbers = ", ".join(f"{abs(m):.4g}" for m in sorted(o.multipliers, key=abs, reverse=True))
        else:
            numbers = ", ".join(
                f"{complex(m).real:.4g}{complex(m).imag:+.4g}i"
                for m in sorted(o.multipliers, key=lambda m: -complex(m).real)
            )
        card = (
            f"**{vary} = {o.value:.6g}** (branch {o.branch}, orbit {o.index})  \n"
            f"{'stable' if o.stable else '**unstable**'}; period {o.period:.6g}  \n"
            f"{spectrum}: {numbers}" + "".join(f"  \n_{note}_" for note in notes)
        )
        rec.log("atlas/orbit", rr.TextDocument(card, media_type=rr.MediaType.MARKDOWN))


def write_backbone_rrd(path: Path, doc: dict[str, Any], atlas: AtlasShape | None = None) -> None:
    """A backbones document (:meth:`pendviz.periodic.Backbones.to_dict`) as a Rerun recording: in one
    2D view (``/periodic``) each exact backbone's amplitude against its frequency as
    ``periodic/backbone<i>/stable|unstable`` line strips, each multiple-scales one as a grey strip
    ``periodic/asymptotic<i>``, the bifurcations as labelled points; with ``atlas`` (the exact
    orbits' motions, value = frequency), the walk along them in 3D on the ``orbit`` timeline, as
    :func:`write_periodic_rrd` draws it. The document is the recording's ``pendviz`` property.

    Parameters
    ----------
    path : Path
        The .rrd written.
    doc : dict
        The backbones document.
    atlas : optional
        The orbits' motions.

    Returns
    -------
    None
    """
    import rerun as rr
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("pendviz", send_properties=False)
    plane = rrb.Spatial2DView(origin="/periodic", name="mode amplitude against frequency")
    rec.save(str(path), default_blueprint=rrb.Blueprint(plane) if atlas is None else _atlas_blueprint(atlas, plane))
    rec.send_property("pendviz", rr.AnyValues(kind="backbones", json=json_text(doc, indent=None)))
    box = PlotBox.around([c["frequency"] for c in doc["backbones"]], [c["amplitude"] for c in doc["backbones"]],
                         y_from_zero=True)  # fmt: skip
    box.log_frame(rec, "periodic", "frequency ω", "amplitude")
    for i, c in enumerate(doc["backbones"]):
        freq, amp = np.asarray(c["frequency"], dtype=float), np.asarray(c["amplitude"], dtype=float)
        if freq.size < 2:
            continue
        if c["source"] == "exact":
            _log_branch(rec, f"periodic/backbone{i}", freq, amp, np.asarray(c["stable"], dtype=bool), box)
        else:
            rec.log(
                f"periodic/asymptotic{i}",
                box.transform(),
                rr.LineStrips2D(
                    [np.column_stack([freq, amp])], colors=[(150, 150, 150)], radii=rr.Radius.ui_points(1.0)
                ),
                rr.AnyValues(name=f"{c['mode']}: multiple scales"),
                static=True,
            )
    if doc.get("events"):
        rec.log(
            "periodic/bifurcations",
            box.transform(),
            rr.Points2D([[e["frequency"], e["amplitude"]] for e in doc["events"]],
                        labels=[e["kind"] for e in doc["events"]], radii=rr.Radius.ui_points(4.0)),
            static=True,
        )  # fmt: skip
    if atlas is not None:
        rec.log("periodic/cursor", box.transform(), static=True)
        _log_atlas(rec, atlas, "ω")
    rec.flush()
    rec.disconnect()


def write_bifurcation_set_rrd(path: Path, doc: dict[str, Any]) -> None:
    """A bifurcation-set document (:meth:`pendviz.steady.BifurcationSet.to_dict`) as a Rerun
    recording: one 2D view ``/set`` with the regions as square points shaded by their number of
    stable steady states (``/set/regions``), each curve a line strip ``/set/<kind><i>`` (asymptotic
    black and red, exact blue and orange) and the codimension-2 points labelled (``/set/points``);
    the document as the recording's ``pendviz`` property.

    Parameters
    ----------
    path : Path
        The .rrd written.
    doc : dict
        The document.

    Returns
    -------
    None
    """
    import rerun as rr
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("pendviz", send_properties=False)
    name = f"bifurcation set: {doc['vary2']} against {doc['vary']}"
    rec.save(str(path), default_blueprint=rrb.Blueprint(rrb.Spatial2DView(origin="/set", name=name)))
    rec.send_property("pendviz", rr.AnyValues(kind="bifurcation-set", json=json_text(doc, indent=None)))
    regions = doc.get("regions") or {}
    box = PlotBox.around([doc["range"]], [doc["range2"]])
    box.log_frame(rec, "set", doc["vary"], doc["vary2"])
    if regions.get("stable"):
        P, Q = np.meshgrid(np.asarray(regions["values"]), np.asarray(regions["values2"]))
        counts = np.asarray(regions["stable"], dtype=int)
        shades = np.array([(242, 242, 242), (207, 227, 245), (143, 189, 230), (79, 143, 207), (42, 95, 158)])
        width, width2 = doc["range"][1] - doc["range"][0], doc["range2"][1] - doc["range2"][0]
        half = 0.5 * float(np.diff(regions["values"]).min()) if len(regions["values"]) > 1 else 0.5 * width
        half2 = 0.5 * float(np.diff(regions["values2"]).min()) if len(regions["values2"]) > 1 else 0.5 * width2
        rec.log(
            "set/regions",
            box.transform(),
            rr.Points2D(
                np.column_stack([P.ravel(), Q.ravel()]),
                colors=shades[np.clip(counts.ravel(), 0, 4)],
                radii=box.cell_radius(half, half2),
            ),
            rr.AnyValues(stable=counts.ravel().tolist()),
            static=True,
        )
    colours = {("fold", "asymptotic"): (0, 0, 0), ("hopf", "asymptotic"): (214, 39, 40),
               ("fold", "exact"): (31, 119, 180), ("hopf", "exact"): (255, 127, 14),
               ("period-doubling", "exact"): (44, 160, 44), ("branch-point", "asymptotic"): (148, 103, 189),
               ("neimark-sacker", "exact"): (255, 127, 14), ("branch-point", "exact"): (148, 103, 189)}  # fmt: skip
    for i, c in enumerate(doc["curves"]):
        strip = np.column_stack([c["values"], c["values2"]])
        rec.log(
            f"set/{c['kind']}{i}",
            box.transform(),
            rr.LineStrips2D(
                [strip], colors=[colours.get((c["kind"], c["source"]), (44, 160, 44))], radii=rr.Radius.ui_points(1.5)
            ),
            rr.AnyValues(source=c["source"]),
            static=True,
        )
    if doc.get("points"):
        rec.log(
            "set/points",
            box.transform(),
            rr.Points2D([[p["value"], p["value2"]] for p in doc["points"]], labels=[p["kind"] for p in doc["points"]],
                        radii=rr.Radius.ui_points(5.0)),
            static=True,
        )  # fmt: skip
    rec.flush()
    rec.disconnect()


_BASIN_COLOURS = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75)]
_BASIN_OTHER = {"unbounded": (34, 34, 34), "unclassified": (200, 200, 200)}


def write_basins_rrd(path: Path, doc: dict[str, Any]) -> None:
    """A basins document (:meth:`pendviz.chaos.Basins.to_dict`) as a Rerun recording: one 2D view
    ``/basins`` with every computed cell a square point at its initial state, coloured by its
    attractor (``/basins/attractor<k>``, labelled), and each periodic attractor's stroboscopic
    state starred at ``/basins/orbits``; the document itself as the recording's property.

    Parameters
    ----------
    path : Path
        The .rrd written.
    doc : dict
        The basins document.

    Returns
    -------
    None
    """
    import rerun as rr
    import rerun.blueprint as rrb

    (a, xs), (b, ys) = ((k, np.asarray(v, dtype=float)) for k, v in doc["axes"].items())
    labels = np.array([[-1 if v is None else v for v in row] for row in doc["labels"]], dtype=np.int64)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    rec = rr.RecordingStream("pendviz", send_properties=False)
    rec.save(str(path), default_blueprint=rrb.Blueprint(rrb.Spatial2DView(origin="/basins", name=f"basins: {a} × {b}")))
    rec.send_property("pendviz", rr.AnyValues(kind="basins", json=json_text(doc, indent=None)))
    box = PlotBox.around([xs], [ys])
    box.log_frame(rec, "basins", a, b)
    hx = 0.5 * float(np.diff(xs).min()) if xs.size > 1 else 0.5
    hy = 0.5 * float(np.diff(ys).min()) if ys.size > 1 else 0.5
    names = doc.get("state_names", [a, b])
    i, j = names.index(a), names.index(b)
    orbits, tags = [], []
    for k, att in enumerate(doc["attractors"]):
        cells = labels == k
        colour = _BASIN_OTHER.get(att["kind"], _BASIN_COLOURS[k % len(_BASIN_COLOURS)])
        tag = f"orbit {k + 1}: {att['periods']} T" if att["kind"] == "periodic" else att["kind"]
        if cells.any():
            rec.log(
                f"basins/attractor{k}",
                box.transform(),
                rr.Points2D(np.column_stack([X[cells], Y[cells]]), radii=box.cell_radius(hx, hy), colors=[colour]),
                rr.AnyValues(name=f"{tag}, {int(cells.sum())} cells"),
                static=True,
            )
        if att["kind"] == "periodic":
            orbits.append([att["state"][i], att["state"][j]])
            tags.append(tag)
    if orbits:
        rec.log(
            "basins/orbits",
            box.transform(),
            rr.Points2D(orbits, labels=tags, radii=rr.Radius.ui_points(6.0), colors=[(255, 255, 255)]),
            static=True,
        )
    rec.flush()
    rec.disconnect()
