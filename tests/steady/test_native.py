"""The compiled steady-state kernels (built ahead of time, :mod:`pendviz.steady._native`) take the
same steps as their numpy counterparts: the homotopy finds the same roots, the continuation the
same points, tangents and ends, and a response curve is the same curve to rounding."""

from __future__ import annotations

import os

import numpy as np
import pytest

import pendviz
from pendviz.continuation import tangent
from pendviz.steady import _continuation, _native, frequency_response
from pendviz.steady._continuation import PolynomialLaw, continue_branch
from pendviz.steady._homotopy import PolynomialSystem, solve_many
from pendviz.steady._systems import _fitted_law
from tests.components import require
from tests.steady.test_continuation import _circle, _dlam, _jac


@pytest.fixture
def numpy_only(monkeypatch: pytest.MonkeyPatch) -> None:
    require("numba.pycc and a C compiler (the compiled steady-state kernels)", _native.kernels())
    monkeypatch.setattr(_native, "kernels", lambda: None)


def _fresh(monkeypatch: pytest.MonkeyPatch, look_again: float = 1.0):  # type: ignore[no-untyped-def]
    """The kernels' module as a new process finds it: not loaded, not looked for."""
    from pendviz.startup import CachedModule

    fresh = CachedModule(_native.NAME, _native.EXPORTS, _native.path, "pendviz.steady._native", look_again=look_again)
    monkeypatch.setattr(_native, "_module", lambda: fresh)
    return fresh


def _on_numpy(monkeypatch: pytest.MonkeyPatch, run):  # type: ignore[no-untyped-def]
    with monkeypatch.context() as m:
        m.setattr(_native, "kernels", lambda: None)
        return run()


def test_the_kernels_are_built_where_a_compiler_is() -> None:
    """The test session builds them (tests/conftest.py), as a machine's first run starts to."""
    require("numba.pycc and a C compiler (the compiled steady-state kernels)", _native.kernels())
    assert _native.path().exists()


def _duffing_system(sigma: float) -> PolynomialSystem:
    mu, alpha, F = 0.01, 0.1, 0.03
    k = 3 * alpha / 8
    exps = np.array([[1, 0], [0, 1], [2, 1], [0, 3], [3, 0], [1, 2], [0, 0]])
    coef = np.array([[-mu, -sigma, k, k, 0, 0, 0], [sigma, -mu, 0, 0, -k, -k, -F / 2]], dtype=complex)
    return PolynomialSystem(exps, coef)


def test_the_compiled_homotopy_finds_the_roots_numpy_finds(monkeypatch: pytest.MonkeyPatch) -> None:
    """Duffing's slow flow at five detunings (one root or three) and a dense random system of
    degrees (3, 3, 3) (27 roots): the same roots to 1e-10, the same counts of paths that went to
    infinity or failed."""
    require("the compiled steady-state kernels", _native.kernels())
    rng = np.random.default_rng(11)
    exps = np.array([e for e in np.ndindex(4, 4, 4) if sum(e) <= 3])
    dense = PolynomialSystem(exps, rng.normal(size=(3, len(exps))) + 1j * rng.normal(size=(3, len(exps))))
    for systems in ([_duffing_system(s) for s in (-0.05, 0.0, 0.03, 0.06, 0.1)], [dense]):
        compiled = solve_many(systems)
        reference = _on_numpy(monkeypatch, lambda s=systems: solve_many(s))
        for a, b in zip(compiled, reference):
            assert (len(a.roots), a.diverged, a.failed) == (len(b.roots), b.diverged, b.failed)
            apart = np.abs(a.roots[:, None, :] - b.roots[None, :, :]).max(axis=2)
            assert np.all(apart.min(axis=1) < 1e-10) and np.all(apart.min(axis=0) < 1e-10)
    assert sum(len(r.roots) for r in compiled) == 27


def _circle_law() -> PolynomialLaw:
    """x₀² + λ² − 1 = 0, x₁ − 0.3·x₀ = 0 as a polynomial law (about λ = 0)."""
    exps = np.array([[2, 0], [0, 0], [0, 1], [1, 0]], dtype=np.int64)
    coef = np.zeros((3, 2, 4))
    coef[0, 0, 0], coef[0, 0, 1], coef[2, 0, 1] = 1.0, -1.0, 1.0
    coef[0, 1, 2], coef[0, 1, 3] = 1.0, -0.3
    return PolynomialLaw(exps, coef, 0.0)


