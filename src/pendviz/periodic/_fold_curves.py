"""Folds and period doublings of the exact periodic orbits continued in two parameters (λ, μ), on
the minimally augmented system (Govaerts 2000, §4.4; as MatCont's limit-point-of-cycles and
period-doubling curves, here by single shooting):

    y(T; y₀, λ, μ) − y₀ = 0,   g(y₀, λ, μ) = 0,

where g is the border of [[M ∓ I, b], [cᵀ, 0]] [v; g] = [0; 1] (M the monodromy matrix; b and c the
left and right null vectors of M ∓ I at the start), which vanishes where M has the multiplier +1
(a fold, M − I) or −1 (a period doubling, M + I).
Its gradient is −wᵀ (∂M/∂z) v with w from the transposed system: the directional derivatives of M v
are one-column variational runs, so each Newton step costs one monodromy and 2(n + 2) runs of one
column."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..continuation import Corrected, Steps, bordered_newton, both_ways
from ..errors import InputError
from ..models import Model
from ._shooting import Flow

if TYPE_CHECKING:
    from ..steady import BifurcationSet


@dataclass
class FoldPoint:
    """A fold of periodic orbits: the state at phase 0, λ, μ (unscaled X), and the unit tangent in
    the scaled unknowns."""

    X: np.ndarray
    Z: np.ndarray
    tangent: np.ndarray


class ExactFolds:
    """The minimally augmented fold (``kind`` "fold") or period-doubling system of ``model``'s
    periodic orbits in (``vary``, ``vary2``) as a continuation problem in scaled unknowns Z = X / scale."""

    def __init__(
        self,
        model: Model,
        vary: str,
        vary2: str,
        multiple: int,
        steps: int,
        y0: np.ndarray,
        lam: float,
        mu: float,
        kind: str = "fold",
    ):
        self.model, self.vary, self.vary2, self.multiple, self.steps = model, vary, vary2, multiple, steps
        self.shift = -1.0 if kind == "fold" else 1.0
        self._flows: dict[tuple[float, float], Flow | None] = {}
        flow = self._flow(lam, mu)
        if flow is None:
            raise InputError(f"{vary} = {lam:g}, {vary2} = {mu:g} is outside the model's allowed values")
        _, M = flow.map(y0)
        if M is None:
            raise InputError(f"the orbit at {vary} = {lam:g}, {vary2} = {mu:g} does not integrate")
        u, _, vt = np.linalg.svd(M + self.shift * np.eye(M.shape[0]))
        self.b, self.c = u[:, -1], vt[-1]
        self.n = y0.size
        self.scale = np.ones(self.n + 2)

    def _flow(self, lam: float, mu: float) -> Flow | None:
        """The period map at (λ, μ), kept for the evaluation's other runs there (the 2n columns of
        the state's directions share the point's own)."""
        key = (lam, mu)
        if key not in self._flows:
            if len(self._flows) > 16:
                self._flows.clear()
            try:
                m = self.model.with_parameters(**{self.vary: lam, self.vary2: mu})
            except InputError:
                self._flows[key] = None
            else:
                self._flows[key] = Flow.at(m, self.multiple, self.steps)
        return self._flows[key]

    def _border(self, M: np.ndarray) -> tuple[float, np.ndarray, np.ndarray] | None:
        """(g, v, w) of the bordered systems at monodromy M."""
        n = self.n
        B = np.zeros((n + 1, n + 1))
        B[:n, :n], B[:n, n], B[n, :n] = M + self.shift * np.eye(n), self.b, self.c
        rhs = np.zeros(n + 1)
        rhs[n] = 1.0
        try:
            right, left = np.linalg.solve(B, rhs), np.linalg.solve(B.T, rhs)
        except np.linalg.LinAlgError:
            return None
        return float(right[n]), right[:n], left[:n]

    def evaluate(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(G, ∂G/∂Z) at the scaled unknowns Z: G = (y(T) − y₀, g)."""
        n, s = self.n, self.scale
        X = s * Z
        y0, lam, mu = X[:n], float(X[n]), float(X[n + 1])
        flow = self._flow(lam, mu)
        if flow is None:
            return None
        yT, M = flow.map(y0)
        if M is None or not np.all(np.isfinite(yT)):
            return None
        border = self._border(M)
        if border is None:
            return None
        g, v, w = border
        GX = np.zeros((n + 1, n + 2))
        GX[:n, :n] = M - np.eye(n)
        dMv = np.zeros((n, n + 2))
        for j in range(n + 2):
            h = 1e-6 * max(1.0, abs(float(X[j])))
            plus, minus = X.copy(), X.copy()
            plus[j] += h
            minus[j] -= h
            ends = [self._column(x, v) for x in (plus, minus)]
            if ends[0] is None or ends[1] is None:
                return None
            (yp, Mvp), (ym, Mvm) = ends  # type: ignore[misc]
            dMv[:, j] = (Mvp - Mvm) / (2 * h)
            if j >= n:
                GX[:n, j] = (yp - ym) / (2 * h)
        GX[n] = -w @ dMv
        return np.concatenate([yT - y0, [g]]), GX * s

    def _column(self, X: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(y(T), M v) at unscaled X by one run of the state and one variational column."""
        n = self.n
        flow = self._flow(float(X[n]), float(X[n + 1]))
        if flow is None:
            return None
        y = np.array(X[:n], dtype=float)
        Q = np.array(v, dtype=float).reshape(n, 1).copy()
        if not flow.stepper(0.0, y, Q, flow.T / flow.steps, flow.steps):
            return None
        return y, Q[:, 0]

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[FoldPoint] | None:
        found = bordered_newton(self.evaluate, prediction, direction, tol=1e-9, step_tol=1e-10, iterations=15)
        if found is None:
            return None
        Z, GZ, k = found
        _, _, vt = np.linalg.svd(GZ)
        t = vt[-1] if float(vt[-1] @ direction) >= 0 else -vt[-1]
        return Corrected(FoldPoint(self.scale * Z, Z.copy(), t), Z, k)

    def position(self, point: FoldPoint) -> np.ndarray:
        return point.Z

    def tangent(self, point: FoldPoint) -> np.ndarray:
        return point.tangent


def trace_exact_curves(
    model: Model,
    vary: str,
    vary2: str,
    box: tuple[float, float, float, float],
    start: tuple[np.ndarray, float, float],
    steps: int,
    step: float,
    max_points: int,
    multiple: int = 1,
    kind: str = "fold",
) -> list[FoldPoint]:
    """The curve of exact folds through ``start`` (state at phase 0 near a fold, λ, μ), both ways
    across the box (λ_lo, λ_hi, μ_lo, μ_hi); [] where the start does not converge onto it."""
    y0, lam, mu = start
    lo, hi, lo2, hi2 = box
    problem = ExactFolds(model, vary, vary2, multiple, steps, y0, lam, mu, kind)
    n = problem.n
    problem.scale[:n] = max(1e-6, float(np.max(np.abs(y0))))
    problem.scale[n], problem.scale[n + 1] = hi - lo, hi2 - lo2
    Z0 = np.concatenate([y0, [lam, mu]]) / problem.scale
    across = np.zeros(n + 2)
    across[n + 1] = 1.0  # onto the curve at μ held
    first = problem.correct(Z0, across)
    if first is None:
        return []

    def inside(p: FoldPoint) -> bool:
        l, m = float(p.X[n]), float(p.X[n + 1])
        return bool(
            lo - step * (hi - lo) <= l <= hi + step * (hi - lo)
            and lo2 - step * (hi2 - lo2) <= m <= hi2 + step * (hi2 - lo2)
        )

    steps_ = Steps(step, step, step / 128, grow_within=3, shrink_beyond=6, second_order=True, closes=True)
    return both_ways(problem, first.point, steps_, inside=inside, max_points=max_points,
                     turned=lambda p: FoldPoint(p.X, p.Z, -p.tangent))  # fmt: skip


EXACT_SEEDS = 3
"""Values of the second parameter (its ends and middle) at which exact one-parameter curves seed
the exact fold curves."""


def exact_curves(
    model: Model,
    result: BifurcationSet,
    values: np.ndarray,
    *,
    kinds: tuple[str, ...] = ("fold", "period-doubling"),
    seeds: int = EXACT_SEEDS,
    max_points: int = 2000,
    progress: Callable[[str], None] | None = None,
) -> BifurcationSet:
    """Add to a bifurcation set of the slow flow (:func:`pendviz.steady.bifurcation_set`) the
    curves of folds and period doublings of the exact periodic orbits of the full equations
    (``source`` "exact"), and the folds' cusps, where both components of the curve's tangent in
    the plane change sign (the curve, smooth in (y₀, λ, μ), points along the state alone).

    Parameters
    ----------
    model : Model
        The model of ``result``.
    result : BifurcationSet
        The set to add to (its parameters and ranges are used).
    values : sequence of float
        The first parameter's values (their count sets the exact curves' step).
    kinds : tuple of str
        Which curves: "fold", "period-doubling".
    seeds : int
        Values of the second parameter whose exact one-parameter curves seed the fold curves.
    max_points : int
        Budget of points per exact curve.
    progress : callable, optional
        ``progress(text)``.

    Returns
    -------
    BifurcationSet
        ``result``, with the exact curves and cusps added.
    """
    from ..steady import SetCurve
    from ._api import periodic

    vary, vary2 = result.vary, result.vary2
    (lo, hi), (lo2, hi2) = result.range, result.range2
    step = 1.0 / max(10, len(values))
    unknown = set(kinds) - {"fold", "period-doubling"}
    if unknown:
        raise InputError(f"kinds={sorted(unknown)!r} are unknown; allowed: fold, period-doubling")
    found: dict[str, list[list[FoldPoint]]] = {k: [] for k in kinds}
    for q in np.linspace(lo2, hi2, seeds):
        m_q = model.with_parameters(**{vary2: float(q)})
        curve = periodic(m_q, vary, np.linspace(lo, hi, len(values)), double=False)
        for b in curve.bifurcations:
            if b.kind not in kinds or any(
                _near(points, b.state, b.value, float(q), step, (hi - lo, hi2 - lo2)) for points in found[b.kind]
            ):
                continue
            points = trace_exact_curves(model, vary, vary2, (lo, hi, lo2, hi2), (b.state, b.value, float(q)),
                                       curve.steps, step, max_points, kind=b.kind)  # fmt: skip
            if len(points) < 2:
                result.warnings.append(
                    f"the exact {b.kind} at {vary} = {b.value:.6g}, {vary2} = {q:.6g} did not continue"
                )
                continue
            found[b.kind].append(points)
            X = np.array([p.X for p in points])
            n = X.shape[1] - 2
            result.curves.append(SetCurve(b.kind, "exact", X[:, n], X[:, n + 1], X[:, :n]))
            if len(points) >= max_points:
                result.warnings.append(
                    f"an exact {b.kind} curve reached the budget of {max_points} points and stops short"
                )
            for lam, mu in _cusps(points, n) if b.kind == "fold" else []:
                if lo <= lam <= hi and lo2 <= mu <= hi2:
                    result.points.append({"kind": "cusp", "value": lam, "value2": mu, "source": "exact"})
            if progress:
                progress(f"exact {b.kind} curve: {len(points)} points")
    return result


def _near(
    points: list[FoldPoint], y0: np.ndarray, lam: float, mu: float, step: float, widths: tuple[float, float]
) -> bool:
    """Whether the bifurcation (y0, λ, μ) lies on a traced curve: within three steps of one of its
    points in the plane (scaled by the box) with the state there within 5 % of its size, or within
    one step whatever the state (a symmetric copy of an orbit — x → −x half a period later — has
    its own state at phase 0 but the same bifurcations: one curve in the plane)."""
    X = np.array([p.X for p in points])
    n = X.shape[1] - 2
    plane = np.hypot((X[:, n] - lam) / widths[0], (X[:, n + 1] - mu) / widths[1])
    k = int(np.argmin(plane))
    size = 1.0 + float(np.max(np.abs(X[:, :n])))
    return bool(plane[k] < step or (plane[k] < 3 * step and np.max(np.abs(X[k, :n] - y0)) < 0.05 * size))


def _cusps(points: list[FoldPoint], n: int) -> list[tuple[float, float]]:
    """(λ, μ) where the tangent's λ and μ components change sign within one interval of each other."""
    t = np.array([p.tangent for p in points])
    flip_l = np.flatnonzero(np.sign(t[:-1, n]) * np.sign(t[1:, n]) < 0)
    flip_m = np.flatnonzero(np.sign(t[:-1, n + 1]) * np.sign(t[1:, n + 1]) < 0)
    out = []
    for k in flip_m:
        if flip_l.size and np.min(np.abs(flip_l - k)) <= 1:
            a, b = points[k], points[k + 1]
            s = t[k, n + 1] / (t[k, n + 1] - t[k + 1, n + 1])
            X = (1 - s) * a.X + s * b.X
            out.append((float(X[n]), float(X[n + 1])))
    return out
