"""Where a 3D view starts: the box the machine fills over a run (world coordinates, Z up) and
a camera that holds all of it, so the first look shows the whole machine rather than the inside of
its links."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._geometry import Frames, SceneSpec, plane_rectangle

FIELD_OF_VIEW = 45.0
"""Degrees, the vertical field of view assumed where the viewer's own is not known (a recording's
layout for Rerun and Foxglove, which open at 45-60°); the live viewer frames with its client's."""

FILL = 0.8
"""The share of the view's height (or width, where the machine is wider than the view) the
machine's extent fills when framed with the view's own field of view and aspect."""

FILL_ASSUMED = 0.75
"""The share it fills at :data:`FIELD_OF_VIEW` where the field of view is assumed: 0.54 in a
60° view, so 50-80 % either way."""

VIEWS = {"front": (0.0, -1.0, 0.0), "side": (1.0, 0.0, 0.0), "top": (0.0, -1e-3, 1.0)}
"""Direction from the target to the camera of each preset view ("front": facing the plane of
motion, the way the papers draw it)."""


@dataclass(frozen=True)
class Extent:
    """An axis-aligned box in world coordinates (model length unit).

    Attributes
    ----------
    lo, hi : (3,) ndarray
        The smallest and the largest x, y, z.
    """

    lo: np.ndarray
    hi: np.ndarray

    def union(self, other: Extent | None) -> Extent:
        if other is None:
            return self
        return Extent(np.minimum(self.lo, other.lo), np.maximum(self.hi, other.hi))

    @property
    def centre(self) -> np.ndarray:
        return (self.lo + self.hi) / 2

    @property
    def radius(self) -> float:
        """Half the box's diagonal: the radius of a sphere about :attr:`centre` holding it."""
        return float(np.linalg.norm(self.hi - self.lo) / 2)


@dataclass(frozen=True)
class Camera:
    """A camera pose in world coordinates (model length unit, Z up).

    Attributes
    ----------
    position : tuple of 3 float
        Where the camera is.
    look_at : tuple of 3 float
        The point it looks at.
    up : tuple of 3 float
        Its up direction (a unit vector).
    """

    position: tuple[float, float, float]
    look_at: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)


def initial_extent(spec: SceneSpec) -> Extent:
    """What is known before a run: the pivot's path, the machine's reach about the pivot at rest
    (:attr:`SceneSpec.length` every way in the plane) and, for a rotating plane, the plane's
    rectangle swept about the vertical axis.

    Parameters
    ----------
    spec : SceneSpec
        The scene.

    Returns
    -------
    Extent
        The box (world coordinates).
    """
    L = spec.length
    parts = [spec.pivot_path.reshape(-1, 3), np.array([[-L, 0.0, -L], [L, 0.0, L]])]
    parts += [spec.support.reshape(-1, 3), spec.scale_bar.reshape(-1, 3)]
    if spec.rotating:
        parts.append(plane_rectangle(spec))
    return _extent(parts, spec.rotating)


def frames_extent(spec: SceneSpec, frames: Frames, samples: np.ndarray | None = None) -> Extent:
    """The box the machine fills at the samples of ``frames`` (or those indexed by ``samples``,
    e.g. the display rate's): every named point, every body's centre and the tips of the load
    arrows; a rotating plane's points swept about the vertical.

    Parameters
    ----------
    spec : SceneSpec
        The scene.
    frames : Frames
        The poses (:func:`compute_frames`).
    samples : ndarray of int, optional
        The samples counted (default all).

    Returns
    -------
    Extent
        The box (world coordinates).
    """
    pick = slice(None) if samples is None else samples
    parts = [p[pick] for p in frames.points.values()] + [b[pick] for b in frames.body_pos]
    parts += [o[pick] + v[pick] for o, v in zip(frames.load_origin, frames.load_vector)]
    parts += [spec.support.reshape(-1, 3), spec.scale_bar.reshape(-1, 3)]  # drawn too: never cut
    box = _extent(parts, spec.rotating)
    pad = spec.length * 0.05  # the bodies' own size about their points
    return Extent(box.lo - pad, box.hi + pad)


