"""The compiled path (numba kernels and integrators) against the Python path: the same
right-hand side, the same adaptive steps and trajectories, identical batches."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import pendviz
from pendviz.solve import _compiled
from tests.components import require

COMPILED_IDS = [
    "trbp",
    "triple-pendulum",
    "spring-pendulum",
    "rotating-spring-pendulum",
    "duffing",
    "series-springs-m1",
]


def _model(name: str) -> pendviz.Model:
    if name == "series-springs-m1":
        return pendviz.load_model("series-springs", m1=0.01)
    return pendviz.load_model(name, **({"f3": 0.05} if name == "trbp" else {}))


@pytest.fixture(autouse=True)
def _numba() -> None:
    require("numba", _compiled.available())


@pytest.mark.parametrize("name", COMPILED_IDS)
def test_compiled_rhs_equals_generated_python(name: str, rng: np.random.Generator) -> None:
    m = _model(name)
    for _ in range(50):
        y = rng.uniform(-1, 1, m.state_size) + m.default_initial_state()
        t = float(rng.uniform(0, 50))
        ref = m.rhs(t, y)
        assert np.max(np.abs(_compiled.rhs(m, t, y) - ref)) <= 1e-12 * max(1.0, np.max(np.abs(ref)))


@pytest.mark.parametrize("name", COMPILED_IDS)
def test_compiled_dop853_takes_scipys_steps(name: str) -> None:
    """Same number of evaluations as scipy's DOP853 and the same samples to rounding."""
    m = _model(name)
    T = 5 * 2 * np.pi / m.natural_frequencies().min()
    a = pendviz.simulate(m, t_end=T, dt=T / 200, rtol=1e-10, atol=1e-13, backend="compiled")
    b = pendviz.simulate(m, t_end=T, dt=T / 200, rtol=1e-10, atol=1e-13, backend="python")
    assert a.success and b.success
    np.testing.assert_array_equal(a.t, b.t)
    assert abs(a.nfev - b.nfev) <= 0.03 * b.nfev  # last-bit differences of sin/cos can flip a step decision
    assert np.max(np.abs(a.y - b.y)) < 1e-8


@pytest.mark.parametrize("name", ["trbp", "triple-pendulum", "duffing"])
def test_compiled_rk4_equals_python_rk4(name: str) -> None:
    m = _model(name)
    a = pendviz.simulate(m, t_end=7.05, dt=0.01, method="rk4", backend="compiled")
    b = pendviz.simulate(m, t_end=7.05, dt=0.01, method="rk4", backend="python")
    np.testing.assert_array_equal(a.t, b.t)
    assert np.max(np.abs(a.y - b.y)) < 1e-12


def test_solver_steps_output_matches_python() -> None:
    """Without t_eval or dt the samples are the solver's own steps, as with scipy (the error
    estimate is a difference of large stage sums, so summation order shows at ~1e-7 in h)."""
    m = _model("duffing")
    a = pendviz.simulate(m, t_end=20.0, backend="compiled")
    b = pendviz.simulate(m, t_end=20.0, backend="python")
    assert len(a) == len(b) and a.nfev == b.nfev
    np.testing.assert_allclose(a.t, b.t, rtol=1e-5)
    np.testing.assert_allclose(a.t[-1], 20.0)


def test_chunks_do_not_change_the_result() -> None:
    """A run streamed in small chunks equals the one-shot run, bit for bit."""
    from pendviz.solve import integrate

    m = _model("triple-pendulum")
    whole = pendviz.simulate(m, t_end=10.0, dt=0.01)
    chunks = list(integrate(m, t_end=10.0, dt=0.01, chunk_size=7))
    np.testing.assert_array_equal(np.concatenate([c.t for c in chunks]), whole.t)
    np.testing.assert_array_equal(np.concatenate([c.y for c in chunks]), whole.y)


