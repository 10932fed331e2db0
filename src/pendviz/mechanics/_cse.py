"""Preparing generated expressions for common-subexpression elimination: the code printer, trig of
sums expanded, c·sin² + c·cos² reduced to c, parameter-only terms hoisted into ``parameter_terms``."""
# pyright: reportAttributeAccessIssue=false, reportArgumentType=false, reportCallIssue=false
# pyright: reportIndexIssue=false, reportReturnType=false
# (sympy's stubs type printer output, Matrix iteration and Expr attributes too narrowly)

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter


class _Printer(PythonCodePrinter):
    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": False, "standard": "python3"})


def _trig_of_sums_expanded(expr: Any) -> Any:
    """``expr`` with every sine and cosine of a sum (sin(q₀ − q₁), cos(2φ − ωt)) expanded into
    products of sines and cosines of its terms, so that the code evaluates one sine and one cosine
    per coordinate (which the compiler pairs into one ``sincos``) instead of one per combination.
    Transcendental calls dominate the right-hand side's cost."""
    trig = {
        a
        for a in expr.atoms(sp.sin, sp.cos)
        if isinstance(a.args[0], sp.Add) or (isinstance(a.args[0], sp.Mul) and a.args[0].args[0].is_Integer)
    }
    expanded = {a: sp.expand_trig(a) for a in trig}
    # a long sum or a high multiple would cost more arithmetic than the calls it saves
    return expr.xreplace({a: e for a, e in expanded.items() if sp.count_ops(e) <= _MAX_EXPANDED_OPS})


def _pythagoras(expr: Any) -> Any:
    """``expr`` with c·sin²x + c·cos²x replaced by c in every sum (kinetic energies leave
    l²(sin²q + cos²q)q'² in the mass matrix and the forcing). Local to each sum: nothing is
    expanded."""

    def squares(term: Any) -> list[tuple[Any, Any, Any]]:
        factors = sp.Mul.make_args(term)
        out = []
        for j, f in enumerate(factors):
            if f.is_Pow and f.exp == 2 and isinstance(f.base, (sp.sin, sp.cos)):
                out.append((f.base.func, f.base.args[0], sp.Mul(*factors[:j], *factors[j + 1 :])))
        return out

    def reduce(add: Any) -> Any:
        terms = list(add.args)
        cosines: dict[tuple[Any, Any], list[int]] = {}
        for i, term in enumerate(terms):
            for func, x, c in squares(term):
                if func is sp.cos:
                    cosines.setdefault((x, c), []).append(i)
        used: set[int] = set()
        merged = []
        for i, term in enumerate(terms):
            if i in used:
                continue
            for func, x, c in squares(term):
                partner = next((j for j in cosines.get((x, c), []) if j not in used and j != i), None)
                if func is sp.sin and partner is not None:
                    used.update((i, partner))
                    merged.append(c)
                    break
        if not merged:
            return add
        return sp.Add(*merged, *(t for i, t in enumerate(terms) if i not in used))

    return expr.replace(lambda e: e.is_Add, reduce)


_MAX_EXPANDED_OPS = 19
"""Largest expansion kept (operations): sin(a − b) has 7, cos(a + b + c) 19 (kept), cos(10x) 20 (not)."""


class _ParameterTerms:
    """The kernels' subexpressions that depend on the parameters alone — sin of an equilibrium
    angle, (1 + μ)·m, the product of two parameters multiplying a state term — named ``p_k`` for
    k ≥ the number of parameters, so that the compiled code reads them from the parameter array
    instead of recomputing them at every evaluation. :meth:`source` is the function
    ``parameter_terms(p)`` that evaluates them once per trajectory."""

    def __init__(self, params: Sequence[sp.Symbol]) -> None:
        self.params = list(params)
        self._set = set(self.params)
        self.terms: dict[Any, sp.Symbol] = {}
        self._memo: dict[Any, Any] = {}

    def _fixed(self, e: Any) -> bool:
        symbols = e.free_symbols
        return bool(symbols) and symbols <= self._set

    def _name(self, e: Any) -> sp.Symbol:
        if e.is_Symbol:
            return e
        if e not in self.terms:
            self.terms[e] = sp.Symbol(f"p_{len(self.params) + len(self.terms)}")
        return self.terms[e]

    def hoist(self, e: Any) -> Any:
        """``e`` with its largest parameter-only subexpressions (and parameter-only factors of
        products and terms of sums) replaced by their names."""
        if e.is_Atom:
            return e
        if e in self._memo:
            return self._memo[e]
        if self._fixed(e):
            out: Any = self._name(e)
        elif isinstance(e, (sp.Add, sp.Mul)):
            fixed = [a for a in e.args if self._fixed(a)]
            # a coefficient joins the term, but a sign stays outside (−p·x and p·x share p·x)
            numbers = [a for a in e.args if a.is_Number and (isinstance(e, sp.Add) or abs(a) != 1)]
            if fixed:
                fixed = [self._name(e.func(*fixed, *numbers))]
            else:
                numbers = []
            rest = [self.hoist(a) for a in e.args if not (self._fixed(a) or a in numbers)]
            out = e.func(*fixed, *rest)
        else:
            out = e.func(*(self.hoist(a) for a in e.args))
        self._memo[e] = out
        return out

    def header(self) -> list[str]:
        """Lines reading every term from the parameter array."""
        return [f"    {s} = p[{len(self.params) + k}]" for k, s in enumerate(self.terms.values())]

    def source(self) -> str:
        """``def parameter_terms(p)``: the tuple of the terms' values for parameters ``p``."""
        printer = _Printer()
        lines = ["def parameter_terms(p):"]
        if not self.terms:
            return "\n".join(lines + ["    return ()"]) + "\n"
        lines += [f"    {s} = p[{k}]" for k, s in enumerate(self.params)]
        replacements, reduced = sp.cse(list(self.terms), symbols=sp.numbered_symbols("_t"), optimizations="basic")
        lines += [f"    {printer.doprint(a)} = {printer.doprint(b)}" for a, b in replacements]
        lines.append(f"    return ({', '.join(printer.doprint(r) for r in reduced)},)")
        return "\n".join(lines) + "\n"


def _cse(
    outputs: Sequence[Any], prefix: str, terms: _ParameterTerms | None = None
) -> tuple[list[tuple[Any, Any]], list[Any]]:
    """Common subexpressions of ``outputs`` (after expanding trigonometric functions of sums and,
    given ``terms``, naming their parameter-only subexpressions)."""
    return sp.cse(_prepared(outputs, terms), symbols=sp.numbered_symbols(prefix), optimizations="basic")


def _prepared(outputs: Sequence[Any], terms: _ParameterTerms | None) -> list[Any]:
    """``outputs`` with trigonometric functions of sums expanded, c·sin² + c·cos² reduced and,
    given ``terms``, their parameter-only subexpressions named: what every CSE here starts from."""
    exprs = [_pythagoras(_trig_of_sums_expanded(sp.sympify(o))) for o in outputs]
    return [terms.hoist(e) for e in exprs] if terms is not None else exprs
