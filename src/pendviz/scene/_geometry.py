"""Scene geometry from (model, state, time): the single source of what Rerun, MCAP and the viewer
draw, under the same names.

3D conventions (docs/conventions.md): a plane point (x, y-down) is (x, 0, −y) in the frame
``world/plane``, which is the world frame turned about world +Z by the model's frame angle (zero
unless the plane rotates). A body of angle θ has its local −Z axis along e(θ); its pose is the
rotation about +Y by −θ. Quaternions here are (x, y, z, w).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # not at run time: the Rerun writer's process draws without the models
    from ..models import Model

PLANE = "world/plane"
"""Entity path / frame of the plane of motion."""


def plane_to_3d(xy: np.ndarray) -> np.ndarray:
    """Plane coordinates (..., 2) → 3D points (..., 3) in the plane frame.

    Parameters
    ----------
    xy : (..., 2) ndarray
        Plane coordinates.

    Returns
    -------
    (..., 3) ndarray
        3D points (x, 0, −y): the plane is y = 0, its y axis downward along −z.
    """
    xy = np.asarray(xy, dtype=float)
    out = np.zeros(xy.shape[:-1] + (3,))
    out[..., 0] = xy[..., 0]
    out[..., 2] = -xy[..., 1]
    return out


def body_quaternion(theta: np.ndarray) -> np.ndarray:
    """(N,) angles → (N, 4) quaternions (x, y, z, w): rotation about +Y by −θ."""
    theta = np.asarray(theta, dtype=float)
    q = np.zeros(theta.shape + (4,))
    q[..., 1] = -np.sin(theta / 2)
    q[..., 3] = np.cos(theta / 2)
    return q


def frame_quaternion(angle: np.ndarray) -> np.ndarray:
    """(N,) angles → (N, 4) quaternions (x, y, z, w): rotation about +Z by ``angle``."""
    angle = np.asarray(angle, dtype=float)
    q = np.zeros(angle.shape + (4,))
    q[..., 2] = np.sin(angle / 2)
    q[..., 3] = np.cos(angle / 2)
    return q


@dataclass(frozen=True)
class Shape:
    """A solid fixed to a body, in the body's local frame (model length unit).

    Attributes
    ----------
    kind : str
        ``"box"`` (half_sizes), ``"sphere"`` (radius) or ``"capsule"`` (a rod: a cylinder of
        ``radius`` along the local z axis, half_sizes[2] from its centre to each cap's centre).
    center : tuple of 3 float
        The solid's centre in the body frame (model length unit).
    half_sizes : tuple of 3 float
        A box's half extents along the body's x, y, z; a capsule's half length in the last.
    radius : float
        A sphere's or capsule's radius (model length unit).
    color : tuple of 4 int
        RGBA, 0-255.
    """

    kind: str
    center: tuple[float, float, float]
    half_sizes: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    color: tuple[int, int, int, int] = (90, 140, 220, 255)

    @property
    def ends(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """A capsule's cap centres (its axis's ends) in the body frame."""
        x, y, z = self.center
        h = self.half_sizes[2]
        return (x, y, z - h), (x, y, z + h)


@dataclass(frozen=True)
class Body:
    """A drawn body: entity ``world/plane/<name>`` posed every frame.

    Attributes
    ----------
    name : str
        The body's name in the model (``link1``, ``mass``, ...).
    path : str
        Its entity path, ``world/plane/<name>``.
    shapes : tuple of Shape
        The solids it is drawn with, in its own frame.
    display_only : bool
        True where the shapes are drawing only (the equations use none of their sizes).
    """

    name: str
    path: str
    shapes: tuple[Shape, ...]
    display_only: bool = False


@dataclass(frozen=True)
class Spring:
    """A coil drawn along the line between two named points.

    Attributes
    ----------
    name, path : str
        The spring's name in the model and its entity path.
    start, end : str
        The named points it joins (:attr:`Frames.points`).
    turns : int
        Coils drawn.
    radius : float
        The coil's radius (model length unit; built at 5 % of :attr:`SceneSpec.length`).
    """

    name: str
    path: str
    start: str
    end: str
    turns: int = 8
    radius: float = 0.03


@dataclass(frozen=True)
class Damper:
    """A dashpot drawn beside the line between two named points.

    Attributes
    ----------
    name, path : str
        The damper's name and its entity path.
    start, end : str
        The named points it joins.
    offset : float
        How far beside the joining line it is drawn (model length unit).
    rest_length : float
        The distance between its ends at rest, which sizes its cup and piston (0: the current one).
    """

    name: str
    path: str
    start: str
    end: str
    offset: float
    rest_length: float = 0.0


@dataclass(frozen=True)
class Load:
    """An excitation arrow at ``anchor``; a force lies in the plane, a moment is drawn along −Y.

    Attributes
    ----------
    name, path : str
        The excitation's name (its amplitude parameter) and its entity path.
    anchor : str
        The named point the arrow starts at.
    moment : bool
        True for a moment (an arrow along the axis), False for a force.
    frequency : float
        Its angular frequency (rad per model time unit), for the arrow's animation.
    sign : float
        The sign of the load's amplitude (+1, −1, or 0 for none): the arrow's direction at t = 0.
    """

    name: str
    path: str
    anchor: str
    moment: bool
    frequency: float
    sign: float


@dataclass(frozen=True)
class SceneSpec:
    """The static part of a model's scene (lengths in the model's length unit).

    Attributes
    ----------
    model_id : str
    bodies, springs, loads, dampers : tuple
        The drawn :class:`Body`, :class:`Spring`, :class:`Load` and :class:`Damper` elements.
    pivot_path : (P, 3) ndarray
        Points of the pivot's path in the plane frame.
    length : float
        Characteristic size: arrows and markers scale with it.
    rotating : bool
        True where the plane of motion turns in the world (the rotating-plane models).
    plane_half_size : tuple of 2 float
        The drawn plane's half width and half height.
    trail_body : str
        The body whose path is drawn as a trail.
    points : tuple of str
        The model's named points, as :attr:`Frames.points` holds them.
    support : (S, 2, 3) ndarray
        Line segments of a fixed pivot's hatched support in the plane frame (none for a moving
        pivot, whose path is drawn instead).
    scale_bar : (3, 2, 3) ndarray
        The segments of a scale bar (the bar and its end ticks) in the plane frame.
    scale_label : str
        The scale bar's length with the model's unit, e.g. "0.2 m".
    """

    model_id: str
    bodies: tuple[Body, ...]
    springs: tuple[Spring, ...]
    loads: tuple[Load, ...]
    pivot_path: np.ndarray
    length: float
    rotating: bool
    plane_half_size: tuple[float, float]
    trail_body: str
    points: tuple[str, ...] = field(default=())
    dampers: tuple[Damper, ...] = field(default=())
    support: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    scale_bar: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    scale_label: str = ""


@dataclass(frozen=True)
class Frames:
    """Poses and geometry at N samples; arrays index (element, sample, ...). Quaternions are
    (x, y, z, w); positions are in the model's length unit.

    Attributes
    ----------
    t : (N,) ndarray
        Sample times (model time unit).
    plane_quat : (N, 4) ndarray
        Orientation of the plane frame in the world.
    points : dict of str to (N, 3) ndarray
        Each named point in the plane frame.
    body_pos : (B, N, 3) ndarray
        Body origins (centres of mass) in the plane frame, in :attr:`SceneSpec.bodies` order.
    body_quat : (B, N, 4) ndarray
        Body orientations in the plane frame.
    load_origin : (E, N, 3) ndarray
        Where each load's arrow starts.
    load_vector : (E, N, 3) ndarray
        Each load's arrow, scaled for drawing.
    """

    t: np.ndarray
    plane_quat: np.ndarray
    points: dict[str, np.ndarray]
    body_pos: np.ndarray
    body_quat: np.ndarray
    load_origin: np.ndarray
    load_vector: np.ndarray

    def __len__(self) -> int:
        return int(self.t.shape[0])


def _pivot_path(model: Model, q0: np.ndarray, t_end: float) -> np.ndarray:
    kind = model.metadata["pivot"]["kind"]
    if kind == "fixed":
        return plane_to_3d(
            np.array([model.point_positions(0.0, q0)["pivot" if "pivot" in model.metadata["points"] else "origin"]])
        )
    freqs = [
        abs(v)
        for k, v in {**model.parameters, **model.derived}.items()
        if k in model.metadata["pivot"].get("frequencies", [])
    ] or [2 * math.pi / max(t_end, 1e-9)]
    slowest = min(f for f in freqs if f > 0) if any(f > 0 for f in freqs) else 2 * math.pi / max(t_end, 1e-9)
    span = min(t_end, 20 * 2 * math.pi / slowest) if t_end > 0 else 2 * math.pi / slowest
    ts = np.linspace(0.0, span, 2000)
    return plane_to_3d(np.array([model.point_positions(float(t), q0)["pivot"] for t in ts]))


def build_scene(model: Model, *, t_end: float = 0.0) -> SceneSpec:
    """The static scene of ``model`` (shapes from its declaration, sizes in its length unit).

    Parameters
    ----------
    model : Model
        The model.
    t_end : float
        The run's end (a moving pivot's path is drawn over it), model time units.

    Returns
    -------
    SceneSpec
        Bodies, springs, dampers, loads, pivot path, support and scale bar, and the machine's length.
    """
    meta = model.metadata
    q0 = model.equilibrium()
    pts0 = {k: np.array(v) for k, v in model.point_positions(0.0, q0).items()}
    angles0 = model.body_angles(0.0, q0)
    base = pts0.get("pivot", pts0["origin"])
    length = max([float(np.hypot(*(p - base))) for p in pts0.values()] + [0.5])
    bodies = _bodies(model, q0, pts0, angles0, length)
    springs = tuple(
        Spring(s["name"], f"{PLANE}/springs/{s['name']}", s["start"], s["end"], 10, 0.05 * length)
        for s in meta["springs"]
    )
    loads = []
    for e, (anchor, moment) in zip(model.excitations, meta["load_anchors"]):
        values = {**model.parameters, **model.derived}
        amp = values.get(e.amplitude, 0.0)
        loads.append(
            Load(
                e.name,
                f"{PLANE}/loads/{e.name.replace(' ', '_')}",
                anchor,
                bool(moment),
                float(values.get(e.frequency, 0.0)),
                float(np.sign(amp)),
            )
        )
    dampers = tuple(
        Damper(
            d["name"],
            f"{PLANE}/dampers/{d['name']}",
            d["start"],
            d["end"],
            0.14 * length,
            float(np.hypot(*(pts0[d["end"]] - pts0[d["start"]]))),
        )  # fmt: skip
        for d in meta.get("dampers", [])
    )
    trail = bodies[-1].name if bodies else "origin"
    half = (1.3 * length, 1.3 * length)
    support, bar, label = _decorations(model, pts0, base, length)
    return SceneSpec(
        model.id,
        tuple(bodies),
        springs,
        tuple(loads),
        _pivot_path(model, q0, t_end),
        length,
        meta["frame_rate"] is not None,
        half,
        trail,
        tuple(meta["points"]),
        dampers,
        support,
        bar,
        label,
    )


def _bodies(
    model: Model, q0: np.ndarray, pts0: dict[str, np.ndarray], angles0: dict[str, float], length: float
) -> list[Body]:
    """The drawn bodies at rest: rods as capsules at least :data:`ROD_WIDTH` thick (derived for
    rigid bodies declared without a shape), plates as boxes, particles as spheres enlarged together
    so that the largest is at least :data:`PARTICLE_RADIUS`."""
    meta = model.metadata
    bodies = []
    declared = [
        float(b["shape"].get("radius", 0.05 * length)) for b in meta["bodies"] if b["shape"].get("type") == "sphere"
    ]
    enlarge = max(1.0, PARTICLE_RADIUS * length / max(declared)) if declared else 1.0
    undeclared = _derived_rods(model, q0)
    for info in model.metadata["bodies"]:
        name = info["name"]
        shape: dict[str, Any] = undeclared.get(name) or info["shape"]
        c = pts0[info["point"]]
        theta = angles0.get(name, 0.0)
        shapes: list[Shape] = []
        display_only = bool(shape.get("display_only"))
        color = (160, 160, 170, 255) if display_only else (90, 140, 220, 255)
        if shape.get("type") == "rod":  # drawn at least ROD_WIDTH thick, whatever its declared width
            width = max(float(shape.get("width", 0.0)), ROD_WIDTH * length)
            a = pts0[shape["from"]]
            shapes += _rod(a, pts0[shape["to"]] if "to" in shape else 2 * c - a, c, theta, width, color)
        elif shape.get("type") == "box":
            ends = [_local(pts0[shape[k]], c, theta) for k in ("from", "to")]
            mid = (ends[0] + ends[1]) / 2
            half_len = float(np.linalg.norm(ends[1] - ends[0])) / 2
            w = max(float(shape.get("width", 0.05 * length)), ROD_WIDTH * length) / 2
            shapes.append(Shape("box", _triple(mid), (w, 2 * w, max(half_len, w)), color=color))
            shapes.append(Shape("sphere", (0.0, 0.0, 0.0), radius=0.5 * w, color=(230, 90, 60, 255)))
        else:
            radius = enlarge * float(shape.get("radius", 0.05 * length))  # the largest ≥ PARTICLE_RADIUS
            shapes.append(Shape("sphere", (0.0, 0.0, 0.0), radius=radius, color=(230, 150, 60, 255)))
        bodies.append(Body(name, f"{PLANE}/{name}", tuple(shapes), display_only))
    return bodies


ROD_WIDTH = 0.07
"""A rod's least drawn diameter, in units of the scene's length (its declared width where larger)."""
PARTICLE_RADIUS = 0.06
"""The largest particle's least drawn radius, in units of the scene's length (all particles are
enlarged by one factor: their declared sizes keep their proportions)."""
PIN_COLOR = (70, 70, 80, 255)
"""The joints' pins at a rod's ends."""


def _local(p: np.ndarray, c: np.ndarray, theta: float) -> np.ndarray:
    """A plane point in the frame of a body at ``c`` of angle θ (its axis e(θ) along local −Z)."""
    d = p - c
    ct, st = math.cos(theta), math.sin(theta)
    return np.array([d[0] * ct - d[1] * st, 0.0, -(d[0] * st + d[1] * ct)])


def _rod(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, theta: float, width: float, color: tuple[int, int, int, int]
) -> list[Shape]:
    """A rod from ``a`` to ``b`` as a capsule of diameter ``width``, pins at both ends (the joints)
    and a marker at its centre of mass ``c``."""
    ends = [_local(p, c, theta) for p in (a, b)]
    mid, r = (ends[0] + ends[1]) / 2, width / 2
    half_len = float(np.linalg.norm(ends[1] - ends[0])) / 2
    pins = [Shape("sphere", _triple(e), radius=1.3 * r, color=PIN_COLOR) for e in ends]
    centre = Shape("sphere", (0.0, 0.0, 0.0), radius=0.8 * r, color=(230, 90, 60, 255))
    return [Shape("capsule", _triple(mid), (r, r, half_len), radius=r, color=color), *pins, centre]


def _triple(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _decorations(
    model: Model, pts0: dict[str, np.ndarray], base: np.ndarray, length: float
) -> tuple[np.ndarray, np.ndarray, str]:
    """A fixed pivot's hatched support (above it where the machine hangs below it at rest) and a
    scale bar beside the support, right of the pivot (the framing holds both)."""
    from ._decor import scale_bar, scale_bar_segments, support_hatch

    pivot3, rest = plane_to_3d(base), plane_to_3d(np.array(list(pts0.values())))
    fixed = model.metadata["pivot"]["kind"] == "fixed"
    hangs = float(rest[:, 2].mean()) <= float(pivot3[2])
    support = support_hatch(pivot3, length, up=hangs) if fixed else np.zeros((0, 2, 3))
    value, label = scale_bar(length, model.length_unit)
    top = max(float(rest[:, 2].max()), float(pivot3[2])) + 0.1 * length
    origin = np.array([float(pivot3[0]) + 0.35 * length, 0.0, top])
    return support, scale_bar_segments(origin, value, length), label


def compute_frames(model: Model, spec: SceneSpec, t: np.ndarray, y: np.ndarray) -> Frames:
    """Poses and arrows of every element at the samples (t (N,), y (N, state size)).

    Parameters
    ----------
    model : Model
        The model.
    spec : SceneSpec
        Its scene (:func:`build_scene`).
    t : (N,) ndarray
        Sample times.
    y : (N, state_size) ndarray
        States.

    Returns
    -------
    Frames
        The times, the plane's orientation, the named points, the bodies' positions and
        orientations, and the load arrows' origins and vectors.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(y, dtype=float)[:, : model.n]
    names = spec.points
    pts = model.point_positions_many(t, q)
    angle_index = {name: j for j, name in enumerate(model.metadata["angles"])}
    all_angles = model.body_angles_many(t, q)
    body_angle = np.array(
        [all_angles[angle_index[b.name]] if b.name in angle_index else np.zeros(t.size) for b in spec.bodies]
    ).reshape(len(spec.bodies), t.size)
    load_dirs = model.load_directions_many(t, q)
    points = {name: plane_to_3d(pts[j]) for j, name in enumerate(names)}
    body_pos = np.array([points[b.name] for b in spec.bodies]).reshape(len(spec.bodies), t.size, 3)
    body_quat = body_quaternion(body_angle)
    plane_quat = frame_quaternion(model.frame_angles(t))
    scale = 0.35 * spec.length
    origins, vectors = [], []
    for j, load in enumerate(spec.loads):
        s = load.sign * np.cos(load.frequency * t) * scale
        origins.append(points[load.anchor])
        if load.moment:
            v = np.zeros((t.size, 3))
            v[:, 1] = -s
        else:
            v = plane_to_3d(load_dirs[j]) * s[:, None]
        vectors.append(v)
    empty = np.zeros((0, t.size, 3))
    return Frames(
        t,
        plane_quat,
        points,
        body_pos,
        body_quat,
        np.array(origins) if origins else empty,
        np.array(vectors) if vectors else empty,
    )


