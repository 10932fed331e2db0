"""The homotopy's path tracker: every path of H(x, t) = (1 − t)·G(x) + t·P(x) from t = 0 to 1 by
RK4 predictor steps in s = −ln(1 − t) and three Newton corrector steps each, the step length per
path halved on failure and grown on success; and Newton on P from the paths' ends. Compiled
(:mod:`._native`) where built, else on numpy with every live path a row of each step's arrays
(the same steps and constants)."""

from __future__ import annotations

import numpy as np

from . import _native
from ._polynomial import PolynomialSystem

FAR = 100.0
"""Past t = 0.95, a path with |x| beyond this is heading to a root at infinity and is stopped
there (the last stretch to t = 1 is where such paths crawl): steady states of slow flows are
modal amplitudes in the model's units, never that large."""

END = 1e-6
"""A path is done at t = 1 − END: Newton on P takes it the rest of the way (1e-6 from a
nonsingular root, (1e-6)^(1/m) from a root of multiplicity m; a point it does not converge from,
as on a path heading to a root at infinity, is dropped), instead of crawling towards t = 1 with
ever shorter steps (23 of the 83 tracker steps at trbp's seed values)."""

STALL = 1e-4
"""A path whose steps shrink to nothing past t = 1 − STALL is at a singular end point (a root at
infinity or a multiple root, where the corrector's accuracy runs out): Newton on P decides, as at
t = 1 − END."""

MAX_STEPS = 4000
"""Steps of the tracker (each over every live path) before the paths still running count as failed."""


MAX_DT = 0.1
"""Largest step in t."""

MAX_DS = 2.0
"""Largest step in s = −ln(1 − t), the tracker's variable: near t = 1 the paths to roots at infinity
(and to multiple roots) go as a power of 1 − t, smooth in s, so the steps stay a fixed fraction of
1 − t instead of shrinking with it (trbp's and Duffing's seed values: 60 → 44 tracker steps, half
of them failed before, a tenth now)."""


CHUNK = 32
"""Paths per call of the compiled tracker (Ctrl-C is seen between calls: 32 paths take about
a millisecond on the slow flows' systems, 4000 steps each at the very worst a second)."""


def track(batch: PolynomialSystem, owner: np.ndarray, start: int, Y: np.ndarray) -> np.ndarray:
    """Every path from t = 0 to 1 (``Y`` updated in place); returns which paths ended. On the
    compiled tracker where it is built (:mod:`._native`), else on numpy (:func:`_track_numpy`)."""
    kernels = _native.kernels()
    if kernels is None:
        return _track_numpy(batch, owner, start, Y)
    assert Y.shape[1] == start
    exps, nz_u, nz_c, coefs = _sparse(batch)
    consts = np.array([END, STALL, MAX_DT, MAX_DS, FAR, MAX_STEPS], dtype=float)
    Z = np.ascontiguousarray(Y, dtype=complex)
    mine = np.ascontiguousarray(owner, dtype=np.int64)
    ended = np.zeros(len(Y), dtype=bool)
    for lo in range(0, len(Y), CHUNK):
        hi = lo + CHUNK
        kernels.track_paths(exps, nz_u, nz_c, coefs, mine[lo:hi], Z[lo:hi], consts, ended[lo:hi])
    Y[:] = Z
    return ended


