"""Taylor expansion of a model's derived equations about its equilibrium, in modal coordinates.

The equations M(q, t) q'' = f(q, q', t) are read back from the model's derivation (sympy) and
evaluated in truncated Fourier–polynomial series (:mod:`._series`): q = q0 + T η, q' = T η',
q'' = T η'', the small parameters (damping, excitation amplitudes, pivot motion) as variables of
their ordering weight, and every cos/sin(k·Ω t + …) as exponentials over the excitation
frequencies. The result is exact Taylor coefficients (to round-off) of

    Tᵀ (M(q0 + Tη) T η'' − f(q0 + Tη, Tη', t)) / m   (one row per mode, m the modal masses)

up to a total weight (the expansion order), where a coordinate, rate or acceleration weighs 1 and
a small parameter its ordering weight.
"""
# pyright: reportAttributeAccessIssue=false, reportArgumentType=false, reportCallIssue=false
# pyright: reportIndexIssue=false, reportReturnType=false
# (sympy's stubs type printer output, Matrix iteration and Expr attributes too narrowly)

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..models import Model
from . import _series as S


@dataclass(frozen=True)
class Expansion:
    """Series equations of motion in modal coordinates.

    Attributes
    ----------
    rows
        one series per mode: η''_j + ω_j² η_j + N_j = 0 holds with ``rows[j]`` = that whole
        left side, over the variables ``variables`` and the frequencies ``frequencies``.
    variables
        ``eta<j>``, ``etad<j>``, ``etadd<j>`` for each mode, with a junction ``z`` and
        ``zd``, then the small parameters.
    weights
        the ordering weight of each variable.
    frequencies
        names of the excitation frequencies (the ν of a term counts these).
    frequency_values
        their values.
    order
        the truncation weight.
    """

    rows: list[S.Series]
    junction: S.Series | None
    """With a massless junction: its balance along the junction direction n (q = q0 + Tη + n z),
    divided by the coefficient of z, so that z + J'(η, η', η'', z, z', p) = 0."""
    variables: tuple[str, ...]
    weights: tuple[float, ...]
    frequencies: tuple[str, ...]
    frequency_values: tuple[float, ...]
    order: int


def symbolic_equations(model: Model) -> tuple[Any, Any, dict[str, Any]]:
    """M and f of ``model`` as sympy matrices, and the symbols by name (imports sympy).

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    tuple
        (M, f, symbols by name).
    """
    import sympy as sp

    namespace = {k: getattr(sp, k) for k in dir(sp) if not k.startswith("_")}
    srepr = model.metadata["srepr"]
    mass = eval(srepr["mass"], namespace)
    forcing = eval(srepr["forcing"], namespace)
    symbols = {s.name: s for s in mass.free_symbols | forcing.free_symbols}
    return mass, forcing, symbols


def _frequency_names(model: Model) -> dict[str, float]:
    values = {**model.parameters, **model.derived}
    names: list[str] = [e.frequency for e in model.excitations]
    meta = model.metadata
    names += list(meta["pivot"].get("frequencies", []))
    if meta.get("frame_rate"):
        names.append(meta["frame_rate"])
    return {n: float(values[n]) for n in dict.fromkeys(names) if n in values}


ALIAS_MULTIPLES = (1, 2, 3, 4)
"""Whole multiples k for which a frequency W_b = k·W_a of an earlier one is expressed through it."""


def frequency_aliases(model: Model) -> dict[str, tuple[str, int]]:
    """Frequencies equal to a whole multiple k of an earlier one (series-springs' moment at
    WM = Wt: k = 1; a load at twice the pivot's frequency: k = 2), each → (that one, k): the
    commensurate excitations are one frequency of the expansion, so a resonance with it keeps all
    of them (and varying it moves them together).

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    dict of str to tuple of (str, int)
        Alias → (the frequency it repeats, k).
    """
    out: dict[str, tuple[str, int]] = {}
    seen: dict[str, float] = {}
    for n, w in _frequency_names(model).items():
        twin = next(
            ((m, k) for m, v in seen.items() for k in ALIAS_MULTIPLES if w > 0 and abs(k * v - w) <= 1e-12 * w), None
        )
        if twin is None:
            seen[n] = w
        else:
            out[n] = twin
    return out


def frequency_basis(model: Model) -> dict[str, float]:
    """Every distinct frequency that multiplies t in the equations (loads, pivot, rotating frame),
    by name (of those sharing a value, the first: see :func:`frequency_aliases`)."""
    aliases = frequency_aliases(model)
    return {n: w for n, w in _frequency_names(model).items() if n not in aliases}


