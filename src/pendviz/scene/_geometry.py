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
from functools import lru_cache

import numpy as np

from ..models import Model

PLANE = "world/plane"
"""Entity path / frame of the plane of motion."""


def plane_to_3d(xy: np.ndarray) -> np.ndarray:
    """Plane coordinates (..., 2) → 3D points (..., 3) in the plane frame."""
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
    """A solid fixed to a body, in the body's local frame (model length unit)."""

    kind: str
    """``"box"`` (half_sizes) or ``"sphere"`` (radius)."""
    center: tuple[float, float, float]
    half_sizes: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    color: tuple[int, int, int, int] = (90, 140, 220, 255)


@dataclass(frozen=True)
class Body:
    """A drawn body: entity ``world/plane/<name>`` posed every frame."""

    name: str
    path: str
    shapes: tuple[Shape, ...]
    display_only: bool = False


@dataclass(frozen=True)
class Spring:
    name: str
    path: str
    start: str
    end: str
    turns: int = 8
    radius: float = 0.03


@dataclass(frozen=True)
class Damper:
    """A dashpot drawn beside the line between two named points."""

    name: str
    path: str
    start: str
    end: str
    offset: float


@dataclass(frozen=True)
class Load:
    """An excitation arrow at ``anchor``; a force lies in the plane, a moment is drawn along −Y."""

    name: str
    path: str
    anchor: str
    moment: bool
    frequency: float
    sign: float


@dataclass(frozen=True)
class SceneSpec:
    """The static part of a model's scene."""

    model_id: str
    bodies: tuple[Body, ...]
    springs: tuple[Spring, ...]
    loads: tuple[Load, ...]
    pivot_path: np.ndarray
    """(P, 3) points of the pivot's path in the plane frame."""
    length: float
    """Characteristic size (model length unit): arrows and markers scale with it."""
    rotating: bool
    plane_half_size: tuple[float, float]
    trail_body: str
    points: tuple[str, ...] = field(default=())
    dampers: tuple[Damper, ...] = field(default=())


@dataclass(frozen=True)
class Frames:
    """Poses and geometry at N samples; arrays index (element, sample, ...)."""

    t: np.ndarray
    plane_quat: np.ndarray
    """(N, 4) orientation of the plane frame in the world."""
    points: dict[str, np.ndarray]
    """Point name → (N, 3) in the plane frame."""
    body_pos: np.ndarray
    """(B, N, 3) body origins (centres of mass) in the plane frame."""
    body_quat: np.ndarray
    """(B, N, 4)."""
    load_origin: np.ndarray
    """(E, N, 3)."""
    load_vector: np.ndarray
    """(E, N, 3), scaled for drawing."""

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
    """The static scene of ``model`` (shapes from its declaration, sizes in its length unit)."""
    meta = model.metadata
    q0 = model.equilibrium()
    pts0 = {k: np.array(v) for k, v in model.point_positions(0.0, q0).items()}
    angles0 = model.body_angles(0.0, q0)
    base = pts0.get("pivot", pts0["origin"])
    length = max([float(np.hypot(*(p - base))) for p in pts0.values()] + [0.5])
    bodies = []
    for info in model.metadata["bodies"]:
        name, shape = info["name"], info["shape"]
        c = pts0[info["point"]]
        theta = angles0.get(name, 0.0)
        shapes: list[Shape] = []
        display_only = bool(shape.get("display_only"))
        color = (160, 160, 170, 255) if display_only else (90, 140, 220, 255)
        if shape.get("type") in ("rod", "box"):
            a, b = pts0[shape["from"]], pts0[shape["to"]]
            # local coordinates: rotate the plane offsets by +θ so the body axis maps to local −Z
            local = []
            for p in (a, b):
                d = p - c
                ct, st = math.cos(theta), math.sin(theta)
                along = d[0] * st + d[1] * ct  # component along e(θ)
                across = d[0] * ct - d[1] * st  # component along n(θ)
                local.append(np.array([across, 0.0, -along]))
            mid = (local[0] + local[1]) / 2
            half_len = float(np.linalg.norm(local[1] - local[0])) / 2
            w = float(shape.get("width", 0.05 * length)) / 2
            depth = w if shape.get("type") == "rod" else 2 * w
            shapes.append(Shape("box", tuple(mid), (w, depth, max(half_len, w)), color=color))
            shapes.append(Shape("sphere", (0.0, 0.0, 0.0), radius=1.4 * w, color=(230, 90, 60, 255)))
        else:
            radius = float(shape.get("radius", 0.05 * length))
            shapes.append(Shape("sphere", (0.0, 0.0, 0.0), radius=radius, color=(230, 150, 60, 255)))
        bodies.append(Body(name, f"{PLANE}/{name}", tuple(shapes), display_only))
    springs = tuple(
        Spring(s["name"], f"{PLANE}/springs/{s['name']}", s["start"], s["end"], 8, 0.04 * length)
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
        Damper(d["name"], f"{PLANE}/dampers/{d['name']}", d["start"], d["end"], 0.1 * length)
        for d in meta.get("dampers", [])
    )
    trail = bodies[-1].name if bodies else "origin"
    half = (1.3 * length, 1.3 * length)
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
    )