def _sparse(system: PolynomialSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(monomials (U, m), entries' monomial and output, coefficients (systems, entries)): the
    evaluation table of ``system`` (see ``_tables``) without its zeros, for the compiled kernels."""
    union, table = system._tables
    T = table if table.ndim == 3 else table[None]
    nz_u, nz_c = np.nonzero(np.any(T != 0, axis=0))
    return (
        np.ascontiguousarray(union, dtype=np.int64),
        nz_u.astype(np.int64),
        nz_c.astype(np.int64),
        np.ascontiguousarray(T[:, nz_u, nz_c]),
    )


def _track_numpy(batch: PolynomialSystem, owner: np.ndarray, start: int, Y: np.ndarray) -> np.ndarray:
    """:func:`track` on numpy, every live path a row of each step's arrays."""
    t = np.zeros(len(Y))
    h = np.full(len(Y), 0.02)  # steps in s
    alive = np.ones(len(Y), dtype=bool)
    done = np.zeros(len(Y), dtype=bool)
    s_end = -np.log(END)
    for _ in range(MAX_STEPS):
        idx = np.flatnonzero(alive & ~done)
        if idx.size == 0:
            break
        rest = 1.0 - t[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            cap = np.where(rest > MAX_DT, -np.log1p(-MAX_DT / rest), MAX_DS)
        step = np.minimum(np.minimum(h[idx], cap), s_end + np.log(rest))
        system = batch.select(owner[idx])
        Yp, t_new = _predict(system, start, Y[idx], t[idx], step)
        Yc, ok = _correct(system, start, Yp, t_new)
        good = idx[ok]
        Y[good], t[good] = Yc[ok], t_new[ok]
        h[good] = np.minimum(h[good] * 1.6, MAX_DS)
        bad = idx[~ok]
        h[bad] *= 0.5
        far = idx[(t[idx] > 0.95) & (np.abs(Y[idx, 0]) * FAR < np.abs(Y[idx]).max(axis=1))]
        done[far] = True  # heading to a root at infinity: classified as such below
        stalled = bad[h[bad] < 1e-13]
        done[stalled[t[stalled] > 1 - STALL]] = True  # a singular end point: Newton on P decides
        alive[stalled[t[stalled] <= 1 - STALL]] = False
        done |= alive & (t >= 1.0 - END * (1 + 1e-9))
    return done & alive


def _homotopy(
    system: PolynomialSystem, start: int, X: np.ndarray, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(H, H_x, H_t) at points X and times t; ``system`` holds the target's rows, then from row
    ``start`` on the start system's."""
    v, j = system.evaluate(X)
    p, pj, g, gj = v[:, :start], j[:, :start], v[:, start:], j[:, start:]
    tt = t[:, None]
    return (1 - tt) * g + tt * p, (1 - tt[..., None]) * gj + tt[..., None] * pj, p - g


def _velocity(system: PolynomialSystem, start: int, X: np.ndarray, t: np.ndarray) -> np.ndarray:
    _, hx, ht = _homotopy(system, start, X, t)
    return -_solve(hx, ht)


def _predict(
    system: PolynomialSystem, start: int, X: np.ndarray, t: np.ndarray, h: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """RK4 in s = −ln(1 − t) (dX/ds = (1 − t)·dX/dt) over steps ``h`` in s: (X, t) at their ends."""
    hh = h[:, None]
    rest = 1.0 - t
    mid, end = 1.0 - rest * np.exp(-0.5 * h), 1.0 - rest * np.exp(-h)
    k1 = rest[:, None] * _velocity(system, start, X, t)
    k2 = (1.0 - mid)[:, None] * _velocity(system, start, X + 0.5 * hh * k1, mid)
    k3 = (1.0 - mid)[:, None] * _velocity(system, start, X + 0.5 * hh * k2, mid)
    k4 = (1.0 - end)[:, None] * _velocity(system, start, X + hh * k3, end)
    return X + hh * (k1 + 2 * k2 + 2 * k3 + k4) / 6, end


def _correct(system: PolynomialSystem, start: int, X: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Three Newton steps on H(·, t); a point converged when its last step is small and shrinking."""
    last = np.full(len(X), np.inf)
    ok = np.ones(len(X), dtype=bool)
    for it in range(3):
        hv, hx, _ = _homotopy(system, start, X, t)
        dx = _solve(hx, -hv)
        size = np.abs(dx).max(axis=1) / (1 + np.abs(X).max(axis=1))
        ok &= np.isfinite(size) & ((it == 0) | (size < 0.5 * last) | (size < 1e-10))
        X = X + np.where(np.isfinite(dx), dx, 0)
        last = size
    return X, ok & (last < 1e-6)


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with A x = b for each point (P, n, n), (P, n); NaN rows where A is singular or not finite."""
    try:
        return np.linalg.solve(A, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        out = np.full(b.shape, np.nan, dtype=complex)
        for i in range(len(A)):
            try:
                out[i] = np.linalg.solve(A[i], b[i])
            except np.linalg.LinAlgError:
                pass
        return out


def newton_refine(batch: PolynomialSystem, owner: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Newton on P from each end point X[i] (of the system ``owner[i]`` of ``batch``), up to 30
    steps, a point left alone once its step is below 1e-14 (relative); and which converged (its
    last step below 1e-9: an end point near a root at infinity creeps outwards instead)."""
    kernels = _native.kernels()
    if kernels is None:
        return _newton_numpy(batch, owner, X)
    exps, nz_u, nz_c, coefs = _sparse(batch)
    X = np.array(X, dtype=complex, order="C")
    converged = np.zeros(len(X), dtype=bool)
    kernels.newton_paths(exps, nz_u, nz_c, coefs, np.ascontiguousarray(owner, dtype=np.int64), X, converged)
    return X, converged


def _newton_numpy(batch: PolynomialSystem, owner: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`newton_refine` on numpy."""
    X = X.copy()
    converged = np.zeros(len(X), dtype=bool)
    active = np.arange(len(X))
    for _ in range(30):
        if not active.size:
            break
        p, pj = batch.select(owner[active]).evaluate(X[active])
        dx = _solve(pj, -p)
        X[active] += np.where(np.isfinite(dx), dx, 0)
        scale = 1 + np.abs(X[active])
        converged[active] = np.all(np.abs(dx) < 1e-9 * scale, axis=1)
        active = active[~np.all(np.abs(dx) < 1e-14 * scale, axis=1)]
    return X, converged