GHOST_ALPHA = 90
"""Opacity (of 255) of the asymptotic overlay's ghost bodies."""


def ghost_path(path: str) -> str:
    """Entity path of a body's ghost (the asymptotic overlay): under ``world/plane/ghost``.

    Parameters
    ----------
    path : str
        The body's entity path.

    Returns
    -------
    str
        The ghost's entity path.
    """
    return path.replace(PLANE + "/", PLANE + "/ghost/", 1)


def ghost_color(color: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """A translucent, lighter copy of a body colour for its ghost.

    Parameters
    ----------
    color : tuple of int
        RGBA, 0-255.

    Returns
    -------
    tuple of int
        The ghost's RGBA.
    """
    r, g, b, _ = color
    return (int(r + (255 - r) * 0.4), int(g + (255 - g) * 0.4), int(b + (255 - b) * 0.4), GHOST_ALPHA)


def plane_rectangle(spec: SceneSpec) -> np.ndarray:
    """Corners (5, 3) of the translucent rectangle drawn for a rotating plane (closed loop).

    Parameters
    ----------
    spec : SceneSpec
        The scene.

    Returns
    -------
    (5, 3) ndarray
        The corners, the first repeated.
    """
    hx, hz = spec.plane_half_size
    return np.array([[-hx, 0, hz * 0.3], [hx, 0, hz * 0.3], [hx, 0, -hz], [-hx, 0, -hz], [-hx, 0, hz * 0.3]])


__all__ = [
    "Body",
    "Frames",
    "Load",
    "PLANE",
    "SceneSpec",
    "Shape",
    "Spring",
    "build_scene",
    "compute_frames",
    "Damper",
    "plane_rectangle",
    "plane_to_3d",
]


UNDECLARED = {"type": "sphere", "radius": 0.05}
"""The shape the mechanics gives a rigid body declared without one."""


def _derived_rods(model: Model, q0: np.ndarray) -> dict[str, dict[str, Any]]:
    """Rods for the rigid bodies declared without a shape, from the model's points: the points
    fixed on a body's axis (on the line through its centre along e(θ) in two random states as at
    rest) are its joints; the rod spans the outermost two, or runs from the one joint through the
    centre to as far beyond it. A body with no point on its axis keeps its sphere."""
    bodies = [b for b in model.metadata["bodies"] if b.get("kind") == "rigid" and b["shape"] == UNDECLARED]
    if not bodies:
        return {}
    rng = np.random.default_rng(0)
    states = [q0, q0 + rng.uniform(-0.6, 0.6, q0.shape), q0 + rng.uniform(-0.6, 0.6, q0.shape)]
    views = [(model.point_positions(0.0, q), model.body_angles(0.0, q)) for q in states]
    out: dict[str, dict[str, Any]] = {}
    for body in bodies:
        name, centre = body["name"], body["point"]
        if name not in views[0][1]:
            continue
        along: dict[str, float] = {}
        for p in views[0][0]:
            offsets = []
            for points, angles in views:
                e = np.array([math.sin(angles[name]), math.cos(angles[name])])  # e(θ), plane y down
                d = np.asarray(points[p], dtype=float) - np.asarray(points[centre], dtype=float)
                offsets.append((float(d @ e), abs(float(d[0] * e[1] - d[1] * e[0]))))
            size = max(1.0, max(abs(a) for a, _ in offsets))
            if p != centre and all(abs(a - offsets[0][0]) < 1e-9 * size and c < 1e-9 * size for a, c in offsets):
                along[p] = offsets[0][0]
        if along:
            first, last = min(along, key=along.__getitem__), max(along, key=along.__getitem__)
            out[name] = {"type": "rod", "from": first, "to": last} if first != last else {"type": "rod", "from": first}
    return out
