"""Lyapunov exponents from the variational equations, and Poincaré maps."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz.chaos import lyapunov
from pendviz.models.triple_pendulum import CHAOTIC
from pendviz.solve import stroboscopic


def test_damped_unforced_oscillator_contracts_at_the_damping_rate():
    """x'' + 2μx' + x = 0: both exponents are −μ (underdamped: Re of the eigenvalues)."""
    L = lyapunov(pendviz.load_model("duffing", mu=0.05, F=0.0, alpha=0.0), t_end=200, count=2)
    assert L.exponents == pytest.approx([-0.05, -0.05], abs=3e-3)


def test_periodic_undamped_forced_response_has_zero_exponents():
    """An undamped forced linear oscillator (periodic, not chaotic): exponents ≈ 0."""
    L = lyapunov(pendviz.load_model("duffing", mu=0.0, alpha=0.0, F=0.1, Omega=0.7), t_end=300, count=2)
    assert np.abs(L.exponents).max() < 1e-3


def test_ueda_oscillator_is_chaotic_and_contracts_volume_at_2mu():
    """Ueda's x'' + 0.05x' + x³ = 7.5 cos t (ω₀ → 0): λ₁ ≈ 0.1 > 0 and λ₁ + λ₂ = −2μ = −0.05."""
    model = pendviz.load_model("duffing", mu=0.025, omega0=1e-3, alpha=1.0, F=7.5, Omega=1.0)
    for steps in (200, 400):
        L = lyapunov(model, t_end=500, t_transient=100, count=2, steps=steps)
        assert 0.05 < L.largest < 0.15
        assert L.exponents.sum() == pytest.approx(-0.05, abs=1e-3)


def test_shipped_triple_pendulum_set_is_chaotic_robustly():
    """pendviz's chaotic triple-pendulum set: λ₁ > 0 at two step sizes, converged within 0.02."""
    model = pendviz.load_model("triple-pendulum", **CHAOTIC)
    for steps in (100, 200):
        L = lyapunov(model, t_end=200, t_transient=20, steps=steps)
        assert L.largest > 0.05 and L.convergence < 0.02


def test_poincare_map_of_a_periodic_response_is_one_point():
    """A damped forced Duffing oscillator at small forcing settles on the forcing period: after
    the transient the stroboscopic map is one point."""
    model = pendviz.load_model("duffing", mu=0.1, alpha=0.1, F=0.05, Omega=1.2)
    period = 2 * np.pi / 1.2
    run = stroboscopic(model, period=period, periods=240, skip=200)
    assert np.ptp(run.y, axis=0).max() < 1e-7