def frequency_slopes(model: Model, vary: str) -> dict[str, float]:
    """d(frequency)/d(vary) for each frequency of :func:`frequency_basis` (finite difference
    through the model's derived values, e.g. trbp's P3 = ϖ + σ3).

    Parameters
    ----------
    model : Model
        The model.
    vary : str
        A parameter.

    Returns
    -------
    dict of str to float
        Frequency → its derivative with respect to ``vary``.
    """
    base = model.parameters[vary]
    h = 1e-6 * max(1.0, abs(base))
    w0 = frequency_basis(model)
    w1 = frequency_basis(model.with_parameters(**{vary: base + h}))
    return {k: (w1[k] - w0[k]) / h for k in w0}


class _Evaluator:
    """Evaluates a sympy tree in series (memoized on nodes)."""

    def __init__(
        self,
        mapping: Mapping[str, Any],
        basis: Sequence[str],
        basis_values: Sequence[float],
        weights: Sequence[float],
        limit: float,
        nvar: int,
        t_name: str = "t",
    ):
        self.mapping = mapping
        self.basis = list(basis)
        self.basis_values = list(basis_values)
        self.aliases: dict[str, tuple[str, int]] = {}
        self.weights = weights
        self.limit = limit
        self.nvar = nvar
        self.nf = len(basis)
        self.t_name = t_name
        self.memo: dict[Any, S.Series] = {}

    def const(self, v: complex) -> S.Series:
        return S.constant(v, self.nf, self.nvar)

    def __call__(self, e: Any) -> S.Series:
        hit = self.memo.get(e)
        if hit is not None:
            return hit
        out = self._eval(e)
        self.memo[e] = out
        return out

    def _eval(self, e: Any) -> S.Series:
        import sympy as sp

        if e.is_Number:
            return self.const(complex(e))
        if e.is_Symbol:
            if e.name == self.t_name:
                raise ValueError("time appears outside a harmonic: the expansion needs excitations cos/sin(Ω t)")
            if e.name not in self.mapping:
                raise KeyError(f"no value for symbol {e.name}")
            v = self.mapping[e.name]
            return v if isinstance(v, dict) else self.const(v)
        if e.is_Add:
            return S.add(*(self(a) for a in e.args))
        if e.is_Mul:
            out = self.const(1.0)
            for a in e.args:
                out = S.mul(out, self(a), self.weights, self.limit)
            return out
        if e.is_Pow:
            base, ex = e.args
            if ex.is_Integer and int(ex) >= 0:
                b = self(base)
                out = self.const(1.0)
                for _ in range(int(ex)):
                    out = S.mul(out, b, self.weights, self.limit)
                return out
            return S.power(self(base), float(ex), self.weights, self.limit, self.nf, self.nvar)
        if isinstance(e, (sp.sin, sp.cos)):
            return self._trig(e)
        raise ValueError(f"cannot expand {type(e).__name__} in {e}")

    def _trig(self, e: Any) -> S.Series:
        import sympy as sp

        arg = e.args[0]
        t = sp.Symbol(self.t_name)
        nu = [0] * self.nf
        if arg.has(t):
            rate = sp.diff(arg, t)
            if rate.has(t):
                raise ValueError(f"time enters {e} non-linearly")
            rest = sp.expand(arg - rate * t)
            for term in sp.Add.make_args(sp.expand(rate)):
                k, sym = term.as_coeff_Mul()
                rep, mult = self.aliases.get(sym.name, (sym.name, 1)) if sym.is_Symbol else ("", 1)
                if not (sym.is_Symbol and rep in self.basis and float(k) == int(k)):
                    raise ValueError(
                        f"the frequency {term} in {e} is not an integer multiple of an excitation frequency"
                    )
                nu[self.basis.index(rep)] += int(k) * mult
        else:
            rest = arg
        ez = S.expi(self(rest), self.weights, self.limit, self.nf, self.nvar)
        emz = S.expi(S.scale(self(rest), -1.0), self.weights, self.limit, self.nf, self.nvar)
        plus = S.mul(S.harmonic(nu, self.nvar), ez)
        minus = S.mul(S.harmonic([-x for x in nu], self.nvar), emz)
        if isinstance(e, sp.cos):
            return S.add(S.scale(plus, 0.5), S.scale(minus, 0.5))
        return S.add(S.scale(plus, -0.5j), S.scale(minus, 0.5j))


