"""Periodic orbits of the full equations as a PNG (matplotlib, the ``plots`` extra): each branch's
amplitude against the varied parameter (stable solid, unstable dashed, period-doubled green),
folds (×), period doublings (◇), Neimark–Sacker points (○); with a comparison, the asymptotic
curve underneath and a second panel with the asymptotic amplitude's relative error."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ._notes import draw_notes, notes_height

if TYPE_CHECKING:
    from ..periodic import PeriodicCurve


FOOT = 1e-3
"""Errors (%) below this are drawn at it: agreement to rounding (an orbit that does not swing
against an asymptotic θ = 0) would stretch the scale over 25 decades."""

TITLE_WIDTH = 100
"""Characters per line of the title (a model's parameters run longer than the figure is wide)."""


def periodic_png(
    path: Path,
    curve: PeriodicCurve,
    coordinate: str,
    *,
    comparison: Any = None,
    title: str = "",
    units: tuple[str, str] = ("", ""),
) -> Any:
    """Write the figure (the curve's warnings printed under it); returns the matplotlib figure
    (closed) for inspection.

    Parameters
    ----------
    path : Path
        The PNG written.
    curve : PeriodicCurve
        The orbits.
    coordinate : str
        The coordinate whose amplitude is drawn.
    comparison : Comparison, optional
        The multiple-scales curve drawn beside it.
    title : str
        The figure's title.
    units : tuple of str
        The units of the varied parameter and of the coordinate.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (closed).
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("PNG figures need matplotlib; allowed: install pendviz[plots]") from None
    rows = 2 if comparison is not None else 1
    notes = list(curve.warnings)
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 3.4 * rows + 0.4 + notes_height(notes)), sharex=True, squeeze=False)
    ax = axes[0, 0]
    if comparison is not None:
        for i, (b, a) in enumerate(zip(comparison.asymptotic.branches, comparison.excursions)):
            ax.plot(b.values, a, "-", color="0.6", lw=3, alpha=0.5, label="multiple scales" if i == 0 else None)
    labelled: set[str] = set()  # one legend entry per kind of line, however many branches draw it
    for b in curve.branches:
        a = b.amplitudes[coordinate]
        color = "C2" if b.multiple > 1 else None
        for stable, style in ((True, "-"), (False, "--")):
            on = b.stable == stable
            y = np.where(on | np.concatenate([[False], on[:-1]]), a, np.nan)  # joined to the next orbit
            label = f"exact, period {b.multiple}T, {'stable' if stable else 'unstable'}"
            shown = label not in labelled and bool(np.isfinite(y).any())
            labelled |= {label} if shown else set()
            ax.plot(
                b.values, y, style, lw=1.3, color=color or ("C0" if stable else "C3"), label=label if shown else None
            )
    for kind, marker in (("fold", "x"), ("period-doubling", "D"), ("neimark-sacker", "o"), ("branch-point", "s")):
        pts = [p for p in curve.bifurcations if p.kind == kind]
        if pts:
            amps = [_amplitude_at(curve.branches[p.branch], coordinate, p.value) for p in pts]
            ax.plot([p.value for p in pts], amps, marker, color="k", mfc="none", ms=7, label=kind)
    vary_unit, coordinate_unit = units
    ax.set_ylabel(f"{coordinate} amplitude" + (f" [{coordinate_unit}]" if coordinate_unit else ""))
    ax.legend(fontsize=7, loc="best")
    ax.set_title(textwrap.fill(title, TITLE_WIDTH), fontsize=9)
    if comparison is not None:
        ax2 = axes[1, 0]
        for b, err in zip(curve.branches, comparison.errors):
            ax2.plot(b.values, np.clip(100 * err, FOOT, None), ".", ms=2, color="C2" if b.multiple > 1 else "C0")
        ax2.axhline(
            100 * comparison.tolerance, color="k", lw=0.8, ls=":", label=f"tolerance {comparison.tolerance:.0%}"
        )
        ax2.set_ylabel("asymptotic amplitude error [%]")
        ax2.set_yscale("log")
        ax2.set_ylim(bottom=max(FOOT / 2, ax2.get_ylim()[0]))
        ax2.legend(fontsize=7)
    axes[-1, 0].set_xlabel(curve.vary + (f" [{vary_unit}]" if vary_unit else ""))
    fig.tight_layout(rect=draw_notes(fig, notes))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return fig


def _amplitude_at(branch: Any, coordinate: str, value: float) -> float:
    k = int(np.argmin(np.abs(branch.values - value)))
    return float(branch.amplitudes[coordinate][k])
