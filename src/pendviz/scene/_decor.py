"""What a drawing of a machine needs beyond its moving parts, from its static scene: the hatched
support a fixed pivot hangs from, and a scale bar of a round length in the model's unit (plane
frame, model length unit)."""

from __future__ import annotations

import math

import numpy as np

HATCH_STROKES = 7
"""Diagonal strokes of a support's hatch."""


def support_hatch(pivot: np.ndarray, length: float, *, up: bool = True) -> np.ndarray:
    """The hatched support of a fixed pivot.

    Parameters
    ----------
    pivot : (3,) float array
        The pivot in the plane frame (x, 0, −y of the plane's y-down coordinates).
    length : float
        The scene's length scale (model length unit).
    up : bool
        The support lies above the pivot (a hanging machine); below it otherwise.

    Returns
    -------
    (1 + HATCH_STROKES + 1, 2, 3) float array
        Line segments: the support's edge (0.5 × length wide), the hatch strokes on its far side,
        and the link from the edge down to the pivot.
    """
    half, rise, gap = 0.25 * length, 0.07 * length, 0.06 * length
    s = 1.0 if up else -1.0
    edge_z = float(pivot[2]) + s * gap
    x0 = float(pivot[0])
    segments = [[[x0 - half, 0.0, edge_z], [x0 + half, 0.0, edge_z]]]
    for x in np.linspace(x0 - half, x0 + half - rise, HATCH_STROKES):
        segments.append([[x, 0.0, edge_z], [x + rise, 0.0, edge_z + s * rise]])
    segments.append([[x0, 0.0, edge_z], [x0, 0.0, float(pivot[2])]])
    return np.array(segments, dtype=float)


def scale_bar(extent: float, unit: str) -> tuple[float, str]:
    """A round length for a scale bar about a fifth of a machine's size.

    Parameters
    ----------
    extent : float
        The machine's size (model length unit), > 0.
    unit : str
        The model's length unit ("m", or "dimensionless").

    Returns
    -------
    (float, str)
        The bar's length (1, 2 or 5 × a power of ten) and its label, e.g. ``(0.2, "0.2 m")``.
    """
    target = 0.25 * max(extent, 1e-12)
    power = 10.0 ** math.floor(math.log10(target))
    value = max(m * power for m in (1.0, 2.0, 5.0) if m * power <= target)
    label = {"": f"{value:g}", "dimensionless": f"{value:g}", "display": f"{value:g} (display units)"}.get(
        unit, f"{value:g} {unit}"
    )
    return value, label


def scale_bar_segments(origin: np.ndarray, value: float, length: float) -> np.ndarray:
    """The scale bar as line segments: the bar from ``origin`` along +x and its two end ticks.

    Returns
    -------
    (3, 2, 3) float array
        In the plane frame.
    """
    tick = 0.04 * length
    o = np.asarray(origin, dtype=float)
    end = o + [value, 0.0, 0.0]
    return np.array([[o, end], [o - [0, 0, tick], o + [0, 0, tick]], [end - [0, 0, tick], end + [0, 0, tick]]])
