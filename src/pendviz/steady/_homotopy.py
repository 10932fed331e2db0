"""Every isolated root of a small polynomial system, by a total-degree homotopy.

Why our own: the slow flows' fixed-point systems are small (2 to 6 Cartesian variables, degree 3
to 5), so the Bézout number of paths is at most a few thousand and all of them are tracked at once
as numpy arrays. The one packaged alternative, bertini2, is GPL-3 and cannot be a dependency of an
MIT package (see ``docs/steady_states.md``).

The homotopy H(x, t) = (1 − t)·γ·G(x) + t·P(x), G_i = x_i^{d_i} − 1 (d_i the degree of P_i) and
a random complex γ (the "gamma trick"), joins the Π d_i known roots of G at t = 0 to every isolated
root of P at t = 1 with probability one; the paths run in projective space, and those ending
beyond :data:`INFINITE` go to roots at infinity and are dropped. Each step: a Runge–Kutta
predictor along dx/ds = −(1 − t)·H_x⁻¹ H_t in s = −ln(1 − t) (see :data:`MAX_DS`) and Newton
correctors, the step length per path halved on failure and grown on success.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

MAX_PATHS = 300
"""Default budget of the Bézout number Π d_i (the paths tracked): up to two modes in declared
relations at cubic order (81 paths, about 0.1 s per parameter value), or one mode at any order.
Three modes (729 paths) take about 2 s per value (trbp's three primary resonances: 2.1 s, 4.4 s
before the tracking in s): raise it with ``max_paths=`` knowing that."""

INFINITE = 1e4
"""An end point whose largest |x_i| passes this counts as a root at infinity: the paths to the
(multiple) roots at infinity of the slow-flow systems end in double precision near |x| ~ 1e5, and
no steady state of a slow flow (modal amplitudes in the model's units) is that large."""


@dataclass(frozen=True)
class PolynomialSystem:
    """P_i(x) = Σ_t coef[i, t] · Π_k x_k^exps[t, k], complex coefficients.

    Attributes:
        exps: (terms, n) non-negative integer exponents.
        coef: (n, terms) coefficients of each equation.
    """

    exps: np.ndarray
    coef: np.ndarray
    """(n, terms), or (B, n, terms): a batch of systems over the same monomials."""
    owner: np.ndarray | None = None
    """With a batch: which system each evaluated point belongs to."""

    @property
    def degrees(self) -> np.ndarray:
        """Total degree of each equation (at least 1)."""
        total = self.exps.sum(axis=1)
        used = np.abs(self.coef) > 0
        return np.array([max(1, int(total[row].max(initial=0))) for row in used])

    def evaluate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(P(X), ∂P/∂x(X)) at points X (P, n): shapes (P, n) and (P, n, n)."""
        union, table = self._tables
        powers = _powers(X, int(union.max(initial=0)))
        mono = powers[:, 0, :][:, union[:, 0]]
        for k in range(1, X.shape[1]):
            mono = mono * powers[:, k, :][:, union[:, k]]
        out = self._apply(mono, table)  # (P, rows · (1 + n)): the values, then each ∂/∂x_k
        rows = self.coef.shape[-2]
        return out[:, :rows], out[:, rows:].reshape(X.shape[0], X.shape[1], rows).swapaxes(1, 2)

    @functools.cached_property
    def _tables(self) -> tuple[np.ndarray, np.ndarray]:
        """(monomials U, coefficients (…, U, rows · (1 + n))): P and every ∂P/∂x_k as sums over
        the monomials U — the terms' own and those one degree lower in each x_k — so that one
        product evaluates them all (no division by x_k, exact at x_k = 0)."""
        E = self.exps
        n = E.shape[1]
        lowered = [E - np.eye(n, dtype=int)[k] for k in range(n)]
        union = np.unique(np.vstack([E, *[d[d.min(axis=1) >= 0] for d in lowered]]), axis=0)
        where = {tuple(int(v) for v in e): i for i, e in enumerate(union)}
        rows = self.coef.shape[-2]
        table = np.zeros((*self.coef.shape[:-2], len(union), rows * (1 + n)), dtype=complex)
        for t, e in enumerate(E):
            table[..., where[tuple(int(v) for v in e)], :rows] += self.coef[..., :, t]
            for k in range(n):
                if e[k] > 0:
                    u = where[tuple(int(v) for v in lowered[k][t])]
                    table[..., u, rows * (1 + k) : rows * (2 + k)] += e[k] * self.coef[..., :, t]
        return union, table

    def _apply(self, mono: np.ndarray, table: np.ndarray) -> np.ndarray:
        if table.ndim == 2:
            return mono @ table
        assert self.owner is not None
        if mono.size * table.shape[-1] < 2_000_000:  # small: one stacked product beats one per system
            return np.matmul(mono[:, None, :], self._gathered)[:, 0, :]
        out = np.empty((mono.shape[0], table.shape[-1]), dtype=complex)
        for b in np.unique(self.owner):  # one matrix product per system of the batch
            rows = self.owner == b
            out[rows] = mono[rows] @ table[b]
        return out

    @functools.cached_property
    def _gathered(self) -> np.ndarray:
        """Each point's system's table (points, U, rows · (1 + n)), gathered once per selection
        (a tracker step evaluates its selection seven times)."""
        assert self.owner is not None
        return self._tables[1][self.owner]

    def select(self, owner: np.ndarray) -> PolynomialSystem:
        """The batch evaluated at points owned by ``owner`` (a single system is shared by all);
        its evaluation tables are this system's."""
        if self.coef.ndim == 2:
            return self
        out = PolynomialSystem(self.exps, self.coef, owner)
        out.__dict__["_tables"] = self._tables
        return out


def _common_monomials(systems: list[PolynomialSystem]) -> list[PolynomialSystem]:
    """The systems over the union of their monomials (zero coefficients where one lacks a term)."""
    if all(s.exps.shape == systems[0].exps.shape and np.array_equal(s.exps, systems[0].exps) for s in systems):
        return systems
    union = np.unique(np.vstack([s.exps for s in systems]), axis=0)
    return [PolynomialSystem(union, _over(union, s.exps, s.coef)) for s in systems]


def _over(union: np.ndarray, exps: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """Coefficients (…, len(union)) over the monomials ``union`` of the terms ``exps`` with
    coefficients ``coef`` (…, terms); repeated monomials add up."""
    where = {tuple(int(v) for v in e): i for i, e in enumerate(union)}
    out = np.zeros((*coef.shape[:-1], len(union)), dtype=complex)
    for t, e in enumerate(exps):
        out[..., where[tuple(int(v) for v in e)]] += coef[..., t]
    return out


def _powers(X: np.ndarray, top: int) -> np.ndarray:
    """X[p, k] ** e for e = 0 … top, shape (P, n, top + 1)."""
    out = np.ones((*X.shape, top + 1), dtype=complex)
    for e in range(1, top + 1):
        out[..., e] = out[..., e - 1] * X
    return out


@dataclass(frozen=True)
class Roots:
    """What the homotopy found: the finite roots (deduplicated) and what became of the paths."""

    roots: np.ndarray
    """(R, n) complex roots, each refined by Newton on P."""
    paths: int
    diverged: int
    """Paths that went to infinity (or ended at no root: creeping towards one at infinity)."""
    failed: int
    """Paths whose step length collapsed before t = 1 (a near-singular path; its root may be missed)."""


def solve_all(system: PolynomialSystem, *, seed: int = 2026, max_paths: int = MAX_PATHS) -> Roots:
    """Every isolated finite root of ``system`` (complex), by a total-degree homotopy."""
    return solve_many([system], seed=seed, max_paths=max_paths)[0]


def solve_many(systems: list[PolynomialSystem], *, seed: int = 2026, max_paths: int = MAX_PATHS) -> list[Roots]:
    """:func:`solve_all` for several systems of the same shape (a parameter's values), their
    paths tracked together.

    The paths run in projective space — x = y/y₀ on a random affine patch a·(y₀, y) = 1 — so the
    paths to roots at infinity (most of them for the deficient slow-flow systems) stay finite and
    end with y₀ → 0 instead of stalling."""
    systems = _common_monomials(systems)
    n = systems[0].exps.shape[1]
    d = np.max([s.degrees for s in systems], axis=0)
    count = int(np.prod(d.astype(float)))
    if count > max_paths:
        raise InputError(
            f"all steady states: Bézout number {count:,} of {n} equations of degrees {d.tolist()} is over "
            f"the budget of {max_paths:,} homotopy paths; allowed: fewer modes in the declared relations, a lower "
            "order, or a larger max_paths"
        )
    rng = np.random.default_rng(seed)
    gamma = np.exp(2j * np.pi * rng.random())
    patch = rng.normal(size=n + 1) + 1j * rng.normal(size=n + 1)
    homogeneous = [_homogenize(s, d, patch) for s in systems]
    target = PolynomialSystem(homogeneous[0].exps, np.stack([s.coef for s in homogeneous]))
    grids = np.meshgrid(*[np.exp(2j * np.pi * np.arange(k) / k) for k in d], indexing="ij")
    zeta = np.column_stack([np.ones(count), *[g.ravel() for g in grids]]).astype(complex)
    start = np.tile(zeta / (zeta @ patch)[:, None], (len(systems), 1))
    Y = start.copy()
    owner = np.repeat(np.arange(len(systems)), count)
    ended = np.zeros(len(Y), dtype=bool)
    todo = np.arange(len(Y))
    for attempt in range(1 + RETRIES):  # a failed path again from its start, on another γ's paths
        if attempt:
            gamma = np.exp(2j * np.pi * rng.random())
            Y[todo] = start[todo]
        batch = _joint(target, _start_system(d, patch, gamma))
        Z = Y[todo]
        with np.errstate(all="ignore"):  # a path that overflows fails its corrector and is dropped
            ended[todo] = _track(batch, owner[todo], n + 1, Z)
        Y[todo] = Z
        todo = todo[~ended[todo]]
        if not todo.size:
            break
    at_infinity = np.abs(Y[:, 0]) < np.abs(Y).max(axis=1) / INFINITE
    finite = ended & ~at_infinity
    batch = PolynomialSystem(systems[0].exps, np.stack([s.coef for s in systems]))
    with np.errstate(all="ignore"):
        X, converged = _newton(batch, owner[finite], Y[finite, 1:] / Y[finite, :1])
    out = []
    for b, s in enumerate(systems):
        mine = owner == b
        with np.errstate(all="ignore"):
            roots, accepted = _refine(s, X[(owner[finite] == b) & converged])
        out.append(Roots(roots, count, int((mine & ended).sum()) - accepted, int(mine.sum() - (mine & ended).sum())))
    return out


FAR = 100.0
"""Past t = 0.95, a path with |x| beyond this is heading to a root at infinity and is stopped
there (the last stretch to t = 1 is where such paths crawl): steady states of slow flows are
modal amplitudes in the model's units, never that large."""

END = 1e-6
"""A path is done at t = 1 − END: Newton on P takes it the rest of the way (1e-6 from a
nonsingular root, (1e-6)^(1/m) from a root of multiplicity m; a point it does not converge from,
as on a path heading to a root at infinity, is dropped), instead of crawling towards t = 1 with
ever shorter steps (23 of the 83 tracker steps at trbp's seed values)."""

RETRIES = 2
"""Times a path that failed (its step shrank to nothing short of t = 1: it passed too near a
singular point) is tracked again from its start root with a fresh random γ, whose paths avoid
that point (with probability one): the roots at its end would otherwise be missing."""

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


def _track(batch: PolynomialSystem, owner: np.ndarray, start: int, Y: np.ndarray) -> np.ndarray:
    """Every path from t = 0 to 1 (``Y`` updated in place); returns which paths ended."""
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


def _homogenize(system: PolynomialSystem, degrees: np.ndarray, patch: np.ndarray) -> PolynomialSystem:
    """y₀^{d_i} P_i(y/y₀) for each equation, and the patch a·y − 1, over y = (y₀, y₁ … yₙ)."""
    T, n = system.exps.shape
    rows = [np.column_stack([degrees[i] - system.exps.sum(axis=1), system.exps]) for i in range(n)]
    exps = np.vstack(rows + [np.eye(n + 1, dtype=int), np.zeros((1, n + 1), dtype=int)])
    coef = np.zeros((*system.coef.shape[:-2], n + 1, len(exps)), dtype=complex)
    for i in range(n):
        coef[..., i, i * T : (i + 1) * T] = system.coef[..., i, :]
    coef[..., n, n * T : n * T + n + 1] = patch
    coef[..., n, -1] = -1.0
    keep = np.all(exps >= 0, axis=1)
    exps, coef = exps[keep], coef[..., keep]
    unique = np.unique(exps, axis=0)  # equal degrees: the equations' blocks coincide
    return PolynomialSystem(unique, _over(unique, exps, coef))


def _start_system(degrees: np.ndarray, patch: np.ndarray, gamma: complex) -> PolynomialSystem:
    """γ·(y_i^{d_i} − y₀^{d_i}) and γ·(a·y − 1): its roots are y = ζ/(a·ζ), ζ = (1, roots of unity)."""
    n = len(degrees)
    exps = np.zeros((2 * n + n + 2, n + 1), dtype=int)
    coef = np.zeros((n + 1, len(exps)), dtype=complex)
    for i in range(n):
        exps[2 * i, i + 1] = exps[2 * i + 1, 0] = degrees[i]
        coef[i, 2 * i], coef[i, 2 * i + 1] = gamma, -gamma
    for k in range(n + 1):
        exps[2 * n + k, k] = 1
        coef[n, 2 * n + k] = gamma * patch[k]
    coef[n, -1] = -gamma
    return PolynomialSystem(exps, coef)


def _joint(target: PolynomialSystem, start: PolynomialSystem) -> PolynomialSystem:
    """Target (batch) and start system as one batch whose rows are both, over their monomials'
    union, so that each evaluation of the homotopy computes the monomials once."""
    union = np.unique(np.vstack([target.exps, start.exps]), axis=0)
    rows = _over(union, target.exps, target.coef)
    extra = np.broadcast_to(_over(union, start.exps, start.coef), (rows.shape[0], *start.coef.shape[:-1], len(union)))
    return PolynomialSystem(union, np.concatenate([rows, extra], axis=1))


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


def _newton(batch: PolynomialSystem, owner: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Newton on P from each end point X[i] (of the system ``owner[i]`` of ``batch``), up to 30
    steps, a point left alone once its step is below 1e-14 (relative); and which converged (its
    last step below 1e-9: an end point near a root at infinity creeps outwards instead)."""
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


def _refine(system: PolynomialSystem, X: np.ndarray) -> tuple[np.ndarray, int]:
    """The converged end points ``X`` that are roots of P (the residual at rounding level), one per
    cluster; and how many end points were roots."""
    out: list[np.ndarray] = []
    if len(X):
        value, _ = system.evaluate(X)
        size = np.abs(PolynomialSystem(system.exps, np.abs(system.coef)).evaluate(np.abs(X))[0])
        floor = 1e-13 * np.abs(system.coef).max(axis=-1)  # absolute, for roots at or next to 0
        ok = np.all(np.isfinite(value), axis=1) & np.all(np.abs(value) <= 1e-9 * size + floor, axis=1)
        X = X[ok]
    for x in X:
        if all(np.abs(x - y).max() > 1e-7 * (1 + np.abs(x).max()) for y in out):
            out.append(x)
    return np.array(out).reshape(len(out), system.exps.shape[1]), len(X)


def real_roots(roots: np.ndarray, tol: float = 1e-7) -> np.ndarray:
    """The real ones among complex roots (imaginary parts below ``tol`` relative), as real arrays."""
    if len(roots) == 0:
        return np.zeros((0, roots.shape[1] if roots.ndim == 2 else 0))
    scale = 1 + np.abs(roots).max(axis=1)
    keep = np.abs(np.imag(roots)).max(axis=1) < tol * scale
    return np.real(roots[keep])
