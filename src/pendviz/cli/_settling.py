"""How long steady states and periodic orbits take to settle, in words for the commands' summaries:
the slowest stable point of a curve where its e-folding time passes :data:`SLOW_PERIODS` forcing
periods (a simulation from elsewhere reaches it only after several of those), and the neutral
points (a margin indistinguishable from zero: not called stable)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

SLOW_PERIODS = 100.0
"""An e-folding time beyond this many forcing periods is reported as slow."""


def settling_lines(
    vary: str,
    values: np.ndarray,
    decay: np.ndarray,
    stable: np.ndarray,
    neutral: np.ndarray,
    period_at: Callable[[float], float | None],
    time_unit: str,
) -> list[str]:
    """The summary's lines on settling (none where every stable point settles quickly).

    Parameters
    ----------
    vary : str
        The varied parameter.
    values, decay, stable, neutral : (N,) arrays
        Every point of the curve: its value, decay rate (1/model time unit), stability, neutrality.
    period_at : callable(value) → float or None
        The forcing period at a value (None where the model is unforced there).
    time_unit : str
        The model's time unit.
    """
    unit = "" if time_unit in ("", "dimensionless") else f" {time_unit}"
    lines = []
    ok = stable & ~neutral & np.isfinite(decay) & (decay > 0)
    if ok.any():
        k = int(np.flatnonzero(ok)[np.argmin(decay[ok])])
        tau = 1.0 / float(decay[k])
        period = period_at(float(values[k]))
        periods = tau / period if period else math.inf
        if periods > SLOW_PERIODS:
            rate = f"1/{time_unit}" if unit else "per time unit"
            lines.append(
                f"  slowest stable state at {vary} = {values[k]:.6g}: decay rate {decay[k]:.3g} {rate}, "
                f"e-folding time {tau:.4g}{unit}"
                + (f" = {periods:,.0f} forcing periods" if math.isfinite(periods) else "")
                + ": a run from elsewhere settles there only after several times that"
            )
    if neutral.any():
        lines.append(
            f"  {int(neutral.sum())} neutral point(s): a decay rate indistinguishable from zero, neither stable nor "
            "unstable to the tests' precision (reported as not stable)"
        )
    return lines
