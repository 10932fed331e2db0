"""How the scene is drawn, read by every output (Rerun, MCAP, the viewer): colours as RGBA bytes,
line widths and marker sizes as fractions of the scene's length scale ``SceneSpec.length``."""

from __future__ import annotations

from dataclasses import dataclass

RGBA = tuple[int, int, int, int]


@dataclass(frozen=True)
class LineStyle:
    """A drawn line.

    Attributes
    ----------
    color : tuple of 4 int
        RGBA, 0-255.
    width : float
        Its full width (thickness) in units of ``SceneSpec.length`` (in screen points for the
        phase planes' lines).
    """

    color: RGBA
    width: float

    def thickness(self, length: float) -> float:
        """The full width in the model's length unit."""
        return self.width * length

    def radius(self, length: float) -> float:
        """Half the width (Rerun's line radius) in the model's length unit."""
        return 0.5 * self.width * length


@dataclass(frozen=True)
class SceneStyle:
    """Every style constant of the scene; ``STYLE`` is the one in use. Colours are RGBA bytes,
    sizes fractions of ``SceneSpec.length`` unless said.

    Attributes
    ----------
    pivot_path, spring, damper, support, scale_bar, trail, load : LineStyle
        The moving pivot's path, a spring's wire, a dashpot's strokes, a fixed pivot's hatched
        support, the scale bar, the trail and the load arrows.
    pivot_marker_color : tuple of 4 int
    pivot_marker_radius : float
    plane_color : tuple of 4 int
        The rotating plane's translucent surface.
    plane_thickness : float
    phase_history, phase_recent : LineStyle
        A phase plane's whole portrait so far (faint) and its last few time units (bright);
        widths in screen points.
    asymptotic_series, error_series : tuple of 4 int
        The colours of the overlay's series and of its error.
    """

    pivot_path: LineStyle = LineStyle((200, 200, 80, 255), 0.006)
    spring: LineStyle = LineStyle((150, 156, 170, 255), 0.014)
    damper: LineStyle = LineStyle((110, 110, 130, 255), 0.012)
    support: LineStyle = LineStyle((90, 90, 100, 255), 0.012)
    scale_bar: LineStyle = LineStyle((60, 60, 60, 255), 0.008)
    trail: LineStyle = LineStyle((255, 120, 80, 255), 0.004)
    load: LineStyle = LineStyle((80, 200, 120, 255), 0.01)
    pivot_marker_color: RGBA = (60, 60, 60, 255)
    pivot_marker_radius: float = 0.03
    plane_color: RGBA = (120, 160, 255, 50)
    plane_thickness: float = 0.004
    phase_history: LineStyle = LineStyle((150, 175, 220, 110), 1.0)
    phase_recent: LineStyle = LineStyle((30, 90, 200, 255), 2.0)
    asymptotic_series: RGBA = (240, 140, 40, 255)
    error_series: RGBA = (200, 60, 60, 255)

    @property
    def plane_opacity(self) -> float:
        return self.plane_color[3] / 255


STYLE = SceneStyle()
