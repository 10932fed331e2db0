"""Poincaré sections and stroboscopic maps report their progress (the CLI's bar: `poincare` ran
silent for up to a minute): increasing times up to the end, and the same points as without."""

from __future__ import annotations

import math

import numpy as np

import pendviz
from pendviz.solve import section, stroboscopic


def test_stroboscopic_progress_reaches_the_end_and_changes_nothing() -> None:
    m = pendviz.load_model("duffing")
    period = 2 * math.pi / m.parameters["Omega"]
    seen: list[float] = []
    with_bar = stroboscopic(m, period=period, periods=200, skip=50, progress=seen.append)
    plain = stroboscopic(m, period=period, periods=200, skip=50)
    assert len(seen) >= 5 and np.all(np.diff(seen) > 0) and math.isclose(seen[-1], 200 * period)
    np.testing.assert_allclose(with_bar.y, plain.y, rtol=0, atol=1e-12)


def test_section_progress_reaches_the_end() -> None:
    m = pendviz.load_model("duffing")
    seen: list[float] = []
    run = section(m, t_end=2000.0, variable="x_dot", direction=-1, progress=seen.append)
    assert run.success and seen and np.all(np.diff(seen) >= 0) and math.isclose(seen[-1], 2000.0)
