"""What a figure's result does not hold, said on the figure itself: the result's warnings (a
branch cut at its budget, a seed search that could not run, a corrector that stopped, a strobe
that is no Poincaré section) as red lines under the axes."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import Any

WIDTH = 110
"""Characters per line of a note (7-point text across a 7-inch figure)."""
LINE = 0.16
"""Inches per line of notes."""


def notes_height(notes: Sequence[str]) -> float:
    """The inches the notes take under the axes (add them to the figure's height)."""
    return LINE * sum(len(_wrapped(n)) for n in notes)


def draw_notes(fig: Any, notes: Sequence[str]) -> tuple[float, float, float, float]:
    """Write ``notes`` at the figure's foot; returns the rect for ``tight_layout`` that keeps the
    axes above them."""
    if not notes:
        return (0.0, 0.0, 1.0, 1.0)
    lines = [line for n in notes for line in _wrapped(n)]
    fig.text(0.01, 0.01, "\n".join(lines), fontsize=7, color="C3", va="bottom")
    return (0.0, min(0.6, (LINE * len(lines) + 0.05) / fig.get_figheight()), 1.0, 1.0)


def _wrapped(note: str) -> list[str]:
    return textwrap.wrap(f"note: {note}", WIDTH)
