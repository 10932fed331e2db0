"""The slow flow as a fixed-point problem F(x, λ) = 0 in the Cartesian amplitudes (p_j, q_j)
against a varied parameter λ: directly from the analysed slow flow (frequencies, detunings,
small parameters), or re-derived along the range for a structural parameter."""
# pyright: reportAttributeAccessIssue=false, reportArgumentType=false, reportCallIssue=false
# pyright: reportIndexIssue=false, reportReturnType=false
# (sympy's stubs type printer output, Matrix iteration and Expr attributes too narrowly)

from __future__ import annotations

from typing import Any

import numpy as np

from ..asymptotics import Asymptotic, CompiledSeries, monomials, phase_rates
from ..continuation import quadratic_through
from ..errors import InputError
from ._continuation import PolynomialLaw
from ._polynomial import PolynomialSystem


class CartesianFixedPoints:
    """What both slow-flow systems share: the modes in declared relations (the others sit at
    a = 0, an invariant set whose stability is their own damping), the variables (p, q of those
    modes) and the amplitudes a_j of every mode at fixed points."""

    def _set_modes(self, scales: Any) -> None:
        r = scales.r
        self.r = r
        self.active = [j for j in range(r) if any(rel[j] for rel in scales.relations)] or list(range(r))
        self.variables = [f"p{j + 1}" for j in self.active] + [f"q{j + 1}" for j in self.active]
        self.amplitude_names = [f"a{j + 1}" for j in range(r)]

    def law(self, lo: float, hi: float) -> PolynomialLaw | None:
        """F as a polynomial in x whose coefficients are quadratics in λ over [lo, hi], for the
        compiled continuation; None where it is not one."""
        return None

    def amplitudes(self, x: np.ndarray) -> np.ndarray:
        """a_j of every mode (zero for the modes left out) at fixed points ``x`` (N, 2·active)."""
        x = np.atleast_2d(x)
        k = len(self.active)
        out = np.zeros((x.shape[0], self.r))
        out[:, self.active] = np.sqrt(x[:, :k] ** 2 + x[:, k:] ** 2)
        return out


