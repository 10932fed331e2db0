"""Test functions along a continued branch: a special point lies between two consecutive points
where a test function changes sign (the tangent's λ component at a fold, det F_u at a branch point,
a multiplier's distance from the unit circle at a Neimark–Sacker point, and so on), located in
between by the function's linear interpolation (folds: :func:`._hermite.fold_between`)."""

from __future__ import annotations

import numpy as np


def sign_changes(values: np.ndarray) -> np.ndarray:
    """The intervals of a branch where a test function changes sign.

    Parameters
    ----------
    values : (points,) float array
        The test function at consecutive points of a branch.

    Returns
    -------
    (changes,) bool array of length points − 1
        True at k where values[k] and values[k + 1] have strictly opposite signs.
    """
    v = np.asarray(values, dtype=float)
    return v[:-1] * v[1:] < 0


def crossing(fa: float, fb: float) -> float:
    """Where the linear interpolant of a test function vanishes between two points.

    Parameters
    ----------
    fa, fb : float
        The function at the two points (of opposite signs).

    Returns
    -------
    float
        The fraction σ ∈ [0, 1] of the way from the first point (0.5 where fa = fb).
    """
    return fa / (fa - fb) if fa != fb else 0.5
