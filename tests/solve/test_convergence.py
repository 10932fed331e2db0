"""Numerical convergence: tighter tolerances change the end state by < 1e-8, classical RK4 is
fourth order, and the small-junction-mass series-springs converges to the massless one at O(m1)."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz

# trbp's default f3 = 1 drives link 3 round and round; its motion is too sensitive for a
# tolerance comparison over ten periods, so the convergence checks use f3 = 0.05.
OVERRIDES = {"trbp": {"f3": 0.05}}


def _model(model_id: str) -> pendviz.Model:
    return pendviz.load_model(model_id, **OVERRIDES.get(model_id, {}))


def _slow_period(m: pendviz.Model) -> float:
    return 2 * np.pi / m.natural_frequencies().min()


def test_end_state_converges_with_tolerance(model_id: str) -> None:
    """Over ten periods of the slowest mode, rtol 1e-10 and 1e-12 agree to 1e-8."""
    m = _model(model_id)
    T = 10 * _slow_period(m)
    a = pendviz.simulate(m, t_end=T, rtol=1e-10, atol=1e-13, t_eval=[T])
    b = pendviz.simulate(m, t_end=T, rtol=1e-12, atol=1e-15, t_eval=[T])
    assert a.success and b.success
    assert np.max(np.abs(a.y[-1] - b.y[-1])) < 1e-8


def test_rk4_is_fourth_order(model_id: str) -> None:
    """Halving dt divides the RK4 error after one slow period by 16 (13..20)."""
    m = _model(model_id)
    P = _slow_period(m)
    ref = pendviz.simulate(m, t_end=P, rtol=1e-13, atol=1e-15, t_eval=[P]).y[-1]
    # series-springs' junction relaxes in (c1+c2)/(k1+k2) = 2.6 ms: RK4 needs dt well below it.
    n = 2000 if model_id == "series-springs" else 100
    errors = [np.max(np.abs(pendviz.simulate(m, t_end=P, dt=P / k, method="rk4").y[-1] - ref)) for k in (n, 2 * n)]
    assert 13 < errors[0] / errors[1] < 20, errors


def test_rk4_lands_exactly_on_t_end() -> None:
    """A t_end that is not a multiple of dt ends with a shorter last step at exactly t_end."""
    m = pendviz.load_model("duffing")
    r = pendviz.simulate(m, t_end=1.05, dt=0.1, method="rk4")
    assert r.t[-1] == 1.05
    np.testing.assert_allclose(np.diff(r.t)[:-1], 0.1, rtol=1e-12)


def test_small_junction_mass_converges_to_massless_junction() -> None:
    """series-springs with junction mass m1 → 0: the state at t = 2 s approaches the massless model's,
    the error halving with m1 (O(m1))."""
    massless = pendviz.load_model("series-springs")
    y0 = massless.default_initial_state()
    y0[3] = 0.2
    ref = pendviz.simulate(massless, t_end=2.0, y0=y0, rtol=1e-12, atol=1e-14, t_eval=[2.0]).y[-1]
    qd0 = massless.velocities(0.0, y0)
    errors = []
    for m1 in (4e-4, 2e-4, 1e-4):
        m = pendviz.load_model("series-springs", m1=m1)
        assert m.state_names == ("x1", "x2", "phi", "x1_dot", "x2_dot", "phi_dot")
        r = pendviz.simulate(
            m, t_end=2.0, y0=np.concatenate([y0[:3], qd0]), method="Radau", rtol=1e-10, atol=1e-13, t_eval=[2.0]
        )
        y = r.y[-1]
        reduced = np.array([y[0], y[1], y[2], y[3] + y[4], y[5]])
        errors.append(np.max(np.abs(reduced - ref)))
    assert errors[0] < 1e-3
    for big, small in zip(errors, errors[1:]):
        assert 1.8 < big / small < 2.2, errors


@pytest.mark.parametrize("method", ["RK45", "Radau", "LSODA"])
def test_other_scipy_methods_agree_with_dop853(method: str) -> None:
    """Every adaptive method gives the same motion to its tolerance."""
    m = pendviz.load_model("spring-pendulum")
    ref = pendviz.simulate(m, t_end=20.0, rtol=1e-12, atol=1e-14, t_eval=[20.0]).y[-1]
    r = pendviz.simulate(m, t_end=20.0, method=method, rtol=1e-9, atol=1e-12, t_eval=[20.0])
    assert r.success
    assert np.max(np.abs(r.y[-1] - ref)) < 1e-6