def compute_frames(model: Model, spec: SceneSpec, t: np.ndarray, y: np.ndarray) -> Frames:
    """Poses and arrows of every element at the samples (t (N,), y (N, state size))."""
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


@dataclass(frozen=True)
class Coils:
    """Springs drawn in their own frames: the coil's points are ``origin + R(rotation) · points``.
    The frame's z axis runs along the spring from its start to its end, y is the plane's normal
    (+Y) and x = y × z lies in the plane; its origin is the start. In this frame only the points'
    z (= fraction of the way · length) changes as the spring stretches."""

    origin: np.ndarray
    """(N, 3) the springs' start points, in the plane frame."""
    rotation: np.ndarray
    """(N, 4) quaternions (x, y, z, w) of the springs' frames in the plane frame."""
    xy: np.ndarray
    """(M, 2) x, y of the coil's points in the spring's frame: the same in every frame."""
    z: np.ndarray
    """(N, M) z of the coil's points in the spring's frame: fraction of the way · length."""

    @property
    def points(self) -> np.ndarray:
        """(N, M, 3) the coils in the springs' frames."""
        out = np.empty(self.z.shape + (3,))
        out[:, :, :2] = self.xy
        out[:, :, 2] = self.z
        return out


@lru_cache(maxsize=64)
def _coil_profile(turns: int, radius: float, per_turn: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fraction of the way s (M,), and x, y of each coil point in the spring's frame."""
    m = turns * per_turn
    s = np.linspace(0.0, 1.0, m + 1)
    envelope = np.clip(np.minimum(s, 1 - s) * 12, 0, 1)  # straight lead-in and lead-out
    phase = 2 * np.pi * turns * s
    for a in (s, envelope, phase):
        a.flags.writeable = False
    return s, -radius * envelope * np.cos(phase), radius * envelope * np.sin(phase)


def _spring_axes(
    start: np.ndarray, end: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(N, 3) axis = end − start, (N,) its length and the unit axes x, y, z of the springs' frames.
    A spring of zero length points along −Z; one along Y (never, for planar models) takes x = +X."""
    axis = end - start
    length = np.linalg.norm(axis, axis=1)
    z = np.where(length[:, None] > 0, axis / np.where(length > 0, length, 1.0)[:, None], np.array([0.0, 0.0, -1.0]))
    x = np.cross(np.array([0.0, 1.0, 0.0]), z)
    norm = np.linalg.norm(x, axis=1, keepdims=True)
    x = np.where(norm > 1e-12, x / np.where(norm > 1e-12, norm, 1.0), np.array([1.0, 0.0, 0.0]))
    return axis, length, x, np.cross(z, x), z


def coils(start: np.ndarray, end: np.ndarray, *, turns: int, radius: float, per_turn: int = 12) -> Coils:
    """The coils of springs from ``start`` to ``end`` ((N, 3) each, plane frame) in their own
    frames (:class:`Coils`): the outputs that can pose a line (MCAP) send the frame and points
    whose x, y never change, which compress far better than the same coil in the plane frame."""
    from scipy.spatial.transform import Rotation

    start, end = np.atleast_2d(np.asarray(start, dtype=float)), np.atleast_2d(np.asarray(end, dtype=float))
    _, length, x, y, z = _spring_axes(start, end)
    s, px, py = _coil_profile(turns, float(radius), per_turn)
    rotation = Rotation.from_matrix(np.stack([x, y, z], axis=-1)).as_quat()
    return Coils(start, rotation, np.column_stack([px, py]), s[None, :] * length[:, None])


def helix(start: np.ndarray, end: np.ndarray, *, turns: int, radius: float, per_turn: int = 12) -> np.ndarray:
    """Points of a coil from ``start`` to ``end`` (3D, in the plane frame): (M, 3) for one pair of
    points, (N, M, 3) for N pairs. The coils stretch and shrink with the spring; the helix winds
    about its axis in the plane's normal (Y) and the in-plane perpendicular directions. The same
    points as :func:`coils` posed by their frames."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    single = start.ndim == 1
    start, end = np.atleast_2d(start), np.atleast_2d(end)
    axis, _, x, y, _ = _spring_axes(start, end)
    s, px, py = _coil_profile(turns, float(radius), per_turn)
    # out = start + s·axis + px·x + py·y, in place (the arrays are large: a recording draws ~10⁵
    # coils of ~10² points per chunk)
    out = np.multiply(s[None, :, None], axis[:, None, :])
    out += start[:, None, :]
    out += px[None, :, None] * x[:, None, :]
    out += py[None, :, None] * y[:, None, :]
    return out[0] if single else out


def spring_strips(spec: SceneSpec, frames: Frames, k: int) -> list[np.ndarray]:
    """The coils of every spring at sample ``k``."""
    return [
        helix(frames.points[s.start][k], frames.points[s.end][k], turns=s.turns, radius=s.radius) for s in spec.springs
    ]


def spring_strips_many(spec: SceneSpec, frames: Frames, indices: np.ndarray) -> list[np.ndarray]:
    """Per spring, its coils (len(indices), M, 3) at the given samples."""
    return [
        helix(frames.points[s.start][indices], frames.points[s.end][indices], turns=s.turns, radius=s.radius)
        for s in spec.springs
    ]


def spring_coils_many(spec: SceneSpec, frames: Frames, indices: np.ndarray) -> list[Coils]:
    """Per spring, its coils at the given samples in the spring's own frame (:func:`coils`)."""
    return [
        coils(frames.points[s.start][indices], frames.points[s.end][indices], turns=s.turns, radius=s.radius)
        for s in spec.springs
    ]


def damper_segments(spec: SceneSpec, frames: Frames, indices: np.ndarray) -> list[np.ndarray]:
    """Per damper, (len(indices), 4, 3): the cylinder (first 60 % of the way) and the piston rod
    (last 60 %) as two segments, offset from the joining line out of the plane (−Y)."""
    out = []
    for d in spec.dampers:
        a, b = frames.points[d.start][indices], frames.points[d.end][indices]
        shift = np.array([0.0, -d.offset, 0.0])
        seg = np.empty((len(indices), 4, 3))
        seg[:, 0] = a + shift
        seg[:, 1] = a + 0.6 * (b - a) + shift
        seg[:, 2] = a + 0.4 * (b - a) + shift
        seg[:, 3] = b + shift
        out.append(seg)
    return out


GHOST_ALPHA = 90
"""Opacity (of 255) of the asymptotic overlay's ghost bodies."""


def ghost_path(path: str) -> str:
    """Entity path of a body's ghost (the asymptotic overlay): under ``world/plane/ghost``."""
    return path.replace(PLANE + "/", PLANE + "/ghost/", 1)


def ghost_color(color: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """A translucent, lighter copy of a body colour for its ghost."""
    r, g, b, _ = color
    return (int(r + (255 - r) * 0.4), int(g + (255 - g) * 0.4), int(b + (255 - b) * 0.4), GHOST_ALPHA)


def plane_rectangle(spec: SceneSpec) -> np.ndarray:
    """Corners (5, 3) of the translucent rectangle drawn for a rotating plane (closed loop)."""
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
    "helix",
    "spring_strips",
    "spring_strips_many",
    "damper_segments",
    "Damper",
    "plane_rectangle",
    "plane_to_3d",
]