class SlowFlowSystem(CartesianFixedPoints):
    """The Cartesian slow flow as numeric F(x, λ), its Jacobian and ∂F/∂λ for a varied parameter.

    Parameters
    ----------
    result : Asymptotic
        The multiple-scales analysis.
    vary : str or None
        The varied parameter (a model parameter, or ``sigma<k>`` for a detuning); None: none.
    """

    def __init__(self, result: Asymptotic, vary: str | None):
        """``vary=None``: the slow flow at the analysed values only (λ is not used)."""
        import sympy as sp

        cart = result.cartesian()
        if cart is None:
            raise InputError(
                "the declared resonances have dependent mode parts: no Cartesian slow flow to "
                "find steady states in; declare at most one relation per mode"
            )
        self.result = result
        self._set_modes(result.scales)
        r = self.r
        syms = [sp.Symbol(v) for v in self.variables]
        params = dict(cart.parameters)
        lam = sp.Symbol("__lambda")
        subs: dict[Any, Any] = {}
        if vary is None:
            self.start = 0.0
        else:
            subs, self.start = parameter_substitution(result, params, vary, lam)
        for name, value in params.items():
            s = sp.Symbol(name)
            if s not in subs:
                subs[s] = value
        for j in range(r):
            if j not in self.active:
                subs[sp.Symbol(f"p{j + 1}")] = 0
                subs[sp.Symbol(f"q{j + 1}")] = 0
        exprs = [cart.equations[v].xreplace(subs) for v in self.variables]
        jac = sp.Matrix(exprs).jacobian(syms)
        dl = sp.Matrix(exprs).diff(lam)
        self._exprs, self._syms, self._lam = exprs, syms, lam
        self._poly: Any = None
        self._laws: dict[tuple[float, float], PolynomialLaw | None] = {}
        self._f = sp.lambdify([syms, lam], exprs, "numpy")
        self._j = sp.lambdify([syms, lam], jac, "numpy")
        self._dl = sp.lambdify([syms, lam], list(dl), "numpy")
        self.vary = vary

    def F(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.array(self._f(list(x), lam), dtype=float).reshape(-1)

    def polynomial(self, lam: float) -> PolynomialSystem:
        """F(·, λ) as a polynomial system in the Cartesian variables."""
        import sympy as sp

        if self._poly is None:
            exps, table = _polynomial_table(self._exprs, self._syms)
            self._poly = (exps, sp.lambdify([self._lam], table, "numpy"))
        exps, coef = self._poly
        values = np.array(coef(lam), dtype=complex).reshape(len(self._exprs), len(exps))
        return PolynomialSystem(exps, values)

    def J(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.array(self._j(list(x), lam), dtype=float).reshape(len(x), len(x))

    def law(self, lo: float, hi: float) -> PolynomialLaw | None:
        """The coefficients of :meth:`polynomial` fitted by a quadratic in λ through lo, the middle
        and hi, kept where it reproduces them to 1e-12 (of the largest) at three more values, two
        of them half the range outside it (frequencies, detunings, amplitudes and dampings enter
        the slow flow affinely)."""
        key = (float(lo), float(hi))
        if key not in self._laws:
            self._laws[key] = _fitted_law(self.polynomial, *key)
        return self._laws[key]

    def dlam(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.array(self._dl(list(x), lam), dtype=float).reshape(-1)


class RederivedFlow(CartesianFixedPoints):
    """The Cartesian slow flow for a *structural* varied parameter (a stiffness, a mass, …): the
    analysis is re-derived at Chebyshev points of the range and every numeric coefficient (and each
    detuning) is interpolated in the parameter, so F(x, λ) is smooth for continuation. Jacobians
    by central differences. The modal amplitudes refer to each λ's own modes."""

    POINTS = 17

    def __init__(self, result: Asymptotic, vary: str, lo: float, hi: float):
        from numpy.polynomial import chebyshev as C

        from ..asymptotics import asymptotic

        sc = result.scales
        self._set_modes(sc)
        k = len(self.active)
        self.vary = vary
        span = hi - lo
        self.lo, self.hi = lo - 0.02 * span, hi + 0.02 * span
        nodes = np.cos(np.pi * (np.arange(self.POINTS) + 0.5) / self.POINTS)
        lams = 0.5 * (self.lo + self.hi) + 0.5 * (self.hi - self.lo) * nodes
        lam_matrix = phase_rates(sc)
        if lam_matrix is None:
            raise InputError("the declared resonances have dependent mode parts: no Cartesian slow flow")
        self._L = lam_matrix
        model = result.model
        keys: list[list[tuple[Any, ...]]] = [[] for _ in range(sc.r)]
        samples = []
        self.nodes = nodes
        self.analyses: list[Asymptotic] = []
        """The analysis at each node (``nodes`` in [−1, 1] of the widened range, see :meth:`_x`):
        the motion at a steady state is reconstructed with the analyses about its value."""
        for lam in lams:
            other = asymptotic(
                model.with_parameters(**{vary: float(lam)}),
                resonances=list(result.used),
                order=result.order,
                ordering=dict(result.ordering) or None,
            )
            self.analyses.append(other)
            o = other.scales
            if o.r != sc.r or len(o.relations) != len(sc.relations):
                raise InputError(f"vary {vary!r}: the analysis changes structure inside the range")
            flow = o.slow_flow()
            values = {**other.model.parameters, **other.model.derived}
            p = np.array([values[n] for n in o.small])
            sig = np.array([float(np.dot(rel, o.frequencies)) for rel in o.relations])
            per_mode = []
            for j in range(sc.r):
                comp = CompiledSeries(flow[j], o.frequencies, o.nvar)
                per_mode.append({tuple(e.astype(int)): c for e, c in zip(comp.exps, comp.coef)})
                for key in per_mode[-1]:
                    if key not in keys[j]:
                        keys[j].append(key)
            samples.append((per_mode, sig, p))
        self._exps = [np.array(kj, dtype=float).reshape(len(kj), sc.nvar) for kj in keys]
        self._coef = []
        for j in range(sc.r):
            table = np.array([[s[0][j].get(key, 0.0) for key in keys[j]] for s in samples])
            self._coef.append(C.chebfit(nodes, table, self.POINTS - 1))
        self._sig = C.chebfit(nodes, np.array([s[1] for s in samples]), self.POINTS - 1)
        self._p = samples[0][2]
        self._C = C
        self._k = k
        self._last: tuple[float, np.ndarray, dict[int, np.ndarray]] | None = None

    def _x(self, lam: float) -> float:
        return (2 * lam - (self.lo + self.hi)) / (self.hi - self.lo)

    def position(self, lam: np.ndarray) -> np.ndarray:
        """Values of the varied parameter as the coordinate of :attr:`nodes` (in [−1, 1] over the
        widened range)."""
        return (2 * np.asarray(lam, dtype=float) - (self.lo + self.hi)) / (self.hi - self.lo)

    def _interpolated(self, lam: float) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """(phase rates, each active mode's coefficients) at λ, kept for the last λ asked: the
        Jacobian's central differences ask 2n times at one λ (Chebyshev sums are most of F)."""
        if self._last is None or self._last[0] != lam:
            C, u = self._C, self._x(lam)
            sig = np.atleast_1d(C.chebval(u, self._sig))
            rates = self._L @ sig if self._L.size else np.zeros(self.r)
            self._last = (lam, rates, {j: C.chebval(u, self._coef[j]) for j in self.active})
        return self._last[1], self._last[2]

    def F(self, x: np.ndarray, lam: float) -> np.ndarray:
        return self._many(np.asarray(x, dtype=float)[None, :], lam)[0]

    def _many(self, X: np.ndarray, lam: float) -> np.ndarray:
        """F at each row of X (m, 2k), at one λ."""
        r, k = self.r, self._k
        rates, coefs = self._interpolated(lam)
        B = np.zeros((len(X), r), dtype=complex)
        B[:, self.active] = 0.5 * (X[:, :k] - 1j * X[:, k:])
        v = np.concatenate([B, np.conj(B), np.broadcast_to(self._p, (len(X), len(self._p)))], axis=1)
        out = np.empty((len(X), 2 * k))
        for i, j in enumerate(self.active):
            dB = -1j * rates[j] * B[:, j] + monomials(v, self._exps[j]) @ coefs[j]
            out[:, i], out[:, k + i] = 2 * dB.real, -2 * dB.imag
        return out

    def polynomial(self, lam: float) -> PolynomialSystem:
        """F(·, λ) as a polynomial system in the Cartesian variables (the interpolated
        coefficients at λ, expanded in p, q)."""
        import sympy as sp

        C, k = self._C, self._k
        u = self._x(lam)
        real = sp.symbols(f"x0:{2 * k}", real=True)
        sig = np.atleast_1d(C.chebval(u, self._sig))
        rates = self._L @ sig if self._L.size else np.zeros(self.r)
        B: list[Any] = [0] * self.r
        for i, j in enumerate(self.active):
            B[j] = (real[i] - sp.I * real[k + i]) / 2
        v = B + [sp.conjugate(b) for b in B] + [sp.Float(float(p)) for p in self._p]
        eqs_p, eqs_q = [], []
        for j in self.active:
            coef = C.chebval(u, self._coef[j])
            dB = -sp.I * float(rates[j]) * v[j]
            for e, c in zip(self._exps[j], coef):
                term = complex(c)
                dB += (term.real + sp.I * term.imag) * sp.Mul(*[v[m] ** int(p) for m, p in enumerate(e) if p])
            dB = sp.expand(dB)
            re, im = dB.as_real_imag()
            eqs_p.append(2 * re)
            eqs_q.append(-2 * im)
        exps, table = _polynomial_table([sp.expand(e) for e in eqs_p + eqs_q], real)
        return PolynomialSystem(exps, np.array(table, dtype=complex).reshape(len(table), len(exps)))

    def J(self, x: np.ndarray, lam: float) -> np.ndarray:
        n = len(x)
        h = 1e-7 * max(1.0, float(np.abs(x).max()))
        steps = h * np.eye(n)
        values = self._many(np.concatenate([x + steps, x - steps]), lam)
        return ((values[:n] - values[n:]) / (2 * h)).T

    def dlam(self, x: np.ndarray, lam: float) -> np.ndarray:
        h = 1e-7 * max(1.0, abs(lam), self.hi - self.lo)
        return (self.F(x, lam + h) - self.F(x, lam - h)) / (2 * h)


def _fitted_law(polynomial: Any, lo: float, hi: float) -> PolynomialLaw | None:
    """:meth:`SlowFlowSystem.law` of the coefficients ``polynomial(λ)``."""
    span = hi - lo
    if not (np.isfinite(span) and span > 0):
        return None
    fit, check = np.array([0.0, 0.5, 1.0]) * span, np.array([-0.5, 0.3, 1.5]) * span
    try:
        with np.errstate(all="ignore"):  # a coefficient not finite at a probe: no law (below)
            values = [polynomial(lo + s) for s in [*fit, *check]]
    except (ArithmeticError, ValueError):  # a coefficient undefined at a probe (a 1/λ at λ = 0, say)
        return None
    exps = values[0].exps
    coef = np.array([v.coef for v in values])
    if np.abs(coef.imag).max(initial=0.0) > 0 or not np.all(np.isfinite(coef.real)):
        return None
    coef = coef.real
    law = quadratic_through(0.5 * span, coef[:3])
    predicted = np.einsum("ks,k...->s...", np.vander(check, 3, increasing=True).T, law)
    scale = 1.0 + np.abs(coef).max(initial=0.0)
    if np.abs(predicted - coef[3:]).max(initial=0.0) > 1e-12 * scale:
        return None
    return PolynomialLaw(np.ascontiguousarray(exps, dtype=np.int64), np.ascontiguousarray(law), float(lo))


def _polynomial_table(exprs: list[Any], symbols: Any) -> tuple[np.ndarray, list[list[Any]]]:
    """(exponents (terms, n), coefficient rows) of polynomial expressions in ``symbols`` over the
    union of their monomials (sympy coefficients, zero where an equation lacks a term)."""
    import sympy as sp

    polys = [sp.Poly(e, *symbols) for e in exprs]
    monomials = sorted({m for p in polys for m in p.monoms()})
    where = {m: i for i, m in enumerate(monomials)}
    table = [[sp.S(0)] * len(monomials) for _ in polys]
    for row, p in zip(table, polys):
        for m, c in p.terms():
            row[where[m]] = c
    return np.array(monomials, dtype=int).reshape(len(monomials), len(symbols)), table


_SYSTEMS: dict[tuple[str, str, float, float], SlowFlowSystem] = {}
"""The slow-flow systems built in this process, by the analysis's cache key, the varied parameter
and the range (a pure function of them; lambdifying one takes 5–25 ms)."""


def slow_flow_system(result: Asymptotic, vary: str, lo: float, hi: float) -> SlowFlowSystem:
    key = None if result.cache_key is None else (result.cache_key, vary, float(lo), float(hi))
    if key is not None and key in _SYSTEMS:
        return _SYSTEMS[key]
    system = _built(result, vary, lo, hi)
    if key is not None:
        if len(_SYSTEMS) >= 32:
            _SYSTEMS.pop(next(iter(_SYSTEMS)))
        _SYSTEMS[key] = system
    return system


def _built(result: Asymptotic, vary: str, lo: float, hi: float) -> SlowFlowSystem:
    model = result.model
    if vary in model.parameters and model.parameter_info[vary].role not in ("frequency", "damping", "forcing", "pivot"):
        return RederivedFlow(result, vary, lo, hi)
    if vary in model.parameters and model.parameter_info[vary].role == "frequency" and _tuned(result, vary):
        return RederivedFlow(result, vary, lo, hi)
    return SlowFlowSystem(result, vary)


def _tuned(result: Asymptotic, frequency: str) -> bool:
    """Whether the slow flow's coefficients depend on the excitation ``frequency`` — through the
    non-resonant response to a hard excitation at it (sub- and superharmonic resonances), any term
    of its amplitude beyond the resonant forcing c·F — so that varying it must re-derive them."""
    import sympy as sp

    from ..asymptotics import symbol_names

    cart = result.cartesian()
    if cart is None:
        return False
    model = result.model
    from ..asymptotics import frequency_aliases

    aliases = frequency_aliases(model)
    amplitudes = {e.amplitude for e in model.excitations if aliases.get(e.frequency, (e.frequency, 1))[0] == frequency}
    pivot = model.metadata.get("pivot", {})
    if frequency in pivot.get("frequencies", []):
        amplitudes |= set(pivot.get("parameters", []))
    names = symbol_names(result.scales.small, len(result.scales.relations), result.scales.r)
    symbols = {sp.Symbol(names[a]) for a in amplitudes if a in names}
    for eq in cart.equations.values():
        for term in sp.Add.make_args(sp.expand(eq)):
            hit = symbols & {sp.Symbol(s.name) for s in term.free_symbols}
            if hit and not any((term / sp.Symbol(s.name)).is_number for s in hit):
                return True
    return False


def parameter_substitution(
    result: Asymptotic, params: dict[str, float], vary: str, lam: Any
) -> tuple[dict[Any, Any], float]:
    """The slow flow's symbols that follow the model parameter (or slow-flow parameter) ``vary`` as
    the symbol ``lam`` (a forcing frequency moves each relation's detuning σ_k by its slope), with
    the value it starts at; :class:`InputError` for a name that is neither.

    Parameters
    ----------
    result : Asymptotic
        The analysis.
    params : dict of str to float
        The Cartesian slow flow's parameter values.
    vary : str
        The parameter.
    lam : sympy.Symbol
        The symbol standing for it.

    Returns
    -------
    (dict, float)
        Symbol → expression in ``lam``, and the analysed value.
    """
    import sympy as sp

    model = result.model
    r = result.scales.r
    subs: dict[Any, Any] = {}
    if vary in model.parameters and model.parameter_info[vary].role in ("frequency",):
        from ..asymptotics import frequency_slopes

        base = model.parameters[vary]
        dW = np.array(list(frequency_slopes(model, vary).values()))
        nm = len(result.frequencies)
        for k, rel in enumerate(result.scales.relations):
            slope = float(np.dot(rel[nm:], dW))
            name = f"sigma{k + 1}"
            subs[sp.Symbol(name)] = params[name] + slope * (lam - base)
        start = base
    elif vary in params:
        subs[sp.Symbol(vary)] = lam
        start = params[vary]
    else:
        from ..asymptotics import symbol_names

        small_names = symbol_names(result.scales.small, len(result.scales.relations), r)
        if vary in small_names and small_names[vary] in params:
            subs[sp.Symbol(small_names[vary])] = lam
            start = params[small_names[vary]]
        else:
            allowed = list(model.parameters) + list(params)
            raise InputError(
                f"vary {vary!r}: not a parameter of {model.id} nor of its slow flow; allowed: "
                f"{', '.join(dict.fromkeys(allowed))}"
            )
    return subs, start
