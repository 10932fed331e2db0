"""Bifurcations of periodic orbits between consecutive points of a branch: folds (the branch turns
back in λ; a multiplier passes +1), period doublings (a real multiplier passes −1), Neimark–Sacker
points (a complex pair leaves or enters the unit circle) and branch points (det(M − I) changes sign
where the branch does not turn), each located by interpolation between the two points."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


def _hermite_turn(a: OrbitPoint, b: OrbitPoint, scale: np.ndarray) -> float:
    """Where λ turns between a and b: the stationary point of the cubic Hermite λ(σ)."""
    p0, p1, m0, m1 = _hermite(a, b, scale)
    # λ'(σ) = 3c3 σ² + 2c2 σ + m0 with the Hermite coefficients
    c2 = 3 * (p1 - p0) - 2 * m0 - m1
    c3 = 2 * (p0 - p1) + m0 + m1
    roots = np.roots([3 * c3, 2 * c2, m0]) if abs(c3) > 1e-300 else np.roots([2 * c2, m0])
    real = [float(r.real) for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and -1e-9 <= r.real <= 1 + 1e-9]
    sigma = min(real, key=lambda r: abs(r - 0.5)) if real else 0.5
    return sigma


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
            sigma = _hermite_turn(a, b, scale)
            _, state = _lerp(a, b, sigma)
            out.append(Bifurcation("fold", _hermite_value(a, b, scale, sigma), branch, state, nearer))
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


def _hermite_value(a: OrbitPoint, b: OrbitPoint, scale: np.ndarray, sigma: float) -> float:
    p0, p1, m0, m1 = _hermite(a, b, scale)
    h00 = 2 * sigma**3 - 3 * sigma**2 + 1
    h10 = sigma**3 - 2 * sigma**2 + sigma
    h01 = -2 * sigma**3 + 3 * sigma**2
    h11 = sigma**3 - sigma**2
    return float(h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1)


def _outer_complex(m: np.ndarray) -> int:
    """How many multipliers with a non-zero imaginary part lie outside the unit circle."""
    return int(np.sum((np.abs(np.imag(m)) > 1e-9) & (np.abs(m) > 1.0)))


def _complex_radius(m: np.ndarray) -> float | None:
    """The largest modulus of the multipliers with a non-zero imaginary part, or None."""
    c = m[np.abs(np.imag(m)) > 1e-9]
    return float(np.max(np.abs(c))) if c.size else None
