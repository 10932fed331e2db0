"""Polynomial systems with complex coefficients, evaluated with their Jacobians in one product
over their monomials (the homotopy's and the slow flows' fixed-point systems)."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PolynomialSystem:
    """P_i(x) = Σ_t coef[i, t] · Π_k x_k^exps[t, k], complex coefficients.

    Attributes
    ----------
    exps
        (terms, n) non-negative integer exponents.
    coef
        (n, terms) coefficients of each equation.
    """

    exps: np.ndarray
    coef: np.ndarray
    """(n, terms), or (B, n, terms): a batch of systems over the same monomials."""
    owner: np.ndarray | None = None
    """With a batch: which system each evaluated point belongs to."""

    @property
    def degrees(self) -> np.ndarray:
        """Total degree of each equation (at least 1)."""
        total = self.exps.sum(axis=1)
        used = np.abs(self.coef) > 0
        return np.array([max(1, int(total[row].max(initial=0))) for row in used])

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(P(X), ∂P/∂x(X)) at points X (P, n): shapes (P, n) and (P, n, n)."""
        union, table = self._tables
        powers = _powers(X, int(union.max(initial=0)))
        mono = powers[:, 0, :][:, union[:, 0]]
        for k in range(1, X.shape[1]):
            mono = mono * powers[:, k, :][:, union[:, k]]
        out = self._apply(mono, table)  # (P, rows · (1 + n)): the values, then each ∂/∂x_k
        rows = self.coef.shape[-2]
        return out[:, :rows], out[:, rows:].reshape(X.shape[0], X.shape[1], rows).swapaxes(1, 2)

    @functools.cached_property
    def _tables(self) -> tuple[np.ndarray, np.ndarray]:
        """(monomials U, coefficients (…, U, rows · (1 + n))): P and every ∂P/∂x_k as sums over
        the monomials U — the terms' own and those one degree lower in each x_k — so that one
        product evaluates them all (no division by x_k, exact at x_k = 0)."""
        E = self.exps
        n = E.shape[1]
        lowered = [E - np.eye(n, dtype=int)[k] for k in range(n)]
        union = np.unique(np.vstack([E, *[d[d.min(axis=1) >= 0] for d in lowered]]), axis=0)
        where = {tuple(int(v) for v in e): i for i, e in enumerate(union)}
        rows = self.coef.shape[-2]
        table = np.zeros((*self.coef.shape[:-2], len(union), rows * (1 + n)), dtype=complex)
        for t, e in enumerate(E):
            table[..., where[tuple(int(v) for v in e)], :rows] += self.coef[..., :, t]
            for k in range(n):
                if e[k] > 0:
                    u = where[tuple(int(v) for v in lowered[k][t])]
                    table[..., u, rows * (1 + k) : rows * (2 + k)] += e[k] * self.coef[..., :, t]
        return union, table

    def _apply(self, mono: np.ndarray, table: np.ndarray) -> np.ndarray:
        if table.ndim == 2:
            return mono @ table
        assert self.owner is not None
        if mono.size * table.shape[-1] < 2_000_000:  # small: one stacked product beats one per system
            return np.matmul(mono[:, None, :], self._gathered)[:, 0, :]
        out = np.empty((mono.shape[0], table.shape[-1]), dtype=complex)
        for b in np.unique(self.owner):  # one matrix product per system of the batch
            rows = self.owner == b
            out[rows] = mono[rows] @ table[b]
        return out

    @functools.cached_property
    def _gathered(self) -> np.ndarray:
        """Each point's system's table (points, U, rows · (1 + n)), gathered once per selection
        (a tracker step evaluates its selection seven times)."""
        assert self.owner is not None
        return self._tables[1][self.owner]

    def select(self, owner: np.ndarray) -> PolynomialSystem:
        """The batch evaluated at points owned by ``owner`` (a single system is shared by all);
        its evaluation tables are this system's."""
        if self.coef.ndim == 2:
            return self
        out = PolynomialSystem(self.exps, self.coef, owner)
        out.__dict__["_tables"] = self._tables
        return out


def on_monomials(union: np.ndarray, exps: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Coefficients (…, len(union)) over the monomials ``union`` of the terms ``exps`` with
    coefficients ``coef`` (…, terms); repeated monomials add up."""
    where = {tuple(int(v) for v in e): i for i, e in enumerate(union)}
    out = np.zeros((*coef.shape[:-1], len(union)), dtype=complex)
    for t, e in enumerate(exps):
        out[..., where[tuple(int(v) for v in e)]] += coef[..., t]
    return out


def _powers(X: np.ndarray, top: int) -> np.ndarray:
    """X[p, k] ** e for e = 0 … top, shape (P, n, top + 1)."""
    out = np.ones((*X.shape, top + 1), dtype=complex)
    for e in range(1, top + 1):
        out[..., e] = out[..., e - 1] * X
    return out
