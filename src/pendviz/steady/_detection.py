"""Special points on continued branches of steady states: branch points (det J changes sign
away from a fold), folds (the tangent's λ component changes sign) and Hopf points (stability
changes through a complex pair while det J keeps its sign), each found by the sign change of its
test function between two points (:func:`pendviz.continuation.sign_changes`) and located by linear
interpolation between them (folds by the core's cubic Hermite in arclength, then refined)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from ..continuation import fold_between, on_plane, second_direction, sign_changes, tangent
from ._continuation import Path
from ._curve import Branch, Point

if TYPE_CHECKING:
    from ._systems import SlowFlowSystem


def branch_points(sys: SlowFlowSystem, path: Path, kind: str) -> Iterator[tuple[int, np.ndarray, float, np.ndarray]]:
    """(index, x, λ, direction of the crossing branch) at each sign change of det J along
    ``path`` that is not a fold."""
    dets = np.array([np.linalg.det(sys.J(x, l)) for x, l in zip(path.x, path.lam)])
    turning = sign_changes(np.array([t[-1] for t in path.tangents]))
    for k in np.flatnonzero(sign_changes(dets) & ~turning):
        k = int(k)
        xm = 0.5 * (path.x[k] + path.x[k + 1])
        lm = 0.5 * (path.lam[k] + path.lam[k + 1])
        if kind == "trivial":
            _, _, vt = np.linalg.svd(sys.J(xm, lm))
            direction = np.concatenate([vt[-1], [0.0]])
        else:
            direction = second_direction(sys.J, sys.dlam, xm, lm, path.tangents[k])
        yield k, xm, lm, direction


def folds(sys: SlowFlowSystem, path: Path, lo: float, hi: float) -> list[Point]:
    """The folds of a continued path inside [lo, hi]."""
    out = []
    flam, ftan = np.array(path.lam), np.array(path.tangents)
    famp = sys.amplitudes(np.array(path.x))
    X = np.column_stack([np.array(path.x), flam])
    for k in np.flatnonzero(sign_changes(ftan[:, -1])) if len(ftan) else []:
        chord = float(np.linalg.norm(X[k + 1] - X[k]))
        w, val = fold_between(float(flam[k]), float(flam[k + 1]), chord * ftan[k][-1], chord * ftan[k + 1][-1])
        refined = _refine_fold(sys, X[k], ftan[k], X[k + 1], w * chord, chord)
        if refined is not None:
            w, val = refined
        amps = {a: float(famp[k, j] + w * (famp[k + 1, j] - famp[k, j])) for j, a in enumerate(sys.amplitude_names)}
        if lo <= val <= hi:
            out.append(Point("fold", val, amps))
    return out


def _refine_fold(
    sys: SlowFlowSystem, X: np.ndarray, t: np.ndarray, X1: np.ndarray, guess: float, chord: float
) -> tuple[float, float] | None:
    """(fraction of the chord, λ) of the fold after (x, λ) = X along tangent t: the arclength s
    where the tangent's λ component vanishes, by the Illinois method on points corrected onto the
    curve; None if a correction fails."""

    def g(s: float) -> tuple[float, float] | None:
        Y = on_plane(sys.F, sys.J, sys.dlam, X + s * t, t) if s else X
        if Y is None:
            return None
        return float(tangent(sys.J, sys.dlam, Y[:-1], Y[-1], t)[-1]), float(Y[-1])

    a, b = 0.0, float(np.dot(t, X1 - X))  # the next point's own plane
    ga, gb = g(a), g(b)
    guess = min(max(guess, 0.05 * b), 0.95 * b)
    if ga is None or gb is None or ga[0] * gb[0] > 0:
        return None
    s, side = guess, 0
    for _ in range(40):
        gs = g(s)
        if gs is None:
            return None
        if abs(gs[0]) < 1e-12 or b - a < 1e-13 * max(chord, 1e-300):
            return min(s / chord, 1.0), gs[1]
        if gs[0] * ga[0] > 0:
            a, ga = s, gs
            gb = (gb[0] / 2, gb[1]) if side == -1 else gb
            side = -1
        else:
            b, gb = s, gs
            ga = (ga[0] / 2, ga[1]) if side == 1 else ga
            side = 1
        s = a - ga[0] * (b - a) / (gb[0] - ga[0])
    return None


def hopf_points(branch: Branch, n: int) -> list[Point]:
    """The Hopf points of a branch of an ``n``-dimensional slow flow."""
    out = []
    lam = branch.values
    for k in range(len(lam) - 1):
        e_a, e_b = branch.eigenvalues[k], branch.eigenvalues[k + 1]
        if n < 2 or branch.stable[k] == branch.stable[k + 1]:
            continue
        complex_a = np.abs(e_a[np.argmax(e_a.real)].imag) > 1e-9 * (1 + np.abs(e_a).max())
        complex_b = np.abs(e_b[np.argmax(e_b.real)].imag) > 1e-9 * (1 + np.abs(e_b).max())
        if complex_a and complex_b and np.prod(e_a).real * np.prod(e_b).real > 0:
            h_a, h_b = e_a.real.max(), e_b.real.max()
            w = abs(h_a) / (abs(h_a) + abs(h_b))
            val = float(lam[k] + w * (lam[k + 1] - lam[k]))
            amps = {a: float(v[k] + w * (v[k + 1] - v[k])) for a, v in branch.amplitudes.items()}
            out.append(Point("hopf", val, amps))
    return out
