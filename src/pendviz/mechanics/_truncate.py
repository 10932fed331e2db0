"""Polynomial truncation of derived equations: the papers' "numerical solution" integrates the
equations Taylor-expanded to cubic order about the equilibrium, so pendviz offers that system as a
model variant (``load_model(id, truncate=3)``).

The mass matrix is expanded to degree ``order − 1`` and the forcing to degree ``order`` in the
deviations q − q0 and the rates q' jointly (so M q'' − f is of degree ``order`` when q'' counts
as degree 1); excitations stay exact in their amplitudes (their state dependence is truncated
like everything else). The expansion point q0 enters as derived values ``q0_<coordinate>`` (the
equilibrium of the full model for the current parameters), so the variant keeps every parameter
symbolic and ``with_parameters`` works as for the full model.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import sympy as sp


def taylor(expr: Any, variables: list[Any], at: list[Any], degree: int) -> Any:
    """Σ_{|α| ≤ degree} ∂^α expr(at) (v − at)^α / α! (derivatives shared along the way)."""
    cache: dict[tuple[int, ...], Any] = {(): expr}
    at_map = dict(zip(variables, at))
    out = sp.Integer(0)
    for d in range(degree + 1):
        for alpha in itertools.combinations_with_replacement(range(len(variables)), d):
            if alpha not in cache:
                parent = cache[alpha[:-1]]
                cache[alpha] = sp.diff(parent, variables[alpha[-1]]) if parent != 0 else sp.Integer(0)
            value = cache[alpha].xreplace(at_map)
            if value == 0:
                continue
            term = value
            for i in set(alpha):
                k = alpha.count(i)
                term = term * (variables[i] - at[i]) ** k / math.factorial(k)
            out += term
    return out


def truncate_derivation(derivation: Any, order: int) -> Any:
    """A copy of ``derivation`` with M and f replaced by their truncations about q0."""
    import dataclasses

    q, qd = derivation.q, derivation.qd
    q0 = [sp.Symbol(f"q0_{s.name}", real=True) for s in q]
    mass = sp.Matrix(
        derivation.mass.shape[0],
        derivation.mass.shape[1],
        lambda i, j: taylor(derivation.mass[i, j], list(q), q0, order - 1),
    )
    forcing = sp.Matrix(
        [taylor(f, list(q) + list(qd), q0 + [sp.Integer(0)] * len(qd), order) for f in derivation.forcing]
    )
    return dataclasses.replace(derivation, mass=mass, forcing=forcing)
