"""Python source for the numeric functions of a :class:`Derivation`, with common subexpression
elimination. The source is plain ``math`` code (no sympy at run time) so that it can be cached on
disk and loaded fast; its functions take tuples ``q``, ``qd``, ``p`` and return tuples."""
# pyright: reportAttributeAccessIssue=false, reportArgumentType=false, reportCallIssue=false
# pyright: reportIndexIssue=false, reportReturnType=false
# (sympy's stubs type printer output, Matrix iteration and Expr attributes too narrowly)

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import sympy as sp

from ._cse import _cse, _ParameterTerms, _prepared, _Printer
from ._derive import Derivation
from ._vector_math import WIDTH as _VECTOR_WIDTH

_KERNEL_IMPORTS = "from math import *\nfrom pendviz.mechanics._vector_math import vcos4 as _vcos4, vsin4 as _vsin4\n"


SPLIT = "    # split"
"""Where :func:`_cse_lines` leaves room for the definition of its ``split`` symbol."""


def _cse_lines(
    printer: _Printer,
    outputs: Sequence[Any],
    prefix: str,
    terms: _ParameterTerms | None = None,
    split: sp.Symbol | None = None,
) -> tuple[list[str], list[Any]]:
    """Assignment lines of the common subexpressions of ``outputs`` (as :func:`_cse`) and the
    reduced outputs, with every sine and cosine whose argument holds none computed up front, four
    at a time (``_vsin4``/``_vcos4``: one SIMD call each where the machine has a vector math
    library, about the cost of one scalar call). Lines that need none of them come first. Given
    ``split`` (a symbol the caller defines from outputs that do not contain it), the lines that
    need it follow the line :data:`SPLIT`, all others precede it."""
    exprs = _prepared(outputs, terms)
    calls = sorted(
        {a for e in exprs for a in e.atoms(sp.sin, sp.cos) if not a.args[0].has(sp.sin, sp.cos)},
        key=sp.default_sort_key,
    )
    if len(calls) < 2:
        calls = []
    named = {c: sp.Symbol(f"{prefix}t{k}") for k, c in enumerate(calls)}
    exprs = [e.xreplace(named) for e in exprs]
    args = [c.args[0] for c in calls]
    replacements, reduced = sp.cse(args + exprs, symbols=sp.numbered_symbols(prefix), optimizations="basic")
    arg_values, reduced = reduced[: len(args)], reduced[len(args) :]
    late = {split} if split is not None else set()
    needs_trig = set(named.values())
    before, after = [], []
    for sym, e in replacements:
        if e.free_symbols & late:
            late.add(sym)
        if e.free_symbols & needs_trig:
            needs_trig.add(sym)
            after.append((sym, e))
        else:
            before.append((sym, e))
    entries = [(sym in late, f"    {printer.doprint(sym)} = {printer.doprint(e)}") for sym, e in before]
    for func, vector in ((sp.sin, "_vsin4"), (sp.cos, "_vcos4")):
        group = [(named[c], v) for c, v in zip(calls, arg_values) if c.func is func]
        for k in range(0, len(group), _VECTOR_WIDTH):
            part = group[k : k + _VECTOR_WIDTH]
            if len(part) == 1:
                entries.append((False, f"    {part[0][0]} = {func.__name__}({printer.doprint(part[0][1])})"))
                continue
            pad = _VECTOR_WIDTH - len(part)
            names = ", ".join([str(n) for n, _ in part] + ["_"] * pad)
            values = ", ".join([printer.doprint(v) for _, v in part] + ["0.0"] * pad)
            entries.append((False, f"    {names} = {vector}({values})"))
    entries += [(sym in late, f"    {printer.doprint(sym)} = {printer.doprint(e)}") for sym, e in after]
    lines = [line for is_late, line in entries if not is_late]
    if split is not None:
        lines += [SPLIT, *(line for is_late, line in entries if is_late)]
    return lines, reduced


