"""numba kernel of the slow flow's pseudo-arclength continuation, compiled ahead of time with
:mod:`._native_kernels` by :mod:`._native` (never imported by a run): :func:`continue_path` runs
the loop of :func:`._continuation.continue_branch` on a polynomial slow flow (the same predictor,
corrector, tangents, step control and ends; only rounding differs)."""

from __future__ import annotations

import numpy as _np
from numba import njit as _njit

from ._native_kernels import _fill_powers, _solve_in_place


@_njit(nogil=True)
def _flow(exps, coef, s, x, powers, F, J, dl):  # type: ignore[no-untyped-def]
    """F(x, λ), ∂F/∂x and ∂F/∂λ of the polynomial slow flow Σ_t c_it(λ)·x^exps[t] whose
    coefficients are c(λ) = coef[0] + s·coef[1] + s²·coef[2] (coef (3, n, terms)), s = λ − λ_a."""
    n = x.size
    _fill_powers(x, powers)
    F[:] = 0.0
    J[:] = 0.0
    dl[:] = 0.0
    for t in range(exps.shape[0]):
        mono = powers[0, exps[t, 0]]
        for k in range(1, n):
            mono *= powers[k, exps[t, k]]
        for i in range(n):
            c1, c2 = coef[1, i, t], coef[2, i, t]
            c = coef[0, i, t] + s * (c1 + s * c2)
            if c == 0.0 and c1 == 0.0 and c2 == 0.0:
                continue
            F[i] += c * mono
            dl[i] += (c1 + 2.0 * s * c2) * mono
            for k in range(n):
                if exps[t, k] > 0:
                    lowered = exps[t, k] * c
                    for kk in range(n):
                        lowered *= powers[kk, exps[t, kk] - (1 if kk == k else 0)]
                    J[i, k] += lowered


@_njit(nogil=True)
def _corrected(exps, coef, lam_a, pred, t, Y, work):  # type: ignore[no-untyped-def]
    """Newton on F = 0 with (x, λ) on the hyperplane through ``pred`` normal to ``t`` (at most 30
    steps) into ``Y``; whether it converged (as :func:`._continuation._corrected`)."""
    powers, F, J, dl, A, g = work
    n = pred.size - 1
    Y[:] = pred
    for _ in range(30):
        _flow(exps, coef, Y[n] - lam_a, Y[:n], powers, F, J, dl)
        size = 0.0
        for i in range(n):
            g[i] = F[i]
        along = 0.0
        for j in range(n + 1):
            along += t[j] * (Y[j] - pred[j])
        g[n] = along
        for i in range(n + 1):
            size = max(size, abs(g[i])) if _np.isfinite(g[i]) else _np.inf
        if not _np.isfinite(size):
            return False
        if size < 1e-11:
            return True
        for i in range(n):
            for j in range(n):
                A[i, j] = J[i, j]
            A[i, n] = dl[i]
            g[i] = -g[i]
        for j in range(n + 1):
            A[n, j] = t[j]
        g[n] = -g[n]
        if not _solve_in_place(A, g):
            return False
        step, top = 0.0, 0.0
        for j in range(n + 1):
            Y[j] += g[j]
            step = max(step, abs(g[j]))
            top = max(top, abs(Y[j]))
        if step < 1e-13 * (1 + top):
            _flow(exps, coef, Y[n] - lam_a, Y[:n], powers, F, J, dl)
            worst = 0.0
            for i in range(n):
                worst = max(worst, abs(F[i])) if _np.isfinite(F[i]) else _np.inf
            return worst < 1e-9
    return False


