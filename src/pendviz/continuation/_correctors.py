"""Newton correctors for a problem F(u, λ) = 0 given as callables (F, F_u, F_λ): at fixed λ, and
with (u, λ) held on a hyperplane (pseudo-arclength), with the tangents of the null space of
[F_u F_λ] by an SVD (a start, a branch point's second direction)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._linalg import solve_small

Fun = Callable[[np.ndarray, float], np.ndarray]
"""F(u, λ) → (n,) residual; its derivatives F_u (n, n) and F_λ (n,) have the same signature."""


def newton(F: Fun, J: Fun, x: np.ndarray, lam: float, *, tol: float = 1e-12, iters: int = 40) -> np.ndarray | None:
    """A solution of F(·, λ) = 0 near a guess, λ held fixed.

    Parameters
    ----------
    F, J : callables (u, λ) → array
        The residual (n,) and its Jacobian F_u (n, n).
    x : (n,) float array
        The guess.
    lam : float
        λ.
    tol : float
        The residual (max norm) or relative step at which it has converged.
    iters : int
        The most Newton steps.

    Returns
    -------
    (n,) float array or None
        The solution, or None where Newton fails.
    """
    x = np.array(x, dtype=float)
    for _ in range(iters):
        f = F(x, lam)
        if not np.all(np.isfinite(f)):
            return None
        if np.abs(f).max() < tol:
            return x
        try:
            dx = np.linalg.solve(J(x, lam), -f)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J(x, lam), -f, rcond=None)[0]
        x = x + dx
        if np.abs(dx).max() < tol * (1 + np.abs(x).max()):
            return x
    return x if np.abs(F(x, lam)).max() < 1e3 * tol else None


def augmented(J: Fun, dlam: Fun, x: np.ndarray, lam: float) -> np.ndarray:
    """The matrix whose null vector is the branch's tangent.

    Parameters
    ----------
    J, dlam : callables (u, λ) → array
        F_u (n, n) and F_λ (n,).
    x : (n,) float array
    lam : float

    Returns
    -------
    (n, n + 1) float array
        [F_u F_λ] at (x, λ).
    """
    return np.column_stack([J(x, lam), dlam(x, lam)])


def tangent(J: Fun, dlam: Fun, x: np.ndarray, lam: float, previous: np.ndarray | None) -> np.ndarray:
    """The unit tangent of the branch at (x, λ) by an SVD, oriented like ``previous`` (if given).

    Parameters
    ----------
    J, dlam : callables (u, λ) → array
        F_u (n, n) and F_λ (n,).
    x : (n,) float array
    lam : float
    previous : (n + 1,) float array or None
        The orientation (the last tangent), or None.

    Returns
    -------
    (n + 1,) float array
        In (u, λ).
    """
    _, _, vt = np.linalg.svd(augmented(J, dlam, x, lam))
    t = vt[-1]
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t / np.linalg.norm(t)


def second_direction(J: Fun, dlam: Fun, x: np.ndarray, lam: float, current: np.ndarray) -> np.ndarray:
    """At a branch point: the null direction of [F_u F_λ] other than the current tangent.

    Parameters
    ----------
    J, dlam : callables (u, λ) → array
        F_u (n, n) and F_λ (n,).
    x : (n,) float array
        The branch point (approximately).
    lam : float
    current : (n + 1,) unit float array
        The tangent of the branch traced.

    Returns
    -------
    (n + 1,) float array
        Unit length, normal to ``current``.
    """
    _, _, vt = np.linalg.svd(augmented(J, dlam, x, lam))
    basis = vt[-2:]
    v = basis[0] - np.dot(basis[0], current) * current
    if np.linalg.norm(v) < 1e-8:
        v = basis[1] - np.dot(basis[1], current) * current
    return v / np.linalg.norm(v)


def on_plane(F: Fun, J: Fun, dlam: Fun, pred: np.ndarray, direction: np.ndarray) -> np.ndarray | None:
    """Newton on F = 0 with (u, λ) held on the hyperplane through ``pred`` normal to ``direction``.

    Parameters
    ----------
    F, J, dlam : callables (u, λ) → array
        The residual (n,), F_u (n, n) and F_λ (n,).
    pred : (n + 1,) float array
        The prediction, in (u, λ).
    direction : (n + 1,) float array
        The plane's normal.

    Returns
    -------
    (n + 1,) float array or None
        The point (residual below 1e-11 within 40 steps), or None.
    """
    n = len(pred) - 1
    Y = pred.copy()
    for _ in range(40):
        g = np.concatenate([F(Y[:n], Y[n]), [np.dot(direction, Y - pred)]])
        if not np.all(np.isfinite(g)):
            return None
        if np.abs(g).max() < 1e-11:
            return Y
        A = np.vstack([augmented(J, dlam, Y[:n], Y[n]), direction])
        try:
            Y = Y + np.linalg.solve(A, -g)
        except np.linalg.LinAlgError:
            return None
    return None


def pseudo_arclength(F: Fun, J: Fun, dlam: Fun, pred: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, int] | None:
    """A continuation step's corrector: :func:`on_plane` with LAPACK's small solves, at most 30
    steps, converged at a residual below 1e-11 (or a step below 1e-13 relative with the residual
    below 1e-9).

    Parameters
    ----------
    F, J, dlam : callables (u, λ) → array
        The residual (n,), F_u (n, n) and F_λ (n,).
    pred : (n + 1,) float array
        The prediction, in (u, λ).
    t : (n + 1,) float array
        The hyperplane's normal (the tangent the prediction followed).

    Returns
    -------
    ((n + 1,) float array, int) or None
        The point and the Newton steps taken, or None.
    """
    n = len(pred) - 1
    Y = pred.copy()
    A = np.empty((n + 1, n + 1))
    g = np.empty(n + 1)
    for k in range(1, 31):
        g[:n] = F(Y[:n], Y[n])
        g[n] = np.dot(t, Y - pred)
        size = np.abs(g).max()
        if not np.isfinite(size):
            return None
        if size < 1e-11:
            return Y, k
        A[:n, :n] = J(Y[:n], Y[n])
        A[:n, n] = dlam(Y[:n], Y[n])
        A[n] = t
        dY = solve_small(A, -g)
        if dY is None:
            return None
        Y = Y + dY
        if np.abs(dY).max() < 1e-13 * (1 + np.abs(Y).max()):
            return (Y, k) if np.abs(F(Y[:n], Y[n])).max() < 1e-9 else None
    return None


Evaluate = Callable[[np.ndarray], "tuple[np.ndarray, np.ndarray] | None"]
"""X → (G(X) (m,), ∂G/∂X (m, m + 1)) in one evaluation, or None where it cannot be evaluated."""


def bordered_newton(
    evaluate: Evaluate,
    prediction: np.ndarray,
    direction: np.ndarray,
    *,
    tol: float = 1e-11,
    step_tol: float = 1e-12,
    iterations: int = 25,
) -> tuple[np.ndarray, np.ndarray, int] | None:
    """A continuation step's corrector for a problem that computes its residual and Jacobian
    together (a shooting map and its monodromy, an extended system): Newton on G(X) = 0 with X held
    on the hyperplane through ``prediction`` normal to ``direction``.

    Parameters
    ----------
    evaluate : callable X → (G, ∂G/∂X) or None
        The residual (m,) and its Jacobian (m, m + 1), in the continuation's (scaled) unknowns.
    prediction : (m + 1,) float array
    direction : (m + 1,) float array
        The hyperplane's normal (the tangent the prediction followed).
    tol : float
        Converged where max |G| and the plane's residual are below this.
    step_tol : float
        Or where a Newton step is below this relative to X (with max |G| below 1e-9).
    iterations : int
        The most Newton steps.

    Returns
    -------
    ((m + 1,) array, (m, m + 1) array, int) or None
        The point, the Jacobian there and the Newton steps taken; None where Newton fails.
    """
    X = np.array(prediction, dtype=float)
    m = X.size - 1
    A = np.empty((m + 1, m + 1))
    g = np.empty(m + 1)
    for k in range(1, iterations + 1):
        out = evaluate(X)
        if out is None:
            return None
        G, GX = out
        g[:m], g[m] = G, float(np.dot(direction, X - prediction))
        if not np.all(np.isfinite(g)) or not np.all(np.isfinite(GX)):
            return None
        if np.abs(g).max() < tol:
            return X, GX, k
        A[:m], A[m] = GX, direction
        dX = solve_small(A, -g)
        if dX is None:
            return None
        X = X + dX
        if np.abs(dX).max() < step_tol * (1 + np.abs(X).max()):
            out = evaluate(X)
            if out is None or not np.abs(out[0]).max() < 1e-9:
                return None
            return X, out[1], k
    return None
