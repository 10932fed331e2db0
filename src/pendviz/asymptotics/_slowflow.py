"""The modulation equations in sympy: complex, polar and Cartesian forms.

Conventions (physical time t, modal amplitudes in the unit of each mode's dominant coordinate):

* complex: η_j ≈ A_j e^{iω_j t} + c.c. + higher-order terms, dA_j/dt = Σ_m S_j^(m);
* polar: A_j = ½ a_j e^{iβ_j}; one modified phase per resonance relation r,
  γ_r = σ_r t + Σ_l r_l β_l with σ_r = r·(ω, Ω) the detuning, so that the slow flow in the a_j and
  γ_r is autonomous (Nayfeh's γ = σt − β for primary resonance Ω ≈ ω); the phase β_j of a mode in
  no relation is kept as a variable (its rate is the frequency correction: the backbone);
* Cartesian: A_j = ½ (p_j − i q_j) e^{iλ_j t}, λ the least-norm solution of r_modes·λ = −σ_r for
  every relation (regular at a = 0).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._msm import Lattice, Scales


@dataclass
class SlowFlow:
    """Slow-flow equations: ``equations[v]`` is dv/dt (sympy) for each variable name ``v``.

    Attributes
    ----------
    variables : list of str
        The slow variables: ``a1, …`` and ``gamma1, …`` (``beta…`` for a free phase) in the polar
        form; ``p1, q1, …`` (the amplitudes' components in the rotating frame) in the cartesian form.
    equations : dict of str to sympy.Expr
        dv/dt for each variable, in the model's time unit.
    parameters : dict of str to float
        The detunings ``sigma…`` and the small parameters' values the equations use.
    form : str
        ``"polar"`` or ``"cartesian"``.
    """

    variables: list[str]
    equations: dict[str, Any]
    parameters: dict[str, float]
    form: str


def _safe(name: str, taken: set[str]) -> str:
    import sympy as sp

    out = name
    while out in taken or not isinstance(sp.sympify(out), sp.Symbol):
        out += "_"
    return out


def symbol_names(small: Sequence[str], relations: int, r: int) -> dict[str, str]:
    """Names of the small parameters in the slow flow, avoiding the slow variables and sympy's
    constants (``E``, ``I``, ``S``, ...).

    Parameters
    ----------
    small : sequence of str
        The small parameters' names.
    relations : int
        The number of resonance relations.
    r : int
        The number of modes.

    Returns
    -------
    dict of str to str
        Parameter name → its symbol's name.
    """
    reserved = {f"a{j + 1}" for j in range(r)} | {f"gamma{k + 1}" for k in range(relations)}
    reserved |= {f"beta{j + 1}" for j in range(r)}
    reserved |= {f"sigma{k + 1}" for k in range(relations)} | {f"p{j + 1}" for j in range(r)}
    reserved |= {f"q{j + 1}" for j in range(r)} | {"t"}
    out: dict[str, str] = {}
    for name in small:
        out[name] = _safe(name, reserved | set(out.values()))
    return out


def _re_im(c: complex) -> tuple[Any, Any]:
    import sympy as sp

    return sp.Float(c.real, 15), sp.Float(c.imag, 15)


def polar(sc: Scales, small_values: Mapping[str, float]) -> SlowFlow:
    import sympy as sp

    r, nrel = sc.r, len(sc.relations)
    names = symbol_names(sc.small, nrel, r)
    a = [sp.Symbol(f"a{j + 1}") for j in range(r)]
    g = [sp.Symbol(f"gamma{k + 1}") for k in range(nrel)]
    sig = [sp.Symbol(f"sigma{k + 1}") for k in range(nrel)]
    p = [sp.Symbol(names[n]) for n in sc.small]
    lattice = Lattice(sc.relations, len(sc.frequencies))
    flow = sc.slow_flow()
    da, adb = [], []
    for j in range(r):
        re_part, im_part = sp.Integer(0), sp.Integer(0)
        for (d, mono), c in flow[j].items():
            n = lattice.coordinates(d)
            assert n is not None
            psi = sum(int(k) * g[i] for i, k in enumerate(n))
            amp = sp.Integer(2)
            for l in range(r):
                e = mono[l] + mono[r + l]
                if e:
                    amp *= (a[l] / 2) ** e
            for i, e in enumerate(mono[2 * r :]):
                if e:
                    amp *= p[i] ** e
            cr, ci = _re_im(c)
            re_part += amp * (cr * sp.cos(psi) - ci * sp.sin(psi))
            im_part += amp * (cr * sp.sin(psi) + ci * sp.cos(psi))
        da.append(sp.expand(re_part))
        adb.append(sp.expand(im_part))
    eqs: dict[str, Any] = {f"a{j + 1}": da[j] for j in range(r)}
    for k, rel in enumerate(sc.relations):
        expr = sig[k]
        for l in range(r):
            if rel[l]:
                expr += int(rel[l]) * sp.expand(adb[l] / a[l])
        eqs[f"gamma{k + 1}"] = sp.expand(expr)
    free = [j for j in range(r) if not any(rel[j] for rel in sc.relations)]
    for j in free:
        eqs[f"beta{j + 1}"] = sp.expand(adb[j] / a[j])
    params = {f"sigma{k + 1}": float(np.dot(rel, sc.frequencies)) for k, rel in enumerate(sc.relations)}
    params.update({names[n]: float(small_values[n]) for n in sc.small})
    variables = (
        [f"a{j + 1}" for j in range(r)] + [f"gamma{k + 1}" for k in range(nrel)] + [f"beta{j + 1}" for j in free]
    )
    return SlowFlow(variables, eqs, params, "polar")


def phase_rates(sc: Scales) -> np.ndarray | None:
    """λ (r × relations): the Cartesian frame rates λ = Λ σ, or None when the relations' mode parts
    are dependent (no autonomous Cartesian form).

    Parameters
    ----------
    sc : Scales
        The solution's scales (relations and detunings).

    Returns
    -------
    (r, relations) ndarray or None
        λ, or None.
    """
    R = np.array([rel[: sc.r] for rel in sc.relations], dtype=float).reshape(len(sc.relations), sc.r)
    if not len(R):
        return np.zeros((sc.r, 0))
    if np.linalg.matrix_rank(R) < len(R):
        return None
    return -R.T @ np.linalg.inv(R @ R.T)


def cartesian(sc: Scales, small_values: Mapping[str, float]) -> SlowFlow | None:
    import sympy as sp

    r, nrel = sc.r, len(sc.relations)
    lam_matrix = phase_rates(sc)
    if lam_matrix is None:
        return None
    names = symbol_names(sc.small, nrel, r)
    P = [sp.Symbol(f"p{j + 1}", real=True) for j in range(r)]
    Q = [sp.Symbol(f"q{j + 1}", real=True) for j in range(r)]
    sig = [sp.Symbol(f"sigma{k + 1}", real=True) for k in range(nrel)]
    prm = [sp.Symbol(names[n], real=True) for n in sc.small]
    B = [(P[j] - sp.I * Q[j]) / 2 for j in range(r)]
    Bc = [(P[j] + sp.I * Q[j]) / 2 for j in range(r)]
    flow = sc.slow_flow()
    eqs: dict[str, Any] = {}
    for j in range(r):
        lam = sum(sp.nsimplify(lam_matrix[j, k], rational=True) * sig[k] for k in range(nrel))
        expr = -sp.I * lam * B[j]
        for (_d, mono), c in flow[j].items():
            term = sp.Float(c.real, 15) + sp.I * sp.Float(c.imag, 15)
            for l in range(r):
                term *= B[l] ** mono[l] * Bc[l] ** mono[r + l]
            for i, e in enumerate(mono[2 * r :]):
                term *= prm[i] ** e
            expr += term
        expr = sp.expand(expr)
        re_part, im_part = expr.as_real_imag()
        plain = {x: sp.Symbol(x.name) for x in [*P, *Q, *sig, *prm]}
        eqs[f"p{j + 1}"] = sp.expand(2 * re_part).xreplace(plain)
        eqs[f"q{j + 1}"] = sp.expand(-2 * im_part).xreplace(plain)
    params = {f"sigma{k + 1}": float(np.dot(rel, sc.frequencies)) for k, rel in enumerate(sc.relations)}
    params.update({names[n]: float(small_values[n]) for n in sc.small})
    variables = [f"p{j + 1}" for j in range(r)] + [f"q{j + 1}" for j in range(r)]
    return SlowFlow(variables, eqs, params, "cartesian")


def solvability(sc: Scales, small_values: Mapping[str, float]) -> list[tuple[int, int, Any]]:
    """(order m, mode j, sympy expression of 2iω_j D_m A_j) for every non-empty condition, with
    ``A<j>``, ``Abar<j>`` and ``exp(I*sigma_k*t)`` for the slow factors."""
    import sympy as sp

    r, nrel = sc.r, len(sc.relations)
    names = symbol_names(sc.small, nrel, r)
    A = [sp.Symbol(f"A{j + 1}") for j in range(r)]
    Ab = [sp.Symbol(f"Abar{j + 1}") for j in range(r)]
    prm = [sp.Symbol(names[n]) for n in sc.small]
    sig = [sp.Symbol(f"sigma{k + 1}") for k in range(nrel)]
    t = sp.Symbol("t")
    lattice = Lattice(sc.relations, len(sc.frequencies))
    out = []
    for m in range(1, sc.order):
        for j in range(r):
            if not sc.S[m][j]:
                continue
            expr = sp.Integer(0)
            for (d, mono), c in sc.S[m][j].items():
                cc = 2j * sc.frequencies[j] * c
                term = sp.Float(cc.real, 12) + sp.I * sp.Float(cc.imag, 12)
                for l in range(r):
                    term *= A[l] ** mono[l] * Ab[l] ** mono[r + l]
                for i, e in enumerate(mono[2 * r :]):
                    term *= prm[i] ** e
                n = lattice.coordinates(d)
                if n is not None and n.any():
                    term *= sp.exp(sp.I * t * sum(int(k) * sig[i] for i, k in enumerate(n)))
                expr += term
            out.append((m, j, expr))
    return out


def phase_eliminated(flow: SlowFlow) -> Any | None:
    """The frequency-response equation G(a, σ, …) = 0 of a polar slow flow with one amplitude and
    one modified phase, when its steady-state conditions are linear in sin γ and cos γ (primary,
    parametric, super- and subharmonic resonances of one mode): sin γ and cos γ solved for and
    sin² + cos² = 1 imposed. None when the phase cannot be eliminated that way."""
    import sympy as sp

    amps = [v for v in flow.variables if v.startswith("a")]
    phases = [v for v in flow.variables if v.startswith("gamma")]
    active = [a for a in amps if flow.equations[a] != 0]
    if len(phases) != 1 or len(active) != 1:
        return None
    a, g = sp.Symbol(active[0]), sp.Symbol(phases[0])
    s, c = sp.symbols("__s __c")
    eqs = []
    for expr in (flow.equations[active[0]], flow.equations[phases[0]] * a):
        e = sp.expand(expr).subs({sp.sin(g): s, sp.cos(g): c})
        if e.has(g):
            return None
        poly = sp.Poly(e, s, c)
        if poly.total_degree() > 1:
            return None
        eqs.append(e)
    sol = sp.solve(eqs, [s, c], dict=True)
    if len(sol) != 1:
        return None
    G = sp.together(sol[0][s] ** 2 + sol[0][c] ** 2 - 1)
    num, _ = sp.fraction(G)
    return sp.expand(num)
