"""Stability of a fixed point two ways: the eigenvalues of the Jacobian, and the Routh–Hurwitz
determinants of its characteristic polynomial det(sI − J) = s^n + c_1 s^(n−1) + … + c_n."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Stability:
    """Both verdicts on one fixed point.

    Attributes
    ----------
    eigenvalues : complex ndarray
        Of the Jacobian, 1/model time unit.
    stable_eigen : bool
        Every eigenvalue has a negative real part (beyond ``tol``).
    coefficients : ndarray
        c_1 … c_n of the characteristic polynomial.
    hurwitz : ndarray
        The Hurwitz determinants Δ_1 … Δ_n.
    stable_rh : bool
        Every c_k > 0 and every Δ_k > 0 (beyond ``tol``, relative).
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
    """Δ_1 … Δ_n of the monic polynomial s^n + c_1 s^(n−1) + … + c_n (``c`` = c_1 … c_n).

    Parameters
    ----------
    c : (n,) ndarray
        The coefficients c_1 … c_n.

    Returns
    -------
    (n,) ndarray
        The Hurwitz determinants Δ_1 … Δ_n (all positive: every root in the open left half-plane).
    """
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
    characteristic polynomial of J + tol·ρ·I, in double precision where every condition is clear
    by 1e-6 of its size, else in 60-digit arithmetic (:func:`stabilities` of one point).

    Parameters
    ----------
    J : (n, n) ndarray
        The slow flow's Jacobian at the fixed point.
    tol : float
        The relative margin: Re λ < −tol·ρ counts as stable.

    Returns
    -------
    Stability
        The eigenvalues and their verdict, the characteristic polynomial's coefficients, the
        Hurwitz determinants and their verdict.
    """
    J = np.asarray(J, dtype=float)
    return stabilities(J.reshape(1, *J.shape), tol)[0]


def stabilities(Js: np.ndarray, tol: float = 1e-10) -> list[Stability]:
    """:func:`stability` of each Jacobian of the stack ``Js`` (N, n, n) — the same verdicts, with
    the eigenvalues, the characteristic polynomials and the Hurwitz minors of all the points
    computed together (a branch's hundreds of points in one call each instead of one per point);
    only the points too close to call in floating point go one by one to 60 digits."""
    Js = np.asarray(Js, dtype=float)
    N, n = Js.shape[0], Js.shape[1]
    if N == 0:
        return []
    eig = np.linalg.eigvals(Js)
    rho = np.abs(eig).max(axis=1)
    rho = np.where(rho > 0, rho, 1.0)
    stable_eigen = np.all(eig.real < -tol * rho[:, None], axis=1)
    c = _monic_from_roots(eig)
    shifted = Js + (tol * rho)[:, None, None] * np.eye(n)
    scaled = _monic_from_roots(np.linalg.eigvals(shifted)) / rho[:, None] ** np.arange(1, n + 1)
    hz, _ = _minors(c)
    verdict_minors, sizes = _minors(scaled)
    margin = 1e-6
    low = (verdict_minors < -margin * sizes) | (scaled < -margin)
    unclear = (verdict_minors < margin * sizes) | (scaled < margin)
    out = []
    for i in range(N):
        if low[i].any():
            verdict = False
        elif not unclear[i].any():
            verdict = True
        else:  # too close to call in floating point: 60 digits
            verdict = _hurwitz_positive(_charpoly_mp(shifted[i]))
        out.append(Stability(eig[i], bool(stable_eigen[i]), c[i], hz[i], verdict))
    return out


def _monic_from_roots(r: np.ndarray) -> np.ndarray:
    """c_1 … c_n (real parts) of Π (s − r_k) for each row of roots (N, n), as ``np.poly``."""
    a = np.zeros((r.shape[0], r.shape[1] + 1), dtype=complex)
    a[:, 0] = 1.0
    for k in range(r.shape[1]):
        a[:, 1 : k + 2] = a[:, 1 : k + 2] - r[:, k : k + 1] * a[:, : k + 1]
    return np.real(a[:, 1:])


def _minors(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The leading principal minors Δ_1 … Δ_n of each row's Hurwitz matrix (N, n), and Hadamard's
    bound of each (the product of the minor's row norms)."""
    N, n = c.shape
    a = np.concatenate([np.ones((N, 1)), c, np.zeros((N, 1))], axis=1)
    i, j = np.meshgrid(np.arange(1, n + 1), np.arange(1, n + 1), indexing="ij")
    index = 2 * j - i
    H = np.where((index >= 0) & (index <= n), a[:, np.clip(index, 0, n + 1)], 0.0)
    minors = np.empty((N, n))
    sizes = np.empty((N, n))
    for k in range(1, n + 1):
        sub = H[:, :k, :k]
        minors[:, k - 1] = np.linalg.det(sub)
        size = np.prod(np.linalg.norm(sub, axis=2), axis=1)
        sizes[:, k - 1] = np.where(size > 0, size, 1.0)
    return minors, sizes
