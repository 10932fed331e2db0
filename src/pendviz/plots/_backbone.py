"""The backbones figure: each mode's frequency against its amplitude, exact (solid where stable,
dotted where not, the branches switched onto from its period doublings in their own colour) and
from multiple scales (dashed), the bifurcations marked; beside it, the energy against the
frequency (the frequency–energy plot of nonlinear normal modes)."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._figures import _plt, _save
from ._notes import draw_notes, notes_height

if TYPE_CHECKING:
    from ..periodic import Backbones

_MARKERS = {"period-doubling": "s", "branch-point": "D", "turn": "v"}


def backbone_png(path: str | Path, result: Backbones, title: str, units: dict[str, str] | None = None) -> Path:
    """Draw ``result`` (:class:`~pendviz.periodic.Backbones`) to the PNG ``path``.

    Parameters
    ----------
    path : str or Path
        The PNG written.
    result : Backbones
        The curves.
    title : str
        The figure's title.
    units : dict of str to str, optional
        Each coordinate's unit, for the axis labels; also ``"time"`` and ``"energy"``.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    units = units or {}
    notes = list(result.warnings)
    fig, (ax, fep) = plt.subplots(1, 2, figsize=(11.0, 4.8 + notes_height(notes)))
    modes = list(dict.fromkeys(c.mode for c in result.curves))
    colour = {m: f"C{k % 10}" for k, m in enumerate(modes)}
    for i, c in enumerate(result.curves):
        if c.amplitude.size == 0:
            continue
        col = colour[c.mode] if c.origin in ("", "linear mode") else f"C{(len(modes) + i) % 10}"
        if c.source == "asymptotic":
            ax.plot(c.frequency, c.amplitude, "--", color=col, lw=1.2, label=f"{c.mode}: multiple scales")
            continue
        name = f"{c.mode}: exact" + ("" if c.origin == "linear mode" else f" ({c.origin})")
        stable = np.asarray(c.stable, dtype=bool)
        ax.plot(c.frequency, np.where(stable, c.amplitude, np.nan), "-", color=col, lw=2.0, label=name)
        ax.plot(c.frequency, np.where(stable, np.nan, c.amplitude), ":", color=col, lw=2.0)
        fep.plot(c.frequency, c.energy, "-", color=col, lw=1.6, label=name)
    for e in result.events:
        m = _MARKERS.get(e["kind"], "o")
        ax.plot(e["frequency"], e["amplitude"], m, mfc="white", mec="k", ms=7)
        fep.plot(e["frequency"], e["energy"], m, mfc="white", mec="k", ms=7)
    for kind, m in _MARKERS.items():
        if any(e["kind"] == kind for e in result.events):
            ax.plot([], [], m, mfc="white", mec="k", label=kind)
    ax.plot([], [], ":", color="0.4", label="unstable (exact)")
    time = units.get("time", "")
    per = f"rad/{time}" if time and time != "dimensionless" else "rad per time unit"
    ax.set_xlabel(f"frequency ω ({per})")
    shared = {units.get(m, "") for m in modes}
    ax.set_ylabel(
        "amplitude: half the peak-to-peak of the mode's coordinate"
        + (f" ({shared.pop()})" if len(shared) == 1 and "" not in shared else ""),
        fontsize=8,
    )
    lo, hi = result.range
    ax.set_ylim(lo, hi * 1.02)
    ax.legend(fontsize=7, loc="best", framealpha=0.9)
    ax.set_title("backbones", fontsize=9)
    fep.set_xlabel(f"frequency ω ({per})")
    energy = units.get("energy", "")
    fep.set_ylabel("energy E = T + V" + (f" ({energy})" if energy else ""))
    fep.set_title("frequency–energy plot (exact)", fontsize=9)
    fig.suptitle(textwrap.fill(title, 110), fontsize=9)
    return _save(fig, path, rect=draw_notes(fig, notes))