def _solve_lines(printer: _Printer, reduced: Sequence[Any], n: int, *, keep_matrix: bool = False) -> list[str]:
    """Straight-line code solving M s = f for ``_s0.._s{n-1}``, where ``reduced`` holds M
    (row-major) then f: by the adjugate for n ≤ 3 (its cofactors are independent products and
    one division ends it: a short dependency chain, where elimination chains n(n+1)/2 divisions
    and the updates between them), by Gaussian elimination beyond. ``keep_matrix`` saves M as
    ``_m{i}_{j}`` first (the Jacobian kernel solves with it again)."""
    a = [[f"_a{i}_{j}" for j in range(n)] for i in range(n)]
    b = [f"_b{i}" for i in range(n)]
    lines = [f"    {a[i][j]} = {printer.doprint(reduced[i * n + j])}" for i in range(n) for j in range(n)]
    lines += [f"    {b[i]} = {printer.doprint(reduced[n * n + i])}" for i in range(n)]
    if keep_matrix:
        lines += [f"    _m{i}_{j} = {a[i][j]}" for i in range(n) for j in range(n)]
    if n <= 3:
        return lines + _adjugate_solve(a, b)
    for k in range(n):
        for i in range(k + 1, n):
            lines.append(f"    _l = {a[i][k]} / {a[k][k]}")
            lines += [f"    {a[i][j]} -= _l * {a[k][j]}" for j in range(k + 1, n)]
            lines.append(f"    {b[i]} -= _l * {b[k]}")
    for i in reversed(range(n)):
        terms = "".join(f" - {a[i][j]} * _s{j}" for j in range(i + 1, n))
        lines.append(f"    _s{i} = ({b[i]}{terms}) / {a[i][i]}")
    return lines


def _adjugate_solve(a: list[list[str]], b: list[str]) -> list[str]:
    """s = adj(M) f / det M for n ≤ 3 (names of M's entries ``a``, of f ``b``)."""
    n = len(b)
    if n == 1:
        return [f"    _s0 = {b[0]} / {a[0][0]}"]
    if n == 2:
        return [
            f"    _r = 1.0 / ({a[0][0]} * {a[1][1]} - {a[0][1]} * {a[1][0]})",
            f"    _s0 = ({a[1][1]} * {b[0]} - {a[0][1]} * {b[1]}) * _r",
            f"    _s1 = ({a[0][0]} * {b[1]} - {a[1][0]} * {b[0]}) * _r",
        ]

    def cofactor(i: int, j: int) -> str:  # of entry (i, j), sign included
        r, c = [k for k in range(3) if k != i], [k for k in range(3) if k != j]
        first, second = f"{a[r[0]][c[0]]} * {a[r[1]][c[1]]}", f"{a[r[0]][c[1]]} * {a[r[1]][c[0]]}"
        return f"({first} - {second})" if (i + j) % 2 == 0 else f"({second} - {first})"

    lines = [f"    _c{i}_{j} = {cofactor(i, j)}" for i in range(3) for j in range(3)]
    lines.append(f"    _r = 1.0 / ({a[0][0]} * _c0_0 + {a[0][1]} * _c0_1 + {a[0][2]} * _c0_2)")
    for i in range(3):  # row i of M⁻¹ is column i of the cofactors over det M
        lines.append(f"    _s{i} = (_c0_{i} * {b[0]} + _c1_{i} * {b[1]} + _c2_{i} * {b[2]}) * _r")
    return lines


def _function(
    name: str, arguments: Sequence[tuple[str, Sequence[sp.Symbol]]], outputs: Sequence[Any], *, solve: int = 0
) -> str:
    """Source of ``def name(<arguments>)`` returning ``outputs`` (with CSE). With ``solve = n``,
    ``outputs`` are an n×n matrix (row-major) and an n-vector and the function returns the
    solution of that linear system, by unrolled Gaussian elimination."""
    printer = _Printer()
    rename: dict[sp.Symbol, sp.Symbol] = {}
    header: list[str] = []
    for arg, symbols in arguments:
        if arg == "t":
            continue
        names = []
        for k, s in enumerate(symbols):
            code_name = sp.Symbol(f"{arg}_{k}")
            rename[s] = code_name
            names.append(str(code_name))
        if names:
            header.append(f"    {', '.join(names)}{',' if len(names) == 1 else ''} = {arg}")
    outputs = [sp.sympify(o).xreplace(rename) for o in outputs]
    replacements, reduced = _cse(outputs, "_x")
    body = [f"    {printer.doprint(sym)} = {printer.doprint(expr)}" for sym, expr in replacements]
    args = ", ".join(a for a, _ in arguments)
    lines = [f"def {name}({args}):", *header, *body]
    if solve:
        lines += _solve_lines(printer, reduced, solve)
        lines.append(f"    return ({', '.join(f'_s{i}' for i in range(solve))},)")
    else:
        lines.append(f"    return ({', '.join(printer.doprint(r) for r in reduced)}{',' if reduced else ''})")
    return "\n".join(lines) + "\n"


