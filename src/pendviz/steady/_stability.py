"""Stability of a fixed point two ways: the eigenvalues of the Jacobian, and the Routh–Hurwitz
determinants of its characteristic polynomial det(sI − J) = s^n + c_1 s^(n−1) + … + c_n."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Stability:
    """Both verdicts on one fixed point.

    Attributes:
        eigenvalues: of the Jacobian.
        stable_eigen: every eigenvalue has a negative real part (beyond ``tol``).
        coefficients: c_1 … c_n of the characteristic polynomial.
        hurwitz: the Hurwitz determinants Δ_1 … Δ_n.
        stable_rh: every c_k > 0 and every Δ_k > 0 (beyond ``tol``, relative).
    """

    eigenvalues: np.ndarray
    stable_eigen: bool
    coefficients: np.ndarray
    hurwitz: np.ndarray
    stable_rh: bool

    @property
    def agree(self) -> bool:
        return self.stable_eigen == self.stable_rh


def hurwitz_determinants(c: np.ndarray) -> np.ndarray:
    """Δ_1 … Δ_n of the monic polynomial s^n + c_1 s^(n−1) + … + c_n (``c`` = c_1 … c_n)."""
    n = len(c)
    a = np.concatenate([[1.0], c])  # a_0 = 1, a_k = c_k

    def coef(k: int) -> float:
        return float(a[k]) if 0 <= k <= n else 0.0

    H = np.array([[coef(2 * (j + 1) - (i + 1)) for j in range(n)] for i in range(n)])
    return np.array([np.linalg.det(H[:k, :k]) for k in range(1, n + 1)])


def stability(J: np.ndarray, tol: float = 1e-10) -> Stability:
    """Eigenvalue and Routh–Hurwitz stability of a fixed point with Jacobian ``J``."""
    J = np.asarray(J, dtype=float)
    eig = np.linalg.eigvals(J)
    scale = max(1.0, float(np.abs(J).max()))
    stable_eigen = bool(np.all(eig.real < -tol * scale))
    c = np.real(np.poly(J))[1:]
    hz = hurwitz_determinants(c)
    # each Δ_k scales like scale^(k(k+1)/2) and each c_k like scale^k
    c_ok = all(ck > tol * scale**k for k, ck in enumerate(c, start=1))
    h_ok = all(d > tol * scale ** (k * (k + 1) // 2) for k, d in enumerate(hz, start=1))
    return Stability(eig, stable_eigen, c, hz, bool(c_ok and h_ok))
