"""The slow flow alone (Asymptotic.modulation) is the one the approximate motion is built on: the
same amplitudes and phases, matched to the same initial state."""

from __future__ import annotations

import numpy as np

import pendviz
from pendviz.asymptotics import asymptotic


def test_modulation_is_the_approximate_motions_slow_flow() -> None:
    res = asymptotic(pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02), resonances=["Omega ≈ ω[x]"])
    t = np.linspace(0.0, 300.0, 601)
    y0 = [0.3, 0.0]
    A = res.modulation(t, y0)
    approx = res.approximate(t, y0)
    assert A.shape == (len(t), 1)
    assert np.allclose(2 * np.abs(A), approx.extra["amplitudes"], rtol=0, atol=1e-15)
    assert np.allclose(np.angle(A), approx.extra["phases"], rtol=0, atol=1e-15)
    # a forced, damped Duffing oscillator's amplitude does move in time from a state off the steady one
    assert np.ptp(2 * np.abs(A[:, 0])) > 1e-3