def test_batch_equals_one_by_one() -> None:
    m = _model("trbp")
    sets = [{"sigma3": s, "f3": f} for s, f in zip(np.linspace(-0.3, 0.3, 6), np.linspace(0.01, 0.08, 6))]
    batch = pendviz.simulate_batch(m, t_end=60.0, dt=0.5, parameters=sets)
    assert np.all(batch.status == 0)
    for i, p in enumerate(sets):
        one = pendviz.simulate(m.with_parameters(**p), t_end=60.0, dt=0.5)
        np.testing.assert_array_equal(batch.y[i], one.y)
    states = [m.default_initial_state() * (1 + 0.1 * k) for k in range(4)]
    b2 = pendviz.simulate_batch(m, t_end=20.0, dt=0.5, y0=states)
    for i, y0 in enumerate(states):
        np.testing.assert_array_equal(b2.y[i], pendviz.simulate(m, t_end=20.0, dt=0.5, y0=y0).y)


def test_compiled_divergence_keeps_the_samples() -> None:
    m = pendviz.load_model("duffing", alpha=-1.0, F=1.0)
    a = pendviz.simulate(m, t_end=100.0, dt=0.01, backend="compiled")
    b = pendviz.simulate(m, t_end=100.0, dt=0.01, backend="python")
    assert a.status == b.status == pendviz.solve.FAILED
    assert "diverged" in a.message and len(a) == len(b)
    np.testing.assert_allclose(a.y, b.y, rtol=1e-9, atol=1e-9)


def test_without_numba_the_python_path_is_chosen() -> None:
    code = (
        "import pendviz; m = pendviz.load_model('duffing'); r = pendviz.simulate(m, t_end=1.0, dt=0.1); "
        "import sys; print(r.success, 'numba' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**os.environ, "PENDVIZ_NO_NUMBA": "1"},
        check=True,
    )
    assert out.stdout.split() == ["True", "False"]


@pytest.mark.parametrize("over", [{}, {"c1": 0.0, "c2": 0.0}], ids=["first-order junction", "algebraic junction"])
def test_massless_junction_compiled_equals_python(over: dict, rng: np.random.Generator) -> None:
    """The compiled junction kernel: same right-hand side, same motion to tolerance."""
    m = pendviz.load_model("series-springs", **over)
    for _ in range(20):
        y = m.default_initial_state() + np.concatenate([[0.0, 0.0], rng.uniform(-0.5, 0.5, 3)])
        y = m.project_state(0.0, y)
        ref = m.rhs(0.7, y)
        assert np.max(np.abs(_compiled.rhs(m, 0.7, y) - ref)) <= 1e-11 * max(1.0, np.max(np.abs(ref)))
    a = pendviz.simulate(m, t_end=3.0, dt=0.01, backend="compiled", rtol=1e-11, atol=1e-13)
    b = pendviz.simulate(m, t_end=3.0, dt=0.01, backend="python", rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(a.y - b.y)) < 1e-8


def test_junction_kernels_compile_only_the_path_the_parameters_need() -> None:
    """A damped junction's kernel module binds the damped right-hand side alone (the algebraic
    projection is never compiled); an undamped one, and a batch that undamps some rows, get both
    paths; the batch equals one-by-one runs (bit for bit; the algebraic rows to rounding, since
    ``simulate`` reports those samples re-projected onto the junction constraint)."""
    damped = pendviz.load_model("series-springs")
    undamped = damped.with_parameters(c1=0.0, c2=0.0)
    assert not damped.algebraic_junction and undamped.algebraic_junction
    assert _compiled.kernels(damped).rhs_into is _compiled.kernels(damped).damped_rhs_into
    assert _compiled.kernels(undamped).rhs_into is not _compiled.kernels(undamped).damped_rhs_into
    sets = [{}, {"c1": 0.0, "c2": 0.0}]
    batch = pendviz.simulate_batch(damped, t_end=2.0, dt=0.1, parameters=sets)
    for i, over in enumerate(sets):
        one = pendviz.simulate(damped.with_parameters(**over), t_end=2.0, dt=0.1, backend="compiled")
        assert batch.nfev[i] == one.nfev
        if over:
            np.testing.assert_allclose(batch.y[i], one.y, rtol=0, atol=1e-12)
        else:
            np.testing.assert_array_equal(batch.y[i], one.y)


