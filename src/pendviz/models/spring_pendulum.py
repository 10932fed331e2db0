"""``spring-pendulum``: a rigid body hanging on a cubic spring from a fixed point, with a force
along the spring and moments on both angles (seed 003). Dimensionless: lengths in L = L₀ + X_r,
time τ = ω₁t with ω₁² = k₁/m, energies in m L² ω₁².

ξ is the elongation measured from the static elongation ξ_r (α ξ_r³ + ξ_r = w₂²). The body's
radius of gyration about its attachment point A is r = R_A/L with r² = s/κ = s w₂²/w₃²; the third
equation is Lagrange's equation for γ divided by r² (so the paper's f₃, c₃ are per m R_A²).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from ..mechanics import ModelDefinition

if TYPE_CHECKING:
    from ._model import Model

_ERRATA = [
    "eq (1): the coefficient 'e' of sin(φ−γ)γ̈ is s",
    "eq (2): '2ξφ̇ + 2ξφ̇' is 2(1+ξ)ξ̇φ̇ (dots possibly lost in the text extraction: 2ξ̇φ̇ + 2ξξ̇φ̇ is right)",
    "eq (3): 'ẋ' is ξ̇, and the φ̈ term needs the factor (1+ξ)",
    "ω₃² = Sg/R_A is dimensionally wrong: ω₃² = gS/R_A²; f₃ = M₀₂/(mR_A²ω₁²), c₃ = C₃/(mR_A²ω₁)",
]


def declare(s: Any) -> None:
    s.title = "Spring physical pendulum with three excitations"
    s.description = (
        "A rigid body (eccentricity s between attachment A and centre C) hangs from a fixed point on a "
        "cubic spring; a harmonic force along the spring and harmonic moments on the spring angle and on "
        "the body; viscous dampers on the three coordinates."
    )
    s.reference = (
        "'External and internal resonances in a mass-spring-damper system with 3-dof' (title as printed; authors, "
        "journal and year not printed), eqs (1)-(4)"
    )
    s.time_unit = "dimensionless"
    s.length_unit = "dimensionless"
    s.errata = list(_ERRATA)
    D = dict(unit="dimensionless")
    alpha = s.parameter("alpha", 0.25, symbol="α", role="stiffness", description="k₂L²/k₁", **D)
    w2 = s.parameter("w2", 0.32, symbol="w₂", positive=True, role="gravity", description="√(g/L)/ω₁", **D)
    s.parameter("w3", 0.24, symbol="w₃", positive=True, role="gravity", description="√(gS)/(R_A ω₁)", **D)
    sp_ = s.parameter("s", 0.03, positive=True, role="geometry", description="S/L (printed as 'e')", **D)
    c = [
        s.parameter(f"c{j}", v, symbol=f"c{'₁₂₃'[j - 1]}", nonnegative=True, role="damping", **D)
        for j, v in ((1, 0.1), (2, 0.01), (3, 0.001))
    ]
    f = [
        s.parameter(f"f{j}", v, symbol=f"f{'₁₂₃'[j - 1]}", role="forcing", **D)
        for j, v in ((1, 1.0), (2, 0.05), (3, 0.01))
    ]
    p = [
        s.parameter(f"p{j}", v, symbol=f"p{'₁₂₃'[j - 1]}", nonnegative=True, role="frequency", **D)
        for j, v in ((1, 3.13), (2, 1.58), (3, 1.78))
    ]
    xi_r, r2 = s.derived("xi_r"), s.derived("r2")
    xi = s.coordinate("xi", unit="dimensionless", description="elongation from the static one, over L", symbol="ξ")
    phi = s.coordinate("phi", description="spring angle from the downward vertical", symbol="φ")
    gamma = s.coordinate("gamma", description="angle of AC from the downward vertical", symbol="γ")
    t = s.t
    attach = s.point("A", (1 + xi) * s.e(phi))
    shape = {"type": "rod", "from": "A", "to": "C", "width": 0.02}
    s.rigid_body("body", 1, attach + sp_ * s.e(gamma), gamma, r2 - sp_**2, shape=shape)
    s.point("C", attach + sp_ * s.e(gamma))
    s.gravity(w2**2)
    s.spring("spring", k=1, k3=alpha, elongation=xi, preload=xi_r, between=("origin", "A"))
    s.damper("c1", c[0], xi.diff(t), between=("origin", "A"))
    s.damper("c2", c[1], phi.diff(t))
    s.damper("c3", r2 * c[2], gamma.diff(t))
    s.harmonic("force", "generalized", f[0], p[0], xi)
    s.harmonic("moment on phi", "generalized", f[1], p[1], phi)
    s.harmonic("moment on gamma", "generalized", f[2], p[2], gamma, weight=r2)


def static_elongation(alpha: float, w2: float) -> float:
    """The real root ξ_r > 0 of α ξ³ + ξ = w₂² (eq (4)), by Newton's method."""
    target = w2**2
    x = target
    for _ in range(100):
        step = (alpha * x**3 + x - target) / (3 * alpha * x**2 + 1)
        x -= step
        if abs(step) < 1e-16 * max(1.0, abs(x)):
            break
    return x