@_njit(nogil=True)
def _null_direction(A, previous, largest, out, B, e):  # type: ignore[no-untyped-def]
    """``out`` ← the unit null vector of the n × (n + 1) matrix A oriented like ``previous``: the
    bordered system's solution, or where that is singular or passes ``largest``, the last column
    of the QR factorization of Aᵀ (as :func:`._linalg.null_direction`, whose fallback, the SVD's
    last right singular vector, is the same vector of a full-rank A)."""
    n = A.shape[0]
    for j in range(n + 1):
        for i in range(n):
            B[i, j] = A[i, j]
        B[n, j] = previous[j]
        e[j] = 0.0
    e[n] = 1.0
    if _solve_in_place(B, e):
        size = 0.0
        for j in range(n + 1):
            size += e[j] * e[j]
        size = _np.sqrt(size)
        if size <= largest:
            for j in range(n + 1):
                out[j] = e[j] / size
            return
    M = A.T.copy()  # (n + 1, n): Householder reflections H_0 … H_{n−1} make it triangular
    V = _np.zeros((n, n + 1))
    beta = _np.zeros(n)
    for j in range(n):
        norm = 0.0
        for i in range(j, n + 1):
            norm += M[i, j] * M[i, j]
        norm = _np.sqrt(norm)
        alpha = -norm if M[j, j] >= 0 else norm
        for i in range(j, n + 1):
            V[j, i] = M[i, j]
        V[j, j] -= alpha
        vv = 0.0
        for i in range(j, n + 1):
            vv += V[j, i] * V[j, i]
        beta[j] = 2.0 / vv if vv > 0 else 0.0
        for c in range(j, n):
            dot = 0.0
            for i in range(j, n + 1):
                dot += V[j, i] * M[i, c]
            for i in range(j, n + 1):
                M[i, c] -= beta[j] * V[j, i] * dot
    for i in range(n + 1):
        out[i] = 0.0
    out[n] = 1.0
    for j in range(n - 1, -1, -1):  # Q e_{n+1} = H_0 … H_{n−1} e_{n+1}
        dot = 0.0
        for i in range(j, n + 1):
            dot += V[j, i] * out[i]
        for i in range(j, n + 1):
            out[i] -= beta[j] * V[j, i] * dot
    size, along = 0.0, 0.0
    for i in range(n + 1):
        size += out[i] * out[i]
        along += out[i] * previous[i]
    size = _np.sqrt(size) if along >= 0 else -_np.sqrt(size)
    for i in range(n + 1):
        out[i] /= size


@_njit(nogil=True)
def continue_path(exps, coef, opts, first, current, scalars, buffer):  # type: ignore[no-untyped-def]
    """Continue a branch of the polynomial slow flow (:func:`_flow`, ``coef`` about λ_a) from
    ``current`` = (X, tangent) (updated) as :func:`._continuation.continue_branch` does, ``first``
    = (its start point, tangent), ``opts`` = (λ_a, lo, hi, step, x_bound, largest, max_points),
    ``scalars`` = (h, travelled, points so far) (updated). New points and tangents fill
    ``buffer`` (rows ≥ 2, 2, n + 1). Returns 4·written + how it stopped: 0 it left the range or its
    step collapsed, 1 it closed, 2 it reached max_points (truncated), 3 the buffer is full."""
    n = current.shape[1] - 1
    lam_a, lo, hi, step, x_bound, largest, max_points = opts[0], opts[1], opts[2], opts[3], opts[4], opts[5], opts[6]
    span = hi - lo
    h, travelled, count = scalars[0], scalars[1], scalars[2]
    top = 0
    for u in range(exps.shape[0]):
        for k in range(n):
            top = max(top, exps[u, k])
    work = (
        _np.empty((n, top + 1)), _np.empty(n), _np.empty((n, n)), _np.empty(n),
        _np.empty((n + 1, n + 1)), _np.empty(n + 1),
    )  # fmt: skip
    powers, F, J, dl = work[0], work[1], work[2], work[3]
    pred, Y = _np.empty(n + 1), _np.empty(n + 1)
    Aug, B, e = _np.empty((n, n + 1)), _np.empty((n + 1, n + 1)), _np.empty(n + 1)
    X, t = current[0], current[1]
    written, status = 0, 2
    while count < max_points:
        if written >= buffer.shape[0] - 1:  # room for this point and a closing one
            status = 3
            break
        for j in range(n + 1):
            pred[j] = X[j] + h * t[j]
        if not _corrected(exps, coef, lam_a, pred, t, Y, work):
            h /= 2
            if h < 1e-9 * span:
                status = 0
                break
            continue
        _flow(exps, coef, Y[n] - lam_a, Y[:n], powers, F, J, dl)
        for i in range(n):
            for j in range(n):
                Aug[i, j] = J[i, j]
            Aug[i, n] = dl[i]
        _null_direction(Aug, t, largest, pred, B, e)
        X[:] = Y
        t[:] = pred
        buffer[written, 0] = X
        buffer[written, 1] = t
        written += 1
        count += 1
        big, far = 0.0, 0.0
        for i in range(n):
            big = max(big, abs(X[i]))
        if X[n] < lo - 1e-9 * span or X[n] > hi + 1e-9 * span or big > x_bound:
            status = 0
            break
        travelled += h
        for j in range(n + 1):
            far += (X[j] - first[0, j]) ** 2
        if travelled > 4 * step and _np.sqrt(far) < 1.5 * h:
            buffer[written, 0] = first[0]
            buffer[written, 1] = first[1]
            written += 1
            status = 1
            break
        h = min(8 * step, h * 1.3)
    scalars[0], scalars[1], scalars[2] = h, travelled, count
    return 4 * written + status


@_njit(nogil=True)
def null_vector(A, previous, largest, out):  # type: ignore[no-untyped-def]
    """:func:`_null_direction` with its own work arrays (``steady.null_direction``'s kernel)."""
    n = A.shape[0]
    _null_direction(A, previous, largest, out, _np.empty((n + 1, n + 1)), _np.empty(n + 1))
