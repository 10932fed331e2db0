"""``load_model(id, truncate=3)``: the cubic truncation the papers integrate. Its mass matrix and
forcing are the Taylor polynomials of the full ones about the equilibrium: the differences fall as
the fourth power of the deviation (forcing) and the third (mass matrix)."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz import InputError

SEEDS = ["trbp", "triple-pendulum", "series-springs", "spring-pendulum", "rotating-spring-pendulum", "elastic-pendulum"]


@pytest.mark.parametrize("model_id", SEEDS)
def test_truncation_is_the_taylor_polynomial(model_id: str) -> None:
    full = pendviz.load_model(model_id)
    cubic = pendviz.load_model(model_id, truncate=3)
    assert "truncated to order 3" in cubic.title and cubic.metadata["truncate"] == 3
    q0 = full.equilibrium()
    np.testing.assert_allclose(cubic.equilibrium(), q0, atol=1e-10)
    rng = np.random.default_rng(7)
    d, v = rng.normal(size=full.n), rng.normal(size=full.n)
    f_err, m_err = [], []
    for eps in (0.04, 0.02):
        q, qd = q0 + eps * d, eps * v
        f_err.append(np.abs(cubic.forcing(0.3, q, qd) - full.forcing(0.3, q, qd)).max())
        m_err.append(np.abs(cubic.mass_matrix(0.3, q) - full.mass_matrix(0.3, q)).max())
    assert f_err[0] / f_err[1] > 12, f_err  # O(eps^4): 16 per halving
    assert m_err[0] <= 1e-14 or m_err[0] / m_err[1] > 6, m_err  # O(eps^3): 8 per halving
    assert np.allclose(cubic.natural_frequencies(), full.natural_frequencies(), rtol=1e-9)


def test_truncated_model_keeps_its_parameters_and_variant() -> None:
    """with_parameters on the variant rebuilds the same truncation at the new values."""
    cubic = pendviz.load_model("elastic-pendulum", truncate=3)
    other = cubic.with_parameters(k=40.0)
    assert other.metadata["truncate"] == 3
    assert other.derived["q0_u"] == pytest.approx(9.81 / 40.0)
    assert other.natural_frequencies()[1] == pytest.approx(np.sqrt(40.0), rel=1e-9)


def test_truncated_duffing_is_the_duffing_oscillator() -> None:
    """A system already cubic is its own truncation."""
    full, cubic = pendviz.load_model("duffing", alpha2=0.2), pendviz.load_model("duffing", alpha2=0.2, truncate=3)
    for x, v, t in ((0.7, -0.3, 1.1), (-2.0, 1.5, 4.0)):
        assert cubic.acceleration(t, [x], [v]) == pytest.approx(full.acceleration(t, [x], [v]), rel=1e-13)


@pytest.mark.parametrize("bad", [1, 7, "3", 2.5, True])
def test_bad_truncation_order(bad) -> None:
    with pytest.raises(InputError, match="truncate="):
        pendviz.load_model("trbp", truncate=bad)