def expand(
    model: Model,
    transform: np.ndarray,
    q0: np.ndarray,
    small: Mapping[str, float],
    order: int,
    *,
    normalize: np.ndarray | None = None,
    junction: np.ndarray | None = None,
) -> Expansion:
    """Series of Tᵀ(M T η'' − f)/m about ``q0`` with q = q0 + T η (``transform`` = T, n × r).

    ``small`` maps the small parameters to their ordering weights; every other parameter is
    replaced by its value. ``normalize`` (length r) divides row j (default: the modal masses
    Tᵀ M(q0) T's diagonal). ``junction`` (the null direction n of a massless junction's mass
    matrix) adds q = … + n z and the junction balance nᵀ(M q'' − f) = 0 as ``Expansion.junction``.
    """
    mass, forcing, symbols = symbolic_equations(model)
    n, r = transform.shape
    basis = frequency_basis(model)
    small_names = [s for s in small if s in symbols]
    extra = ["z", "zd"] if junction is not None else []
    variables = (
        [f"eta{j}" for j in range(r)]
        + [f"etad{j}" for j in range(r)]
        + [f"etadd{j}" for j in range(r)]
        + extra
        + small_names
    )
    weights = tuple([1.0] * (3 * r + len(extra)) + [float(small[s]) for s in small_names])
    nvar = len(variables)
    nf = len(basis)
    values = {**model.parameters, **model.derived}
    mapping = _substitutions(model, symbols, small_names, variables, values, transform, q0, junction, nf)
    ev = _Evaluator(mapping, list(basis), list(basis.values()), weights, order, nvar)
    ev.aliases = frequency_aliases(model)
    qdd = []
    for i in range(n):
        acc: S.Series = {}
        for j in range(r):
            if transform[i, j] != 0:
                acc = S.add(acc, S.variable(2 * r + j, nf, nvar, transform[i, j]))
        qdd.append(acc)
    residual: list[S.Series] = []
    for i in range(n):
        row = S.scale(ev(forcing[i]), -1.0)
        for j in range(n):
            if qdd[j] and mass[i, j] != 0:
                row = S.add(row, S.mul(ev(mass[i, j]), qdd[j], weights, order))
        residual.append(row)
    if normalize is None:
        M0 = model.mass_matrix(0.0, q0)
        normalize = np.diag(transform.T @ M0 @ transform)
    rows = []
    for j in range(r):
        row: S.Series = {}
        for i in range(n):
            if transform[i, j] != 0:
                row = S.add(row, S.scale(residual[i], transform[i, j] / normalize[j]))
        rows.append(row)
    balance = _junction_balance(residual, junction, r, nf, nvar) if junction is not None else None
    return Expansion(rows, balance, tuple(variables), weights, tuple(basis), tuple(basis.values()), order)


def _substitutions(
    model: Model,
    symbols: Any,
    small_names: list[str],
    variables: list[str],
    values: Mapping[str, float],
    transform: np.ndarray,
    q0: np.ndarray,
    junction: np.ndarray | None,
    nf: int,
) -> dict[str, Any]:
    """What each symbol of the equations becomes: a small parameter its variable, another
    parameter its value, each coordinate and rate its modal series q0 + T η (+ n z)."""
    nvar = len(variables)
    r = transform.shape[1]
    mapping: dict[str, Any] = {}
    for name in symbols:
        if name in small_names:
            mapping[name] = S.variable(variables.index(name), nf, nvar)
        elif name in values:
            mapping[name] = values[name]
    for i, c in enumerate(model.coordinates):
        q = S.constant(q0[i], nf, nvar)
        qd: S.Series = {}
        for j in range(r):
            if transform[i, j] != 0:
                q = S.add(q, S.variable(j, nf, nvar, transform[i, j]))
                qd = S.add(qd, S.variable(r + j, nf, nvar, transform[i, j]))
        if junction is not None and junction[i] != 0:
            q = S.add(q, S.variable(3 * r, nf, nvar, junction[i]))
            qd = S.add(qd, S.variable(3 * r + 1, nf, nvar, junction[i]))
        mapping[c] = q
        mapping[c + "_d"] = qd
    return mapping


def _junction_balance(residual: list[S.Series], junction: np.ndarray, r: int, nf: int, nvar: int) -> S.Series:
    """nᵀ(M q'' − f), normalized so that the junction coordinate z has coefficient 1."""
    balance: S.Series = {}
    for i in range(len(residual)):
        if junction[i] != 0:
            balance = S.add(balance, S.scale(residual[i], junction[i]))
    zkey = ((0,) * nf, tuple(1 if v == 3 * r else 0 for v in range(nvar)))
    kz = balance.get(zkey, 0.0)
    if abs(kz) == 0:
        raise ValueError("the junction balance does not depend on the junction coordinate")
    return S.scale(balance, 1.0 / kz)


def linear_part(expansion: Expansion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coefficients of η'', η' and η (r × r each) in the weight-1 part without frequencies."""
    r = len(expansion.rows)
    Mm, Cm, Km = (np.zeros((r, r)) for _ in range(3))
    for j, row in enumerate(expansion.rows):
        for (nu, m), c in row.items():
            if any(nu) or sum(m) != 1:
                continue
            i = m.index(1)
            if i < r:
                Km[j, i] += c.real
            elif i < 2 * r:
                Cm[j, i - r] += c.real
            elif i < 3 * r:
                Mm[j, i - 2 * r] += c.real
    return Mm, Cm, Km
