"""Folds, period doublings, Neimark–Sacker points and branch points of the exact periodic orbits
continued in two parameters (λ, μ), on the minimally augmented system (Govaerts 2000, §4.4 and
§10.2; as MatCont's limit-point, period-doubling and Neimark–Sacker curves of cycles, here by single
shooting):

    y(T; y₀, λ, μ) − y₀ = 0,   g(y₀, λ, μ) = 0,

where g is the border of [[A, b], [cᵀ, 0]] [v; g] = [0; 1] (b and c the left and right null vectors
of A at the start) for A = M − I (a fold or, on a symmetric branch, a branch point: a multiplier
+1), M + I (a period doubling: −1) or M⊙M − I (a Neimark–Sacker point: M's bialternate product,
whose eigenvalues are the products μᵢμⱼ, i < j, singular where a pair has μᵢμⱼ = 1; the points where
that pair is real — a neutral saddle, not a bifurcation — are cut from the curve).
Its gradient is −wᵀ (∂A/∂z) v with w from the transposed system. For M ∓ I the directional
derivatives of M v are one-column variational runs (one monodromy and 2(n + 2) one-column runs per
Newton step); for M⊙M − I they are whole monodromies (2(n + 2) of them)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..continuation import Corrected, Steps, bordered_newton, both_ways
from ..errors import InputError
from ..models import Model
from ._period import forcing_period
from ._shooting import Flow

if TYPE_CHECKING:
    from ..steady import BifurcationSet


KINDS = ("fold", "period-doubling", "neimark-sacker", "branch-point")
"""The curves of exact periodic orbits that can be continued in two parameters."""


@dataclass
class FoldPoint:
    """A point of a curve of bifurcating periodic orbits: the state at phase 0, λ, μ (unscaled X),
    the unit tangent in the scaled unknowns and the orbit's Floquet multipliers."""

    X: np.ndarray
    Z: np.ndarray
    tangent: np.ndarray
    multipliers: np.ndarray
    transversal: float = float("nan")
    """|wᵀ ∂y(T)/∂λ| / (|w| |∂y(T)/∂λ|), w the left null vector of M − I: zero at a branch point
    (the parameter's push has no part along the missing direction), of order one at a fold."""


def bialternate(M: np.ndarray) -> np.ndarray:
    """M⊙M, the (n(n − 1)/2)² matrix of V ↦ M V Mᵀ on the antisymmetric n × n matrices (basis
    eᵢ∧eⱼ, i < j, in ``np.triu_indices`` order): entries MᵢₖMⱼₗ − MᵢₗMⱼₖ, eigenvalues μᵢμⱼ (i < j)."""
    i, j = np.triu_indices(M.shape[0], 1)
    return M[np.ix_(i, i)] * M[np.ix_(j, j)] - M[np.ix_(i, j)] * M[np.ix_(j, i)]


