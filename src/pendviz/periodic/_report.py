"""Asymptotic against exact: the multiple-scales response curve next to the periodic orbits of the
full equations — the amplitude error along the exact branches, the folds of each, and the
amplitude beyond which the asymptotic result is no longer within a stated tolerance."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..asymptotics import Asymptotic
from ..steady import ResponseCurve
from ._api import PeriodicCurve

TOLERANCE = 0.05
"""Relative amplitude error up to which the asymptotic curve counts as agreeing."""


@dataclass
class Comparison:
    """The two curves of one coordinate (the exact orbits' half peak-to-peak excursion, the
    asymptotic amplitude of that coordinate's mode), their folds, and the relative error of the
    asymptotic amplitude at each exact orbit (against the nearest asymptotic branch)."""

    coordinate: str
    vary: str
    exact: PeriodicCurve
    asymptotic: ResponseCurve
    mode: str
    share: float
    """The mode shape's component in ``coordinate`` (the asymptotic amplitude is scaled by it)."""
    tolerance: float
    errors: list[np.ndarray] = field(default_factory=list)
    """Per exact branch, the relative error at each orbit (NaN where no asymptotic branch covers it)."""

    @property
    def exact_folds(self) -> list[float]:
        return sorted(b.value for b in self.exact.folds())

    @property
    def asymptotic_folds(self) -> list[float]:
        return sorted(p.value for p in self.asymptotic.folds)

    @property
    def valid_up_to(self) -> float | None:
        """The largest exact amplitude below which every orbit's error is within the tolerance
        (None when even the smallest is not)."""
        pairs = sorted(
            (float(a), float(e))
            for b, err in zip(self.exact.branches, self.errors)
            for a, e in zip(b.amplitudes[self.coordinate], err)
            if b.kind != "period-doubled" and np.isfinite(e)
        )
        last = None
        for a, e in pairs:
            if e > self.tolerance:
                return last
            last = a
        return last

    @property
    def outside(self) -> list[tuple[float, float]]:
        """The intervals of the varied parameter where some exact orbit's asymptotic amplitude
        misses by more than the tolerance (branches of the asked period, not doubled ones)."""
        runs: list[tuple[float, float]] = []
        for b, err in zip(self.exact.branches, self.errors):
            if b.kind == "period-doubled":
                continue
            bad = np.isfinite(err) & (err > self.tolerance)
            k = 0
            while k < len(bad):  # each run of consecutive orbits beyond the tolerance
                if not bad[k]:
                    k += 1
                    continue
                j = k
                while j + 1 < len(bad) and bad[j + 1]:
                    j += 1
                runs.append((float(b.values[k : j + 1].min()), float(b.values[k : j + 1].max())))
                k = j + 1
        out: list[tuple[float, float]] = []
        for a, z in sorted(runs):
            if out and a <= out[-1][1]:
                out[-1] = (out[-1][0], max(out[-1][1], z))
            else:
                out.append((a, z))
        return out

    def to_dict(self) -> dict[str, Any]:
        return {
            "coordinate": self.coordinate,
            "outside_tolerance": [list(x) for x in self.outside],
            "vary": self.vary,
            "tolerance": self.tolerance,
            "folds": {"exact": self.exact_folds, "asymptotic": self.asymptotic_folds},
            "valid_up_to_amplitude": self.valid_up_to,
            "max_error": float(np.nanmax(np.concatenate(self.errors))) if self.errors else None,
            "errors": [e.tolist() for e in self.errors],
        }

    def text(self) -> str:
        fe = ", ".join(f"{v:.6g}" for v in self.exact_folds) or "none"
        fa = ", ".join(f"{v:.6g}" for v in self.asymptotic_folds) or "none"
        valid = self.valid_up_to
        lines = [
            f"asymptotic vs exact periodic orbits, {self.coordinate} against {self.vary}:",
            f"  folds: exact {fe}; asymptotic {fa}",
            f"  largest amplitude error {np.nanmax(np.concatenate(self.errors)):.1%}"
            if self.errors and np.any(np.isfinite(np.concatenate(self.errors)))
            else "  no exact orbit is covered by an asymptotic branch",
            f"  within {self.tolerance:.0%} for every orbit of amplitude up to {valid:.4g}"
            if valid is not None
            else f"  the smallest orbit already misses by more than {self.tolerance:.0%}",
            "  beyond the tolerance for "
            + (", ".join(f"{self.vary} in [{a:.6g}, {b:.6g}]" for a, b in self.outside) or "no orbit"),
        ]
        return "\n".join(lines)


def compare(
    exact: PeriodicCurve,
    asymptotic: ResponseCurve,
    result: Asymptotic,
    *,
    tolerance: float = TOLERANCE,
    coordinate: str | None = None,
) -> Comparison:
    """The comparison on ``coordinate`` (default: that of the mode with the largest asymptotic
    amplitude): its
    mode's asymptotic amplitude, scaled by the mode shape's component in that coordinate, against
    the exact orbits' half peak-to-peak excursion."""
    if coordinate is None:  # the coordinate of the mode the asymptotic curve excites most
        j = int(
            np.argmax(
                [
                    max((float(np.max(b.amplitudes[a])) for b in asymptotic.branches), default=0.0)
                    for a in asymptotic.amplitude_names
                ]
            )
        )
        coordinate = result.model.coordinates[int(np.argmax(np.abs(result.modes[:, j])))]
    i = result.model.coordinates.index(coordinate)
    j = int(np.argmax(np.abs(result.modes[i, :])))
    name = asymptotic.amplitude_names[j]
    share = abs(float(result.modes[i, j]))
    comp = Comparison(coordinate, exact.vary, exact, asymptotic, name, share, tolerance)
    j = asymptotic.amplitude_names.index(name)
    pieces = [p for ab in asymptotic.branches for p in _monotone_pieces(ab.values, ab.states, ab.amplitudes[name])]
    for b in exact.branches:
        err = np.full(len(b.points), np.nan)
        for k, (value, a) in enumerate(zip(b.values, b.amplitudes[coordinate])):
            candidates = [share * _asymptotic_amplitude(asymptotic, piece, value, j) for piece in pieces
                          if piece[0][0] <= value <= piece[0][-1]]  # fmt: skip
            if candidates and a > 0:
                err[k] = min(abs(c - a) for c in candidates) / a
        comp.errors.append(err)
    return comp


Piece = tuple[np.ndarray, np.ndarray, np.ndarray]
"""A monotone piece of an asymptotic branch: values (ascending), steady states (by row), one
mode's amplitude."""


def _asymptotic_amplitude(curve: ResponseCurve, piece: Piece, value: float, j: int) -> float:
    """Mode j's amplitude on ``piece`` at ``value``: a steady state there by Newton from the
    interpolated one (a coarse curve's chords missed the curve by more than the tolerance), the
    interpolated amplitude only where Newton fails. Newton may reach another branch's steady state
    at that value: an asymptotic answer there all the same (the error is the least over them)."""
    x, X, a = piece
    exact = curve.amplitudes_at(np.array([np.interp(value, x, column) for column in X.T]), value)
    return float(np.interp(value, x, a)) if exact is None else float(exact[j])


def _monotone_pieces(x: np.ndarray, X: np.ndarray, a: np.ndarray) -> list[Piece]:
    """The pieces of a branch (values ``x``, steady states ``X``, amplitudes ``a``) between its
    turns, each with x ascending."""
    cuts = [0] + [k + 1 for k in range(1, len(x) - 1) if (x[k] - x[k - 1]) * (x[k + 1] - x[k]) < 0] + [len(x)]
    out = []
    for lo, hi in zip(cuts, cuts[1:]):
        xs, Xs, As = x[max(0, lo - 1) : hi], X[max(0, lo - 1) : hi], a[max(0, lo - 1) : hi]
        if len(xs) > 1:
            order = np.argsort(xs)
            out.append((xs[order], Xs[order], As[order]))
    return out
