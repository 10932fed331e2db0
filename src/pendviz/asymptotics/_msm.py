"""The method of multiple scales on series equations η''_j + ω_j² η_j + N_j(η, η', η'', p, t) = 0.

Expansion η_j = Σ_k ε^k η_j^(k), d/dt = Σ_m ε^m D_m, A_j(T1, T2, …) the complex amplitudes with
D_m A_j = S_j^(m)(A, Ā, t) found from the solvability conditions. Every η^(k) is a series over
A, Ā and the small parameters, and over integer frequency vectors ν on (ω_1..ω_r, Ω_1..Ω_e):
a term is c · Aᵐ Āⁿ pᵏ · exp(i ν·(ω, Ω) t) with the exact frequencies, so D_0 of a term is
i ν·(ω, Ω) and D_m (m ≥ 1) is the chain rule through S^(m). A term of the order-k right side of
mode j is secular when ν − e_j is an integer combination of the declared resonance relations; it
then enters S_j^(k−1) with the slow factor exp(i (ν − e_j)·(ω, Ω) t) (the detunings), and every
other term gives the particular solution c/(ω_j² − (ν·(ω, Ω))²).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from . import _series as S
from ._expand import Expansion

SMALL_DENOMINATOR = 0.05
"""A non-secular term whose frequency is within this fraction of a mode's frequency is a small
denominator: an undeclared near-resonance, reported as a warning."""


@dataclass
class Scales:
    """The multiple-scales solution.

    Attributes
    ----------
    frequencies
        (ω_1..ω_r, Ω_1..Ω_e), the values a term's ν counts.
    names
        the same, as names (``omega[<mode>]`` and the excitation frequency parameters).
    relations
        the declared resonance relations (integer vectors over ``frequencies``).
    small
        the small-parameter names (the last variables of every series).
    eta
        eta[j][k] = η_j^(k+1), series over (A_1..A_r, Ā_1..Ā_r, small).
    rates
        rates[j][k] = (η_j')^(k+1).
    S
        S[m][j] = D_m A_j for m = 1..order−1 (S[0] is empty); its ν are combinations of the
        relations (the slow factors).
    warnings
        undeclared small denominators met.
    """

    order: int
    r: int
    frequencies: np.ndarray
    names: list[str]
    relations: list[np.ndarray]
    small: list[str]
    eta: list[list[S.Series]]
    rates: list[list[S.Series]]
    S: list[list[S.Series]]
    warnings: list[str] = field(default_factory=list)
    junction: list[S.Series] = field(default_factory=list)
    """With a massless junction: junction[k] = z^(k+1), its displacement along n."""
    junction_rates: list[S.Series] = field(default_factory=list)

    @property
    def nvar(self) -> int:
        return 2 * self.r + len(self.small)

    def slow_flow(self) -> list[S.Series]:
        """dA_j/dt = Σ_m S_j^(m) (reconstitution, ε = 1)."""
        return [S.add(*(self.S[m][j] for m in range(1, self.order))) for j in range(self.r)]


def relation_text(nu: Sequence[int], names: Sequence[str]) -> str:
    left = [(c, n) for c, n in zip(nu, names) if c > 0]
    right = [(-c, n) for c, n in zip(nu, names) if c < 0]

    def side(ts: list[tuple[int, str]]) -> str:
        return " + ".join((f"{c}·" if c != 1 else "") + n for c, n in ts) or "0"

    return f"{side(left)} ≈ {side(right)}"


class Lattice:
    def __init__(self, relations: Sequence[np.ndarray], size: int):
        self.R = np.array(relations, dtype=float).reshape(len(relations), size)
        if len(relations) and np.linalg.matrix_rank(self.R) < len(relations):
            raise ValueError("the declared resonance relations are not independent")

    def coordinates(self, d: Sequence[int] | np.ndarray) -> np.ndarray | None:
        """Integer n with Σ n_r relation_r = d, or None."""
        d = np.asarray(d, dtype=float)
        if not d.any():
            return np.zeros(len(self.R), dtype=int)
        if not len(self.R):
            return None
        n, *_ = np.linalg.lstsq(self.R.T, d, rcond=None)
        k = np.rint(n)
        if np.abs(n - k).max() > 1e-9 or np.abs(self.R.T @ k - d).max() > 1e-9:
            return None
        return k.astype(int)


def multiple_scales(
    ex: Expansion,
    omegas: Sequence[float] | np.ndarray,
    relations: Sequence[Sequence[int] | np.ndarray],
    order: int,
    mode_names: Sequence[str],
) -> Scales:
    """Solve ``ex`` (rows: η''_j + ω_j² η_j + N_j) by multiple scales to ``order``."""
    return _Solver(ex, omegas, relations, order, mode_names).solve()


_Monomial = tuple[S.Series, int, tuple[tuple[int, int], ...]]
"""A term of N_j: (coefficient series in the small parameters with full ν, parameter weight, the
state factors (kind, mode); kind 0: η, 1: η', 2: η'', 3: z, 4: z')."""


class _Solver:
    """The order-by-order solution: at each order k, z^(k) from lower orders, then per mode the
    right-hand side, its secular part (→ the slow flow D_{k−1} A) and its particular solution."""

    def __init__(
        self,
        ex: Expansion,
        omegas: Sequence[float] | np.ndarray,
        relations: Sequence[Sequence[int] | np.ndarray],
        order: int,
        mode_names: Sequence[str],
    ) -> None:
        self.ex, self.omegas, self.order, self.mode_names = ex, omegas, order, mode_names
        r = self.r = len(ex.rows)
        e = len(ex.frequencies)
        self.ns = 3 * r + (2 if ex.junction is not None else 0)
        self.small = list(ex.variables[self.ns :])
        self.nvar = 2 * r + len(self.small)
        self.nfull = r + e
        self.W = np.concatenate([np.asarray(omegas, float), np.asarray(ex.frequency_values, float)])
        self.names = [f"ω[{n}]" for n in mode_names] + list(ex.frequencies)
        self.rel = [np.asarray(x, dtype=int) for x in relations]
        self.lattice = Lattice(self.rel, self.nfull)
        self.small_w = [round(w) for w in ex.weights[self.ns :]]
        self.swap = list(range(r, 2 * r)) + list(range(r)) + list(range(2 * r, self.nvar))
        self.warnings: list[str] = []
        self.junction_items = self._junction_monomials()
        self.monomials = [self._row_monomials(j, row) for j, row in enumerate(ex.rows)]
        self.X: list[list[S.Series]] = [[{} for _ in range(order + 1)] for _ in range(r)]  # index k = order
        self.V: list[list[S.Series]] = [[{} for _ in range(order + 1)] for _ in range(r)]
        self.Acc: list[list[S.Series]] = [[{} for _ in range(order + 1)] for _ in range(r)]
        self.Sm: list[list[S.Series]] = [[{} for _ in range(r)] for _ in range(order)]
        self.Z: list[S.Series] = [{} for _ in range(order + 1)]
        self.Zd: list[S.Series] = [{} for _ in range(order + 1)]
        self.memo: dict[tuple[tuple[tuple[int, int], ...], int], S.Series] = {}

    # --- the nonlinear terms as monomials (the linear part η'' + ω²η dropped) ---------------
    def _split(self, nu: tuple[int, ...], m: tuple[int, ...], c: complex) -> _Monomial:
        r = self.r
        state, params = m[: self.ns], m[self.ns :]
        factors: list[tuple[int, int]] = []
        for i, k in enumerate(state):
            kind = (i // r, i % r) if i < 3 * r else (3 + i - 3 * r, 0)  # 3: z, 4: z'
            factors += [kind] * k
        coef = {((0,) * r + tuple(nu), (0,) * (2 * r) + tuple(params)): c}
        return coef, sum(a * b for a, b in zip(params, self.small_w)), tuple(factors)

    def _junction_monomials(self) -> list[_Monomial]:
        ex, r = self.ex, self.r
        items: list[_Monomial] = []
        if ex.junction is None:
            return items
        for (nu, m), c in ex.junction.items():
            state = m[: self.ns]
            pw = sum(a * b for a, b in zip(m[self.ns :], self.small_w))
            if pw == 0 and not any(nu) and sum(state) == 1:
                i = state.index(1)
                if i == 3 * r:
                    continue  # the z of z + J' = 0
                if abs(c) > 1e-8:
                    raise ValueError(
                        f"the junction balance has a linear term {c} in {ex.variables[i]} that is not small"
                    )
                continue
            items.append(self._split(nu, m, c))
        return items

    def _row_monomials(self, j: int, row: S.Series) -> list[_Monomial]:
        ex, r, omegas = self.ex, self.r, self.omegas
        items: list[_Monomial] = []
        for (nu, m), c in row.items():
            state = m[: self.ns]
            pw = sum(a * b for a, b in zip(m[self.ns :], self.small_w))
            if pw == 0 and not any(nu) and sum(state) == 1:
                i = state.index(1)
                expected = 1.0 if i == 2 * r + j else (omegas[j] ** 2 if i == j else 0.0)
                if i >= 3 * r:
                    expected = 0.0
                if abs(c - expected) > 1e-8 * max(1.0, omegas[j] ** 2):
                    raise ValueError(
                        f"mode {self.mode_names[j]}: the linear part is not modal ({ex.variables[i]}: {c})"
                    )
                continue
            if pw == 0 and sum(state) <= 1:
                if abs(c) > 1e-9 * max(1.0, omegas[j] ** 2):
                    name = ex.variables[state.index(1)] if sum(state) else "a constant"
                    raise ValueError(
                        f"mode {self.mode_names[j]}: a term {c:.4g} in {name} of order <= 1 carries no small "
                        "parameter; give its coefficient the role damping, forcing or pivot"
                    )
                continue
            items.append(self._split(nu, m, c))
        return items

    # --- derivatives and products of the expansion ------------------------------------------
    def D(self, m: int, x: S.Series) -> S.Series:
        """D_m x: D_0 by the exact frequencies, D_m (m ≥ 1) by the chain rule through the slow flow."""
        if not x:
            return {}
        if m == 0:
            out = {}
            for (nu, mono), c in x.items():
                w = float(np.dot(nu, self.W))
                if w != 0.0:
                    out[(nu, mono)] = c * 1j * w
            return out
        parts = []
        for l in range(self.r):
            if self.Sm[m][l]:
                da = S.derivative(x, l)
                if da:
                    parts.append(S.mul(da, self.Sm[m][l]))
                db = S.derivative(x, self.r + l)
                if db:
                    parts.append(S.mul(db, S.conjugate(self.Sm[m][l], self.swap)))
        return S.add(*parts)

    def _factor(self, kind: int, l: int, k: int) -> S.Series:
        if kind == 3:
            return self.Z[k]
        if kind == 4:
            return self.Zd[k]
        return (self.X, self.V, self.Acc)[kind][l][k]

    def order_part(self, items: list[_Monomial], k: int) -> S.Series:
        """The order-k part of a sum of monomials."""
        parts = []
        for coef, pw, factors in items:
            need = k - pw
            if need < len(factors) or (not factors and need != 0):
                continue
            if not factors:
                parts.append(coef)
                continue
            p = self.product(factors, need)
            if p:
                parts.append(S.mul(coef, p))
        return S.add(*parts)

    def product(self, factors: tuple[tuple[int, int], ...], target: int) -> S.Series:
        """Σ over k_1 + … + k_d = target (each ≥ 1) of Π factor_i^(k_i)."""
        key = (factors, target)
        if key in self.memo:
            return self.memo[key]
        if len(factors) == 1:
            out = self._factor(*factors[0], target) if 1 <= target <= self.order else {}
        else:
            parts = []
            for k in range(1, target - len(factors) + 2):
                head = self._factor(*factors[0], k)
                if head:
                    tail = self.product(factors[1:], target - k)
                    if tail:
                        parts.append(S.mul(head, tail))
            out = S.add(*parts)
        self.memo[key] = out
        return out

    # --- order by order -------------------------------------------------------------------
    def solve(self) -> Scales:
        r, order = self.r, self.order
        for k in range(1, order + 1):
            self.memo.clear()
            if self.junction_items:
                self.Z[k] = S.scale(self.order_part(self.junction_items, k), -1.0)  # z^(k) from lower orders only
                self.memo.clear()
            for j in range(r):
                self._mode_order(j, k)
            if self.junction_items:
                self.Zd[k] = S.add(*(self.D(m, self.Z[k - m]) for m in range(k)))
            for j in range(r):
                X = self.X[j]
                self.V[j][k] = S.add(*(self.D(m, X[k - m]) for m in range(k)))
                self.Acc[j][k] = S.add(
                    *(
                        self.D(m1, self.D(m2, X[k - m1 - m2]))
                        for m1 in range(k)
                        for m2 in range(k - m1)
                        if k - m1 - m2 >= 1
                    )
                )
        eta = [[self.X[j][k] for k in range(1, order + 1)] for j in range(r)]
        rates = [[self.V[j][k] for k in range(1, order + 1)] for j in range(r)]
        junction = bool(self.junction_items)
        return Scales(
            order,
            r,
            self.W,
            self.names,
            self.rel,
            self.small,
            eta,
            rates,
            self.Sm,
            self.warnings,
            [self.Z[k] for k in range(1, order + 1)] if junction else [],
            [self.Zd[k] for k in range(1, order + 1)] if junction else [],
        )

    def _mode_order(self, j: int, k: int) -> None:
        """Mode j at order k: the right-hand side from lower orders, split into secular and
        particular parts; order 1 is the homogeneous solution A e^{iωt} + c.c."""
        parts = [S.scale(self.order_part(self.monomials[j], k), -1.0)]
        for m1 in range(k):
            for m2 in range(k - m1):
                lp = k - m1 - m2
                if (m1, m2) == (0, 0) or lp < 1 or (lp == 1 and m1 + m2 == k - 1 and 0 in (m1, m2)):
                    continue
                term = self.D(m1, self.D(m2, self.X[j][lp]))
                if term:
                    parts.append(S.scale(term, -1.0))
        ej = np.zeros(self.nfull, dtype=int)
        ej[j] = 1
        secular, particular = self._secular_split(S.add(*parts), j, k, ej)
        if k > 1:
            self.Sm[k - 1][j] = secular
            self.X[j][k] = particular
            return
        if secular:
            d, _ = next(iter(secular))
            raise ValueError(
                f"the excitation in {relation_text(list(d), self.names)} is resonant "
                "at first order (weight 1, hard); allowed: weight >= 2 for a resonant excitation"
            )
        mA = [0] * self.nvar
        mA[j] = 1
        mB = [0] * self.nvar
        mB[self.r + j] = 1
        hom = {(tuple(int(v) for v in ej), tuple(mA)): 1.0 + 0j, (tuple(int(-v) for v in ej), tuple(mB)): 1.0 + 0j}
        self.X[j][1] = S.add(hom, particular)

    def _secular_split(self, R: S.Series, j: int, k: int, ej: np.ndarray) -> tuple[S.Series, S.Series]:
        """(secular terms / 2iω_j, particular solution) of η''_j + ω_j² η_j = R; warns of undeclared
        small denominators and refuses an exact undeclared resonance."""
        omegas, names = self.omegas, self.names
        secular: S.Series = {}
        particular: S.Series = {}
        for (nu, mono), c in R.items():
            nu_arr = np.asarray(nu)
            if self.lattice.coordinates(nu_arr - ej) is not None:
                secular[(tuple(int(v) for v in nu_arr - ej), mono)] = c / (2j * omegas[j])
                continue
            if self.lattice.coordinates(nu_arr + ej) is not None:
                continue  # the conjugate of a secular term
            w = float(np.dot(nu_arr, self.W))
            den = omegas[j] ** 2 - w * w
            if abs(abs(w) - omegas[j]) < SMALL_DENOMINATOR * omegas[j]:
                sign = 1 if w > 0 else -1
                vec = sign * nu_arr - ej
                if vec[np.flatnonzero(vec)[0]] < 0:
                    vec = -vec  # one spelling for a term and its conjugate
                msg = (
                    f"undeclared near-resonance {relation_text(list(vec), names)} (detuning "
                    f"{float(np.dot(vec, self.W)):+.4g}) met at order {k} in mode {self.mode_names[j]}: "
                    "declare it to treat it as secular"
                )
                if msg not in self.warnings:
                    self.warnings.append(msg)
            if abs(den) <= 1e-12 * omegas[j] ** 2:
                sign = 1 if w > 0 else -1
                text = relation_text(list(sign * nu_arr - ej), names)
                raise InputError(
                    f"exact resonance {text} met at order {k} in mode {self.mode_names[j]} is not "
                    "declared; allowed: declare it (resonances=[...] / --resonance)"
                )
            particular[(nu, mono)] = c / den
        return secular, particular