def points_extent(spec: SceneSpec, parts: list[np.ndarray]) -> Extent:
    """The box holding the (N, 3) arrays of plane-frame points ``parts`` (an atlas's orbits, say),
    padded like :func:`frames_extent`; a rotating plane's points swept about the vertical.

    Parameters
    ----------
    spec : SceneSpec
        The scene.
    parts : list of (N, 3) ndarray
        Plane-frame points.

    Returns
    -------
    Extent
        The box (world coordinates).
    """
    box = _extent(parts, spec.rotating)
    pad = spec.length * 0.05
    return Extent(box.lo - pad, box.hi + pad)


DRAWABLE = 1e12
"""Coordinates beyond this (the integrators' divergence bound) are left out of any extent: a
camera framing them would overflow."""


def _extent(parts: list[np.ndarray], rotating: bool) -> Extent:
    """The box holding the finite (and drawable, :data:`DRAWABLE`) rows of the (N, 3) ``parts`` (plane frame); ``rotating``: turned
    by any angle about the vertical axis. Min and max per array: no stacked copy of every point
    (a record's hot path)."""
    lo, hi, r = np.full(3, np.inf), np.full(3, -np.inf), 0.0
    for part in parts:
        if not part.size:
            continue
        a, b = _minmax(part)
        if not (np.all(np.abs(a) <= DRAWABLE) and np.all(np.abs(b) <= DRAWABLE)):
            part = part[np.all(np.abs(part) <= DRAWABLE, axis=1)]
            if not part.size:
                continue
            a, b = _minmax(part)
        lo, hi = np.minimum(lo, a), np.maximum(hi, b)
        if rotating:
            r = max(r, float(np.sqrt((part[:, 0] ** 2 + part[:, 1] ** 2).max())))
    if not np.all(np.isfinite(lo)):
        lo, hi = np.zeros(3), np.zeros(3)
    if rotating:
        lo[:2], hi[:2] = -r, r
    return Extent(lo, hi)


def _minmax(part: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Column minima and maxima of an (N, 3) array, one column at a time (``min(axis=0)`` over three
    columns is 17 times slower)."""
    cols = [part[:, k] for k in range(3)]
    return np.array([c.min() for c in cols]), np.array([c.max() for c in cols])


def framing(
    extent: Extent,
    view: str = "front",
    *,
    fov: float | None = None,
    aspect: float = 1.0,
    fill: float | None = None,
    shift: float = 0.0,
) -> Camera:
    """A camera looking at ``extent``'s centre from the ``view`` side (see :data:`VIEWS`), as
    close as lets the box's projection fill ``fill`` of the view's height (or of its width, if
    the machine is wider than the view).

    Parameters
    ----------
    extent : Extent
        The box to frame (world coordinates).
    view : str
        One of :data:`VIEWS`.
    fov : float, optional
        The view's vertical field of view, degrees; default :data:`FIELD_OF_VIEW` (assumed).
    aspect : float
        The view's width over its height.
    fill : float, optional
        Default :data:`FILL` with a given ``fov``, :data:`FILL_ASSUMED` with the assumed one.
    shift : float
        How far left of the view's centre the machine is drawn, in units of the view's height
        (a view partly covered on its right by a panel frames the part left of it: ``aspect`` the
        uncovered part's, ``shift`` half the panel's width over the height).

    Returns
    -------
    Camera
        Position, look-at point and up direction.
    """
    direction = np.asarray(VIEWS[view], dtype=float)
    direction /= np.linalg.norm(direction)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(direction, up)
    if np.linalg.norm(right) < 1e-6:  # looking straight down: the screen's up is +y
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    screen_up = np.cross(right, direction)
    half = np.maximum((extent.hi - extent.lo) / 2, 0.0)
    w, h, d = (float(np.abs(axis) @ half) for axis in (right, screen_up, direction))
    share = fill if fill is not None else (FILL if fov is not None else FILL_ASSUMED)
    t = np.tan(np.radians(fov if fov is not None else FIELD_OF_VIEW) / 2)
    size = max(h / t, w / (t * max(aspect, 1e-3)), 1e-6 * (1.0 + extent.radius))
    distance = size / share + d  # the box's near face fills `share` of the view
    target = extent.centre - (2 * shift * distance * t) * right  # ``right``: the screen's left
    position = target + distance * direction
    return Camera(tuple(float(v) for v in position), tuple(float(v) for v in target))  # type: ignore[arg-type]