def _both(monkeypatch: pytest.MonkeyPatch, **kwargs):  # type: ignore[no-untyped-def]
    x0 = np.array([np.sqrt(1 - 0.81), 0.3 * np.sqrt(1 - 0.81)])
    t0 = tangent(_jac, _dlam, x0, -0.9, np.array([0.0, 0.0, 1.0]))

    def run() -> _continuation.Path:
        return continue_branch(_circle, _jac, _dlam, x0, -0.9, t0, (-2.0, 2.0), step=0.01, law=_circle_law(), **kwargs)

    return run(), _on_numpy(monkeypatch, run)


def _same(a: _continuation.Path, b: _continuation.Path, tol: float = 1e-12) -> None:
    assert (len(a.x), a.closed, a.truncated) == (len(b.x), b.closed, b.truncated)
    assert np.abs(np.array(a.x) - np.array(b.x)).max() < tol
    assert np.abs(np.array(a.lam) - np.array(b.lam)).max() < tol
    assert np.abs(np.array(a.tangents) - np.array(b.tangents)).max() < tol


def test_the_compiled_continuation_takes_the_same_steps_round_a_circle(monkeypatch: pytest.MonkeyPatch) -> None:
    """Round a closed curve through both of its turns in λ: the same points and tangents, closed;
    the same when its points come back three at a time (the buffer between calls, where Ctrl-C
    is seen); and cut at max_points, truncated, as the Python loop cuts it."""
    require("the compiled steady-state kernels", _native.kernels())
    compiled, reference = _both(monkeypatch)
    assert compiled.closed and len(compiled.x) > 50
    _same(compiled, reference)
    monkeypatch.setattr(_continuation, "BUFFER", 3)
    _same(_both(monkeypatch)[0], reference)
    short, short_reference = _both(monkeypatch, max_points=20)
    assert short.truncated and len(short.x) == 20
    _same(short, short_reference)


def test_the_compiled_fallback_tangent_is_the_svd_null_vector(monkeypatch: pytest.MonkeyPatch) -> None:
    """With every bordered tangent refused (LARGEST = 0), the compiled continuation takes its
    tangents from a QR factorization and the Python one from an SVD: the same vectors."""
    require("the compiled steady-state kernels", _native.kernels())
    monkeypatch.setattr(_continuation, "LARGEST", 0.0)
    _same(*_both(monkeypatch), tol=1e-10)


def test_a_slow_flows_law_reproduces_it_and_a_cubic_one_is_refused() -> None:
    """Duffing's slow flow in Ω: the fitted law's F, J and ∂F/∂λ equal the lambdified ones at
    random points to 1e-12; a coefficient cubic in λ has no quadratic law, nor one undefined at a
    probe (1/λ at λ = 0)."""
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import analysed_in_range
    from pendviz.steady._systems import slow_flow_system

    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    grid = np.linspace(0.95, 1.12, 20)
    result = asymptotic(analysed_in_range(model, "Omega", grid), resonances=["Omega ≈ ω[x]"], order=3)
    system = slow_flow_system(result, "Omega", 0.95, 1.12)
    law = system.law(0.95, 1.12)
    assert law is not None
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, lam = rng.normal(size=len(system.variables)), float(rng.uniform(0.9, 1.2))
        s = lam - law.lam
        c = law.coef[0] + s * law.coef[1] + s**2 * law.coef[2]
        mono = np.prod(x[None, :] ** law.exps, axis=1)
        assert np.abs(c @ mono - system.F(x, lam)).max() < 1e-12
        assert np.abs((law.coef[1] + 2 * s * law.coef[2]) @ mono - system.dlam(x, lam)).max() < 1e-12
    exps = np.array([[0]])
    assert _fitted_law(lambda lam: PolynomialSystem(exps, np.array([[lam**3 + 0j]])), 0.0, 1.0) is None
    assert _fitted_law(lambda lam: PolynomialSystem(exps, np.array([[1 / float(lam) + 0j]])), 0.0, 1.0) is None
    assert _fitted_law(lambda lam: PolynomialSystem(exps, np.array([[np.log(lam) + 0j]])), 0.0, 1.0) is None
    quadratic = _fitted_law(lambda lam: PolynomialSystem(exps, np.array([[2 - lam + lam**2 + 0j]])), 1.0, 2.0)
    assert quadratic is not None and np.allclose(quadratic.coef[:, 0, 0], [2.0, 1.0, 1.0])