class ExactFolds:
    """The minimally augmented system of ``model``'s periodic orbits of one of :data:`KINDS` in
    (``vary``, ``vary2``) as a continuation problem in scaled unknowns Z = X / scale."""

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
        reflection: np.ndarray | None = None,
    ):
        self.R = reflection if kind == "branch-point" else None
        if self.R is not None and steps % 2:
            steps *= 2  # whole steps to the half period
        self.model, self.vary, self.vary2, self.multiple, self.steps = model, vary, vary2, multiple, steps
        self.kind = kind
        self.shift = 1.0 if kind in ("period-doubling", "branch-point") else -1.0
        self._flows: dict[tuple[float, float], Flow | None] = {}
        flow = self._flow(lam, mu)
        if flow is None:
            raise InputError(f"{vary} = {lam:g}, {vary2} = {mu:g} is outside the model's allowed values")
        _, M = self._map(flow, y0)
        if M is None:
            raise InputError(f"the orbit at {vary} = {lam:g}, {vary2} = {mu:g} does not integrate")
        u, _, vt = np.linalg.svd(self._matrix(M))
        self.b, self.c = u[:, -1], vt[-1]
        self.n = y0.size
        self.scale = np.ones(self.n + 2)
        self._central: tuple[np.ndarray, np.ndarray, float] | None = None

    def _map(self, flow: Flow, y0: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(y(T), M), or for a branch-point curve of symmetric orbits the reflected half-period map
        (R y(T/2), S = R ∂y(T/2)/∂y₀): its fixed points are the symmetric orbits, M = S², and their
        symmetry-breaking pitchfork is S's multiplier −1 (its vector R-odd)."""
        if self.R is None:
            return flow.map(y0)
        y, Phi = flow.segment(y0, 0, 2)
        return self.R * y, (None if Phi is None else self.R[:, None] * Phi)

    def _matrix(self, M: np.ndarray) -> np.ndarray:
        """A, singular on the curve: M ∓ I (S + I for symmetric orbits' pitchforks), or M⊙M − I for
        a Neimark–Sacker curve."""
        if self.kind == "neimark-sacker":
            B = bialternate(M)
            return B - np.eye(B.shape[0])
        return M + self.shift * np.eye(M.shape[0])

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
        A = self._matrix(M)
        m = A.shape[0]
        B = np.zeros((m + 1, m + 1))
        B[:m, :m], B[:m, m], B[m, :m] = A, self.b, self.c
        rhs = np.zeros(m + 1)
        rhs[m] = 1.0
        try:
            right, left = np.linalg.solve(B, rhs), np.linalg.solve(B.T, rhs)
        except np.linalg.LinAlgError:
            return None
        return float(right[m]), right[:m], left[:m]

    def evaluate(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(G, ∂G/∂Z) at the scaled unknowns Z: G = (y(T) − y₀, g) (R y(T/2) − y₀ for symmetric orbits)."""
        n, s = self.n, self.scale
        X = s * Z
        y0, lam, mu = X[:n], float(X[n]), float(X[n + 1])
        flow = self._flow(lam, mu)
        if flow is None:
            return None
        yT, M = self._map(flow, y0)
        if M is None or not np.all(np.isfinite(yT)):
            return None
        border = self._border(M)
        if border is None:
            return None
        g, v, w = border
        GX = np.zeros((n + 1, n + 2))
        GX[:n, :n] = M - np.eye(n)
        dAv = np.zeros((v.size, n + 2))
        column = self._whole if self.kind == "neimark-sacker" else self._column
        for j in range(n + 2):
            h = 1e-6 * max(1.0, abs(float(X[j])))
            plus, minus = X.copy(), X.copy()
            plus[j] += h
            minus[j] -= h
            ends = [column(x, v) for x in (plus, minus)]
            if ends[0] is None or ends[1] is None:
                return None
            (yp, Avp), (ym, Avm) = ends  # type: ignore[misc]
            dAv[:, j] = (Avp - Avm) / (2 * h)
            if j >= n:
                GX[:n, j] = (yp - ym) / (2 * h)
        GX[n] = -w @ dAv
        transversal = float("nan")
        if self.kind == "fold":
            push = GX[:n, n]
            transversal = abs(float(w @ push)) / max(1e-300, float(np.linalg.norm(w) * np.linalg.norm(push)))
        self._central = (X.copy(), M, transversal)
        return np.concatenate([yT - y0, [g]]), GX * s

    def _whole(self, X: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(y(T), A v) at unscaled X by one monodromy."""
        flow = self._flow(float(X[self.n]), float(X[self.n + 1]))
        if flow is None:
            return None
        yT, M = self._map(flow, np.array(X[: self.n], dtype=float))
        if M is None:
            return None
        return yT, self._matrix(M) @ v

    def _column(self, X: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(y(T), M v) at unscaled X by one run of the state and one variational column (R y(T/2),
        S v for symmetric orbits)."""
        n = self.n
        flow = self._flow(float(X[n]), float(X[n + 1]))
        if flow is None:
            return None
        y = np.array(X[:n], dtype=float)
        Q = np.array(v, dtype=float).reshape(n, 1).copy()
        if not flow.stepper(0.0, y, Q, flow.T / flow.steps, flow.steps if self.R is None else flow.steps // 2):
            return None
        if self.R is not None:
            return self.R * y, self.R * Q[:, 0]
        return y, Q[:, 0]

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[FoldPoint] | None:
        found = bordered_newton(self.evaluate, prediction, direction, tol=1e-9, step_tol=1e-10, iterations=15)
        if found is None:
            return None
        Z, GZ, k = found
        _, _, vt = np.linalg.svd(GZ)
        t = vt[-1] if float(vt[-1] @ direction) >= 0 else -vt[-1]
        X = self.scale * Z
        if self._central is None or not np.array_equal(self._central[0], X):
            self.evaluate(Z)  # the corrector's last evaluation is normally at Z itself
        if self._central is None:
            return None
        _, M, transversal = self._central
        mu = np.linalg.eigvals(M)
        return Corrected(FoldPoint(X, Z.copy(), t, mu if self.R is None else mu**2, transversal), Z, k)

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
    reflection: np.ndarray | None = None,
) -> list[FoldPoint]:
    """The curve of exact bifurcations of ``kind`` through ``start`` (state at phase 0 near one, λ,
    μ), both ways across the box (λ_lo, λ_hi, μ_lo, μ_hi); [] where the start does not converge
    onto it. A branch-point curve is of orbits symmetric under ``reflection`` (:func:`reflection`)."""
    y0, lam, mu = start
    lo, hi, lo2, hi2 = box
    problem = ExactFolds(model, vary, vary2, multiple, steps, y0, lam, mu, kind, reflection)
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
                     turned=lambda p: FoldPoint(p.X, p.Z, -p.tangent, p.multipliers, p.transversal))  # fmt: skip


EXACT_SEEDS = 3
"""Values of the second parameter (its ends and middle) at which exact one-parameter curves seed
the exact fold curves."""


def exact_curves(
    model: Model,
    result: BifurcationSet,
    values: np.ndarray,
    *,
    kinds: tuple[str, ...] = KINDS,
    seeds: int = EXACT_SEEDS,
    max_points: int = 2000,
    progress: Callable[[str], None] | None = None,
) -> BifurcationSet:
    """Add to a bifurcation set of the slow flow (:func:`pendviz.steady.bifurcation_set`) the
    curves of folds, period doublings, Neimark–Sacker points and branch points of the exact periodic
    orbits of the full equations (``source`` "exact"), seeded by the bifurcations of exact
    one-parameter curves, and their codimension-2 points: the folds' cusps, where both components of
    the curve's tangent in the plane change sign (the curve, smooth in (y₀, λ, μ), points along the
    state alone), and the strong resonances of the Neimark–Sacker curves ("resonance-1:1" and
    "resonance-1:2" where the pair of multipliers meets at +1 or −1 and the curve goes on as a
    neutral saddle, which is cut; "resonance-1:3", "resonance-1:4" where its angle passes 2π/3, π/2).
    Branch points are continued where the model has a symmetry R half a period later (:func:`reflection`,
    as x → −x) and the orbit is symmetric: they are the symmetric orbits' pitchforks, period doublings
    of the reflected half-period map y₀ ↦ R y(T/2), a regular system (the fold system is singular there
    and cuts the points where the parameter's push has no part across the missing direction).

    Parameters
    ----------
    model : Model
        The model of ``result``.
    result : BifurcationSet
        The set to add to (its parameters and ranges are used).
    values : sequence of float
        The first parameter's values (their count sets the exact curves' step).
    kinds : tuple of str
        Which curves (of :data:`KINDS`): "fold", "period-doubling", "neimark-sacker",
        "branch-point" (the last two need a system of two or more degrees of freedom, or one
        with negative damping somewhere).
    seeds : int
        Values of the second parameter whose exact one-parameter curves seed the fold curves.
    max_points : int
        Budget of points per exact curve.
    progress : callable, optional
        ``progress(text)``.

    Returns
    -------
    BifurcationSet
        ``result``, with the exact curves and codimension-2 points added.
    """
    from ._api import periodic

    vary, vary2 = result.vary, result.vary2
    (lo, hi), (lo2, hi2) = result.range, result.range2
    step = 1.0 / max(10, len(values))
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise InputError(f"kinds={sorted(unknown)!r} are unknown; allowed: {', '.join(KINDS)}")
    found: dict[str, list[list[FoldPoint]]] = {k: [] for k in KINDS}
    symmetry: dict[str, np.ndarray | None] = {}
    for q in np.linspace(lo2, hi2, seeds):
        m_q = model.with_parameters(**{vary2: float(q)})
        curve = periodic(m_q, vary, np.linspace(lo, hi, len(values)), double=False)
        for b in curve.bifurcations:
            if b.kind not in kinds or any(
                _near(points, b.state, b.value, float(q), step, (hi - lo, hi2 - lo2)) for points in found[b.kind]
            ):
                continue
            R = (
                _symmetric(m_q, b.state, b.value, vary, curve.steps, symmetry, result.warnings)
                if b.kind == "branch-point"
                else None
            )
            if b.kind == "branch-point" and R is None:
                continue
            points = trace_exact_curves(model, vary, vary2, (lo, hi, lo2, hi2), (b.state, b.value, float(q)),
                                       curve.steps, step, max_points, kind=b.kind, reflection=R)  # fmt: skip
            if len(points) < 2:
                result.warnings.append(
                    f"the exact {b.kind} at {vary} = {b.value:.6g}, {vary2} = {q:.6g} did not continue"
                )
                continue
            found[b.kind].append(points)
            _add(result, points, b.kind, kinds)
            if len(points) >= max_points:
                result.warnings.append(
                    f"an exact {b.kind} curve reached the budget of {max_points} points and stops short"
                )
            if progress:
                progress(f"exact {b.kind} curve: {len(points)} points")
    return result


def _add(result: BifurcationSet, points: list[FoldPoint], system: str, kinds: tuple[str, ...]) -> None:
    """The traced curve's runs of the asked kinds and their codimension-2 points inside the box, into ``result``."""
    from ..steady import SetCurve

    (lo, hi), (lo2, hi2) = result.range, result.range2
    runs, special = _labelled(points, system)
    for label, run in runs:
        if label not in kinds:
            continue
        X = np.array([p.X for p in run])
        n = X.shape[1] - 2
        result.curves.append(SetCurve(label, "exact", X[:, n], X[:, n + 1], X[:, :n]))
        special += [("cusp", lam, mu) for lam, mu in (_cusps(run, n) if label == "fold" else [])]
    for kind, lam, mu in special:
        if lo <= lam <= hi and lo2 <= mu <= hi2:
            result.points.append({"kind": kind, "value": lam, "value2": mu, "source": "exact"})


def reflection(model: Model, y: np.ndarray, multiple: int = 1) -> np.ndarray | None:
    """The model's symmetry half a forcing period later, if it has one: signs R (one per
    coordinate, its rate's the same, not all +1) with f(t + T/2, R y) = R f(t, y) at three sampled
    times and states around ``y`` (to 1e-9), as x → −x for Duffing's or Ueda's oscillator; None
    where no sign pattern holds (or the state is not coordinates and rates)."""
    import itertools

    n = model.n
    if y.size != 2 * n:
        return None
    T = forcing_period(model, multiple)
    rng = np.random.default_rng(0)
    size = 1.0 + float(np.max(np.abs(y)))
    samples = [(float(rng.uniform(0, T)), y + 0.3 * size * rng.standard_normal(y.size)) for _ in range(3)]
    for signs in itertools.product((1.0, -1.0), repeat=n):
        if min(signs) > 0:
            continue
        R = np.array(signs + signs)
        if all(
            np.allclose(model.rhs(t + T / 2, R * x), R * model.rhs(t, x), rtol=1e-9, atol=1e-9 * size)
            for t, x in samples
        ):
            return R
    return None


def _symmetric(
    model: Model,
    y0: np.ndarray,
    value: float,
    vary: str,
    steps: int,
    symmetry: dict[str, np.ndarray | None],
    warnings: list[str],
) -> np.ndarray | None:
    """R of the model's symmetry (found once, kept in ``symmetry``) where the branch point's orbit
    (interpolated between two points of its branch) is symmetric under it (R y(T/2) = y₀ to 1 % of
    its size); None, with a warning, where not."""
    if "R" not in symmetry:
        symmetry["R"] = reflection(model, y0)
        if symmetry["R"] is None:
            warnings.append(
                "branch points are not continued: the model has no symmetry R half a forcing period later "
                "(a curve of branch points in two parameters needs one)"
            )
    R = symmetry["R"]
    if R is None:
        return None
    flow = Flow.at(model.with_parameters(**{vary: value}), 1, 2 * steps)
    y, _ = flow.segment(y0, 0, 2, monodromy=False)
    if not np.max(np.abs(R * y - y0)) < 1e-2 * (1.0 + float(np.max(np.abs(y0)))):
        warnings.append(f"the branch point at {vary} = {value:.6g} is not on a symmetric orbit; not continued")
        return None
    return R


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


BRANCHING = 1e-2
"""A point traced by the fold system is a branch point, not a fold, where
:attr:`FoldPoint.transversal` is below this (there the system is singular and the point is cut)."""


def _labelled(
    points: list[FoldPoint], system: str
) -> tuple[list[tuple[str, list[FoldPoint]]], list[tuple[str, float, float]]]:
    """The traced curve cut into runs of one kind, and its strong resonances (kind, λ, μ): a curve
    of the fold system is "fold" or "branch-point" point by point; a Neimark–Sacker curve keeps the
    points whose pair of multipliers with product one is complex."""
    n = points[0].X.size - 2
    special: list[tuple[str, float, float]] = []
    if system == "fold":  # a symmetric orbit's pitchfork is singular here: its own system traces it
        labels = ["" if p.transversal < BRANCHING else "fold" for p in points]
    elif system == "neimark-sacker":
        pairs = [_pair(p.multipliers) for p in points]
        labels = ["neimark-sacker" if d > 0 else "" for d, _ in pairs]
        for k in range(len(points) - 1):
            (d0, a0), (d1, a1) = pairs[k], pairs[k + 1]
            if (d0 > 0) != (d1 > 0):
                X = _between(points[k], points[k + 1], d0 / (d0 - d1))
                special.append(
                    ("resonance-1:1" if min(a0, a1) < np.pi / 2 else "resonance-1:2", float(X[n]), float(X[n + 1]))
                )
            elif d0 > 0 and d1 > 0:
                for order, angle in ((3, 2 * np.pi / 3), (4, np.pi / 2)):
                    if (a0 - angle) * (a1 - angle) < 0:
                        X = _between(points[k], points[k + 1], (a0 - angle) / (a0 - a1))
                        special.append((f"resonance-1:{order}", float(X[n]), float(X[n + 1])))
    else:
        labels = [system] * len(points)
    runs: list[tuple[str, list[FoldPoint]]] = []
    for label, point in zip(labels, points, strict=True):
        if runs and runs[-1][0] == label:
            runs[-1][1].append(point)
        else:
            runs.append((label, [point]))
    return [(label, run) for label, run in runs if label and len(run) >= 2], special


def _pair(mu: np.ndarray) -> tuple[float, float]:
    """(d, θ) of the pair of multipliers whose product is nearest one: d = −((μᵢ − μⱼ)/2)², positive
    for a complex pair r e^{±iθ} (r² sin²θ), negative for a real one; θ = |arg μᵢ| (0 or π for a
    real pair, by the sign of its mean)."""
    i, j = np.triu_indices(mu.size, 1)
    k = int(np.argmin(np.abs(mu[i] * mu[j] - 1)))
    a, b = mu[i[k]], mu[j[k]]
    d = float(np.real(-(((a - b) / 2) ** 2)))
    angle = abs(float(np.angle(a))) if d > 0 else (0.0 if np.real(a + b) > 0 else np.pi)
    return d, angle


def _between(a: FoldPoint, b: FoldPoint, s: float) -> np.ndarray:
    return (1 - s) * a.X + s * b.X
