"""Curves of folds and Hopf points of the slow flow in two parameters (λ, μ), continued by the
pseudo-arclength core on the standard extended systems (Govaerts, *Numerical Methods for
Bifurcations of Dynamical Equilibria*, SIAM 2000, ch. 4):

- fold: F(x, λ, μ) = 0, F_x v = 0, vᵀv = 1 — unknowns (x, v, λ, μ);
- Hopf: F = 0, F_x p + ω q = 0, F_x q − ω p = 0, cᵀp = 1, cᵀq = 0 — unknowns (x, p, q, ω, λ, μ),
  c the start's p;

with every derivative exact (sympy on the Cartesian slow flow). Along a fold curve the
codimension-2 points are the sign changes of their test functions: a cusp where the fold's
quadratic coefficient wᵀF_xx(v, v) vanishes (w the left null vector), a Bogdanov–Takens point
where a second real eigenvalue passes zero, a fold–Hopf (zero–Hopf) point where a complex pair
crosses the imaginary axis."""
# pyright: reportAttributeAccessIssue=false, reportArgumentType=false, reportCallIssue=false
# (sympy's stubs type Matrix operations too narrowly)

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..asymptotics import Asymptotic
from ..continuation import Corrected, Steps, bordered_newton, both_ways, crossing, sign_changes
from ..errors import InputError
from ._systems import CartesianFixedPoints, parameter_substitution


@dataclass
class ExtendedPoint:
    """A point of a fold or Hopf curve: the unknowns X (unscaled), the unit tangent (scaled), the
    slow flow's Jacobian there."""

    X: np.ndarray
    Z: np.ndarray
    tangent: np.ndarray
    jacobian: np.ndarray

    @property
    def lam(self) -> float:
        return float(self.X[-2])

    @property
    def mu(self) -> float:
        return float(self.X[-1])


