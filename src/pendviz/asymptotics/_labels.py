"""How a modal amplitude is named on a figure: by the coordinate whose mode it is, as the papers
name it (a₃ for ψ₃'s mode), with that coordinate's unit and its share of the mode.

pendviz numbers the amplitudes a1, a2, … in its modes' order (by frequency under the modal
ordering), which the papers do not: seed 000's a₃ is the amplitude of ψ₃'s mode, pendviz's a2.
Each mode is scaled to a unit dominant coordinate, so its amplitude is in that coordinate's unit."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..models import Model

_SUBSCRIPT = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


@dataclass(frozen=True)
class ModeLabel:
    """One mode's amplitude as a figure names it.

    Attributes
    ----------
    amplitude, coordinate, symbol, unit : str
    share : float
    paper : str
    """

    amplitude: str
    """pendviz's name (``a2``), as in the JSON."""
    coordinate: str
    """The mode's dominant coordinate (``psi3``)."""
    symbol: str
    """That coordinate's symbol (``ψ₃``)."""
    unit: str
    """That coordinate's unit: the amplitude's (the mode has a unit dominant coordinate)."""
    share: float
    """The dominant coordinate's share v_i (M₀ v)_i / vᵀ M₀ v of the mode's kinetic energy."""
    paper: str
    """The papers' name: ``a₃`` for the coordinate ψ₃ (its trailing index), or ``a[ξ]`` where the
    coordinates carry no distinct indices."""

    def axis(self) -> str:
        """``a₃ (rad)``."""
        return f"{self.paper} ({self.unit})" if self.unit else self.paper

    def caption(self) -> str:
        """``a₃ = a2: ψ₃'s mode (98 % of its kinetic energy in ψ₃)``."""
        return (
            f"{self.paper} = {self.amplitude}: {self.symbol}'s mode "
            f"({self.share:.0%} of its kinetic energy in {self.symbol})"
        )


def _paper_names(coordinates: list[str], symbols: list[str]) -> dict[str, str]:
    index = {c: m.group(1) for c in coordinates if (m := re.search(r"(\d+)$", c))}
    if len(index) == len(coordinates) and len(set(index.values())) == len(coordinates):
        return {c: "a" + index[c].translate(_SUBSCRIPT) for c in coordinates}
    return {c: f"a[{s or c}]" for c, s in zip(coordinates, symbols)}


def mode_labels(model: Model, modes: np.ndarray, mode_names: list[str], q0: np.ndarray) -> list[ModeLabel]:
    """One label per mode (a column of ``modes``, named by ``mode_names``), in the order of the
    amplitudes a1, a2, … of the slow flow; kinetic energy with the mass matrix at ``q0``."""
    info = {c.name: c for c in model.coordinate_info}
    coordinates = list(model.coordinates)
    names = _paper_names(coordinates, [info[c].symbol for c in coordinates])
    mass = model.mass_matrix(0.0, q0)
    out = []
    for j, c in enumerate(mode_names):
        v = modes[:, j]
        energy = float(v @ mass @ v)
        i = coordinates.index(c)
        share = float(v[i] * (mass @ v)[i] / energy) if energy > 0 else 1.0
        out.append(ModeLabel(f"a{j + 1}", c, info[c].symbol or c, info[c].unit, share, names[c]))
    return out
