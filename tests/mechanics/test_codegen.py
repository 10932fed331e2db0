"""Generated kernels evaluate one sine and one cosine per coordinate: sines and cosines of sums
are expanded before common subexpressions are taken (the calls dominate a right-hand side)."""

from __future__ import annotations

import re

import numpy as np
import sympy as sp

import pendviz
from pendviz.mechanics._cse import _pythagoras, _trig_of_sums_expanded


def test_trig_of_sums_is_expanded_exactly_and_high_multiples_are_kept() -> None:
    a, b, c, x = sp.symbols("a b c x", real=True)
    expr = sp.sin(a - b) * sp.cos(a + b + c) + sp.cos(2 * x) + sp.sin(10 * x)
    out = _trig_of_sums_expanded(expr)
    assert sp.sin(10 * x) in out.atoms(sp.sin)  # 20 operations expanded: kept as one call
    assert not any(isinstance(f.args[0], sp.Add) for f in out.atoms(sp.sin, sp.cos))
    f, g = sp.lambdify((a, b, c, x), expr), sp.lambdify((a, b, c, x), out)
    for values in np.random.default_rng(0).uniform(-4, 4, size=(20, 4)):
        assert abs(f(*values) - g(*values)) < 1e-12


def _trig_arguments(code: str) -> dict[str, list[str]]:
    """The arguments of every sine and cosine in generated code, scalar or four at a time."""
    out: dict[str, list[str]] = {"sin": [], "cos": []}
    for name in out:
        out[name] += re.findall(rf"\b{name}\(([^()]*)\)", code)
        for args in re.findall(rf"_v{name}4\(([^()]*)\)", code):
            out[name] += [a.strip() for a in args.split(",") if a.strip() != "0.0"]
    return out


def test_trbp_kernel_calls_sine_and_cosine_of_coordinates_only() -> None:
    """sin and cos of the three angles and cos of the three moments' phases, nothing else: nine
    values in three four-wide calls (one SIMD call each where libmvec exists), no scalar call."""
    m = pendviz.load_model("trbp")
    source = m._compiled.kernel_path.read_text()
    rhs = source[source.index("def rhs_into") : source.index("def jac_into")]
    trig = _trig_arguments(rhs)
    assert sorted(trig["sin"]) == ["q_0", "q_1", "q_2"]
    assert sorted(a for a in trig["cos"] if a.startswith("q_")) == ["q_0", "q_1", "q_2"]
    assert len([a for a in trig["cos"] if a.endswith("*t")]) == 3
    assert len(re.findall(r"_v(?:sin|cos)4\(", rhs)) == 3 and not re.findall(r"\b(?:sin|cos)\(", rhs)


def test_batched_trig_calls_come_after_their_arguments_and_before_their_uses() -> None:
    """In every generated right-hand side, each name a four-wide call reads is assigned before it
    and each name it assigns is read only after it."""
    for model_id in ("trbp", "series-springs", "rotating-spring-pendulum", "triple-pendulum"):
        m = pendviz.load_model(model_id)
        paths = [m._compiled.kernel_path]
        if m.massless_junction:
            paths.append(m._compiled.kernel_path.with_name(m._compiled.kernel_path.stem + "_junction.py"))
        for path in paths:
            for function in re.split(r"\n(?=def )", path.read_text()):
                lines = function.splitlines()
                assigned: set[str] = set(re.findall(r"\b\w+\b", lines[0]))
                for line in lines[1:]:
                    call = re.match(r"\s+(.+?) = _v(?:sin|cos)4\((.*)\)$", line)
                    if call:
                        read = set(re.findall(r"\b[A-Za-z_]\w*\b", call.group(2)))
                        assert read <= assigned | {"t"}, (model_id, line)
                    target = re.match(r"\s+([\w, ]+?) = ", line)
                    if target:
                        assigned |= {n.strip() for n in target.group(1).split(",")}
                for line in lines[1:]:
                    call = re.match(r"\s+(.+?) = _v(?:sin|cos)4\(", line)
                    if call:
                        names = {n.strip() for n in call.group(1).split(",")} - {"_"}
                        before = "\n".join(lines[: lines.index(line)])
                        assert not any(re.search(rf"\b{n}\b", before) for n in names), (model_id, line)