def derived(p: Mapping[str, float]) -> dict[str, float]:
    if p["alpha"] < 0:
        disc = 1 + 3 * p["alpha"] * (static_elongation(p["alpha"], p["w2"]) ** 2)
        if disc <= 0:
            raise InputError(f"parameter alpha={p['alpha']:g} leaves no stable static elongation; allowed: >= 0")
    r2 = p["s"] * p["w2"] ** 2 / p["w3"] ** 2
    if r2 <= p["s"] ** 2:
        raise InputError(
            f"parameters s={p['s']:g}, w2={p['w2']:g}, w3={p['w3']:g} give a body whose radius of gyration "
            f"about A is below its eccentricity; allowed: w2²/w3² > s"
        )
    return {"xi_r": static_elongation(p["alpha"], p["w2"]), "r2": r2}


def initial_state(model: Model) -> list[float]:
    return [0.04, 0.04, 0.004, 0.0, 0.0, 0.0]


def from_physical(
    *,
    m: float,
    k1: float,
    k2: float,
    L0: float,
    S: float,
    R_A: float,
    g: float = 9.81,
    C: tuple[float, float, float] = (0.0, 0.0, 0.0),
    F0: float = 0.0,
    M01: float = 0.0,
    M02: float = 0.0,
    Omega: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> dict[str, float]:
    """Dimensionless parameters from physical ones (SI: kg, N/m, N/m³, m, m/s², N·s/m and N·m·s, N,
    N·m, rad/s); returns keyword arguments for ``load_model("spring-pendulum", ...)``."""
    Xr = _physical_static(m, k1, k2, g)
    L = L0 + Xr
    w1 = math.sqrt(k1 / m)
    return {
        "alpha": k2 * L**2 / k1,
        "w2": math.sqrt(g / (L * w1**2)),
        "w3": math.sqrt(g * S / (R_A**2 * w1**2)),
        "s": S / L,
        "c1": C[0] / (m * w1),
        "c2": C[1] / (m * L**2 * w1),
        "c3": C[2] / (m * R_A**2 * w1),
        "f1": F0 / (m * L * w1**2),
        "f2": M01 / (m * L**2 * w1**2),
        "f3": M02 / (m * R_A**2 * w1**2),
        "p1": Omega[0] / w1,
        "p2": Omega[1] / w1,
        "p3": Omega[2] / w1,
    }


def _physical_static(m: float, k1: float, k2: float, g: float) -> float:
    x = m * g / k1
    for _ in range(100):
        step = (k1 * x + k2 * x**3 - m * g) / (k1 + 3 * k2 * x**2)
        x -= step
        if abs(step) < 1e-16 * max(1.0, abs(x)):
            break
    return x


DEFINITION = ModelDefinition(
    "spring-pendulum",
    declare,
    derived=derived,
    initial_state=initial_state,
    no_paper_ordering="the paper's text keeps no multiple-scales section",
)
