"""An orbit's excursion is half its peak-to-peak swing, its extrema refined between samples."""

from __future__ import annotations

import numpy as np

from pendviz.periodic._excursions import SAMPLES, half_swings


def _wave(t: np.ndarray, a: float, phi: float, c: float) -> np.ndarray:
    return a * np.cos(t - phi) + c + a / 5 * np.cos(2 * t)


def test_a_sampled_periodic_signals_half_swing_is_found_between_samples() -> None:
    """a·cos(θ − φ) + c + a/5·cos(2θ) sampled at SAMPLES points of its period, its extrema between
    samples (φ half a sample) and, for φ = 0, at the period's wrap: the half swing from the
    parabolas' vertices is within 1e-6·a of the exact one, and off the grid over 30 times closer
    than the plain sampled extremes."""
    theta = 2 * np.pi * np.arange(SAMPLES) / SAMPLES
    fine = np.linspace(0, 2 * np.pi, 400_001)
    for a, phi, c in ((1.0, 0.0, 0.0), (0.3, np.pi / SAMPLES, 2.0), (2.5, 1.7, -1.0)):
        exact = np.ptp(_wave(fine, a, phi, c)) / 2
        sampled = _wave(theta, a, phi, c)
        got = half_swings(sampled[None, :])[0]
        assert abs(got - exact) < 1e-6 * a, (a, phi, got, exact)
        if phi:
            assert abs(got - exact) < abs(np.ptp(sampled) / 2 - exact) / 30
    assert half_swings(np.full((1, SAMPLES), 3.0))[0] == 0.0  # a coordinate at rest