class TwoParameterFlow(CartesianFixedPoints):
    """The Cartesian slow flow F(x, λ, μ) of an analysis with two of its parameters free, and the
    extended systems of its folds and Hopf points."""

    def __init__(self, result: Asymptotic, vary: str, vary2: str):
        import sympy as sp

        cart = result.cartesian()
        if cart is None:
            raise InputError("the declared resonances have dependent mode parts: no Cartesian slow flow")
        self._set_modes(result.scales)
        params = dict(cart.parameters)
        lam, mu = sp.Symbol("__lambda"), sp.Symbol("__mu")
        one, self.start = parameter_substitution(result, params, vary, lam)
        two, self.start2 = parameter_substitution(result, params, vary2, mu)
        subs: dict[Any, Any] = dict(one)
        for key, expr in two.items():  # both frequencies: each moves the detunings by its slope
            subs[key] = subs[key] + expr - params[str(key)] if key in subs else expr
        for name, value in params.items():
            subs.setdefault(sp.Symbol(name), value)
        for j in range(self.r):
            if j not in self.active:
                subs[sp.Symbol(f"p{j + 1}")] = 0
                subs[sp.Symbol(f"q{j + 1}")] = 0
        x = [sp.Symbol(v) for v in self.variables]
        n = self.n = len(x)
        F = sp.Matrix([cart.equations[v].xreplace(subs) for v in self.variables])
        Jx = F.jacobian(x)
        v = sp.Matrix(sp.symbols(f"__v0:{n}"))
        p, q = sp.Matrix(sp.symbols(f"__p0:{n}")), sp.Matrix(sp.symbols(f"__q0:{n}"))
        c = sp.Matrix(sp.symbols(f"__c0:{n}"))
        w = sp.Symbol("__omega")
        fold = sp.Matrix.vstack(F, Jx * v, sp.Matrix([(v.T * v)[0] - 1]))
        fold_unknowns = [*x, *v, lam, mu]
        hopf = sp.Matrix.vstack(F, Jx * p + w * q, Jx * q - w * p, sp.Matrix([(c.T * p)[0] - 1, (c.T * q)[0]]))
        hopf_unknowns = [*x, *p, *q, w, lam, mu]
        f = sp.lambdify
        self._F = f([x, lam, mu], list(F), "numpy")
        self._J = f([x, lam, mu], Jx, "numpy")
        self._fold = f([fold_unknowns], list(fold), "numpy")
        self._fold_jac = f([fold_unknowns], fold.jacobian(fold_unknowns), "numpy")
        self._hopf = f([hopf_unknowns, list(c)], list(hopf), "numpy")
        self._hopf_jac = f([hopf_unknowns, list(c)], hopf.jacobian(hopf_unknowns), "numpy")
        self._curvature = f([fold_unknowns], list((Jx * v).jacobian(x) * v), "numpy")

    def F(self, x: np.ndarray, lam: float, mu: float) -> np.ndarray:
        return np.array(self._F(list(x), lam, mu), dtype=float).reshape(-1)

    def J(self, x: np.ndarray, lam: float, mu: float) -> np.ndarray:
        return np.array(self._J(list(x), lam, mu), dtype=float).reshape(self.n, self.n)

    def system(
        self, kind: str, c: np.ndarray | None = None
    ) -> tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray], np.ndarray]]:
        """(G, ∂G/∂X) of the extended system of ``kind`` ("fold" or "hopf", with its phase vector c)."""
        m = len(self.variables)
        if kind == "fold":
            size = 2 * m + 1
            return (
                lambda X: np.array(self._fold(list(X)), dtype=float).reshape(-1),
                lambda X: np.array(self._fold_jac(list(X)), dtype=float).reshape(size, size + 1),
            )
        assert c is not None
        size = 3 * m + 2
        cl = list(c)
        return (
            lambda X: np.array(self._hopf(list(X), cl), dtype=float).reshape(-1),
            lambda X: np.array(self._hopf_jac(list(X), cl), dtype=float).reshape(size, size + 1),
        )

    def fold_start(self, x: np.ndarray, lam: float, mu: float) -> np.ndarray:
        """The fold system's unknowns from a fixed point near a fold: v the smallest right singular vector."""
        _, _, vt = np.linalg.svd(self.J(x, lam, mu))
        return np.concatenate([x, vt[-1], [lam, mu]])

    def hopf_start(self, x: np.ndarray, lam: float, mu: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(Hopf unknowns, phase vector c) from a fixed point near a Hopf point: the eigenvector of
        the complex pair nearest the imaginary axis, scaled so that cᵀp = 1, cᵀq = 0 with c = p."""
        e, vecs = np.linalg.eig(self.J(x, lam, mu))
        pairs = np.flatnonzero(np.abs(e.imag) > 1e-9 * (1 + np.abs(e).max()))
        if not pairs.size:
            return None
        k = int(pairs[np.argmin(np.abs(e.real[pairs]))])
        if e.imag[k] < 0:
            k = int(pairs[np.argmin(np.abs(e[pairs] - np.conj(e[k])))])
        z = vecs[:, k]
        c = z.real / float(z.real @ z.real) if np.linalg.norm(z.real) > 1e-12 else z.imag / float(z.imag @ z.imag)
        z = z / complex(c @ z)  # cᵀp = 1, cᵀq = 0
        # J z = iω z with z = p + i q: J p = −ω q, J q = ω p — the system's sign convention is J p + ω q = 0
        return np.concatenate([x, z.real, z.imag, [e.imag[k], lam, mu]]), c

    def fold_tests(
        self, X: np.ndarray, J: np.ndarray, previous_w: np.ndarray | None
    ) -> tuple[float, float, float, np.ndarray]:
        """(cusp, Bogdanov–Takens, fold–Hopf test values, left null vector) at a fold point; the cusp's
        is wᵀF_xx(v, v) / |F_xx(v, v)|, the fold's quadratic coefficient relative to its size."""
        u, _, _ = np.linalg.svd(J)
        w = u[:, -1]
        if previous_w is not None and float(w @ previous_w) < 0:
            w = -w
        curvature = np.array(self._curvature(list(X)), dtype=float).reshape(-1)
        cusp = float(w @ curvature) / max(1e-300, float(np.linalg.norm(curvature)))
        e = np.linalg.eigvals(J)
        rest = np.delete(e, int(np.argmin(np.abs(e))))
        real = rest[np.abs(rest.imag) <= 1e-9 * (1 + np.abs(e).max())].real
        bt = float(real[np.argmin(np.abs(real))]) if real.size else np.nan
        cplx = rest[np.abs(rest.imag) > 1e-9 * (1 + np.abs(e).max())]
        zh = float(cplx.real.max()) if cplx.size else np.nan
        return cusp, bt, zh, w


@dataclass
class _Extended:
    """An extended system as a continuation problem in scaled unknowns Z = X / scale."""

    G: Callable[[np.ndarray], np.ndarray]
    GX: Callable[[np.ndarray], np.ndarray]
    scale: np.ndarray
    flow: TwoParameterFlow

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[ExtendedPoint] | None:
        s = self.scale

        def evaluate(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            X = s * Z
            return self.G(X), self.GX(X) * s

        found = bordered_newton(evaluate, prediction, direction)
        if found is None:
            return None
        Z, _, k = found
        return Corrected(self.point(Z, direction), Z, k)

    def point(self, Z: np.ndarray, direction: np.ndarray) -> ExtendedPoint:
        X = self.scale * Z
        A = self.GX(X) * self.scale
        _, _, vt = np.linalg.svd(A)
        t = vt[-1] if float(vt[-1] @ direction) >= 0 else -vt[-1]
        m = self.flow.n
        return ExtendedPoint(X, Z.copy(), t, self.flow.J(X[:m], X[-2], X[-1]))

    def position(self, point: ExtendedPoint) -> np.ndarray:
        return point.Z

    def tangent(self, point: ExtendedPoint) -> np.ndarray:
        return point.tangent


def trace_curve(
    flow: TwoParameterFlow,
    kind: str,
    X0: np.ndarray,
    c: np.ndarray | None,
    box: tuple[float, float, float, float],
    step: float,
    max_points: int,
) -> list[ExtendedPoint]:
    """The fold or Hopf curve through the approximate point ``X0``, both ways, within the box
    (λ_lo, λ_hi, μ_lo, μ_hi) widened by a step; ordered along the curve ([] where ``X0`` does not
    converge onto it)."""
    lo, hi, lo2, hi2 = box
    m = flow.n
    width, width2 = hi - lo, hi2 - lo2
    xs = max(1e-8, float(np.max(np.abs(X0[:m]))))
    scale = np.ones(X0.size)
    scale[:m], scale[-2], scale[-1] = xs, width, width2
    G, GX = flow.system(kind, c)
    problem = _Extended(G, GX, scale, flow)
    Z0 = X0 / scale
    A = GX(X0) * scale
    _, _, vt = np.linalg.svd(A)
    first = problem.correct(Z0, vt[-1])  # onto the curve, on the plane through X0 normal to its tangent
    if first is None:
        return []

    def inside(p: ExtendedPoint) -> bool:
        margin = step
        return bool(
            np.all(np.isfinite(p.X))
            and lo - margin * width <= p.lam <= hi + margin * width
            and lo2 - margin * width2 <= p.mu <= hi2 + margin * width2
            and (kind != "hopf" or p.X[-3] > 0)
        )

    steps = Steps(step, step, step / 256, grow_within=4, shrink_beyond=8, second_order=True, closes=True)
    return both_ways(problem, first.point, steps, inside=inside, max_points=max_points,
                     turned=lambda p: ExtendedPoint(p.X, p.Z, -p.tangent, p.jacobian))  # fmt: skip


@dataclass
class CodimTwo:
    """A codimension-2 point on a fold curve: ``kind`` "cusp", "bogdanov-takens" or "fold-hopf"."""

    kind: str
    lam: float
    mu: float
    x: np.ndarray


SYMMETRIC = 1e-6
"""|wᵀF_xx(v, v)| / |F_xx(v, v)| below which a fold point's quadratic coefficient vanishes: along
most of a curve, its points are pitchforks of a symmetric system (branch points), and a sign
change between two points of this size is rounding, not a cusp."""


def fold_codim_two(flow: TwoParameterFlow, points: list[ExtendedPoint]) -> tuple[list[CodimTwo], bool]:
    """The cusps, Bogdanov–Takens and fold–Hopf points between consecutive points of a fold curve,
    and whether the curve is one of pitchforks (its quadratic coefficient vanishes along it)."""
    if len(points) < 2:
        return [], False
    tests, w = [], None
    for p in points:
        cusp, bt, zh, w = flow.fold_tests(p.X, p.jacobian, w)
        tests.append((cusp, bt, zh))
    T = np.array(tests)
    symmetric = bool(np.median(np.abs(T[:, 0])) < SYMMETRIC)
    T[np.abs(T[:, 0]) < SYMMETRIC, 0] = 0.0
    out = []
    for col, kind in ((0, "cusp"), (1, "bogdanov-takens"), (2, "fold-hopf")):
        values = np.nan_to_num(T[:, col], nan=0.0)
        for k in np.flatnonzero(sign_changes(values)):
            s = crossing(values[k], values[k + 1])
            a, b = points[k], points[k + 1]
            X = (1 - s) * a.X + s * b.X
            out.append(CodimTwo(kind, float(X[-2]), float(X[-1]), X[: flow.n].copy()))
    return out, symmetric
