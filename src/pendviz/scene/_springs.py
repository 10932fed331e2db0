"""Springs and dampers as drawn: coils that stretch with the spring (points in 3D or in the
spring's own frame) and a damper's cylinder and rod, at the samples of a run's frames."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ._geometry import Frames, SceneSpec


@dataclass(frozen=True)
class Coils:
    """Springs drawn in their own frames: the coil's points are ``origin + R(rotation) · points``.
    The frame's z axis runs along the spring from its start to its end, y is the plane's normal
    (+Y) and x = y × z lies in the plane; its origin is the start. In this frame only the points'
    z (= fraction of the way · length) changes as the spring stretches.

    Attributes
    ----------
    origin : (N, 3) ndarray
        The springs' start points, in the plane frame (model length unit).
    rotation : (N, 4) ndarray
        Quaternions (x, y, z, w) of the springs' frames in the plane frame.
    xy : (M, 2) ndarray
        x, y of the coil's points in the spring's frame: the same in every frame.
    z : (N, M) ndarray
        z of the coil's points in the spring's frame: fraction of the way · length.
    """

    origin: np.ndarray
    rotation: np.ndarray
    xy: np.ndarray
    z: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """(N, M, 3) the coils in the springs' frames."""
        out = np.empty(self.z.shape + (3,))
        out[:, :, :2] = self.xy
        out[:, :, 2] = self.z
        return out


COIL_POINTS_PER_TURN = 10
"""Points per turn of a drawn spring coil."""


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


def coils(
    start: np.ndarray, end: np.ndarray, *, turns: int, radius: float, per_turn: int = COIL_POINTS_PER_TURN
) -> Coils:
    """The coils of springs from ``start`` to ``end`` ((N, 3) each, plane frame) in their own
    frames (:class:`Coils`): the outputs that can pose a line (MCAP) send the frame and points
    whose x, y never change, which compress far better than the same coil in the plane frame.

    Parameters
    ----------
    start, end : (N, 3) ndarray
        The springs' ends, plane frame.
    turns : int
        Coil turns.
    radius : float
        Coil radius, the model's length unit.
    per_turn : int
        Points per turn.

    Returns
    -------
    Coils
        Each coil's frame (origin, rotation) and its points in that frame (x, y fixed, z
        scaled with the spring's length).
    """
    from scipy.spatial.transform import Rotation

    start, end = np.atleast_2d(np.asarray(start, dtype=float)), np.atleast_2d(np.asarray(end, dtype=float))
    _, length, x, y, z = _spring_axes(start, end)
    s, px, py = _coil_profile(turns, float(radius), per_turn)
    rotation = Rotation.from_matrix(np.stack([x, y, z], axis=-1)).as_quat()
    return Coils(start, rotation, np.column_stack([px, py]), s[None, :] * length[:, None])


def helix(
    start: np.ndarray, end: np.ndarray, *, turns: int, radius: float, per_turn: int = COIL_POINTS_PER_TURN
) -> np.ndarray:
    """Points of a coil from ``start`` to ``end`` (3D, in the plane frame): (M, 3) for one pair of
    points, (N, M, 3) for N pairs. The coils stretch and shrink with the spring; the helix winds
    about its axis in the plane's normal (Y) and the in-plane perpendicular directions. The same
    points as :func:`coils` posed by their frames.

    Parameters
    ----------
    start, end : ndarray
        The ends, (3,) or (N, 3), plane frame.
    turns : int
        Coil turns.
    radius : float
        Coil radius, the model's length unit.
    per_turn : int
        Points per turn.

    Returns
    -------
    ndarray
        (M, 3) or (N, M, 3) points.
    """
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
    """The coils of every spring at sample ``k``.

    Parameters
    ----------
    spec : SceneSpec
        The scene.
    frames : Frames
        The poses (:func:`compute_frames`).
    k : int
        The sample.

    Returns
    -------
    list of (M, 3) ndarray
        One coil per spring.
    """
    return [
        helix(frames.points[s.start][k], frames.points[s.end][k], turns=s.turns, radius=s.radius) for s in spec.springs
    ]


