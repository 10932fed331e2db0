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
from ._period import forcing_period

TOLERANCE = 0.05
"""Relative amplitude error up to which the asymptotic curve counts as agreeing."""


@dataclass
class Comparison:
    """The two curves of one coordinate (the half peak-to-peak excursion of the exact orbits and of
    the reconstructed multiple-scales motion), their folds, and the relative error of the
    asymptotic excursion at each exact orbit (against the nearest asymptotic branch).

    Attributes
    ----------
    coordinate, vary : str
    exact : PeriodicCurve
    asymptotic : ResponseCurve
    mode : str
    tolerance : float
        The relative error beyond which a range is reported.
    errors, excursions : list of ndarray
    """

    coordinate: str
    vary: str
    exact: PeriodicCurve
    asymptotic: ResponseCurve
    mode: str
    """The asymptotic amplitude (``a<j>``) of the mode ``coordinate`` stands for."""
    tolerance: float
    errors: list[np.ndarray] = field(default_factory=list)
    """Per exact branch, the relative error at each orbit (NaN where no asymptotic branch covers it)."""
    excursions: list[np.ndarray] = field(default_factory=list)
    """Per asymptotic branch, the coordinate's half peak-to-peak excursion in the reconstructed
    motion at each point (what the exact orbits' amplitudes are compared with)."""

    @property
    def exact_curves(self) -> list[float]:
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
            "folds": {"exact": self.exact_curves, "asymptotic": self.asymptotic_folds},
            "valid_up_to_amplitude": self.valid_up_to,
            "max_error": float(np.nanmax(np.concatenate(self.errors))) if self.errors else None,
            "errors": [e.tolist() for e in self.errors],
        }

    def text(self) -> str:
        fe = ", ".join(f"{v:.6g}" for v in self.exact_curves) or "none"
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
    amplitude): the half peak-to-peak excursion of the reconstructed multiple-scales motion (its
    forced, non-resonant response included: a subharmonic's Λ cos Ωt, the whole motion on a
    trivial branch) at each steady state against that of the exact orbits. The steady state at
    each exact orbit's value is the slow flow's own there (Newton from the curve's interpolated
    state), not a chord of the drawn curve.

    Parameters
    ----------
    exact : PeriodicCurve
        The exact orbits.
    asymptotic : ResponseCurve
        The multiple-scales curve over the same parameter.
    result : Asymptotic
        The solution the curve came from (it reconstructs the motion).
    tolerance : float
        Relative difference within which the two agree.
    coordinate : str, optional
        The coordinate compared.

    Returns
    -------
    Comparison
        Per exact orbit the two amplitudes and their relative difference, and where they agree.
    """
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
    comp = Comparison(coordinate, exact.vary, exact, asymptotic, asymptotic.amplitude_names[j], tolerance)
    motion = _Motion(result, asymptotic, i, min((b.multiple for b in exact.branches), default=1))
    comp.excursions = [motion.excursions(b.states, b.values) for b in asymptotic.branches]
    folds = [p.value for p in asymptotic.folds]
    pieces = [
        _to_folds(piece, folds)
        for ab, e in zip(asymptotic.branches, comp.excursions)
        for piece in _monotone_pieces(ab.values, ab.states, e)
    ]
    span = max((float(np.ptp(b.values)) for b in exact.branches), default=0.0)
    floor = FLOOR * max((float(np.max(b.amplitudes[coordinate], initial=0.0)) for b in exact.branches), default=0.0)
    slack = 1e-9 * max(span, 1e-300)  # an orbit at the range's end, a rounding beyond it (3.3000000000000003)
    for b in exact.branches:
        err = np.full(len(b.points), np.nan)
        orbits, candidates = [], []
        for k, value in enumerate(b.values):
            for piece in pieces:
                if piece[0][0] - slack <= value <= piece[0][-1] + slack:
                    orbits.append(k)
                    candidates.append(motion.at(piece, value))
        a = b.amplitudes[coordinate]
        for k, c in zip(orbits, motion.resolved(candidates, [float(b.values[k]) for k in orbits])):
            if max(a[k], floor) > 0:
                err[k] = np.fmin(err[k], abs(c - a[k]) / max(a[k], floor))
        comp.errors.append(err)
    return comp


FLOOR = 1e-3
"""Amplitudes below this share of the curve's largest count as this in the relative error (an orbit
of a 2:1 pendulum that does not swing, θ ≈ 1e-10, read 1.5e8 % against a motionless asymptotic θ)."""

SAMPLES = 256
"""Samples per period of the reconstructed motion for its excursion (the extremes refined by a
parabola through the three samples about each)."""


class _Motion:
    """Excursions of one coordinate of the reconstructed multiple-scales motion at steady states:
    with the one analysis of the curve, or where the curve's slow flow was re-derived along the
    range (a coefficient depends on the varied value: a subharmonic's Λ(Ω), a structural
    parameter's modes), with each node's analysis, interpolated to the state's value (Chebyshev,
    as the slow flow's coefficients are)."""

    def __init__(self, result: Asymptotic, curve: ResponseCurve, coordinate: int, multiple: int):
        from ._guesses import modes_of

        self.result, self.curve, self.coordinate, self.multiple = result, curve, coordinate, multiple
        self.modes = modes_of(curve.variables)
        self.analyses: list[Asymptotic] = list(getattr(curve.system, "analyses", None) or [])

    def excursions(self, states: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Half the peak-to-peak excursion over one period at each steady state (rows of
        ``states``, at ``values`` of the varied parameter)."""
        if not len(states):
            return np.zeros(0)
        if not self.analyses:
            return self._with(self.result, states)
        from numpy.polynomial import chebyshev as C

        system = self.curve.system
        table = np.array([self._with(a, states) for a in self.analyses])  # (nodes, states)
        coef = C.chebfit(system.nodes, table, len(system.nodes) - 1)
        return np.sum(C.chebvander(system.position(values), len(system.nodes) - 1) * coef.T, axis=1)

    def _with(self, analysis: Asymptotic, states: np.ndarray) -> np.ndarray:
        t = np.linspace(0.0, forcing_period(analysis.model, self.multiple), SAMPLES, endpoint=False)
        q = analysis.steady_coordinates(t, self.modes, states)[..., self.coordinate]
        return 0.5 * (_extreme(q, 1.0) - _extreme(q, -1.0))

    def at(self, piece: Piece, value: float) -> np.ndarray | float:
        """On ``piece`` at ``value``: the steady state there by Newton from the interpolated one,
        or where Newton fails the interpolated excursion (Newton may reach another branch's steady
        state at that value: an asymptotic answer there all the same, and the error is the least
        over them)."""
        x, X, e = piece
        state = self.curve.steady_state_at(np.array([np.interp(value, x, column) for column in X.T]), value)
        return float(np.interp(value, x, e)) if state is None else state

    def resolved(self, found: list[np.ndarray | float], values: list[float]) -> list[float]:
        """The excursions of what :meth:`at` found (at ``values``): of its steady states, in one
        evaluation."""
        picked = [(s, v) for s, v in zip(found, values) if isinstance(s, np.ndarray)]
        excursions = iter(
            self.excursions(np.array([s for s, _ in picked]), np.array([v for _, v in picked])) if picked else []
        )
        return [float(next(excursions)) if isinstance(s, np.ndarray) else s for s in found]


def _extreme(q: np.ndarray, sign: float) -> np.ndarray:
    """The largest (sign 1) or smallest (−1) value of each periodic row of samples, refined by the
    parabola through the extreme sample and its neighbours."""
    k = np.argmax(sign * q, axis=1)
    rows = np.arange(len(q))
    a, b, c = q[rows, k - 1], q[rows, k], q[rows, (k + 1) % q.shape[1]]
    curvature = a - 2 * b + c
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(curvature != 0, 0.5 * (a - c) / curvature, 0.0)
    return b - 0.25 * (a - c) * shift


Piece = tuple[np.ndarray, np.ndarray, np.ndarray]
"""A monotone piece of an asymptotic branch: values (ascending), steady states (by row), the
coordinate's excursion."""


def _to_folds(piece: Piece, folds: list[float]) -> Piece:
    """``piece`` reaching on to each located fold just beyond an end (closer than the end's own
    step): a branch's points stop short of its turn, where asymptotic orbits still exist (an exact
    orbit there was compared with another branch: 66 % off beside a subharmonic's fold)."""
    x, X, e = piece
    if len(x) < 2:
        return piece
    for f in folds:
        if x[0] - (x[1] - x[0]) <= f < x[0]:
            x, X, e = np.concatenate([[f], x]), np.vstack([X[:1], X]), np.concatenate([e[:1], e])
        elif x[-1] < f <= x[-1] + (x[-1] - x[-2]):
            x, X, e = np.concatenate([x, [f]]), np.vstack([X, X[-1:]]), np.concatenate([e, e[-1:]])
    return x, X, e


def _monotone_pieces(x: np.ndarray, X: np.ndarray, e: np.ndarray) -> list[Piece]:
    """The pieces of a branch (values ``x``, steady states ``X``, excursions ``e``) between its
    turns, each with x ascending."""
    cuts = [0] + [k + 1 for k in range(1, len(x) - 1) if (x[k] - x[k - 1]) * (x[k + 1] - x[k]) < 0] + [len(x)]
    out = []
    for lo, hi in zip(cuts, cuts[1:]):
        xs, Xs, Es = x[max(0, lo - 1) : hi], X[max(0, lo - 1) : hi], e[max(0, lo - 1) : hi]
        if len(xs) > 1:
            order = np.argsort(xs)
            out.append((xs[order], Xs[order], Es[order]))
    return out
