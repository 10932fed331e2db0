"""numba kernels of the steady-state search, compiled ahead of time by :mod:`._native` into one
extension module per host (never imported by a run: runs load the built module, or use numpy).

Each kernel runs, per point and without a Python call per step, the loop its numpy counterpart
runs over a batch: :func:`track_paths` the homotopy tracker of :func:`._tracker._track`,
:func:`newton_paths` the end points' Newton of :func:`._tracker._newton` (and, in
:mod:`._native_continuation`, the continuation). The algorithms, constants and tests are theirs;
only rounding differs (one point's sums in another order).

Polynomials are sparse tables over monomials ``exps`` (U, m): entry e adds ``mono[nz_u[e]] ·
coef[e]`` to output ``nz_c[e]``, the outputs being the values of the rows, then each row's
∂/∂x_k (``rows · (1 + m)`` of them, as :attr:`._homotopy.PolynomialSystem._tables` lays them).
"""

from __future__ import annotations

import numpy as _np
from numba import njit as _njit


@_njit(nogil=True)
def _solve_in_place(A, b):  # type: ignore[no-untyped-def]
    """b ← A⁻¹ b by Gaussian elimination with partial pivoting (A is overwritten; real or
    complex); False where A is singular or not finite."""
    m = b.size
    for c in range(m):
        pivot = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                pivot = r
        if not (big > 0.0 and big < _np.inf):
            return False
        if pivot != c:
            for k in range(m):
                A[c, k], A[pivot, k] = A[pivot, k], A[c, k]
            b[c], b[pivot] = b[pivot], b[c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for k in range(c + 1, m):
                    A[r, k] -= f * A[c, k]
                b[r] -= f * b[c]
    for c in range(m - 1, -1, -1):
        acc = b[c]
        for k in range(c + 1, m):
            acc -= A[c, k] * b[k]
        b[c] = acc / A[c, c]
    for c in range(m):
        if not _np.isfinite(b[c]):
            return False
    return True


@_njit(nogil=True)
def _fill_powers(x, powers):  # type: ignore[no-untyped-def]
    """powers[k, e] ← x[k]^e for e = 0 … powers.shape[1] − 1 (real or complex)."""
    for k in range(x.size):
        powers[k, 0] = 1.0
        for e in range(1, powers.shape[1]):
            powers[k, e] = powers[k, e - 1] * x[k]


@_njit(nogil=True)
def _evaluate(exps, nz_u, nz_c, coef, x, powers, mono, out):  # type: ignore[no-untyped-def]
    """``out`` ← the sparse table's outputs at the point ``x`` (complex)."""
    m = x.size
    _fill_powers(x, powers)
    for u in range(exps.shape[0]):
        v = powers[0, exps[u, 0]]
        for k in range(1, m):
            v *= powers[k, exps[u, k]]
        mono[u] = v
    out[:] = 0.0
    for e in range(nz_u.size):
        out[nz_c[e]] += mono[nz_u[e]] * coef[e]


@_njit(nogil=True)
def _homotopy(exps, nz_u, nz_c, coef, x, t, work, H, Hx, Ht):  # type: ignore[no-untyped-def]
    """H = (1 − t)·G + t·P, H_x and H_t = P − G at ``x``: the table's rows are P's, then G's."""
    powers, mono, out = work
    _evaluate(exps, nz_u, nz_c, coef, x, powers, mono, out)
    m = x.size
    rows = 2 * m
    for i in range(m):
        p, g = out[i], out[m + i]
        H[i] = (1 - t) * g + t * p
        Ht[i] = p - g
        for k in range(m):
            Hx[i, k] = (1 - t) * out[rows * (1 + k) + m + i] + t * out[rows * (1 + k) + i]


@_njit(nogil=True)
def _velocity(exps, nz_u, nz_c, coef, x, t, work, H, Hx, v):  # type: ignore[no-untyped-def]
    """v ← −H_x⁻¹ H_t at (x, t); NaN where H_x is singular."""
    _homotopy(exps, nz_u, nz_c, coef, x, t, work, H, Hx, v)
    if not _solve_in_place(Hx, v):
        v[:] = _np.nan
    for i in range(v.size):
        v[i] = -v[i]


@_njit(nogil=True)
def _predict(exps, nz_u, nz_c, coef, X, t, h, work, H, Hx, K, Z, out):  # type: ignore[no-untyped-def]
    """RK4 in s = −ln(1 − t) over the step h in s from (X, t): ``out`` ← X at its end; returns
    the end's t."""
    rest = 1.0 - t
    mid, end = 1.0 - rest * _np.exp(-0.5 * h), 1.0 - rest * _np.exp(-h)
    m = X.size
    _velocity(exps, nz_u, nz_c, coef, X, t, work, H, Hx, K[0])
    for i in range(m):
        K[0, i] *= rest
        Z[i] = X[i] + 0.5 * h * K[0, i]
    _velocity(exps, nz_u, nz_c, coef, Z, mid, work, H, Hx, K[1])
    for i in range(m):
        K[1, i] *= 1.0 - mid
        Z[i] = X[i] + 0.5 * h * K[1, i]
    _velocity(exps, nz_u, nz_c, coef, Z, mid, work, H, Hx, K[2])
    for i in range(m):
        K[2, i] *= 1.0 - mid
        Z[i] = X[i] + h * K[2, i]
    _velocity(exps, nz_u, nz_c, coef, Z, end, work, H, Hx, K[3])
    for i in range(m):
        K[3, i] *= 1.0 - end
        out[i] = X[i] + h * (K[0, i] + 2 * K[1, i] + 2 * K[2, i] + K[3, i]) / 6
    return end


@_njit(nogil=True)
def _correct(exps, nz_u, nz_c, coef, X, t, work, H, Hx, Ht):  # type: ignore[no-untyped-def]
    """Three Newton steps on H(·, t) from X (in place); whether the point converged (its last
    step small and shrinking)."""
    m = X.size
    last = _np.inf
    ok = True
    for it in range(3):
        _homotopy(exps, nz_u, nz_c, coef, X, t, work, H, Hx, Ht)
        for i in range(m):
            H[i] = -H[i]
        if not _solve_in_place(Hx, H):
            H[:] = _np.nan
        big, top = 0.0, 0.0
        for i in range(m):
            big = max(big, abs(H[i])) if _np.isfinite(H[i]) else _np.inf
            top = max(top, abs(X[i]))
        size = big / (1 + top)
        ok = ok and _np.isfinite(size) and (it == 0 or size < 0.5 * last or size < 1e-10)
        for i in range(m):
            if _np.isfinite(H[i]):
                X[i] += H[i]
        last = size
    return ok and last < 1e-6


@_njit(nogil=True)
def _track_one(exps, nz_u, nz_c, coef, Y, consts, work, H, Hx, Ht, K, Z, Yp):  # type: ignore[no-untyped-def]
    """One path from t = 0 to 1 (``Y`` updated in place): whether it ended."""
    end_at, stall, max_dt, max_ds, far, max_steps = consts[0], consts[1], consts[2], consts[3], consts[4], consts[5]
    m = Y.size
    t, h = 0.0, 0.02
    s_end = -_np.log(end_at)
    for _ in range(int(max_steps)):
        rest = 1.0 - t
        cap = -_np.log1p(-max_dt / rest) if rest > max_dt else max_ds
        step = min(min(h, cap), s_end + _np.log(rest))
        t_new = _predict(exps, nz_u, nz_c, coef, Y, t, step, work, H, Hx, K, Z, Yp)
        ok = _correct(exps, nz_u, nz_c, coef, Yp, t_new, work, H, Hx, Ht)
        if ok:
            Y[:] = Yp
            t = t_new
            h = min(h * 1.6, max_ds)
        else:
            h *= 0.5
        if not ok and h < 1e-13:
            return t > 1 - stall  # a singular end point (Newton on P decides), else a failed path
        big = 0.0
        for i in range(m):
            big = max(big, abs(Y[i]))
        if t > 0.95 and abs(Y[0]) * far < big:
            return True  # heading to a root at infinity: classified as such by the caller
        if t >= 1.0 - end_at * (1 + 1e-9):
            return True
    return False


@_njit(nogil=True)
def track_paths(exps, nz_u, nz_c, coefs, owner, Y, consts, ended):  # type: ignore[no-untyped-def]
    """Every path (row of ``Y``, of the system ``owner[i]`` whose table coefficients are
    ``coefs[owner[i]]``) from t = 0 to 1, in place; ``ended[i]`` whether it ended. ``consts`` =
    (END, STALL, MAX_DT, MAX_DS, FAR, MAX_STEPS) of :mod:`._homotopy`. Returns the paths ended."""
    m = Y.shape[1]
    top = 0
    for u in range(exps.shape[0]):
        for k in range(m):
            top = max(top, exps[u, k])
    work = (
        _np.empty((m, top + 1), dtype=_np.complex128),
        _np.empty(exps.shape[0], dtype=_np.complex128),
        _np.empty(2 * m * (1 + m), dtype=_np.complex128),
    )
    H = _np.empty(m, dtype=_np.complex128)
    Ht = _np.empty(m, dtype=_np.complex128)
    Hx = _np.empty((m, m), dtype=_np.complex128)
    K = _np.empty((4, m), dtype=_np.complex128)
    Z = _np.empty(m, dtype=_np.complex128)
    Yp = _np.empty(m, dtype=_np.complex128)
    count = 0
    for i in range(Y.shape[0]):
        ended[i] = _track_one(exps, nz_u, nz_c, coefs[owner[i]], Y[i], consts, work, H, Hx, Ht, K, Z, Yp)
        count += ended[i]
    return count


@_njit(nogil=True)
def newton_paths(exps, nz_u, nz_c, coefs, owner, X, converged):  # type: ignore[no-untyped-def]
    """Newton on P from each row of X (in place; the system ``owner[i]``), up to 30 steps, until
    its step is below 1e-14 (relative); ``converged[i]`` whether the last step was below 1e-9."""
    n = X.shape[1]
    top = 0
    for u in range(exps.shape[0]):
        for k in range(n):
            top = max(top, exps[u, k])
    powers = _np.empty((n, top + 1), dtype=_np.complex128)
    mono = _np.empty(exps.shape[0], dtype=_np.complex128)
    out = _np.empty(n * (1 + n), dtype=_np.complex128)
    A = _np.empty((n, n), dtype=_np.complex128)
    dx = _np.empty(n, dtype=_np.complex128)
    for i in range(X.shape[0]):
        x = X[i]
        converged[i] = False
        for _ in range(30):
            _evaluate(exps, nz_u, nz_c, coefs[owner[i]], x, powers, mono, out)
            for r in range(n):
                dx[r] = -out[r]
                for k in range(n):
                    A[r, k] = out[n * (1 + k) + r]
            if not _solve_in_place(A, dx):
                dx[:] = _np.nan
            small, tiny = True, True
            for k in range(n):
                if _np.isfinite(dx[k]):
                    x[k] += dx[k]
                scale = 1 + abs(x[k])
                step = abs(dx[k])  # NaN compares false: neither small nor tiny
                small = small and step < 1e-9 * scale
                tiny = tiny and step < 1e-14 * scale
            converged[i] = small
            if tiny:
                break
