"""The slow flow's branches by pseudo-arclength continuation through folds: the core's loop
(:func:`pendviz.continuation.trace`) on the slow flow, or, where the flow is a polynomial law and the
compiled kernels are built, the same loop compiled (:mod:`._native_continuation`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..continuation import Corrected, Steps, augmented, null_direction, pseudo_arclength, trace
from . import _native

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


@dataclass(frozen=True)
class _SlowFlow:
    """The slow flow as a problem of :func:`pendviz.continuation.trace`: its points are (X, t),
    X = (x, λ) unscaled, t the unit tangent (the compiled tangent where the kernels are built)."""

    F: Fun
    J: Jac
    dlam: Jac

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[tuple[np.ndarray, np.ndarray]] | None:
        out = pseudo_arclength(self.F, self.J, self.dlam, prediction, direction)
        if out is None:
            return None
        Y, iterations = out
        kernels = _native.kernels()
        t = null_direction(
            augmented(self.J, self.dlam, Y[:-1], float(Y[-1])), direction, LARGEST,
            None if kernels is None else kernels.null_vector,
        )  # fmt: skip
        return Corrected((Y, t), Y, iterations)

    def position(self, point: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        return point[0]

    def tangent(self, point: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        return point[1]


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
    lo, hi = bounds
    span = hi - lo
    n = len(x0)

    def inside(point: tuple[np.ndarray, np.ndarray]) -> bool:
        X = point[0]
        return lo - 1e-9 * span <= X[n] <= hi + 1e-9 * span and np.abs(X[:n]).max() <= x_bound

    first = (np.concatenate([x0, [lam0]]), direction / np.linalg.norm(direction))
    steps = Steps(first=step, largest=8 * step, smallest=2e-9 * span, closes=True)
    traced = trace(_SlowFlow(F, J, dlam), first, first[1], steps, inside=inside, max_points=max_points)
    points = traced.points + ([traced.beyond] if traced.beyond is not None else [])
    if traced.end == "closed":
        points.append(first)
    return Path(
        x=[X[:n].copy() for X, _ in points], lam=[float(X[n]) for X, _ in points],
        tangents=[t.copy() for _, t in points], truncated=traced.end == "truncated", closed=traced.end == "closed",
    )  # fmt: skip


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