def test_pythagorean_sums_reduce_exactly_and_only_with_equal_coefficients() -> None:
    """c·sin²x + c·cos²x is c (kinetic energies leave l²(sin²q + cos²q)q'² behind); with different
    coefficients nothing changes; the result equals the input at random points."""
    x, y, a, b = sp.symbols("x y a b", real=True)
    assert _pythagoras(a * sp.sin(x) ** 2 + a * sp.cos(x) ** 2 + b) == a + b
    assert _pythagoras(sp.sin(x) ** 2 + sp.cos(x) ** 2) == 1
    assert _pythagoras(a * sp.sin(x) ** 2 + b * sp.cos(x) ** 2) == a * sp.sin(x) ** 2 + b * sp.cos(x) ** 2
    assert _pythagoras(a * sp.sin(x) ** 2 + a * sp.cos(y) ** 2) == a * sp.sin(x) ** 2 + a * sp.cos(y) ** 2
    expr = sp.cos(y) * (
        a * sp.sin(x) ** 2 * sp.cos(y) ** 2
        + a * sp.cos(x) ** 2 * sp.cos(y) ** 2
        + b * sp.sin(y) ** 2
        + b * sp.cos(y) ** 2
        + sp.sin(x) ** 2
    )
    out = _pythagoras(expr)
    assert sp.count_ops(out) < sp.count_ops(expr)
    f, g = sp.lambdify((x, y, a, b), expr), sp.lambdify((x, y, a, b), out)
    for values in np.random.default_rng(1).uniform(-3, 3, size=(20, 4)):
        assert abs(f(*values) - g(*values)) < 1e-12


def _parameter_only_parts(source: str, function: str, n_parameters: int) -> list[str]:
    """The lines of ``function``'s body with a subexpression of the model's own parameters
    (p_0 … p_{n-1}) alone, or a sum or product with two or more of them among its terms."""
    body = source[source.index(f"def {function}") :]
    body = body[: body.find("\ndef ", 1) if "\ndef " in body[1:] else None]
    params = {sp.Symbol(f"p_{k}") for k in range(n_parameters)}
    found = []
    for line in body.splitlines()[1:]:
        target, _, rhs = line.strip().partition(" = ")
        if not rhs or target.startswith("p_") or "[" in rhs:
            continue
        expr = sp.sympify(rhs)
        for node in sp.preorder_traversal(expr):
            if (
                isinstance(node, (sp.Add, sp.Mul))
                and sum(a in params for a in node.args) >= 2
                or (not node.is_Atom and node.free_symbols and node.free_symbols <= params)
            ):
                found.append(f"{target} = {rhs}")
                break
    return found


def test_parameter_only_terms_are_computed_once_per_trajectory_not_per_evaluation() -> None:
    """The compiled right-hand side reads sums, products and functions of parameters alone from
    the parameter array (``parameter_terms`` evaluates them once), and gives the numpy model's
    right-hand side with them."""
    from pendviz.solve import _compiled

    for model_id in ("trbp", "triple-pendulum", "spring-pendulum"):
        m = pendviz.load_model(model_id)
        source = m._compiled.kernel_path.read_text()
        assert "def parameter_terms" in source
        assert _parameter_only_parts(source, "rhs_into", len(m._p)) == [], model_id
        p = _compiled.parameters(m)
        assert p.size > len(m._p)
        y = np.random.default_rng(2).uniform(-1, 1, m.state_size)
        assert np.allclose(_compiled.rhs(m, 0.7, y), m.rhs(0.7, y), rtol=1e-12, atol=1e-12)


def test_generated_linear_solve_equals_numpy() -> None:
    """The unrolled solve of M s = f (adjugate for n ≤ 3, elimination beyond) agrees with LAPACK
    on symmetric positive definite matrices like mass matrices, condition numbers up to ~10⁴."""
    from pendviz.mechanics._codegen import _solve_lines
    from pendviz.mechanics._cse import _Printer

    rng = np.random.default_rng(12)
    for n in (1, 2, 3, 4, 5):
        for scale in (1.0, 1e2, 1e4):
            q, _ = np.linalg.qr(rng.normal(size=(n, n)))
            mass = q @ np.diag(np.geomspace(1.0, scale, n)) @ q.T
            f = rng.normal(size=n)
            reduced = [sp.Float(float(x), 17) for x in [*mass.ravel(), *f]]
            code = "def solve():\n" + "\n".join(_solve_lines(_Printer(), reduced, n))
            code += f"\n    return [{', '.join(f'_s{i}' for i in range(n))}]\n"
            namespace: dict[str, object] = {}
            exec(code, namespace)
            exact = np.linalg.solve(mass, f)
            got = np.array(namespace["solve"]())  # type: ignore[operator]
            assert np.max(np.abs(got - exact)) <= 1e-15 * scale * np.max(np.abs(exact)) * 50, (n, scale)
