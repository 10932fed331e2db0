"""Pseudo-arclength continuation of F(x, λ) = 0 through folds, with branch-point detection and
switching (the direction of the second null vector of [F_x F_λ])."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _native
from ._linalg import null_direction, solve_small

Fun = Callable[[np.ndarray, float], np.ndarray]
Jac = Callable[[np.ndarray, float], np.ndarray]


@dataclass
class Path:
    """A continued branch: points (x, λ) in order of arclength."""

    x: list[np.ndarray] = field(default_factory=list)
    lam: list[float] = field(default_factory=list)
    tangents: list[np.ndarray] = field(default_factory=list)
    truncated: bool = False
    """The branch reached ``max_points`` before leaving the range: it is cut there."""
    closed: bool = False
    """The branch came back to its first point: a closed curve (an isola when detached)."""


@dataclass(frozen=True)
class PolynomialLaw:
    """F(x, λ) = Σ_t c_it(λ)·Π_k x_k^exps[t, k] with c(λ) = coef[0] + s·coef[1] + s²·coef[2],
    s = λ − lam: a slow flow in the form the compiled continuation evaluates."""

    exps: np.ndarray
    """(terms, n) int64 exponents."""
    coef: np.ndarray
    """(3, n, terms) float."""
    lam: float


LARGEST = 1e12
"""A bordered tangent longer than this (the previous tangent nearly normal to the null vector) is
taken from a factorization instead (see :func:`._linalg.null_direction`)."""

BUFFER = 1024
"""Points per call of the compiled continuation (Ctrl-C is seen between calls, a few ms apart)."""


def newton(F: Fun, J: Jac, x: np.ndarray, lam: float, *, tol: float = 1e-12, iters: int = 40) -> np.ndarray | None:
    """x with F(x, λ) = 0 near ``x`` (None if Newton fails)."""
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


def _augmented(J: Jac, x: np.ndarray, lam: float, dlam: Callable[[np.ndarray, float], np.ndarray]) -> np.ndarray:
    return np.column_stack([J(x, lam), dlam(x, lam)])


def tangent(
    J: Jac, dlam: Callable[[np.ndarray, float], np.ndarray], x: np.ndarray, lam: float, previous: np.ndarray | None
) -> np.ndarray:
    A = _augmented(J, x, lam, dlam)
    _, _, vt = np.linalg.svd(A)
    t = vt[-1]
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t / np.linalg.norm(t)


def continue_branch(
    F: Fun,
    J: Jac,
    dlam: Callable[[np.ndarray, float], np.ndarray],
    x0: np.ndarray,
    lam0: float,
    direction: np.ndarray,
    bounds: tuple[float, float],
    *,
    step: float,
    max_points: int = 20000,
    x_bound: float = 1e6,
    law: PolynomialLaw | None = None,
) -> Path:
    """Continue from a solution (x0, λ0) along ``direction`` (in (x, λ)) until λ leaves ``bounds``
    (where F is ``law``, given, and the compiled kernels are built: by them, the same steps)."""
    kernels = None if law is None else _native.kernels()
    if kernels is not None and law is not None:
        return _continued_natively(kernels, law, x0, lam0, direction, bounds, step, max_points, x_bound)
    path = Path()
    X = np.concatenate([x0, [lam0]])
    t = direction / np.linalg.norm(direction)
    h = step
    lo, hi = bounds
    span = hi - lo
    path.x.append(X[:-1].copy())
    path.lam.append(float(X[-1]))
    path.tangents.append(t.copy())
    n = len(x0)
    start, travelled = X.copy(), 0.0
    while len(path.x) < max_points:
        pred = X + h * t
        Y = _corrected(F, J, dlam, pred, t)
        if Y is None:
            h /= 2
            if h < 1e-9 * span:
                break
            continue
        X, t = Y, null_direction(_augmented(J, Y[:-1], float(Y[-1]), dlam), t, largest=LARGEST)
        path.x.append(X[:-1].copy())
        path.lam.append(float(X[-1]))
        path.tangents.append(t.copy())
        if X[n] < lo - 1e-9 * span or X[n] > hi + 1e-9 * span or np.abs(X[:n]).max() > x_bound:
            break
        travelled += h
        if travelled > 4 * step and np.linalg.norm(X - start) < 1.5 * h:
            path.x.append(start[:-1].copy())
            path.lam.append(float(start[-1]))
            path.tangents.append(path.tangents[0].copy())
            path.closed = True
            break
        h = min(8 * step, h * 1.3)
    else:
        path.truncated = True
    return path


def _continued_natively(
    kernels: Any,
    law: PolynomialLaw,
    x0: np.ndarray,
    lam0: float,
    direction: np.ndarray,
    bounds: tuple[float, float],
    step: float,
    max_points: int,
    x_bound: float,
) -> Path:
    """:func:`continue_branch` by the compiled kernel, :data:`BUFFER` points per call."""
    n = len(x0)
    first = np.array([np.concatenate([x0, [lam0]]), direction / np.linalg.norm(direction)], dtype=float)
    current, scalars = first.copy(), np.array([step, 0.0, 1.0])
    opts = np.array([law.lam, bounds[0], bounds[1], step, x_bound, LARGEST, max_points], dtype=float)
    buffer = np.empty((BUFFER, 2, n + 1))
    path = Path(x=[first[0, :n].copy()], lam=[float(first[0, n])], tangents=[first[1].copy()])
    while True:
        code = kernels.continue_path(law.exps, law.coef, opts, first, current, scalars, buffer)
        written, status = divmod(int(code), 4)
        path.x.extend(buffer[:written, 0, :n].copy())
        path.lam.extend(buffer[:written, 0, n].tolist())
        path.tangents.extend(buffer[:written, 1].copy())
        if status != 3:
            path.closed, path.truncated = status == 1, status == 2
            return path


def _corrected(
    F: Fun, J: Jac, dlam: Callable[[np.ndarray, float], np.ndarray], pred: np.ndarray, t: np.ndarray
) -> np.ndarray | None:
    """Newton on F = 0 with (x, λ) on the hyperplane through ``pred`` normal to ``t`` (at most 30
    steps), or None."""
    n = len(pred) - 1
    Y = pred.copy()
    A = np.empty((n + 1, n + 1))
    g = np.empty(n + 1)
    for _ in range(30):
        g[:n] = F(Y[:n], Y[n])
        g[n] = np.dot(t, Y - pred)
        size = np.abs(g).max()
        if not np.isfinite(size):
            return None
        if size < 1e-11:
            return Y
        A[:n, :n] = J(Y[:n], Y[n])
        A[:n, n] = dlam(Y[:n], Y[n])
        A[n] = t
        dY = solve_small(A, -g)
        if dY is None:
            return None
        Y = Y + dY
        if np.abs(dY).max() < 1e-13 * (1 + np.abs(Y).max()):
            return Y if np.abs(F(Y[:n], Y[n])).max() < 1e-9 else None
    return None


def second_direction(
    J: Jac, dlam: Callable[[np.ndarray, float], np.ndarray], x: np.ndarray, lam: float, current: np.ndarray
) -> np.ndarray:
    """At a branch point: the null direction of [F_x F_λ] other than the current tangent."""
    A = _augmented(J, x, lam, dlam)
    _, _, vt = np.linalg.svd(A)
    basis = vt[-2:]
    v = basis[0] - np.dot(basis[0], current) * current
    if np.linalg.norm(v) < 1e-8:
        v = basis[1] - np.dot(basis[1], current) * current
    return v / np.linalg.norm(v)


def on_plane(
    F: Fun, J: Jac, dlam: Callable[[np.ndarray, float], np.ndarray], pred: np.ndarray, direction: np.ndarray
) -> np.ndarray | None:
    """Newton on F = 0 with the point (x, λ) held on the hyperplane through ``pred`` normal to
    ``direction`` (None if it fails)."""
    n = len(pred) - 1
    Y = pred.copy()
    for _ in range(40):
        g = np.concatenate([F(Y[:n], Y[n]), [np.dot(direction, Y - pred)]])
        if not np.all(np.isfinite(g)):
            return None
        if np.abs(g).max() < 1e-11:
            return Y
        A = np.vstack([_augmented(J, Y[:n], Y[n], dlam), direction])
        try:
            Y = Y + np.linalg.solve(A, -g)
        except np.linalg.LinAlgError:
            return None
    return None
