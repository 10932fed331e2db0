"""``elastic-pendulum``: the planar spring pendulum — a point mass on a linear spring hanging from a
fixed pivot — the reference two-degree-of-freedom system for 2:1 internal (autoparametric)
resonance (Nayfeh & Mook, *Nonlinear Oscillations*, §6.5; A. Vitt, G. Gorelik 1933).

Coordinates: the spring's elongation ``u`` beyond its rest length (static value m g/k) and the
swing angle ``theta`` from the downward vertical. Viscous damping on both rates, a harmonic force
along the spring. The defaults put the spring frequency √(k/m) at exactly twice the swing
frequency √(g/ℓ) with ℓ = L + m g/k (k = 3 m g / L).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..mechanics import ModelDefinition

if TYPE_CHECKING:
    from ._model import Model


def declare(s: Any) -> None:
    s.title = "Elastic (spring) pendulum"
    s.description = (
        "Point mass on a linear spring from a fixed pivot, swinging in a vertical plane; "
        "damping on the stretch and swing rates, a harmonic force along the spring."
    )
    s.reference = "A. H. Nayfeh, D. T. Mook, Nonlinear Oscillations, Wiley 1979, §6.5 (2:1 internal resonance)"
    A = dict(provenance="assumed")
    m = s.parameter("m", 1.0, unit="kg", positive=True, role="inertia", description="particle mass", **A)
    k = s.parameter(
        "k",
        3 * 9.81,
        unit="N/m",
        positive=True,
        role="stiffness",
        description="spring stiffness (default: k = 3mg/L, spring frequency = 2 × swing frequency)",
        **A,
    )
    L = s.parameter("L", 1.0, unit="m", positive=True, role="geometry", description="rest length of the spring", **A)
    g = s.parameter("g", 9.81, unit="m/s^2", nonnegative=True, role="gravity", **A)
    cu = s.parameter(
        "cu", 0.02, unit="N*s/m", nonnegative=True, role="damping", description="damping on the stretch rate", **A
    )
    ct = s.parameter(
        "ctheta",
        0.005,
        unit="N*m*s",
        nonnegative=True,
        role="damping",
        symbol="c_θ",
        description="damping on the swing rate",
        **A,
    )
    F = s.parameter("F", 0.0, unit="N", role="forcing", description="amplitude of the force along the spring", **A)
    W = s.parameter(
        "Omega",
        5.4249,
        unit="rad/s",
        symbol="Ω",
        nonnegative=True,
        role="frequency",
        description="frequency of the force along the spring",
        **A,
    )
    u = s.coordinate("u", unit="m", description="elongation of the spring beyond its rest length")
    th = s.coordinate("theta", description="swing angle from the downward vertical", symbol="θ")
    t = s.t
    s.particle("bob", m, (L + u) * s.e(th), radius=0.06)
    s.gravity(g)
    s.spring("spring", k=k, elongation=u, between=("origin", "bob"))
    s.damper("stretch damper", cu, u.diff(t))
    s.damper("swing damper", ct, th.diff(t))
    s.harmonic("force along the spring", "force", F, W, "bob", direction=s.e(th))


def equilibrium(p: Mapping[str, float], d: Mapping[str, float]) -> list[float]:
    return [p["m"] * p["g"] / p["k"], 0.0]


def initial_state(model: Model) -> np.ndarray:
    """The spring stretched 2 cm beyond its static length, the swing started at 0.01 rad: the
    energy then flows back and forth between stretch and swing."""
    q = model.equilibrium()
    return np.array([q[0] + 0.02, 0.01, 0.0, 0.0])


DEFINITION = ModelDefinition("elastic-pendulum", declare, equilibrium=equilibrium, initial_state=initial_state)
