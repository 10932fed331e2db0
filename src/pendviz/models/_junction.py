"""The massless junction (series-springs): its equation is the component of Lagrange's equations
along the massless direction n, n·f(q, q') = 0, with q' = G u + λ n for the reduced rates u of the
state. Pure-Python arithmetic on tuples: these run once per right-hand-side evaluation."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np


class JunctionMixin:
    """The junction half of :class:`pendviz.Model` (set up by ``Model._setup_junction``)."""

    n: int
    algebraic_junction: bool
    _p: tuple[float, ...]
    _n_items: list[tuple[int, float]]
    _G_items: list[list[tuple[int, float]]]
    _mass: Callable[..., Any]
    _forcing: Callable[..., Any]
    _jac_q: Callable[..., Any]

    def _dot_n(self, v: Any) -> float:
        return sum(c * v[i] for i, c in self._n_items)

    def _qd(self, u: Any, lam: float) -> tuple[float, ...]:
        qd = [0.0] * self.n
        for i, c in self._n_items:
            qd[i] += lam * c
        for k, col in enumerate(self._G_items):
            for i, c in col:
                qd[i] += u[k] * c
        return tuple(qd)

    def _junction_residual(self, t: float, q: Any, u: Any, lam: float) -> float:
        return self._dot_n(self._forcing(t, tuple(q), self._qd(u, lam), self._p))

    def _n_jac(self, t: float, q: tuple[float, ...], qd: tuple[float, ...]) -> list[float]:
        """n·∂f/∂q as a row."""
        J = self._jac_q(t, q, qd, self._p)
        n = self.n
        return [sum(c * J[i * n + j] for i, c in self._n_items) for j in range(n)]

    def _project_junction(self, t: float, q: Any, u: Any) -> list[float]:
        q = [float(x) for x in q]
        qd = self._qd(u, 0.0)
        for _ in range(30):
            g = self._dot_n(self._forcing(t, tuple(q), qd, self._p))
            dg = self._dot_n(self._n_jac(t, tuple(q), qd))
            if not dg or not math.isfinite(g):
                return [math.nan] * self.n
            step = -g / dg
            for i, c in self._n_items:
                q[i] += step * c
            if abs(step) <= 1e-15 * (1.0 + max(abs(x) for x in q)):
                break
        return q

    def _junction_velocities(self, t: float, y: Any) -> tuple[list[float], tuple[float, ...]]:
        yl = y.tolist() if isinstance(y, np.ndarray) else list(y)
        q, u = yl[: self.n], yl[self.n :]
        if self.algebraic_junction:
            q = self._project_junction(t, q, u)
            qd0 = self._qd(u, 0.0)
            row = self._n_jac(t, tuple(q), qd0)
            denominator = self._dot_n(row)
            lam = -sum(r * v for r, v in zip(row, qd0)) / denominator if denominator else math.nan
        else:
            g0 = self._junction_residual(t, q, u, 0.0)
            g1 = self._junction_residual(t, q, u, 1.0)
            lam = -g0 / (g1 - g0) if g1 != g0 else math.nan
        return q, self._qd(u, lam)

    def _junction_rhs(self, t: float, y: Any) -> np.ndarray:
        q, qd = self._junction_velocities(t, y)
        M = self._mass(t, tuple(q), self._p)
        f = self._forcing(t, tuple(q), qd, self._p)
        n, G = self.n, self._G_items
        k = len(G)
        # Reduced equations G^T M G u' = G^T f, solved by Gaussian elimination on k x k.
        A: list[list[float]] = [
            [sum(ci * cj * M[i * n + j] for i, ci in G[a] for j, cj in G[b]) for b in range(k)] for a in range(k)
        ]
        r: list[float] = [sum(ci * f[i] for i, ci in G[a]) for a in range(k)]
        for c in range(k):
            for i in range(c + 1, k):
                l_ = A[i][c] / A[c][c]
                for j in range(c, k):
                    A[i][j] -= l_ * A[c][j]
                r[i] -= l_ * r[c]
        x = [0.0] * k
        for i in reversed(range(k)):
            x[i] = (r[i] - sum(A[i][j] * x[j] for j in range(i + 1, k))) / A[i][i]
        return np.array(list(qd) + x, dtype=float)
