"""Declaring a planar system from kinematics and energies (on ``sympy.physics.mechanics``).

A :class:`PlanarSystem` collects coordinates, parameters, points, bodies, springs, dampers, loads,
a pivot motion and optionally a uniformly rotating plane. :func:`pendviz.mechanics.derive` turns it
into Lagrange's equations M(q, t) q'' = f(q, q', t). Conventions (docs/conventions.md): the plane
of motion has x to the right and y **downward**; an angle θ is measured from the downward vertical
towards +x, so a link of angle θ points along e(θ) = (sin θ, cos θ); moments are positive in the
sense of increasing angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import sympy as sp
from sympy.physics import mechanics as me

from ..errors import InputError
from ._info import BodyInfo, CoordinateInfo, ExcitationInfo, ParameterInfo, SpringInfo
from ._paths import Fixed, PivotPath


@dataclass
class _Body:
    info: BodyInfo
    mass: Any
    position: Any  # me.Vector from the origin
    angle: Any = None
    inertia: Any = None  # scalar (about the plane normal) or (J_perp, J_along, J_normal)


@dataclass
class _Junction:
    direction: dict[str, float]
    rates: dict[str, dict[str, float]]


@dataclass
class PlanarSystem:
    """A planar mechanical system being declared. Every ``add``-style method returns sympy objects
    to build further kinematics with.

    Parameters
    ----------
    id
        model id (lower case, dashes).
    title
        one line.
    description
        what the system is.
    reference
        the paper it comes from.
    time_unit
        ``"s"``, or ``"dimensionless"`` (then t is the paper's dimensionless time τ).
    length_unit
        the unit of lengths (``"m"``, ``"dimensionless"``, or ``"display"`` where the paper
        gives no lengths and the drawing picks its own).
    errata
        known errors of the paper's printed equations, one string each.
    default_provenance
        the provenance of a parameter declared without one: "declared" (by the model's author;
        the builder makes it "printed" for the seed papers' models shipped with pendviz).
    energy_kind
        ``"mechanical"``, or ``"jacobi"`` in a plane rotating at a given rate (set by
        :meth:`rotating_plane`): the conserved quantity the energy checks use.
    """

    id: str
    title: str
    description: str = ""
    reference: str = ""
    time_unit: str = "s"
    length_unit: str = "m"
    errata: list[str] = field(default_factory=list)
    default_provenance: str = "declared"
    energy_kind: str = "mechanical"

    def __post_init__(self) -> None:
        self.t = me.dynamicsymbols._t
        self.inertial = me.ReferenceFrame("N")
        self.plane = self.inertial
        self.origin = me.Point("O")
        self.origin.set_vel(self.inertial, 0)
        self.parameters: dict[str, ParameterInfo] = {}
        self.symbols: dict[str, sp.Symbol] = {}
        self.derived_names: list[str] = []
        self.coordinates: list[CoordinateInfo] = []
        self.q: list[Any] = []
        self.points: dict[str, Any] = {}
        self.bodies: list[_Body] = []
        self.springs: list[SpringInfo] = []
        self.dampers: list[SpringInfo] = []
        self.potential: Any = sp.Integer(0)
        self.extra_kinetic: Any = sp.Integer(0)
        self.rayleigh: Any = sp.Integer(0)
        self.loads: list[tuple[str, Any, Any]] = []  # (kind, value, target)
        self.excitations: list[ExcitationInfo] = []
        self.excitation_display: list[tuple[str | None, Any, Any]] = []  # (anchor point, direction, target)
        self.gravity_value: Any = None
        self.pivot_path: PivotPath = Fixed()
        self.pivot_parameters: list[str] = []
        self.frame_rate: Any = None
        self.junction: _Junction | None = None
        self.junction_mass: str | None = None
        self.point("origin", self.origin.pos_from(self.origin))

    # --- symbols -------------------------------------------------------------------------
    def parameter(
        self,
        name: str,
        default: float,
        *,
        unit: str,
        description: str = "",
        symbol: str = "",
        minimum: float = -math.inf,
        maximum: float = math.inf,
        exclusive_minimum: bool = False,
        exclusive_maximum: bool = False,
        provenance: str | None = None,
        role: str = "other",
        positive: bool = False,
        nonnegative: bool = False,
    ) -> sp.Symbol:
        """Declare a parameter; ``positive`` means > 0, ``nonnegative`` means >= 0."""
        if positive:
            minimum, exclusive_minimum = 0.0, True
        if nonnegative:
            minimum = 0.0
        info = ParameterInfo(
            name,
            float(default),
            unit,
            description,
            symbol or name,
            minimum,
            maximum,
            exclusive_minimum,
            exclusive_maximum,
            provenance or self.default_provenance,
            role,
        )
        info.check(default)
        self.parameters[name] = info
        self.symbols[name] = sp.Symbol(name, real=True)
        return self.symbols[name]

    def derived(self, name: str) -> sp.Symbol:
        """A numeric value computed from the parameters by the model's ``derived`` hook."""
        self.derived_names.append(name)
        self.symbols[name] = sp.Symbol(name, real=True)
        return self.symbols[name]

    def coordinate(self, name: str, *, unit: str = "rad", description: str = "", symbol: str = "") -> Any:
        """Declare a generalized coordinate; returns it as a function of time."""
        self.coordinates.append(CoordinateInfo(name, unit, description, symbol or name))
        qi = me.dynamicsymbols(name)
        self.q.append(qi)
        return qi

    # --- kinematics ----------------------------------------------------------------------
    def e(self, angle: Any) -> Any:
        """Unit vector of angle θ from the downward vertical: (sin θ, cos θ) in the plane."""
        return sp.sin(angle) * self.plane.x + sp.cos(angle) * self.plane.y

    def vec(self, x: Any, y: Any) -> Any:
        """The plane vector (x, y) (y downward)."""
        return x * self.plane.x + y * self.plane.y

    def rotating_plane(self, rate: Any) -> None:
        """Let the plane of motion rotate uniformly with angular rate ``rate`` about the vertical
        (the plane's y axis). Must be called before any point is declared."""
        self.frame_rate = rate
        self.plane = self.inertial.orientnew("P", "Axis", [rate * self.t, self.inertial.y])
        self.energy_kind = "jacobi"

    def pivot(self, path: PivotPath, *, parameters: tuple[str, ...] = ()) -> Any:
        """The pivot point moving along ``path``; ``parameters`` names the amplitudes that
        ``Model.unforced()`` zeroes. Returns its position vector."""
        self.pivot_path = path
        self.pivot_parameters = list(parameters)
        x, y = path.position(self.t)
        return self.point("pivot", self.vec(x, y))

    def point(self, name: str, position: Any) -> Any:
        """A named point at ``position`` (a vector from the origin); returns ``position``."""
        self.points[name] = position
        return position

    # --- inertia -------------------------------------------------------------------------
    def particle(self, name: str, mass: Any, position: Any, *, radius: float = 0.05) -> Any:
        """A point mass at ``position``; drawn as a sphere of ``radius``."""
        self.point(name, position)
        shape = {"type": "sphere", "radius": radius}
        self.bodies.append(_Body(BodyInfo(name, "particle", name, shape), mass, position))
        return position

    def rigid_body(
        self, name: str, mass: Any, centre: Any, angle: Any, inertia: Any, *, shape: dict[str, Any] | None = None
    ) -> Any:
        """A rigid body with centre of mass at ``centre``, orientation ``angle`` (its axis along
        e(angle)) and centroidal inertia: a scalar about the plane normal, or for a rotating plane
        the triple (J about the in-plane axis ⊥ the body axis, J about the body axis, J about the
        plane normal). ``shape`` is its display shape."""
        self.point(name, centre)
        info = BodyInfo(name, "rigid", name, shape or {"type": "sphere", "radius": 0.05})
        self.bodies.append(_Body(info, mass, centre, angle, inertia))
        return centre

    def mark_junction_mass(self, name: str) -> None:
        """Name the parameter whose value 0 selects the massless-junction form."""
        self.junction_mass = name

    # --- potential and dissipation -------------------------------------------------------
    def gravity(self, g: Any) -> None:
        """Uniform gravity of acceleration ``g`` along +y (downward)."""
        self.gravity_value = g

    def spring(
        self,
        name: str,
        *,
        k: Any,
        k3: Any = 0,
        elongation: Any = None,
        between: tuple[str, str] | None = None,
        rest_length: Any = None,
        preload: Any = 0,
    ) -> None:
        """A spring of force k x + k3 x³ for elongation x. Give ``elongation`` as an expression,
        or ``between`` two named points with a ``rest_length``. ``preload`` adds a constant to
        the elongation (x = elongation + preload). ``between`` (if given) is also drawn."""
        if elongation is None:
            if between is None or rest_length is None:
                raise ValueError("spring needs elongation= or between= and rest_length=")
            d = self.points[between[1]] - self.points[between[0]]
            elongation = sp.sqrt(d.dot(d)) - rest_length
        x = elongation + preload
        self.potential += k * x**2 / 2 + k3 * x**4 / 4
        if between is not None:
            self.springs.append(SpringInfo(name, between[0], between[1]))

    def damper(self, name: str, c: Any, rate: Any, *, between: tuple[str, str] | None = None) -> None:
        """A viscous damper: Rayleigh function c·rate²/2, where ``rate`` is linear in the
        coordinate rates (a coordinate's rate, or a relative rate). ``between`` two named points,
        it is also drawn (as a dashpot beside the line joining them)."""
        self.rayleigh += c * rate**2 / 2
        if between is not None:
            self.dampers.append(SpringInfo(name, between[0], between[1]))

    def kinetic_energy(self, expr: Any) -> None:
        """Add a kinetic energy term given directly in the coordinates' rates (for systems
        declared in a paper's dimensionless groups rather than by their bodies)."""
        self.extra_kinetic += expr

    def potential_energy(self, expr: Any) -> None:
        """Add any potential energy term."""
        self.potential += expr

    # --- loads (virtual work) ------------------------------------------------------------
    def moment(self, name: str, value: Any, angle: Any) -> None:
        """A moment ``value`` doing virtual work value·δ(angle)."""
        self.loads.append(("moment", value, angle))

    def force(self, name: str, value: Any, at: str) -> None:
        """A force (plane vector) applied at the named point."""
        self.loads.append(("force", value, at))

    def generalized_force(self, name: str, value: Any, coordinate: Any) -> None:
        """A generalized force on one coordinate (virtual work value·δq)."""
        self.loads.append(("generalized", value, coordinate))

    def harmonic(
        self,
        name: str,
        kind: str,
        amplitude: sp.Symbol,
        frequency: sp.Symbol,
        target: Any,
        *,
        direction: Any = None,
        weight: Any = 1,
    ) -> Any:
        """A harmonic load amplitude·cos(frequency·t); ``kind`` is "moment" (target: an angle),
        "force" (target: a point name; ``direction`` a plane vector) or "generalized" (target: a
        coordinate). ``weight`` scales the generalized force (row scaling of dimensionless
        equations). Returns the load's time function."""
        value = amplitude * sp.cos(frequency * self.t)
        if kind == "moment":
            self.moment(name, weight * value, target)
            target_name = str(target).replace("(t)", "")
        elif kind == "force":
            self.force(name, weight * value * direction, target)
            target_name = target
        elif kind == "generalized":
            self.generalized_force(name, weight * value, target)
            target_name = str(target).replace("(t)", "")
        else:
            raise ValueError(f"unknown load kind {kind!r}")
        self.excitations.append(ExcitationInfo(name, kind, str(amplitude), str(frequency), target_name))
        if kind == "force":
            self.excitation_display.append((target, direction, None))
        else:
            self.excitation_display.append((None, None, target))
        return value

    def massless_junction(self, direction: dict[str, float], rates: dict[str, dict[str, float]]) -> None:
        """Declare that the system has no inertia along ``direction`` (coordinate → component),
        as a massless junction between springs in series. The state then holds the coordinates
        and the reduced rates ``rates`` (name → combination of coordinates' rates, e.g.
        ``{"s_dot": {"x2": 1}}`` meaning q' = n·λ + Σ u_k g_k). The junction rate λ follows from
        the junction equation (first order with damping, algebraic without)."""
        self.junction = _Junction(dict(direction), {k: dict(v) for k, v in rates.items()})

    def check(self) -> None:
        if not self.q:
            raise InputError(f"model {self.id!r} declares no coordinate")
