"""simulate's promises: output grids, result arrays, partial results with a message on
divergence, and clear errors for bad arguments."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz.solve import FAILED


def test_result_arrays_and_grid() -> None:
    """t, y, q, qd are float64 arrays on the requested grid; q and qd split y."""
    m = pendviz.load_model("triple-pendulum")
    r = pendviz.simulate(m, t_end=2.0, dt=0.25)
    np.testing.assert_allclose(r.t, np.arange(9) * 0.25)
    for a in (r.t, r.y, r.q, r.qd):
        assert a.dtype == np.float64
    assert r.y.shape == (9, 6) and r.q.shape == (9, 3)
    np.testing.assert_array_equal(r.q, r.y[:, :3])
    np.testing.assert_array_equal(r.qd, r.y[:, 3:])
    assert r.nfev > 0 and r.success and r.names == m.state_names
    np.testing.assert_array_equal(r.y[0], m.default_initial_state())


def test_t_eval_and_solver_steps() -> None:
    """t_eval is honoured; with neither t_eval nor dt the samples are the solver's steps."""
    m = pendviz.load_model("duffing")
    r = pendviz.simulate(m, t_end=3.0, t_eval=[0.5, 1.0, 3.0])
    np.testing.assert_array_equal(r.t, [0.5, 1.0, 3.0])
    s = pendviz.simulate(m, t_end=3.0)
    assert s.t[0] == 0.0 and s.t[-1] == 3.0 and np.all(np.diff(s.t) > 0)


def test_series_springs_velocities_follow_the_junction() -> None:
    """For the massless junction, qd holds (x1', x2', φ') computed from the state, x1' + x2' = s'."""
    m = pendviz.load_model("series-springs")
    r = pendviz.simulate(m, t_end=1.0, dt=0.1)
    np.testing.assert_allclose(r.qd[:, 0] + r.qd[:, 1], r.y[:, 3], atol=1e-12)
    np.testing.assert_allclose(r.qd[:, 2], r.y[:, 4])
    with pytest.raises(TypeError, match="rhs"):
        m.acceleration(0.0, [0, 0, 0], [0, 0, 0])


def test_diverging_run_returns_what_it_computed() -> None:
    """A softening Duffing oscillator escapes to infinity: the run stops, keeps every sample up to
    the escape and names the time."""
    m = pendviz.load_model("duffing", alpha=-1.0, F=1.0)
    r = pendviz.simulate(m, t_end=100.0, dt=0.01)
    assert r.status == FAILED
    assert "t = " in r.message
    t_stop = float(r.message.split("t = ")[1].split()[0].rstrip(":"))
    assert 0 < r.t[-1] <= t_stop < 100.0
    assert np.all(np.isfinite(r.y))
    assert len(r) > 10


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"t_end": -1.0}, "t_end"),
        ({"t_end": float("nan")}, "t_end"),
        ({"t_end": 1.0, "method": "Euler"}, "unknown method"),
        ({"t_end": 1.0, "method": "rk4"}, "needs a step"),
        ({"t_end": 1.0, "dt": 0.0}, "dt"),
        ({"t_end": 1.0, "rtol": -1.0}, "rtol"),
        ({"t_end": 1.0, "y0": [1.0]}, "needs 6"),
        ({"t_end": 1.0, "y0": [1.0, 2, 3, 4, 5, float("inf")]}, "not finite"),
        ({"t_end": 1.0, "t_eval": [0.5, 0.2]}, "increasing"),
    ],
)
def test_bad_arguments_raise_input_error(kwargs: dict, match: str) -> None:
    """Each bad argument gets an InputError that names it."""
    m = pendviz.load_model("trbp")
    with pytest.raises(pendviz.InputError, match=match):
        pendviz.simulate(m, **kwargs)
