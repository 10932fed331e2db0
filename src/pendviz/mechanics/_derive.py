"""Lagrange's equations of a declared :class:`PlanarSystem` with ``sympy.physics.mechanics``.

The result is symbolic in plain symbols: ``t``, the coordinates ``q`` and their rates ``qd``
(named ``<name>`` and ``<name>_d``), the parameters and derived values. Nothing is simplified
(``simplify`` is slow and changes nothing numerically); common subexpressions are eliminated later
at code generation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp
from sympy.physics import mechanics as me

from ._system import PlanarSystem


@dataclass
class Derivation:
    """Symbolic equations M(q, t) q'' = f(q, q', t) and the energies, in plain symbols."""

    system: PlanarSystem
    q: list[sp.Symbol]
    qd: list[sp.Symbol]
    params: list[sp.Symbol]
    mass: sp.Matrix
    forcing: sp.Matrix
    kinetic: Any
    potential: Any
    energy: Any
    points: dict[str, tuple[Any, Any]]
    """Named points' plane coordinates (x, y)."""
    angles: dict[str, Any]
    """Rigid bodies' angles."""
    excitations: list[Any]
    """Each excitation's current value (time function)."""
    load_geometry: list[tuple[str, Any, Any, bool]]
    """Per excitation, for drawing: anchor point name, in-plane unit direction (x, y) of a force,
    and whether it is a moment (drawn normal to the plane)."""


def _plain(system: PlanarSystem) -> tuple[dict[Any, sp.Symbol], list[sp.Symbol], list[sp.Symbol]]:
    t = system.t
    q = [sp.Symbol(c.name, real=True) for c in system.coordinates]
    qd = [sp.Symbol(c.name + "_d", real=True) for c in system.coordinates]
    subs: dict[Any, sp.Symbol] = {}
    for qi_t, qi, qdi in zip(system.q, q, qd):
        subs[qi_t.diff(t)] = qdi
        subs[qi_t] = qi
    return subs, q, qd


def _to_plain(expr: Any, subs: dict[Any, sp.Symbol]) -> Any:
    return me.msubs(expr, subs)


def derive(system: PlanarSystem) -> Derivation:
    """Derive the equations of motion of ``system`` from its kinetic and potential energies,
    the Rayleigh function of its dampers and the virtual work of its loads.

    Parameters
    ----------
    system : PlanarSystem
        The declared system.

    Returns
    -------
    Derivation
        M and f of M q'' = f, the kinetic, potential and total energy and the points' positions,
        in sympy.
    """
    system.check()
    N = system.inertial
    t = system.t
    qdots = [qi.diff(t) for qi in system.q]

    kinetic, gravity_potential = _body_energies(system)
    kinetic += system.extra_kinetic
    potential = system.potential + gravity_potential
    lagrangian = kinetic - potential

    method = me.LagrangesMethod(lagrangian, system.q, frame=N)
    method.form_lagranges_equations()
    mass = method.mass_matrix
    forcing = method.forcing

    generalized = _generalized_forces(system, qdots)
    forcing = forcing + generalized

    # Energy: T + V, or the Jacobi integral q'·∂L/∂q' − L in a rotating plane.
    if system.energy_kind == "jacobi":
        energy = sum(qd_i * sp.diff(lagrangian, qd_i) for qd_i in qdots) - lagrangian
    else:
        energy = kinetic + potential

    subs, q, qd = _plain(system)
    plane = system.plane
    points = {
        name: (_to_plain(vec.dot(plane.x), subs), _to_plain(vec.dot(plane.y), subs))
        for name, vec in system.points.items()
    }
    angles = {b.info.name: _to_plain(b.angle, subs) for b in system.bodies if b.info.kind == "rigid"}
    excitations = [_load_value(system, e) for e in system.excitations]
    load_geometry = [_load_geometry(system, display, subs) for display in system.excitation_display]
    params = [system.symbols[n] for n in system.parameters] + [system.symbols[n] for n in system.derived_names]
    return Derivation(
        system=system,
        q=q,
        qd=qd,
        params=params,
        mass=_to_plain(mass, subs),
        forcing=_to_plain(forcing, subs),
        kinetic=_to_plain(kinetic, subs),
        potential=_to_plain(potential, subs),
        energy=_to_plain(energy, subs),
        points=points,
        angles=angles,
        excitations=excitations,
        load_geometry=load_geometry,
    )


def _body_energies(system: PlanarSystem) -> tuple[Any, Any]:
    """Kinetic energy in the inertial frame of every particle and rigid body, and their gravity
    potential."""
    N = system.inertial
    kinetic = sp.Integer(0)
    gravity_potential = sp.Integer(0)
    for body in system.bodies:
        point = me.Point(body.info.name)
        point.set_pos(system.origin, body.position)
        point.set_vel(N, body.position.dt(N))
        if body.info.kind == "particle":
            element: Any = me.Particle(body.info.name, point, body.mass)
        else:
            frame = system.plane.orientnew(body.info.name + "_frame", "Axis", [-body.angle, system.plane.z])
            if isinstance(body.inertia, (tuple, list)):
                j_perp, j_along, j_normal = body.inertia
            else:
                if system.frame_rate is not None:
                    raise ValueError(f"body {body.info.name!r} in a rotating plane needs three inertias")
                j_perp, j_along, j_normal = 0, 0, body.inertia
            dyadic = me.inertia(frame, j_perp, j_along, j_normal)
            element = me.RigidBody(body.info.name, point, frame, body.mass, (dyadic, point))
        kinetic += element.kinetic_energy(N)
        if system.gravity_value is not None:
            gravity_potential -= body.mass * system.gravity_value * body.position.dot(N.y)
    return kinetic, gravity_potential


def _generalized_forces(system: PlanarSystem, qdots: list[Any]) -> Any:
    """Non-conservative generalized forces: dampers (Rayleigh) and loads (virtual work)."""
    N = system.inertial
    generalized = sp.zeros(len(system.q), 1)
    for i, (qi, qdi) in enumerate(zip(system.q, qdots)):
        generalized[i] -= sp.diff(system.rayleigh, qdi)
        for kind, value, target in system.loads:
            if kind == "moment":
                generalized[i] += value * sp.diff(target, qi)
            elif kind == "generalized":
                if target == qi:
                    generalized[i] += value
            else:
                velocity = system.points[target].dt(N)
                generalized[i] += value.dot(velocity.diff(qdi, N))
    return generalized


def _load_geometry(
    system: PlanarSystem, display: tuple[Any, Any, Any], subs: dict[Any, sp.Symbol]
) -> tuple[str, Any, Any, bool]:
    anchor, direction, target = display
    plane = system.plane
    if anchor is not None:  # a force at a point
        d = direction
        norm = sp.sqrt(d.dot(d))
        return anchor, _to_plain(d.dot(plane.x) / norm, subs), _to_plain(d.dot(plane.y) / norm, subs), False
    # A moment on an angle, or a generalized force on a coordinate: draw it at the body turned by
    # that angle, or at the first point the coordinate moves (along that motion).
    for body in system.bodies:
        if body.info.kind == "rigid" and sp.simplify(body.angle - target) == 0:
            return body.info.name, sp.Integer(0), sp.Integer(0), True
    index = system.q.index(target) if target in system.q else None
    unit = system.coordinates[index].unit if index is not None else "rad"
    for name, vec in system.points.items():
        d = vec.diff(target, plane) if index is not None else None
        if d is not None and d != 0 and d.to_matrix(plane) != sp.zeros(3, 1):
            if unit == "rad":
                return name, sp.Integer(0), sp.Integer(0), True
            norm = sp.sqrt(d.dot(d))
            return name, _to_plain(d.dot(plane.x) / norm, subs), _to_plain(d.dot(plane.y) / norm, subs), False
    return "origin", sp.Integer(0), sp.Integer(0), True


def _load_value(system: PlanarSystem, e: Any) -> Any:
    return system.symbols.get(e.amplitude, sp.Symbol(e.amplitude)) * sp.cos(
        system.symbols.get(e.frequency, sp.Symbol(e.frequency)) * system.t
    )
