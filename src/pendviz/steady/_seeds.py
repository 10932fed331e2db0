"""All-solutions seeding of a response curve: every real steady state at a few values spread over
the range (the roots of the polynomial fixed-point system, :mod:`._homotopy`), each one not on a
branch found so far continued both ways — so branches that touch neither the start of the range
nor a branch point (detached branches, isolas, the nontrivial responses of sub- and
superharmonic resonances) are found too."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..continuation import newton, tangent
from ._continuation import Path, continue_branch
from ._homotopy import MAX_PATHS, real_roots, solve_many

if TYPE_CHECKING:
    from ._systems import SlowFlowSystem

SEEDS = 9
"""Values of the varied parameter, evenly spread over the range (ends included), at which every
steady state is computed. A closed branch lying wholly between two of them can be missed."""


def seed_values(lo: float, hi: float, count: int = SEEDS) -> np.ndarray:
    return np.linspace(lo, hi, count)


def steady_states(sys: SlowFlowSystem, lams: np.ndarray, max_paths: int = MAX_PATHS) -> tuple[list[np.ndarray], int]:
    """Every real steady state at each λ (rows of Cartesian variables), and how many homotopy
    paths failed before reaching a root (each may be a missed state)."""
    found = solve_many([sys.polynomial(float(lam)) for lam in lams], max_paths=max_paths)
    states = []
    for lam, roots in zip(lams, found):
        out: list[np.ndarray] = []
        for x in real_roots(roots.roots):
            x = newton(sys.F, sys.J, x, float(lam))
            if x is not None and all(np.abs(x - y).max() > 1e-8 * (1 + np.abs(x).max()) for y in out):
                out.append(x)
        states.append(np.array(out).reshape(len(out), len(sys.variables)))
    return states, sum(r.failed for r in found)


def on_branch(sys: SlowFlowSystem, x: np.ndarray, lam: float, path: Path) -> bool:
    """Whether the steady state x at λ has the amplitudes of a point of ``path`` at the same λ
    (the phase-shifted copies of a sub- or superharmonic response count as the same branch)."""
    amps = sys.amplitudes(x)[0]
    lams = np.array(path.lam)
    scale = 1e-6 * (1 + float(np.abs(amps).max()))
    for k in np.flatnonzero((lams[:-1] - lam) * (lams[1:] - lam) <= 0):
        w = 0.0 if lams[k + 1] == lams[k] else (lam - lams[k]) / (lams[k + 1] - lams[k])
        guess = (1 - w) * path.x[k] + w * path.x[k + 1]
        y = newton(sys.F, sys.J, guess, lam)
        if y is not None and np.abs(sys.amplitudes(y)[0] - amps).max() < scale:
            return True
    return False


def both_ways(
    sys: SlowFlowSystem, x: np.ndarray, lam: float, bounds: tuple[float, float], step: float, budget: int
) -> Path:
    """The branch through (x, λ), continued in both directions (once if it closes on itself)."""
    t0 = tangent(sys.J, sys.dlam, x, lam, None)
    law = sys.law(*bounds)
    ahead = continue_branch(sys.F, sys.J, sys.dlam, x, lam, t0, bounds, step=step, max_points=budget, law=law)
    if ahead.closed:
        return ahead
    back = continue_branch(sys.F, sys.J, sys.dlam, x, lam, -t0, bounds, step=step, max_points=budget, law=law)
    return Path(
        back.x[::-1] + ahead.x[1:],
        back.lam[::-1] + ahead.lam[1:],
        [-t for t in back.tangents[::-1]] + ahead.tangents[1:],
        truncated=ahead.truncated or back.truncated,
    )