def test_a_response_curve_is_the_same_on_either(monkeypatch: pytest.MonkeyPatch) -> None:
    """Duffing's primary resonance and its 1/3 subharmonic curve: the same branches (points to
    1e-9; a corrector stops at a residual of 1e-11, and the seeds' roots are refined apart), the
    same stability and the same folds."""
    require("the compiled steady-state kernels", _native.kernels())
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import analysed_in_range

    cases = [
        ({"mu": 0.01, "alpha": 0.1, "F": 0.03}, "Omega ≈ ω[x]", (0.95, 1.12), 2),
        ({"mu": 0.01, "F": 2.0, "Omega": 3.2}, "Omega ≈ 3·ω[x]", (2.9, 3.4), 1),
    ]
    for values, relation, (lo, hi), folds in cases:
        model = pendviz.load_model("duffing", **values)
        grid = np.linspace(lo, hi, 120)
        result = asymptotic(analysed_in_range(model, "Omega", grid), resonances=[relation], order=3)
        compiled = frequency_response(result, "Omega", grid, points=120)
        reference = _on_numpy(monkeypatch, lambda r=result, g=grid: frequency_response(r, "Omega", g, points=120))
        assert len(compiled.branches) == len(reference.branches) >= 1
        for a, b in zip(compiled.branches, reference.branches):
            assert a.kind == b.kind and np.array_equal(a.stable, b.stable)
            assert np.abs(a.values - b.values).max() < 1e-9 and np.abs(a.states - b.states).max() < 1e-9
        assert [(p.kind, round(p.value, 10)) for p in compiled.points] == [
            (p.kind, round(p.value, 10)) for p in reference.points
        ]
        assert len(compiled.folds) >= folds, relation


def test_no_kernels_where_ahead_of_time_modules_are_off(monkeypatch: pytest.MonkeyPatch) -> None:
    """``PENDVIZ_NO_BACKGROUND=aot``: the kernels are neither loaded nor built; numpy serves."""
    monkeypatch.setenv("PENDVIZ_NO_BACKGROUND", "handover,aot")
    fresh = _fresh(monkeypatch)
    assert _native.kernels() is None and not fresh.lock().exists()
    assert os.environ["PENDVIZ_NO_BACKGROUND"] == "handover,aot"


def test_the_compiled_null_direction_is_numpys(monkeypatch: pytest.MonkeyPatch) -> None:
    """continuation.null_direction with the compiled steady-state kernel and on numpy, of random
    5 × 6 matrices: the same unit vector oriented like ``previous``, by the bordered solve and,
    with it refused (largest = 0), by the fallback (QR compiled, SVD on numpy)."""
    kernels = _native.kernels()
    require("the compiled steady-state kernels", kernels)
    from pendviz.continuation import null_direction

    rng = np.random.default_rng(5)
    for _ in range(20):
        A, previous = rng.normal(size=(5, 6)), rng.normal(size=6)
        for largest in (1e8, 0.0):
            compiled = null_direction(A, previous, largest, kernels.null_vector)
            reference = null_direction(A, previous, largest)
            assert np.abs(compiled - reference).max() < 1e-12
            assert np.abs(A @ compiled).max() < 1e-12 and np.dot(compiled, previous) > 0


def test_a_machines_first_run_builds_them_in_the_background(
    tmp_path: os.PathLike[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """On an empty cache the first call finds no module, starts one background build (its lock
    held meanwhile, numpy serving), and a later call, once the build ended, loads the module."""
    import time

    from pendviz.startup import buildable

    require("numba.pycc and a C compiler", buildable())
    monkeypatch.setenv("PENDVIZ_CACHE_DIR", str(tmp_path))
    fresh = _fresh(monkeypatch, look_again=0.0)
    _native.path.cache_clear()
    try:
        assert _native.kernels() is None and fresh.lock().exists()
        assert str(_native.path()).startswith(str(tmp_path))
        deadline = time.monotonic() + 240
        while fresh.lock().exists() and time.monotonic() < deadline:
            time.sleep(0.5)
        module = _native.kernels()
        assert module is not None and _native.path().exists()
        assert not fresh.lock().exists()
    finally:
        _native.path.cache_clear()


def test_an_unwritable_cache_is_not_waited_for(tmp_path: os.PathLike[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """A cache the module cannot be written to (here a file where its folder would be): the
    first call starts no build and ensure() returns None at once instead of waiting for one."""
    import time
    from pathlib import Path

    blocked = Path(tmp_path) / "cache"
    blocked.write_text("not a folder")
    monkeypatch.setenv("PENDVIZ_CACHE_DIR", str(blocked))
    _fresh(monkeypatch)
    _native.path.cache_clear()
    try:
        assert _native.kernels() is None
        t0 = time.monotonic()
        assert _native.ensure(timeout=60) is None and time.monotonic() - t0 < 5
    finally:
        _native.path.cache_clear()
