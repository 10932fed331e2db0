"""The continuation's tangents, from the bordered system it already has, are the null vectors of
[F_x F_λ] an SVD gives (a circle's, through both of its turns in λ)."""

from __future__ import annotations

import numpy as np

from pendviz.continuation import tangent
from pendviz.steady._continuation import continue_branch


def _circle(x: np.ndarray, lam: float) -> np.ndarray:
    return np.array([x[0] ** 2 + lam**2 - 1.0, x[1] - 0.3 * x[0]])


def _jac(x: np.ndarray, lam: float) -> np.ndarray:
    return np.array([[2 * x[0], 0.0], [-0.3, 1.0]])


def _dlam(x: np.ndarray, lam: float) -> np.ndarray:
    return np.array([2 * lam, 0.0])


def test_the_tangents_are_the_null_vectors_through_the_folds() -> None:
    x0 = np.array([np.sqrt(1 - 0.81), 0.3 * np.sqrt(1 - 0.81)])
    t0 = tangent(_jac, _dlam, x0, -0.9, np.array([0.0, 0.0, 1.0]))
    path = continue_branch(_circle, _jac, _dlam, x0, -0.9, t0, (-2.0, 2.0), step=0.01)
    assert path.closed and len(path.x) > 50
    for x, lam, t in zip(path.x, path.lam, path.tangents):
        svd = tangent(_jac, _dlam, x, lam, t)
        assert np.max(np.abs(t - svd)) < 1e-9
        assert abs(np.linalg.norm(t) - 1.0) < 1e-12
    turns = int(np.sum(np.diff(np.sign([t[-1] for t in path.tangents[:-1]])) != 0))
    assert turns == 2  # round the circle: λ turns back at +1 and at -1