@pytest.mark.parametrize("name", ["trbp", "rotating-spring-pendulum", "duffing"])
def test_compiled_rk45_takes_scipys_steps(name: str) -> None:
    m = _model(name)
    T = 3 * 2 * np.pi / m.natural_frequencies().min()
    a = pendviz.simulate(m, t_end=T, dt=T / 100, method="RK45", rtol=1e-9, atol=1e-12, backend="compiled")
    b = pendviz.simulate(m, t_end=T, dt=T / 100, method="RK45", rtol=1e-9, atol=1e-12, backend="python")
    assert abs(a.nfev - b.nfev) <= 0.03 * b.nfev
    assert np.max(np.abs(a.y - b.y)) < 1e-7


@pytest.mark.parametrize("name", COMPILED_IDS)
def test_generated_jacobian_equals_finite_differences(name: str, rng: np.random.Generator) -> None:
    """∂(dy/dt)/∂y from the generated kernel against central differences of the rhs."""
    m = _model(name)
    for _ in range(5):
        y = m.default_initial_state() + rng.uniform(-0.3, 0.3, m.state_size)
        t = float(rng.uniform(0, 10))
        J = m.jacobian(t, y)
        fd = np.empty_like(J)
        for j in range(m.state_size):
            e = np.zeros_like(y)
            e[j] = 1e-6 * max(1.0, abs(y[j]))
            fd[:, j] = (m.rhs(t, y + e) - m.rhs(t, y - e)) / (2 * e[j])
        assert np.max(np.abs(J - fd)) <= 1e-6 * max(1.0, np.max(np.abs(fd)))


def test_python_jacobian_equals_compiled(rng: np.random.Generator) -> None:
    """Without numba the same generated kernel text runs in Python."""
    m = _model("triple-pendulum")
    y = m.default_initial_state() + rng.uniform(-0.3, 0.3, 6)
    J = np.empty((6, 6))
    kernels = m.python_kernels()
    kernels["jac_into"](0.3, y, np.array(m._p + kernels["parameter_terms"](m._p)), J)
    np.testing.assert_allclose(J, _compiled.kernel_jacobian(m, 0.3, y), rtol=1e-12, atol=1e-12)


def test_section_crossings_of_a_harmonic_oscillator() -> None:
    """x crosses 0 upwards at t = 3π/2 + 2πk with x' = 1 for x'' = −x, x(0) = 1."""
    from pendviz.solve import section

    m = pendviz.load_model("duffing", mu=0.0, F=0.0, alpha=0.0)
    r = section(m, t_end=40.0, variable="x", value=0.0, direction=1, y0=[1.0, 0.0])
    expected = 1.5 * np.pi + 2 * np.pi * np.arange(len(r))
    assert len(r) == 6
    np.testing.assert_allclose(r.t, expected, rtol=1e-10)
    np.testing.assert_allclose(r.y[:, 1], 1.0, rtol=1e-9)
    both = section(m, t_end=40.0, variable="x", value=0.0, direction=0, y0=[1.0, 0.0])
    assert len(both) == 13


def test_stroboscopic_samples_at_the_forcing_period() -> None:
    from pendviz.solve import stroboscopic

    m = pendviz.load_model("duffing")
    T = 2 * np.pi / m.parameters["Omega"]
    r = stroboscopic(m, period=T, periods=50, skip=40)
    np.testing.assert_allclose(r.t, T * np.arange(40, 51))
    # after the transient the forced response repeats every period
    assert np.max(np.abs(np.diff(r.y, axis=0))) < 1e-3