def _into(
    name: str,
    arrays: list[tuple[str, list[sp.Symbol]]],
    outputs: list[Any],
    out: str,
    terms: _ParameterTerms | None = None,
) -> str:
    """``def name(t, <arrays...>, p, out)`` writing ``outputs`` into ``out`` (with CSE; given
    ``terms``, parameter-only subexpressions read from ``p`` after the parameters)."""
    printer = _Printer()
    rename: dict[sp.Symbol, sp.Symbol] = {}
    header = []
    for arg, symbols in arrays:
        for k, s in enumerate(symbols):
            rename[s] = sp.Symbol(f"{arg}_{k}")
            header.append(f"    {arg}_{k} = {arg}[{k}]")
    exprs = [sp.sympify(o).xreplace(rename) for o in outputs]
    body, reduced = _cse_lines(printer, exprs, "_x", terms)
    args = ", ".join(["t"] + [a for a, _ in arrays] + [out])
    lines = [f"def {name}({args}):", *header, *(terms.header() if terms else []), *body]
    lines += [f"    {out}[{i}] = {printer.doprint(r)}" for i, r in enumerate(reduced)]
    return "\n".join(lines) + "\n"


def junction_kernel_source(d: Derivation) -> str:
    """Kernels of a massless-junction system: the junction equation's terms for the algebraic
    case, its coefficients in λ for the damped case, the reduced accelerations, and the
    junction's constant direction ``_N`` and reduced-rate basis ``_G``."""
    junction = d.system.junction
    assert junction is not None, "junction_kernel_source needs a massless junction"
    names = [c.name for c in d.system.coordinates]
    n_vec = [float(junction.direction.get(c, 0.0)) for c in names]
    G = [[float(combo.get(c, 0.0)) for combo in junction.rates.values()] for c in names]
    qqdp = [("q", d.q), ("qd", d.qd), ("p", d.params)]
    N = sp.Matrix([sp.Rational(x) for x in n_vec])
    g = (N.T * d.forcing)[0]
    dg = N.T * d.forcing.jacobian(d.q)  # ∂g/∂q as a row
    qd = sp.Matrix(d.qd)
    terms = _ParameterTerms([sp.Symbol(f"p_{k}") for k in range(len(d.params))])
    parts = [
        # the algebraic junction's Newton projection needs g = N·f, Nᵀ(∂f/∂q)N and Nᵀ(∂f/∂q)q'
        _into("junction_terms_into", qqdp, [g, (dg * N)[0], (dg * qd)[0]], "out", terms),
        _junction_reduction_source(d, n_vec, G, terms),
        f"import numpy as _np0\n_N = _np0.array({n_vec!r})\n_G = _np0.array({G!r})\n_STATE_SIZE = {len(names) + len(G[0])}\n",
        terms.source(),
    ]
    return (
        "# Generated by pendviz.mechanics: junction kernels. Do not edit.\n" + _KERNEL_IMPORTS + "\n" + "\n".join(parts)
    )


