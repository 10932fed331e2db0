"""The bifurcation-set figure: the plane of two parameters shaded by the number of stable steady
states, the fold and Hopf curves over it (asymptotic solid, exact dashed), the cusps and other
codimension-2 points marked and named, what the set does not hold said under it."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._figures import _plt, _save
from ._notes import draw_notes, notes_height

if TYPE_CHECKING:
    from ..steady import BifurcationSet

_STYLE = {("fold", "asymptotic"): ("k", "-"), ("hopf", "asymptotic"): ("C3", "-"),
          ("fold", "exact"): ("C0", "--"), ("hopf", "exact"): ("C1", "--"),
          ("period-doubling", "exact"): ("C2", "-."), ("branch-point", "asymptotic"): ("C4", "-"),
          ("neimark-sacker", "exact"): ("C1", ":"), ("branch-point", "exact"): ("C4", "--")}  # fmt: skip
_MARK = {"cusp": "^", "bogdanov-takens": "s", "fold-hopf": "D", "resonance-1:1": "s", "resonance-1:2": "v",
         "resonance-1:3": "p", "resonance-1:4": "h"}  # fmt: skip


def bifurcation_set_png(
    path: str | Path, result: BifurcationSet, title: str, units: tuple[str, str] = ("", "")
) -> Path:
    """Draw ``result`` (:class:`~pendviz.steady.BifurcationSet`) to the PNG ``path``.

    Parameters
    ----------
    path : str or Path
        The PNG written.
    result : BifurcationSet
        The curves and regions.
    title : str
        The figure's title.
    units : (str, str)
        The two parameters' units, for the axis labels.

    Returns
    -------
    Path
        ``path``.
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    plt = _plt()
    notes = list(result.warnings)
    fig, ax = plt.subplots(figsize=(7.2, 5.6 + notes_height(notes)))
    regions = result.regions
    if regions.get("stable"):
        counts = np.asarray(regions["stable"], dtype=int)
        top = max(2, int(counts.max()))
        shades = ListedColormap(["#f2f2f2", "#cfe3f5", "#8fbde6", "#4f8fcf", "#2a5f9e"][: top + 1])
        mesh = ax.pcolormesh(regions["values"], regions["values2"], counts, cmap=shades,
                             norm=BoundaryNorm(np.arange(-0.5, top + 1.5), shades.N), shading="nearest")  # fmt: skip
        bar = fig.colorbar(mesh, ax=ax, ticks=range(top + 1), fraction=0.05)
        bar.set_label("stable steady states (multiple scales)", fontsize=8)
    seen = set()
    for c in result.curves:
        colour, style = _STYLE.get((c.kind, c.source), ("C2", ":"))
        label = f"{c.kind} ({c.source})"
        ax.plot(c.values, c.values2, style, color=colour, lw=1.6, label=None if label in seen else label)
        seen.add(label)
    for p in result.points:
        ax.plot(p["value"], p["value2"], _MARK.get(p["kind"], "o"), mfc="white", mec="k", ms=9)
        ax.annotate(f"{p['kind']}, {p['source']} ({p['value']:.5g}, {p['value2']:.4g})", (p["value"], p["value2"]),
                    xytext=(8, -12 if p["source"] == "asymptotic" else 6), textcoords="offset points", fontsize=7)  # fmt: skip
    (lo, hi), (lo2, hi2) = result.range, result.range2
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo2, hi2)
    u1, u2 = units
    ax.set_xlabel(result.vary + (f" ({u1})" if u1 else ""))
    ax.set_ylabel(result.vary2 + (f" ({u2})" if u2 else ""))
    if seen:
        ax.legend(fontsize=7, loc="upper left", framealpha=0.9)
    ax.set_title(textwrap.fill(title, 80), fontsize=9)
    return _save(fig, path, rect=draw_notes(fig, notes))
