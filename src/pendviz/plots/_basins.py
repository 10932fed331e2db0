"""The basins figure: the grid coloured by the attractor each cell reaches, each periodic
attractor's stroboscopic states marked where the grid's axes are the state's, and what the
result does not hold (an interrupted run, unclassified cells) said under it."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ._figures import _plt, _save
from ._notes import draw_notes, notes_height

if TYPE_CHECKING:
    from ..chaos import Basins

_OTHER = {"unbounded": "#222222", "unclassified": "#d9d9d9"}


def basins_png(path: str | Path, result: Basins, title: str) -> Path:
    """Draw ``result`` (a :class:`~pendviz.chaos.Basins`) to the PNG ``path``.

    Parameters
    ----------
    path : str or Path
        The PNG written.
    result : Basins
        The labelled grid.
    title : str
        The figure's title.

    Returns
    -------
    Path
        ``path``.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    plt = _plt()
    (a, xs), (b, ys) = result.axes.items()
    colours = [_OTHER.get(att.kind, f"C{k % 10}") for k, att in enumerate(result.attractors)] or ["#ffffff"]
    notes = [result.message] if result.message else []
    unclassified = sum(att.cells for att in result.attractors if att.kind == "unclassified")
    if unclassified:
        notes.append(f"{unclassified} cells did not settle within {result.periods} forcing periods (grey): "
                     "raise --periods, or their motion is not periodic")  # fmt: skip
    fig, ax = plt.subplots(figsize=(6.4, 5.2 + notes_height(notes)))
    shown = np.ma.masked_less(result.labels.T, 0)  # rows: the second axis; columns: the first
    ax.pcolormesh(xs, ys, shown, cmap=ListedColormap(colours), vmin=-0.5, vmax=len(colours) - 0.5, shading="nearest")
    i, j = result.state_names.index(a), result.state_names.index(b)
    handles = []
    for k, (att, share) in enumerate(zip(result.attractors, result.fractions())):
        label = f"{att.kind} ({share:.1%})"
        if att.kind == "periodic" and att.points is not None:
            label = f"orbit {k + 1}: {att.periods} T ({share:.1%})"
            ax.plot(att.points[:, i], att.points[:, j], "*", mfc="white", mec="k", ms=13)
            for x, y in att.points[:, [i, j]]:
                ax.annotate(str(k + 1), (x, y), xytext=(6, 4), textcoords="offset points", fontsize=8, weight="bold")
        handles.append(Patch(facecolor=colours[k], edgecolor="k", label=label))
    ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.9)
    ax.set_xlabel(_label(result, a))
    ax.set_ylabel(_label(result, b))
    ax.set_title(textwrap.fill(title, 70), fontsize=9)
    return _save(fig, path, rect=draw_notes(fig, notes))


def _label(result: Basins, name: str) -> str:
    return f"{name} ({result.units.get(name, '')}) at t = 0"
