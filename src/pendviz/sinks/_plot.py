"""Plots in Rerun's 2D views, which keep one unit for both axes and point y down: each plotted
entity gets the transform that maps its data (x, y) into a :data:`WIDTH` × :data:`HEIGHT` frame
with y up, and the frame is drawn with ticks labelled in data units and the axes named, so that
a resonance curve reads as on paper whatever the ratio of its ranges."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

WIDTH, HEIGHT = 1.6, 1.0
"""The plot frame in the view's units (the data box fills it)."""
MARGIN = 0.04
"""Each range padded by this fraction of its span on both sides."""
FRAME_COLOUR = (90, 90, 90)


def nice_ticks(lo: float, hi: float, count: int = 5) -> np.ndarray:
    """About ``count`` round values (1, 2 or 5 × 10ᵏ apart) within [lo, hi]."""
    span = hi - lo
    if not (math.isfinite(span) and span > 0):
        return np.array([lo])
    raw = span / max(1, count)
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1, 2, 5, 10) if m * power >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    return np.array([v for v in np.arange(first, hi + 1e-9 * step, step)])


def _label(v: float, step: float) -> str:
    digits = max(0, -math.floor(math.log10(step))) if step > 0 else 3
    return f"{v:.{digits}f}" if abs(v) < 1e5 else f"{v:.3g}"


@dataclass(frozen=True)
class PlotBox:
    """The data box (x_lo, x_hi) × (y_lo, y_hi) of one 2D plot."""

    x_range: tuple[float, float]
    y_range: tuple[float, float]

    @classmethod
    def around(cls, xs: Iterable[Any], ys: Iterable[Any], *, y_from_zero: bool = False) -> PlotBox:
        """The box of the finite values in ``xs`` and ``ys`` (arrays of any shape), padded by
        :data:`MARGIN`; an amplitude axis (``y_from_zero``) starts at zero."""
        x, y = (np.concatenate([np.ravel(np.asarray(a, dtype=float)) for a in v] or [np.zeros(0)]) for v in (xs, ys))
        x, y = x[np.isfinite(x)], y[np.isfinite(y)]

        def span(v: np.ndarray, zero: bool) -> tuple[float, float]:
            lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
            lo = min(lo, 0.0) if zero else lo
            if hi - lo <= 1e-12 * max(1.0, abs(hi)):
                lo, hi = lo - 0.5 * max(1.0, abs(lo)), hi + 0.5 * max(1.0, abs(hi))
            pad = MARGIN * (hi - lo)
            return (lo if zero and lo == 0.0 else lo - pad), hi + pad

        return cls(span(x, False), span(y, y_from_zero))

    @property
    def scale(self) -> tuple[float, float]:
        return WIDTH / (self.x_range[1] - self.x_range[0]), HEIGHT / (self.y_range[1] - self.y_range[0])

    def transform(self) -> Any:
        """The Rerun transform from data (x, y) to the frame: x to [0, WIDTH], y to [−HEIGHT, 0] (up)."""
        import rerun as rr

        sx, sy = self.scale
        return rr.Transform3D(translation=[-self.x_range[0] * sx, self.y_range[0] * sy, 0.0], scale=[sx, -sy, 1.0])

    def cell_radius(self, half_x: float, half_y: float) -> float:
        """The radius, in data units before the transform, of a point that covers a cell of those
        half-widths once drawn, assuming the radius is scaled by the transform's smaller factor (as
        seen in Rerun 0.41's web viewer: the cells overlap a little rather than leave gaps)."""
        sx, sy = self.scale
        return max(half_x * sx, half_y * sy) / min(sx, sy)

    def log_frame(self, rec: Any, origin: str, x_name: str, y_name: str) -> None:
        """The frame ``ORIGIN/frame``, ticks labelled in data units ``ORIGIN/ticks/x|y`` (on the
        frame's bottom, and left of it) and the axis names ``ORIGIN/axes``."""
        import rerun as rr

        corners = [[0.0, 0.0], [WIDTH, 0.0], [WIDTH, -HEIGHT], [0.0, -HEIGHT], [0.0, 0.0]]
        rec.log(f"{origin}/frame", rr.LineStrips2D([corners], colors=[FRAME_COLOUR], radii=rr.Radius.ui_points(0.75)),
                static=True)  # fmt: skip
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        left = x0 - 0.04 * (x1 - x0)  # the y ticks' labels clear of the x ticks' at the corner
        for axis, ticks, at in (
            ("x", nice_ticks(x0, x1), lambda v: [v, y0]),
            ("y", nice_ticks(y0, y1), lambda v: [left, v]),
        ):
            step = float(np.diff(ticks).min()) if ticks.size > 1 else 0.0
            rec.log(
                f"{origin}/ticks/{axis}",
                self.transform(),
                rr.Points2D([at(float(v)) for v in ticks], labels=[_label(float(v), step) for v in ticks],
                            colors=[FRAME_COLOUR], radii=rr.Radius.ui_points(2.0)),
                static=True,
            )  # fmt: skip
        rec.log(
            f"{origin}/axes",
            rr.Points2D([[WIDTH / 2, 0.14 * HEIGHT], [-0.22 * HEIGHT, -HEIGHT / 2]], labels=[x_name, y_name],
                        colors=[(0, 0, 0)], radii=rr.Radius.ui_points(0.5)),
            static=True,
        )  # fmt: skip