def spring_strips_many(spec: SceneSpec, frames: Frames, indices: np.ndarray) -> list[np.ndarray]:
    """Per spring, its coils (len(indices), M, 3) at the given samples.

    Parameters
    ----------
    spec : SceneSpec
        The scene.
    frames : Frames
        The poses (:func:`compute_frames`).
    indices : (K,) ndarray of int
        The samples drawn.

    Returns
    -------
    list of (K, M, 3) ndarray
        One per spring.
    """
    return [
        helix(frames.points[s.start][indices], frames.points[s.end][indices], turns=s.turns, radius=s.radius)
        for s in spec.springs
    ]


def drawn_points(spec: SceneSpec) -> int:
    """Points drawn at each display sample for the springs' coils and the dampers' segments.

    Parameters
    ----------
    spec : SceneSpec
        The scene.

    Returns
    -------
    int
        Points per display sample.
    """
    coil = [_coil_profile(s.turns, float(s.radius), COIL_POINTS_PER_TURN)[0].size for s in spec.springs]
    return sum(coil) + 2 * DASHPOT_SEGMENTS * len(spec.dampers)


def spring_coils_many(spec: SceneSpec, frames: Frames, indices: np.ndarray) -> list[Coils]:
    """Per spring, its coils at the given samples in the spring's own frame (:func:`coils`).

    Parameters
    ----------
    spec : SceneSpec
        The scene.
    frames : Frames
        The poses (:func:`compute_frames`).
    indices : (K,) ndarray of int
        The samples drawn.

    Returns
    -------
    list of Coils
        One per spring.
    """
    return [
        coils(frames.points[s.start][indices], frames.points[s.end][indices], turns=s.turns, radius=s.radius)
        for s in spec.springs
    ]


DASHPOT_SEGMENTS = 8
"""Line segments of a drawn dashpot: two brackets, the cup (bottom, two walls, its stem) and the
piston (plate and rod)."""


DASHPOT_STRIPS = np.array([[7, 6, 8, 9, 8, 3, 1, 0], [10, 11, 12, 13, 15, 15, 15, 15]])
"""The dashpot's segments' end points (indices into :func:`damper_segments`' 16) as two polylines
of eight points (retracing, or repeating the last point): the cup with its stem and bracket, the
piston's plate with its rod — for a writer whose cost is per strip (Rerun's)."""


def damper_segments(spec: SceneSpec, frames: Frames, indices: np.ndarray) -> list[np.ndarray]:
    """Per damper, (len(indices), 2 · DASHPOT_SEGMENTS, 3): a dashpot beside the line joining its
    ends, in the plane (its offset along the line's in-plane normal), its cup fixed to the start
    and its piston to the end, so that the piston slides in the cup as the damper's length changes
    (the cup and the piston are sized by the damper's length at rest).

    Parameters
    ----------
    spec : SceneSpec
        The scene.
    frames : Frames
        The poses (:func:`compute_frames`).
    indices : (K,) ndarray of int
        The samples drawn.

    Returns
    -------
    list of ndarray
        Per damper, its segments' end points.
    """
    out = []
    for d in spec.dampers:
        a, b = frames.points[d.start][indices], frames.points[d.end][indices]
        axis = b - a
        size = np.linalg.norm(axis, axis=1, keepdims=True)
        u = np.where(size > 1e-12, axis / np.maximum(size, 1e-300), [0.0, 0.0, -1.0])
        n = np.cross(u, [0.0, 1.0, 0.0])  # in the plane (x, z), normal to the line
        rest = d.rest_length if d.rest_length > 0 else size
        wall, cup = 0.35 * d.offset * n, 0.45 * rest * u
        a1, b1 = a + d.offset * n, b + d.offset * n
        bottom, plate = a1 + 0.15 * rest * u, b1 - 0.55 * rest * u
        ends = [
            (a, a1), (a1, bottom), (bottom - wall, bottom + wall), (bottom - wall, bottom - wall + cup),
            (bottom + wall, bottom + wall + cup), (plate - 0.8 * wall, plate + 0.8 * wall), (plate, b1), (b1, b),
        ]  # fmt: skip
        seg = np.empty((len(indices), 2 * DASHPOT_SEGMENTS, 3))
        for k, (p, q) in enumerate(ends):
            seg[:, 2 * k], seg[:, 2 * k + 1] = p, q
        out.append(seg)
    return out
