"""Where a continued curve turns between two of its points: the cubic Hermite interpolant λ(σ),
σ ∈ [0, 1], through λ0, λ1 with end slopes m0, m1 (dλ/dσ, i.e. the tangents' λ components times
the chord length), and its stationary point — a fold located to third order in the step."""

from __future__ import annotations

import numpy as np


def hermite_turn(p0: float, p1: float, m0: float, m1: float) -> float:
    """Where the cubic Hermite λ(σ) through two points is stationary.

    Parameters
    ----------
    p0, p1 : float
        λ at σ = 0 and σ = 1.
    m0, m1 : float
        dλ/dσ there.

    Returns
    -------
    float
        σ in [0, 1] of the stationary point nearest the middle (0.5 where there is none).
    """
    c2 = 3 * (p1 - p0) - 2 * m0 - m1
    c3 = 2 * (p0 - p1) + m0 + m1
    roots = np.roots([3 * c3, 2 * c2, m0]) if abs(c3) > 1e-300 else np.roots([2 * c2, m0])
    real = [float(r.real) for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and -1e-9 <= r.real <= 1 + 1e-9]
    return min(real, key=lambda r: abs(r - 0.5)) if real else 0.5


def hermite_value(p0: float, p1: float, m0: float, m1: float, sigma: float) -> float:
    """The cubic Hermite interpolant through two points.

    Parameters
    ----------
    p0, p1, m0, m1 : float
        As :func:`hermite_turn`.
    sigma : float
        Where, in [0, 1].

    Returns
    -------
    float
        λ(σ).
    """
    h00 = 2 * sigma**3 - 3 * sigma**2 + 1
    h10 = sigma**3 - 2 * sigma**2 + sigma
    h01 = -2 * sigma**3 + 3 * sigma**2
    h11 = sigma**3 - sigma**2
    return float(h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1)


def fold_between(p0: float, p1: float, m0: float, m1: float) -> tuple[float, float]:
    """Where a branch turns back in λ between two points.

    Parameters
    ----------
    p0, p1 : float
        λ at the two points.
    m0, m1 : float
        dλ/dσ at them: each tangent's λ component times the chord between the points.

    Returns
    -------
    (float, float)
        (σ, λ) of the fold: the fraction of the chord and the parameter value, from the stationary
        point of the cubic Hermite λ(σ) (located to third order in the step).
    """
    sigma = hermite_turn(p0, p1, m0, m1)
    return sigma, hermite_value(p0, p1, m0, m1, sigma)
