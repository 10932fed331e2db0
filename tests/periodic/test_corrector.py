"""The continuation's compiled corrector: the same orbits, in the same Newton iterations, as the
Python corrector it replaces, wherever its law of the parameters holds; the Python corrector where
it does not."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz.periodic._branch import Tracer
from pendviz.periodic._shooting import initial_steps


def _tracer(model: pendviz.Model, vary: str, lo: float, hi: float, compiled: bool) -> Tracer:
    steps = 2 * initial_steps(model.with_parameters(**{vary: lo}), 1)
    tracer = Tracer(model, vary, lo, hi, 1, steps, 1.0, 0.02, 0.04, 400)
    if not compiled:
        tracer._compiled = [None]
    return tracer


CASES = [
    ("duffing", {"mu": 0.01, "alpha": 0.1, "F": 0.03}, "Omega", (0.95, 1.12), np.array([0.3, 0.0])),
    ("duffing", {"mu": 0.01, "alpha": 0.1, "F": 0.03, "Omega": 1.05}, "omega0", (0.95, 1.1), np.array([0.3, 0.0])),
    ("elastic-pendulum", {"F": 0.05}, "Omega", (5.2, 5.6), np.zeros(4)),
]


@pytest.mark.parametrize(("model_id", "values", "vary", "bounds", "guess"), CASES)
def test_the_compiled_corrector_traces_the_python_correctors_branch(model_id, values, vary, bounds, guess) -> None:
    """A frequency (1/T affine in it), a stiffness ω₀ (ω₀² in the equations: the quadratic law) and
    the 2:1 pendulum's forcing frequency: the compiled corrector is used, and the branch it traces
    has the Python corrector's points to 1e-9, in the same iterations per point."""
    model = pendviz.load_model(model_id, **values)
    branches = {}
    for compiled in (True, False):
        tracer = _tracer(model, vary, *bounds, compiled)
        seed = tracer.start(guess, bounds[0])
        assert seed is not None
        branches[compiled] = tracer.both_ways(seed)
        assert (tracer._corrector() is not None) is compiled
    fast, slow = branches[True], branches[False]
    assert len(fast) == len(slow) > 10
    for a, b in zip(fast, slow):
        assert abs(a.value - b.value) < 1e-9
        assert np.max(np.abs(a.state - b.state)) < 1e-9
        assert np.max(np.abs(np.sort_complex(a.multipliers) - np.sort_complex(b.multipliers))) < 1e-8


def test_a_parameter_outside_the_law_runs_the_python_corrector() -> None:
    """trbp's N2 enters its kernels through ω₂ = N1/N2: no quadratic in N2 fits it, so the Python
    corrector runs, and still finds the orbit."""
    model = pendviz.load_model("trbp", f1=0, f2=0, f3=0.0005)
    tracer = _tracer(model, "N2", 0.03570, 0.03572, True)
    assert tracer._corrector() is None
    assert tracer.start(np.zeros(6), 0.0357) is not None


def test_the_compiled_corrector_stops_where_the_model_refuses_the_value() -> None:
    """A corrector step that ends on a frequency the model does not allow (Ω ≤ 0 here, reached
    from a range at the bound) is a failed step, not an orbit at a refused value."""
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    tracer = _tracer(model, "Omega", 1e-3, 0.2, True)
    Z0 = np.array([0.3, 0.0, 1e-3]) * tracer.weights
    direction = np.array([0.0, 0.0, -1.0])
    assert tracer.correct(Z0 + np.array([0.0, 0.0, -0.05]), direction) is None


def test_a_long_compiled_call_is_left_to_the_python_corrector() -> None:
    """Ctrl-C is seen between compiled calls: where one call of the compiled corrector (up to 12
    Newton iterations) would integrate more than its budget, the Python corrector runs, which
    returns after each integration."""
    from pendviz.periodic._corrector import MAX_WORK

    model = pendviz.load_model("trbp", f1=0, f2=0, f3=0.0005)
    steps = 2 * MAX_WORK // model.state_size**2
    tracer = Tracer(model, "sigma3", -0.04, 0.03, 1, steps, 1.0, 0.02, 0.04, 400)
    assert tracer._corrector() is None
    assert _tracer(model, "sigma3", -0.04, 0.03, True)._corrector() is not None
