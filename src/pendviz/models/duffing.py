"""``duffing``: the Duffing oscillator x'' + 2μx' + ω₀²x + α₂x² + αx³ = F cos Ωt (α₂ = 0 by
default), the reference system of the asymptotic engine (Nayfeh & Mook, *Nonlinear Oscillations*, ch. 4)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..mechanics import ModelDefinition

if TYPE_CHECKING:
    from ._model import Model


def declare(s: Any) -> None:
    s.title = "Duffing oscillator"
    s.description = "Unit mass on a hardening (α > 0) or softening cubic spring, damped and forced."
    s.reference = "A. H. Nayfeh, D. T. Mook, Nonlinear Oscillations, Wiley 1979, ch. 4"
    s.time_unit = "dimensionless"
    s.length_unit = "dimensionless"
    mu = s.parameter(
        "mu",
        0.05,
        unit="dimensionless",
        symbol="μ",
        description="damping ratio times ω₀",
        nonnegative=True,
        provenance="assumed",
        role="damping",
    )
    w0 = s.parameter(
        "omega0",
        1.0,
        unit="dimensionless",
        symbol="ω₀",
        description="linear natural frequency",
        positive=True,
        provenance="assumed",
        role="stiffness",
    )
    alpha = s.parameter(
        "alpha",
        0.1,
        unit="dimensionless",
        symbol="α",
        description="cubic stiffness",
        provenance="assumed",
        role="stiffness",
    )
    alpha2 = s.parameter(
        "alpha2",
        0.0,
        unit="dimensionless",
        symbol="α₂",
        description="quadratic stiffness",
        provenance="assumed",
        role="stiffness",
    )
    F = s.parameter(
        "F", 0.1, unit="dimensionless", description="forcing amplitude", provenance="assumed", role="forcing"
    )
    W = s.parameter(
        "Omega",
        1.0,
        unit="dimensionless",
        symbol="Ω",
        description="forcing frequency",
        nonnegative=True,
        provenance="assumed",
        role="frequency",
    )
    x = s.coordinate("x", unit="dimensionless", description="displacement")
    s.particle("mass", 1, s.vec(x, 0), radius=0.1)
    s.spring("spring", k=w0**2, k3=alpha, elongation=x)
    s.potential_energy(alpha2 * x**3 / 3)
    s.damper("damper", 2 * mu, x.diff(s.t))
    s.harmonic("F", "generalized", F, W, x)


def initial_state(model: Model) -> list[float]:
    return [1.0, 0.0]


DEFINITION = ModelDefinition("duffing", declare, initial_state=initial_state)
