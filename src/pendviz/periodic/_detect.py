"""Bifurcations of periodic orbits between consecutive points of a branch: folds (the branch turns
back in λ; a multiplier passes +1), period doublings (a real multiplier passes −1), Neimark–Sacker
points (a complex pair leaves or enters the unit circle) and branch points (det(M − I) changes sign
where the branch does not turn), each located by interpolation between the two points."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..continuation import crossing, fold_between, sign_changes
from ._branch import OrbitPoint


@dataclass
class Bifurcation:
    """A bifurcation located on branch ``branch`` at ``value``, with the interpolated state and
    the multipliers of the nearer point.

    Attributes
    ----------
    kind : str
        "fold", "period-doubling", "neimark-sacker" or "branch-point".
    value : float
        The varied parameter there, in its unit.
    branch : int
        Index into the curve's branches.
    state : (state_size,) ndarray
        The orbit's state at the excitation's phase 0, interpolated.
    multipliers : complex ndarray
        The Floquet multipliers of the nearer computed orbit.
    """

    kind: str
    """"fold", "period-doubling", "neimark-sacker" or "branch-point"."""
    value: float
    branch: int
    state: np.ndarray
    multipliers: np.ndarray

    def to_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "value": self.value, "branch": self.branch, "state": self.state.tolist()}


def _hermite(a: OrbitPoint, b: OrbitPoint, scale: np.ndarray) -> tuple[float, float, float, float]:
    """(λ at a, λ at b, dλ/dσ at a, at b) of the cubic Hermite λ(σ), σ ∈ [0, 1], through both
    points with the tangents' λ components (σ along the scaled chord)."""
    s = float(np.linalg.norm((b.unknowns - a.unknowns) * scale))
    return a.value, b.value, s * a.tangent[-1] / scale[-1], s * b.tangent[-1] / scale[-1]


def _lerp(a: OrbitPoint, b: OrbitPoint, sigma: float) -> tuple[float, np.ndarray]:
    return a.value + sigma * (b.value - a.value), a.state + sigma * (b.state - a.state)


def detect(points: list[OrbitPoint], branch: int, scale: np.ndarray) -> list[Bifurcation]:
    """Every bifurcation between consecutive points of one branch (the test functions of all the
    points computed together; only the pairs where one changes are looked at)."""
    if len(points) < 2:
        return []
    mu = np.array([p.multipliers for p in points])
    turn = np.array([p.tangent[-1] for p in points])
    doubling = np.real(np.prod(1 + mu, axis=1))  # only a real multiplier passing -1 changes its sign
    branching = np.real(np.prod(mu - 1, axis=1))
    complex_pair = np.abs(np.imag(mu)) > 1e-9
    outer = np.any(complex_pair & (np.abs(mu) > 1.0), axis=1)
    radius = np.where(complex_pair, np.abs(mu), -np.inf).max(axis=1)
    fold, doubles, branches = sign_changes(turn), sign_changes(doubling), sign_changes(branching)
    leaves = (outer[:-1] != outer[1:]) & np.isfinite(radius[:-1]) & np.isfinite(radius[1:])
    flagged = fold | doubles | leaves | branches
    out: list[Bifurcation] = []
    for k in np.flatnonzero(flagged):
        a, b = points[k], points[k + 1]
        nearer = a.multipliers
        if fold[k]:  # λ of the turn from the cubic through both points, the state interpolated
            sigma, value = fold_between(*_hermite(a, b, scale))
            _, state = _lerp(a, b, sigma)
            out.append(Bifurcation("fold", value, branch, state, nearer))
        if doubles[k]:
            value, state = _lerp(a, b, crossing(doubling[k], doubling[k + 1]))
            out.append(Bifurcation("period-doubling", value, branch, state, nearer))
        if leaves[k]:
            value, state = _lerp(a, b, crossing(radius[k] - 1.0, radius[k + 1] - 1.0))
            out.append(Bifurcation("neimark-sacker", value, branch, state, nearer))
        if branches[k] and not fold[k]:
            value, state = _lerp(a, b, crossing(branching[k], branching[k + 1]))
            out.append(Bifurcation("branch-point", value, branch, state, nearer))
    return out
