"""Bifurcations of periodic orbits between consecutive points of a branch: folds (the branch turns
back in λ; a multiplier passes +1), period doublings (a real multiplier passes −1), Neimark–Sacker
points (a complex pair leaves or enters the unit circle) and branch points (det(M − I) changes sign
where the branch does not turn), each located by interpolation between the two points."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..steady import hermite_turn, hermite_value
from ._branch import OrbitPoint


@dataclass
class Bifurcation:
    """A bifurcation located on branch ``branch`` at ``value``, with the interpolated state and
    the multipliers of the nearer point."""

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


def _crossing(fa: float, fb: float) -> float:
    return fa / (fa - fb) if fa != fb else 0.5


def detect(points: list[OrbitPoint], branch: int, scale: np.ndarray) -> list[Bifurcation]:
    """Every bifurcation between consecutive points of one branch."""
    out: list[Bifurcation] = []
    for a, b in zip(points, points[1:]):
        nearer = a.multipliers
        fold = a.tangent[-1] * b.tangent[-1] < 0
        if fold:  # λ of the turn from the cubic through both points, the state interpolated
            sigma = hermite_turn(*_hermite(a, b, scale))
            _, state = _lerp(a, b, sigma)
            out.append(Bifurcation("fold", hermite_value(*_hermite(a, b, scale), sigma), branch, state, nearer))
        pd_a, pd_b = float(np.real(np.prod(1 + a.multipliers))), float(np.real(np.prod(1 + b.multipliers)))
        if pd_a * pd_b < 0:  # only a real multiplier passing -1 changes the sign of det(M + I)
            sigma = _crossing(pd_a, pd_b)
            value, state = _lerp(a, b, sigma)
            out.append(Bifurcation("period-doubling", value, branch, state, nearer))
        ca, cb = _outer_complex(a.multipliers), _outer_complex(b.multipliers)
        if (
            (ca > 0) != (cb > 0)
            and _complex_radius(a.multipliers) is not None
            and _complex_radius(b.multipliers) is not None
        ):
            ra, rb = _complex_radius(a.multipliers), _complex_radius(b.multipliers)
            sigma = _crossing(ra - 1.0, rb - 1.0)  # type: ignore[operator]
            value, state = _lerp(a, b, sigma)
            out.append(Bifurcation("neimark-sacker", value, branch, state, nearer))
        da, db = float(np.real(np.prod(a.multipliers - 1))), float(np.real(np.prod(b.multipliers - 1)))
        if da * db < 0 and not fold:
            sigma = _crossing(da, db)
            value, state = _lerp(a, b, sigma)
            out.append(Bifurcation("branch-point", value, branch, state, nearer))
    return out


def _outer_complex(m: np.ndarray) -> int:
    """How many multipliers with a non-zero imaginary part lie outside the unit circle."""
    return int(np.sum((np.abs(np.imag(m)) > 1e-9) & (np.abs(m) > 1.0)))


def _complex_radius(m: np.ndarray) -> float | None:
    """The largest modulus of the multipliers with a non-zero imaginary part, or None."""
    c = m[np.abs(np.imag(m)) > 1e-9]
    return float(np.max(np.abs(c))) if c.size else None