def _junction_reduction_source(d: Derivation, n_vec: list[float], G: list[list[float]], terms: _ParameterTerms) -> str:
    """Straight-line kernels of the massless-junction right-hand side, state y = (q, u) with
    q' = G u + λ N:

    - ``junction_damped_rhs_into(t, y, p, dy) -> g1``: with damping in the junction its equation
      g = N·f(q, G u + λ N) = 0 is affine, g0 + g1 λ; this solves it for λ and writes dy = (q', u')
      with u' solving (Gᵀ M G) u' = Gᵀ f(q, q'), all in one body (the slope and the accelerations
      share their sines and cosines). It returns g1; where g1 = 0 (no damping in the junction:
      algebraic, or g not affine in λ) dy is not written meaningfully and the caller projects.
    - ``reduced_accel_into(t, q, qd, p, out)``: u' for given q, q' (the algebraic junction's path)."""
    printer = _Printer()
    n, k = len(d.q), len(G[0])
    u = [sp.Symbol(f"u_{a}") for a in range(k)]
    lam = sp.Symbol("_lam")
    rename: dict[Any, Any] = {s: sp.Symbol(f"q_{i}") for i, s in enumerate(d.q)}
    rename.update({s: sp.Symbol(f"p_{i}") for i, s in enumerate(d.params)})
    params = [f"    p_{i} = p[{i}]" for i in range(len(d.params))]
    Ge = sp.Matrix([[sp.Rational(x) for x in row] for row in G])
    Ne = [sp.Rational(x) for x in n_vec]
    along = {qd: sum(Ge[i, a] * u[a] for a in range(k)) + lam * Ne[i] for i, qd in enumerate(d.qd)}
    g = sp.expand(sum(Ne[i] * d.forcing[i] for i in range(n)).xreplace(along).xreplace(rename))
    slope = sp.diff(g, lam)
    qd_sym = [sp.Symbol(f"qd_{i}") for i in range(n)]
    rename.update({s: qd_sym[i] for i, s in enumerate(d.qd)})
    reduced_mass = (Ge.T * d.mass * Ge).xreplace(rename).applyfunc(sp.trigsimp)
    reduced_force = (Ge.T * d.forcing).xreplace(rename)
    lines = ["def junction_damped_rhs_into(t, y, p, dy):"]
    if sp.diff(slope, lam) != 0:
        lines.append("    return 0.0")
    else:
        lines += [f"    q_{i} = y[{i}]" for i in range(n)] + [f"    u_{a} = y[{n + a}]" for a in range(k)] + params
        rates = [along[qd] for qd in d.qd]
        force = reduced_force.xreplace(dict(zip(qd_sym, rates)))
        outputs = [g.subs(lam, 0), sp.trigsimp(slope), *rates, *reduced_mass, *force]
        body, reduced = _cse_lines(printer, outputs, "_x", terms, split=lam)
        g0, g1 = (printer.doprint(r) for r in reduced[:2])
        body[body.index(SPLIT)] = f"    _g1 = {g1}\n    _lam = -({g0}) / _g1"
        lines += terms.header() + body
        lines += [f"    dy[{i}] = {printer.doprint(r)}" for i, r in enumerate(reduced[2 : 2 + n])]
        lines += _solve_lines(printer, reduced[2 + n :], k)
        lines += [f"    dy[{n + a}] = _s{a}" for a in range(k)]
        lines.append("    return _g1")
    assignments, reduced = _cse_lines(printer, list(reduced_mass) + list(reduced_force), "_x", terms)
    body = ["def reduced_accel_into(t, q, qd, p, out):"]
    body += [f"    q_{i} = q[{i}]" for i in range(n)] + [f"    qd_{i} = qd[{i}]" for i in range(n)] + params
    body += terms.header()
    body += assignments
    body += _solve_lines(printer, reduced, k)
    body += [f"    out[{a}] = _s{a}" for a in range(k)]
    return "\n".join(lines) + "\n\n\n" + "\n".join(body) + "\n"


def kernel_source(d: Derivation) -> str:
    """Array-based kernels for compiled integrators (numba): ``rhs_into(t, y, p, dy)`` writes
    dy/dt of the state y = (q, q') into ``dy``, ``jac_into(t, y, p, J)`` its Jacobian, and
    ``parameter_terms(p)`` the parameter-only subexpressions that both read from ``p`` after the
    parameters (so ``p`` is the parameters followed by ``parameter_terms`` of them). Plain Python
    over floats and arrays, so the same text runs uncompiled too."""
    n = len(d.q)
    printer = _Printer()
    rename: dict[sp.Symbol, sp.Symbol] = {}
    header = []
    for k, s in enumerate(d.q):
        rename[s] = sp.Symbol(f"q_{k}")
        header.append(f"    q_{k} = y[{k}]")
    for k, s in enumerate(d.qd):
        rename[s] = sp.Symbol(f"qd_{k}")
        header.append(f"    qd_{k} = y[{n + k}]")
    for k, s in enumerate(d.params):
        rename[s] = sp.Symbol(f"p_{k}")
        header.append(f"    p_{k} = p[{k}]")
    terms = _ParameterTerms([rename[s] for s in d.params])
    outputs = [sp.sympify(o).xreplace(rename) for o in list(d.mass) + list(d.forcing)]
    assignments, reduced = _cse_lines(printer, outputs, "_x", terms)
    # ∂a/∂q = M⁻¹(∂f/∂q − ∂(M a)/∂q at fixed a) and ∂a/∂q' = M⁻¹ ∂f/∂q', with a = M⁻¹f = _s
    acc = sp.Matrix([sp.Symbol(f"_s{i}") for i in range(n)])
    jq = (d.forcing.jacobian(d.q) - (d.mass * acc).jacobian(d.q)).xreplace(rename)
    jqd = d.forcing.jacobian(d.qd).xreplace(rename)
    jacobian = _cse(list(jq) + list(jqd), "_z", terms)
    header += terms.header()
    lines = ["def rhs_into(t, y, p, dy):", *header, *assignments]
    lines += _solve_lines(printer, reduced, n, keep_matrix=True)
    for i in range(n):
        lines.append(f"    dy[{i}] = qd_{i}")
        lines.append(f"    dy[{n + i}] = _s{i}")
    head = "# Generated by pendviz.mechanics: compiled kernels. Do not edit.\n" + _KERNEL_IMPORTS + "\n"
    size = f'_STATE_SIZE = {2 * n}\n"""Length of the state y = (q, q\')."""\n'
    return (
        head + "\n".join(lines) + "\n\n" + _jacobian_source(lines, jacobian, n) + "\n\n" + terms.source() + "\n" + size
    )


