"""Every isolated root of a small polynomial system, by a total-degree homotopy.

Why our own: the slow flows' fixed-point systems are small (2 to 6 Cartesian variables, degree 3
to 5), so the Bézout number of paths is at most a few thousand, each tracked by compiled code
(:mod:`._tracker`; all at once as numpy arrays where it is not built). The one packaged alternative, bertini2, is GPL-3 and cannot be a dependency of an
MIT package (see ``docs/steady_states.md``).

The homotopy H(x, t) = (1 − t)·γ·G(x) + t·P(x), G_i = x_i^{d_i} − 1 (d_i the degree of P_i) and
a random complex γ (the "gamma trick"), joins the Π d_i known roots of G at t = 0 to every isolated
root of P at t = 1 with probability one; the paths run in projective space, and those ending
beyond :data:`INFINITE` go to roots at infinity and are dropped. Each step: a Runge–Kutta
predictor along dx/ds = −(1 − t)·H_x⁻¹ H_t in s = −ln(1 − t) (see :data:`._tracker.MAX_DS`) and Newton
correctors, the step length per path halved on failure and grown on success.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..asymptotics import monomials
from ..errors import InputError
from ._polynomial import PolynomialSystem, on_monomials
from ._tracker import newton_refine, track

MAX_PATHS = 300
"""Default budget of the Bézout number Π d_i (the paths tracked): up to two modes in declared
relations at cubic order (81 paths), or one mode at any order (Duffing's nine seed values, 81
paths together: 0.013 s compiled, 0.049 s on numpy). Three modes (729 paths) take about 0.5 s per
value compiled (trbp's three primary resonances: 0.50 s, 1.65 s on numpy): raise it with
``max_paths=`` knowing that."""

INFINITE = 1e4
"""An end point whose largest |x_i| passes this counts as a root at infinity: the paths to the
(multiple) roots at infinity of the slow-flow systems end in double precision near |x| ~ 1e5, and
no steady state of a slow flow (modal amplitudes in the model's units) is that large."""


def _common_monomials(systems: list[PolynomialSystem]) -> list[PolynomialSystem]:
    """The systems over the union of their monomials (zero coefficients where one lacks a term)."""
    if all(s.exps.shape == systems[0].exps.shape and np.array_equal(s.exps, systems[0].exps) for s in systems):
        return systems
    union = np.unique(np.vstack([s.exps for s in systems]), axis=0)
    return [PolynomialSystem(union, on_monomials(union, s.exps, s.coef)) for s in systems]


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
    target = _homogenize(PolynomialSystem(systems[0].exps, np.stack([s.coef for s in systems])), d, patch)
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
            ended[todo] = track(batch, owner[todo], n + 1, Z)
        Y[todo] = Z
        todo = todo[~ended[todo]]
        if not todo.size:
            break
    at_infinity = np.abs(Y[:, 0]) < np.abs(Y).max(axis=1) / INFINITE
    finite = ended & ~at_infinity
    batch = PolynomialSystem(systems[0].exps, np.stack([s.coef for s in systems]))
    with np.errstate(all="ignore"):
        X, converged = newton_refine(batch, owner[finite], Y[finite, 1:] / Y[finite, :1])
    out = []
    for b, s in enumerate(systems):
        mine = owner == b
        with np.errstate(all="ignore"):
            roots, accepted = _refine(s, X[(owner[finite] == b) & converged])
        out.append(Roots(roots, count, int((mine & ended).sum()) - accepted, int(mine.sum() - (mine & ended).sum())))
    return out


RETRIES = 2
"""Times a path that failed (its step shrank to nothing short of t = 1: it passed too near a
singular point) is tracked again from its start root with a fresh random γ, whose paths avoid
that point (with probability one): the roots at its end would otherwise be missing."""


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
    return PolynomialSystem(unique, on_monomials(unique, exps, coef))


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
    rows = on_monomials(union, target.exps, target.coef)
    extra = np.broadcast_to(
        on_monomials(union, start.exps, start.coef), (rows.shape[0], *start.coef.shape[:-1], len(union))
    )
    return PolynomialSystem(union, np.concatenate([rows, extra], axis=1))


def _refine(system: PolynomialSystem, X: np.ndarray) -> tuple[np.ndarray, int]:
    """The converged end points ``X`` that are roots of P (the residual at rounding level), one per
    cluster; and how many end points were roots."""
    out: list[np.ndarray] = []
    if len(X):
        with np.errstate(all="ignore"):  # an overflowing point is not finite, hence not a root
            mono = monomials(X, system.exps)  # (points, terms)
            value = mono @ system.coef.T  # P at each point, and Σ|c|·|monomial|, its size:
            size = np.abs(mono) @ np.abs(system.coef).T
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
