"""Stability of a fixed point two ways: the eigenvalues of the Jacobian, and the Routh–Hurwitz
determinants of its characteristic polynomial det(sI − J) = s^n + c_1 s^(n−1) + … + c_n."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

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


def hurwitz_rows(c: list, one: Any = 1.0, zero: Any = 0.0) -> list[list[Any]]:  # type: ignore[type-arg]
    """The Hurwitz matrix of s^n + c_1 s^(n−1) + … + c_n, entry (i, j) = a_{2j−i} (1-based, a_0 = 1),
    as rows of whatever number type ``c`` holds (floats, mpmath)."""
    n = len(c)
    a = [one] + list(c)
    return [[a[2 * (j + 1) - (i + 1)] if 0 <= 2 * (j + 1) - (i + 1) <= n else zero for j in range(n)] for i in range(n)]


def hurwitz_determinants(c: np.ndarray) -> np.ndarray:
    """Δ_1 … Δ_n of the monic polynomial s^n + c_1 s^(n−1) + … + c_n (``c`` = c_1 … c_n)."""
    H = np.array(hurwitz_rows([float(x) for x in c]))
    return np.array([np.linalg.det(H[:k, :k]) for k in range(1, len(c) + 1)])


def _charpoly_mp(A: np.ndarray, dps: int = 60) -> list:  # type: ignore[type-arg]
    """c_1 … c_n of det(sI − A) by Faddeev–LeVerrier in ``dps``-digit arithmetic (exact enough for
    lightly damped systems, whose Hurwitz determinants are tiny differences of large terms)."""
    import mpmath

    with mpmath.workdps(dps):
        n = A.shape[0]
        M = mpmath.matrix([[mpmath.mpf(float(v)) for v in row] for row in A])
        I = mpmath.eye(n)
        Mk = mpmath.eye(n)
        c = []
        for k in range(1, n + 1):
            AM = M * Mk
            ck = -sum(AM[i, i] for i in range(n)) / k
            c.append(ck)
            Mk = AM + ck * I
        return c


def _hurwitz_positive(c: list) -> bool:  # type: ignore[type-arg]
    import mpmath

    with mpmath.workdps(60):
        if any(ck <= 0 for ck in c):
            return False
        H = mpmath.matrix(hurwitz_rows(c, mpmath.mpf(1), mpmath.mpf(0)))
        return all(mpmath.det(H[:k, :k]) > 0 for k in range(1, len(c) + 1))


def stability(J: np.ndarray, tol: float = 1e-10) -> Stability:
    """Eigenvalue and Routh–Hurwitz stability of a fixed point with Jacobian ``J``.

    Both answer the same question — do all eigenvalues satisfy Re λ < −tol·ρ (ρ the spectral
    radius)? — the first from the eigenvalues, the second from the Routh–Hurwitz conditions on the
    characteristic polynomial of J + tol·ρ·I, computed in 60-digit arithmetic.
    """
    J = np.asarray(J, dtype=float)
    eig = np.linalg.eigvals(J)
    rho = float(np.abs(eig).max()) or 1.0
    stable_eigen = bool(np.all(eig.real < -tol * rho))
    c = np.real(np.poly(J))[1:]
    hz = hurwitz_determinants(c)
    A = J + tol * rho * np.eye(len(J))
    verdict = _float_verdict(A, rho)
    if verdict is None:  # too close to call in floating point: 60 digits
        verdict = _hurwitz_positive(_charpoly_mp(A))
    return Stability(eig, stable_eigen, c, hz, verdict)


def _float_verdict(A: np.ndarray, rho: float, margin: float = 1e-6) -> bool | None:
    """Routh–Hurwitz in double precision on the polynomial of s/ρ, when every condition is clear
    by ``margin`` relative to its size (else None)."""
    n = len(A)
    c = np.real(np.poly(A))[1:] / rho ** np.arange(1, n + 1)
    H = np.array(hurwitz_rows([float(x) for x in c]))
    clear = True
    for k in range(1, n + 1):
        sub = H[:k, :k]
        d = np.linalg.det(sub)
        size = float(np.prod(np.linalg.norm(sub, axis=1))) or 1.0  # Hadamard's bound
        if d < -margin * size or c[k - 1] < -margin:
            return False
        if d < margin * size or c[k - 1] < margin:
            clear = False
    return True if clear else None