def _jacobian_source(rhs_lines: list[str], jacobian: tuple[list[tuple[Any, Any]], list[Any]], n: int) -> str:
    """``jac_into(t, y, p, J)``: the (2n, 2n) Jacobian of dy/dt from the rhs body up to the
    accelerations ``_s`` and the CSE of [∂a/∂q | ∂a/∂q'] before the solve with M."""
    printer = _Printer()
    replacements, reduced = jacobian
    # The rhs body up to the accelerations, then the right-hand sides of M X = [Jq | Jqd].
    body = [line for line in rhs_lines[1:] if not line.startswith("    dy[")]
    lines = ["def jac_into(t, y, p, J):", *body]
    lines += [f"    {printer.doprint(a_)} = {printer.doprint(b_)}" for a_, b_ in replacements]
    m = 2 * n
    for i in range(n):
        for c in range(m):
            src = reduced[i * n + c] if c < n else reduced[n * n + i * n + (c - n)]
            lines.append(f"    _r{i}_{c} = {printer.doprint(src)}")
    lines += _reapply_elimination(n, m)
    for i in range(n):
        for c in range(2 * n):
            lines.append(f"    J[{i}, {c}] = {1.0 if c == n + i else 0.0}")
            lines.append(f"    J[{n + i}, {c}] = _x{i}_{c}")
    return "\n".join(lines) + "\n"


def _reapply_elimination(n: int, m: int) -> list[str]:
    """Gaussian elimination of M X = R for m right-hand sides, on the copy ``_m`` of M that the rhs
    code saved before its own solve."""
    out = []
    for k in range(n):
        for i in range(k + 1, n):
            out.append(f"    _l = _m{i}_{k} / _m{k}_{k}")
            for j in range(k + 1, n):
                out.append(f"    _m{i}_{j} -= _l * _m{k}_{j}")
            for c in range(m):
                out.append(f"    _r{i}_{c} -= _l * _r{k}_{c}")
    for i in reversed(range(n)):
        for c in range(m):
            terms = "".join(f" - _m{i}_{j} * _x{j}_{c}" for j in range(i + 1, n))
            out.append(f"    _x{i}_{c} = (_r{i}_{c}{terms}) / _m{i}_{i}")
    return out


def generate_source(d: Derivation) -> str:
    """The module source of every numeric function of the derivation."""
    n = len(d.q)
    t = d.system.t
    tq_p = [("t", [t]), ("q", d.q), ("p", d.params)]
    tqqd_p = [("t", [t]), ("q", d.q), ("qd", d.qd), ("p", d.params)]
    mass = list(d.mass)
    forcing = list(d.forcing)
    jac_q = list(d.forcing.jacobian(d.q))
    jac_qd = list(d.forcing.jacobian(d.qd))
    point_exprs = [c for xy in d.points.values() for c in xy]
    parts = [
        "# Generated by pendviz.mechanics from the model's declaration. Do not edit.\n",
        "from math import *\n\n",
        _function("mass", tq_p, mass),
        _function("forcing", tqqd_p, forcing),
        _function("accel", tqqd_p, mass + forcing, solve=n),
        _function("energy", tqqd_p, [d.energy]),
        _function("jac_q", tqqd_p, jac_q),
        _function("jac_qd", tqqd_p, jac_qd),
        _function("points", tq_p, point_exprs),
        _function("angles", tq_p, list(d.angles.values())),
        _function("excitations", [("t", [t]), ("p", d.params)], d.excitations),
        _function("load_directions", tq_p, [c for g in d.load_geometry for c in g[1:3]]),
    ]
    return "\n".join(parts)
