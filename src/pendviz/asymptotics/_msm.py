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

from . import _series as S
from ._expand import Expansion

SMALL_DENOMINATOR = 0.05
"""A non-secular term whose frequency is within this fraction of a mode's frequency is a small
denominator: an undeclared near-resonance, reported as a warning."""


@dataclass
class Scales:
    """The multiple-scales solution.

    Attributes:
        frequencies: (ω_1..ω_r, Ω_1..Ω_e), the values a term's ν counts.
        names: the same, as names (``omega[<mode>]`` and the excitation frequency parameters).
        relations: the declared resonance relations (integer vectors over ``frequencies``).
        small: the small-parameter names (the last variables of every series).
        eta: eta[j][k] = η_j^(k+1), series over (A_1..A_r, Ā_1..Ā_r, small).
        rates: rates[j][k] = (η_j')^(k+1).
        S: S[m][j] = D_m A_j for m = 1..order−1 (S[0] is empty); its ν are combinations of the
            relations (the slow factors).
        warnings: undeclared small denominators met.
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


class _Lattice:
    def __init__(self, relations: Sequence[np.ndarray], size: int):
        self.R = np.array(relations, dtype=float).reshape(len(relations), size)
        if len(relations) and np.linalg.matrix_rank(self.R) < len(relations):
            raise ValueError("the declared resonance relations are not independent")

    def coordinates(self, d: Sequence[int]) -> np.ndarray | None:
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
    ex: Expansion, omegas: Sequence[float], relations: Sequence[Sequence[int]], order: int, mode_names: Sequence[str]
) -> Scales:
    """Solve ``ex`` (rows: η''_j + ω_j² η_j + N_j) by multiple scales to ``order``."""
    r = len(ex.rows)
    e = len(ex.frequencies)
    nj = 2 if ex.junction is not None else 0
    ns = 3 * r + nj
    small = list(ex.variables[ns:])
    psmall = len(small)
    nvar = 2 * r + psmall
    nfull = r + e
    W = np.concatenate([np.asarray(omegas, float), np.asarray(ex.frequency_values, float)])
    names = [f"ω[{n}]" for n in mode_names] + list(ex.frequencies)
    rel = [np.asarray(x, dtype=int) for x in relations]
    lattice = _Lattice(rel, nfull)
    small_w = [round(w) for w in ex.weights[ns:]]
    swap = list(range(r, 2 * r)) + list(range(r)) + list(range(2 * r, nvar))
    warnings: list[str] = []

    # N_j as monomials: (coefficient series in the small parameters with full ν, param weight,
    # list of state factors (kind, mode)); the linear part η'' + ω²η is dropped.
    def split(nu: tuple[int, ...], m: tuple[int, ...], c: complex) -> tuple[S.Series, int, tuple[tuple[int, int], ...]]:
        state, params = m[:ns], m[ns:]
        factors: list[tuple[int, int]] = []
        for i, k in enumerate(state):
            kind = (i // r, i % r) if i < 3 * r else (3 + i - 3 * r, 0)  # 3: z, 4: z'
            factors += [kind] * k
        coef = {((0,) * r + tuple(nu), (0,) * (2 * r) + tuple(params)): c}
        return coef, sum(a * b for a, b in zip(params, small_w)), tuple(factors)

    junction_items = []
    if ex.junction is not None:
        for (nu, m), c in ex.junction.items():
            state = m[:ns]
            pw = sum(a * b for a, b in zip(m[ns:], small_w))
            if pw == 0 and not any(nu) and sum(state) == 1:
                i = state.index(1)
                if i == 3 * r:
                    continue  # the z of z + J' = 0
                if abs(c) > 1e-8:
                    raise ValueError(
                        f"the junction balance has a linear term {c} in {ex.variables[i]} that is not small"
                    )
                continue
            junction_items.append(split(nu, m, c))

    monomials: list[list[tuple[S.Series, int, tuple[tuple[int, int], ...]]]] = []
    for j, row in enumerate(ex.rows):
        items = []
        for (nu, m), c in row.items():
            state = m[:ns]
            params = m[ns:]
            pw = sum(a * b for a, b in zip(params, small_w))
            if pw == 0 and not any(nu) and sum(state) == 1:
                i = state.index(1)
                expected = 1.0 if i == 2 * r + j else (omegas[j] ** 2 if i == j else 0.0)
                if i >= 3 * r:
                    expected = 0.0
                if abs(c - expected) > 1e-8 * max(1.0, omegas[j] ** 2):
                    raise ValueError(f"mode {mode_names[j]}: the linear part is not modal ({ex.variables[i]}: {c})")
                continue
            if pw == 0 and sum(state) <= 1:
                if abs(c) > 1e-9 * max(1.0, omegas[j] ** 2):
                    name = ex.variables[state.index(1)] if sum(state) else "a constant"
                    raise ValueError(
                        f"mode {mode_names[j]}: a term {c:.4g} in {name} of order <= 1 carries no small "
                        "parameter; give its coefficient the role damping, forcing or pivot"
                    )
                continue
            items.append(split(nu, m, c))
        monomials.append(items)

    X: list[list[S.Series]] = [[{} for _ in range(order + 1)] for _ in range(r)]  # index k = order
    V: list[list[S.Series]] = [[{} for _ in range(order + 1)] for _ in range(r)]
    Acc: list[list[S.Series]] = [[{} for _ in range(order + 1)] for _ in range(r)]
    Sm: list[list[S.Series]] = [[{} for _ in range(r)] for _ in range(order)]
    Z: list[S.Series] = [{} for _ in range(order + 1)]
    Zd: list[S.Series] = [{} for _ in range(order + 1)]

    def D(m: int, x: S.Series) -> S.Series:
        if not x:
            return {}
        if m == 0:
            out = {}
            for (nu, mono), c in x.items():
                w = float(np.dot(nu, W))
                if w != 0.0:
                    out[(nu, mono)] = c * 1j * w
            return out
        parts = []
        for l in range(r):
            if Sm[m][l]:
                da = S.derivative(x, l)
                if da:
                    parts.append(S.mul(da, Sm[m][l]))
                db = S.derivative(x, r + l)
                if db:
                    parts.append(S.mul(db, S.conjugate(Sm[m][l], swap)))
        return S.add(*parts)

    def factor_series(kind: int, l: int, k: int) -> S.Series:
        if kind == 3:
            return Z[k]
        if kind == 4:
            return Zd[k]
        return (X, V, Acc)[kind][l][k]

    def order_part(items: list[tuple[S.Series, int, tuple[tuple[int, int], ...]]], k: int) -> S.Series:
        parts = []
        for coef, pw, factors in items:
            need = k - pw
            if need < len(factors) or (not factors and need != 0):
                continue
            if not factors:
                parts.append(coef)
                continue
            p = product(factors, need)
            if p:
                parts.append(S.mul(coef, p))
        return S.add(*parts)

    memo: dict[tuple[tuple[tuple[int, int], ...], int], S.Series] = {}

    def product(factors: tuple[tuple[int, int], ...], target: int) -> S.Series:
        """Σ over k_1 + … + k_d = target (each ≥ 1) of Π factor_i^(k_i)."""
        key = (factors, target)
        if key in memo:
            return memo[key]
        if len(factors) == 1:
            out = factor_series(*factors[0], target) if 1 <= target <= order else {}
        else:
            parts = []
            for k in range(1, target - len(factors) + 2):
                head = factor_series(*factors[0], k)
                if head:
                    tail = product(factors[1:], target - k)
                    if tail:
                        parts.append(S.mul(head, tail))
            out = S.add(*parts)
        memo[key] = out
        return out

    for k in range(1, order + 1):
        memo.clear()
        if junction_items:
            Z[k] = S.scale(order_part(junction_items, k), -1.0)  # z^(k) from lower orders only
            memo.clear()
        for j in range(r):
            parts = [S.scale(order_part(monomials[j], k), -1.0)]
            for m1 in range(k):
                for m2 in range(k - m1):
                    lp = k - m1 - m2
                    if (m1, m2) == (0, 0) or lp < 1 or (lp == 1 and m1 + m2 == k - 1 and 0 in (m1, m2)):
                        continue
                    term = D(m1, D(m2, X[j][lp]))
                    if term:
                        parts.append(S.scale(term, -1.0))
            R = S.add(*parts)
            ej = np.zeros(nfull, dtype=int)
            ej[j] = 1
            secular: S.Series = {}
            particular: S.Series = {}
            for (nu, mono), c in R.items():
                nu_arr = np.asarray(nu)
                if lattice.coordinates(nu_arr - ej) is not None:
                    secular[(tuple(int(v) for v in nu_arr - ej), mono)] = c / (2j * omegas[j])
                    continue
                if lattice.coordinates(nu_arr + ej) is not None:
                    continue  # the conjugate of a secular term
                w = float(np.dot(nu_arr, W))
                den = omegas[j] ** 2 - w * w
                if abs(abs(w) - omegas[j]) < SMALL_DENOMINATOR * omegas[j]:
                    sign = 1 if w > 0 else -1
                    vec = sign * nu_arr - ej
                    if vec[np.flatnonzero(vec)[0]] < 0:
                        vec = -vec  # one spelling for a term and its conjugate
                    text = relation_text(list(vec), names)
                    msg = (
                        f"undeclared near-resonance {text} (detuning {float(np.dot(vec, W)):+.4g}) met at "
                        f"order {k} in mode {mode_names[j]}: declare it to treat it as secular"
                    )
                    if msg not in warnings:
                        warnings.append(msg)
                if abs(den) <= 1e-12 * omegas[j] ** 2:
                    from ..errors import InputError

                    sign = 1 if w > 0 else -1
                    text = relation_text(list(sign * nu_arr - ej), names)
                    raise InputError(
                        f"exact resonance {text} met at order {k} in mode {mode_names[j]} is not "
                        "declared; allowed: declare it (resonances=[...] / --resonance)"
                    )
                particular[(nu, mono)] = c / den
            if k == 1:
                if secular:
                    d, _ = next(iter(secular))
                    raise ValueError(
                        f"the excitation in {relation_text(list(d), names)} is resonant "
                        "at first order (weight 1, hard); allowed: weight >= 2 for a resonant excitation"
                    )
                hom = {}
                mA = [0] * nvar
                mA[j] = 1
                mB = [0] * nvar
                mB[r + j] = 1
                hom[(tuple(int(v) for v in ej), tuple(mA))] = 1.0 + 0j
                hom[(tuple(int(-v) for v in ej), tuple(mB))] = 1.0 + 0j
                X[j][1] = S.add(hom, particular)
            else:
                Sm[k - 1][j] = secular
                X[j][k] = particular
        if junction_items:
            Zd[k] = S.add(*(D(m, Z[k - m]) for m in range(k)))
        for j in range(r):
            V[j][k] = S.add(*(D(m, X[j][k - m]) for m in range(k)))
            Acc[j][k] = S.add(
                *(D(m1, D(m2, X[j][k - m1 - m2])) for m1 in range(k) for m2 in range(k - m1) if k - m1 - m2 >= 1)
            )
    eta = [[X[j][k] for k in range(1, order + 1)] for j in range(r)]
    rates = [[V[j][k] for k in range(1, order + 1)] for j in range(r)]
    return Scales(
        order,
        r,
        W,
        names,
        rel,
        small,
        eta,
        rates,
        Sm,
        warnings,
        [Z[k] for k in range(1, order + 1)] if junction_items else [],
        [Zd[k] for k in range(1, order + 1)] if junction_items else [],
    )
