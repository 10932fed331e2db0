"""Exact backbones: the nonlinear normal modes of the conservative, unforced equations (damping and
every excitation removed), continued in amplitude from each linear mode.

A mechanical system without gyroscopic terms is reversible — (q, q', t) → (q, −q', −t) maps
motions to motions — and its normal-mode orbits are *brake orbits*: every rate vanishes at two
turning points half a period apart. An orbit is then found from its first turning point q₀ and
half-period τ alone: the rates at τ vanish, G(q₀, τ) = q'(τ; q₀, q'(0) = 0) = 0, n equations in
n + 1 unknowns whose solutions form the family (Rosenberg's normal modes; Kerschen et al. 2009,
Mech. Syst. Signal Process. 23, 170). The family is continued by the pseudo-arclength core
(:func:`pendviz.continuation.trace`) in the scaled unknowns (q₀ − q_eq) / a₁ and τ ω_j / π, with
the compiled variational DOP853 over τ for G and its Jacobian. The full-period monodromy follows
from the half one by the reversibility, M = R Φ(τ)⁻¹ R Φ(τ) with R = diag(I, −I), so the Floquet
multipliers cost no second integration.

Along a family, a real multiplier pair through −1 is a period doubling (det(M + I) changes sign):
there the family of twice the period (an internal-resonance branch, such as the 2:1 swing–spring
modes of the elastic pendulum leaving its bouncing mode) crosses the doubled one, and is switched
onto by the second null direction of the doubled problem. A branch point of the brake problem
itself (the bordered Jacobian's determinant changes sign) is switched onto the same way.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..continuation import Corrected, Steps, Traced, bordered_newton, crossing, second_direction, sign_changes, trace
from ..errors import InputError
from ..models import Model
from ..solve import dense_states, variational_stepper
from ._excursions import half_swings

MAX_POINTS = 4000
"""Budget of orbits per backbone (every branch of it together)."""

MAX_BRANCHES = 4
"""Branches switched onto from one mode's backbone (period doublings and branch points)."""

RESIDUAL_TOL = 1e-11
"""The corrector's test on the scaled rates at τ (rates / (a₁ ω_j))."""

STEP_TOL = 1e-12
"""A relative Newton step below which the corrector stops (with the residual below 1e-9)."""

UNIT_CIRCLE = 1e-6
"""|ln|μ|| above which a multiplier is off the unit circle: the orbit is unstable (a conservative
orbit is at best neutrally stable, every multiplier on the unit circle)."""

LONGEST = 50.0
"""A family is followed up to a half-period of this many linear half-periods (the period of a
pendulum's swing grows without bound towards its separatrix)."""

FLAT = 1e-6
"""|dτ/ds| (the unit tangent's half-period component, scaled) below which the frequency is taken as
constant along the family: no turn is looked for there (the bouncing of a linear spring)."""

SAMPLES = 256
"""Dense-output samples per period for an orbit's amplitudes (each extremum refined by a parabola)."""


@dataclass
class BackbonePoint:
    """One conservative periodic orbit of a backbone.

    Attributes
    ----------
    state : (state_size,) ndarray
        The state at t = 0, a turning point (every rate zero).
    period : float
        The period T, model time units.
    amplitudes : (n,) ndarray
        Per coordinate, half the peak-to-peak excursion over the orbit.
    energy : float
        The total energy T + V (the model's energy unit).
    multipliers : (state_size,) complex ndarray
        The Floquet multipliers over one period (two at +1: the orbit's phase and its energy).
    """

    state: np.ndarray
    period: float
    amplitudes: np.ndarray
    energy: float
    multipliers: np.ndarray
    unknowns: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    """The scaled continuation unknowns (q₀ − q_eq)/a₁ and τ ω_j/π, for the trace."""
    tangent: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    jacobian: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    """∂G/∂z at the orbit (scaled; for the branch-point test)."""

    @property
    def frequency(self) -> float:
        """2π / T, rad per model time unit."""
        return 2 * math.pi / self.period

    @property
    def stable(self) -> bool:
        """Every multiplier on the unit circle (within :data:`UNIT_CIRCLE`)."""
        return bool(np.max(np.abs(np.log(np.abs(self.multipliers) + 1e-300))) <= UNIT_CIRCLE)


@dataclass
class _Flow:
    """The half-period map of the conservative model from a turning point."""

    model: Model
    q_eq: np.ndarray
    shape: np.ndarray
    """The scaled unknowns' first n entries times this are q₀ − q_eq."""
    tau_scale: float
    """τ = z[n] × this."""
    rate_scale: float
    steps: int
    stepper: Callable[[float, np.ndarray, np.ndarray, float, int], bool]

    def start(self, z: np.ndarray) -> np.ndarray:
        n = self.model.n
        return np.concatenate([self.q_eq + self.shape * z[:n], np.zeros(n)])

    def half(self, z: np.ndarray, multiple: int = 1) -> tuple[np.ndarray, np.ndarray] | None:
        """(state at ``multiple`` × τ, its derivative by the start state) from the turning point of
        ``z``, or None where the run stops being finite."""
        y = self.start(z)
        tau = float(z[-1]) * self.tau_scale * multiple
        if not tau > 0:
            return None
        Phi = np.eye(y.size)
        steps = self.steps * multiple
        if not self.stepper(0.0, y, Phi, tau / steps, steps):
            return None
        return y, Phi

    def residual(self, z: np.ndarray, multiple: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(G, ∂G/∂z, Φ) in scaled units: G the rates at ``multiple`` × τ."""
        out = self.half(z, multiple)
        if out is None:
            return None
        y, Phi = out
        n = self.model.n
        rates = self.model.rhs(0.0, y)[n:]
        J = np.empty((n, n + 1))
        J[:, :n] = Phi[n:, :n] * self.shape[None, :]
        J[:, n] = rates * self.tau_scale * multiple
        return y[n:] / self.rate_scale, J / self.rate_scale, Phi


@dataclass
class _Problem:
    """The brake-orbit family as a continuation problem (:class:`pendviz.continuation.Problem`)."""

    flow: _Flow
    multiple: int = 1

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[BackbonePoint] | None:
        def evaluate(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
            out = self.flow.residual(Z, self.multiple)
            return None if out is None else (out[0], out[1])

        found = bordered_newton(evaluate, prediction, direction, tol=RESIDUAL_TOL, step_tol=STEP_TOL, iterations=24)
        if found is None:
            return None
        Z, J, k = found
        return self._point(Z, J, direction, k)

    def _point(self, Z: np.ndarray, J: np.ndarray, direction: np.ndarray, k: int) -> Corrected[BackbonePoint]:
        t = _null(J, direction)
        return Corrected(self.orbit(Z, t, J), Z, k)

    def orbit(self, Z: np.ndarray, t: np.ndarray, J: np.ndarray) -> BackbonePoint:
        """The orbit of the scaled unknowns ``Z`` (its multipliers from the half-period map)."""
        flow = self.flow
        out = flow.half(Z, self.multiple)
        assert out is not None
        _, Phi = out
        n = flow.model.n
        R = np.diag(np.concatenate([np.ones(n), -np.ones(n)]))
        try:
            M = R @ np.linalg.solve(Phi, R @ Phi)
            mu = np.linalg.eigvals(M)
        except np.linalg.LinAlgError:
            mu = np.full(2 * n, np.nan + 0j)
        y0 = flow.start(Z)
        period = 2 * float(Z[-1]) * flow.tau_scale * self.multiple
        return BackbonePoint(
            y0, period, _amplitudes(flow.model, y0, period), flow.model.energy(0.0, y0), mu, Z.copy(), t, J
        )

    def position(self, point: BackbonePoint) -> np.ndarray:
        return point.unknowns

    def tangent(self, point: BackbonePoint) -> np.ndarray:
        return point.tangent


def _null(J: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """The unit null vector of J (n × (n + 1)) oriented like ``previous``."""
    _, _, vt = np.linalg.svd(J)
    t = vt[-1]
    return -t if np.dot(t, previous) < 0 else t


def _amplitudes(model: Model, y0: np.ndarray, period: float) -> np.ndarray:
    """Half the peak-to-peak excursion of each coordinate over one period (NaN where the dense run fails)."""
    grid = np.linspace(0.0, period, SAMPLES + 1)
    y = dense_states(model, y0, grid, 1e-11, 1e-13)
    if y is None:
        return np.full(model.n, np.nan)
    return half_swings(y[:-1, : model.n].T)


@dataclass
class ExactBranch:
    """One traced family of a backbone: ``origin`` says where it starts ("linear mode", or the
    bifurcation it was switched onto from); ``end`` how its trace ended
    (:data:`pendviz.continuation.ENDS`)."""

    origin: str
    points: list[BackbonePoint]
    end: str


@dataclass
class BackboneEvent:
    """A bifurcation on an exact backbone: ``kind`` "period-doubling", "branch-point" or "turn"
    (the frequency turns back: an internal-resonance tongue), on branch ``branch`` between its
    points ``index`` and ``index + 1``, at the interpolated ``amplitude`` and ``frequency``."""

    kind: str
    branch: int
    index: int
    amplitude: float
    frequency: float
    energy: float
    fraction: float = 0.5
    """Where between the two orbits, 0 to 1 (the test function's linear interpolant)."""


def exact_backbone(
    model: Model,
    mode: str,
    top: float,
    count: int,
    *,
    max_points: int = MAX_POINTS,
    switch: bool = True,
    progress: Callable[[str], None] | None = None,
) -> tuple[list[ExactBranch], list[BackboneEvent], list[str]]:
    """The exact backbone of the linear mode named ``mode`` (the coordinate with most of its kinetic
    energy, as :func:`pendviz.asymptotics.mode_names`), up to amplitude ``top`` of that coordinate,
    about ``count`` orbits over it; with ``switch``, the branches leaving its period doublings and
    branch points too. Returns (branches, events, warnings)."""
    flow, c, phi = _free_flow(model, mode, top)
    free = flow.model
    warnings: list[str] = []
    h = 1.0 / max(10, count)
    start = np.concatenate([1e-3 * phi, [1.0]])
    direction = np.concatenate([phi, [0.0]]) / np.linalg.norm(phi)
    for _ in range(4):  # refine the steps per half-period on the largest orbit, then retrace
        problem = _Problem(flow)
        first = problem.correct(start, direction)
        if first is None:
            raise InputError(
                f"mode {mode} of {model.id}: no small-amplitude normal-mode orbit converged{_resonant(free, mode)}"
            )
        t0 = first.point.tangent if np.dot(first.point.tangent, direction) > 0 else -first.point.tangent
        branches: list[ExactBranch] = []
        budget = [max_points]
        main = _trace(problem, first.point, t0, h, c, top, budget)
        branches.append(ExactBranch("linear mode", _through(main), main.end))
        if progress:
            progress(f"backbone of {mode}: {len(main.points)} orbits ({main.end})")
        needed = _steps_needed(flow, max(main.points, key=lambda p: p.amplitudes[c]))
        if needed == flow.steps:
            break
        flow = replace(flow, steps=needed)
    else:
        warnings.append(
            f"the largest orbits need more than {flow.steps} DOP853 steps per half-period to close to 1e-11"
        )
    events = _events(branches[0].points, 0, c)
    if switch:
        for event in [e for e in events if e.kind in ("period-doubling", "branch-point")][:MAX_BRANCHES]:
            found = _switch(
                flow, branches[0].points[event.index], branches[0].points[event.index + 1], event, h, c, top, budget
            )
            if found is None:
                warnings.append(
                    f"could not switch onto the branch at the {event.kind} at amplitude {event.amplitude:.6g}"
                )
                continue
            index = len(branches)
            branches.append(ExactBranch(f"{event.kind} at amplitude {event.amplitude:.6g}", _through(found), found.end))
            events += [e for e in _events(found.points, index, c) if e.kind == "turn"]
            if progress:
                progress(f"branch {index + 1} of {mode}: {len(found.points)} orbits from the {event.kind}")
    warnings += _end_notes(branches, mode, c, max_points)
    return branches, events, warnings


def _free_flow(model: Model, mode: str, top: float) -> tuple[_Flow, int, np.ndarray]:
    """The half-period map of ``model`` with damping and forcing off, scaled for the mode named
    ``mode`` up to amplitude ``top``; with the mode's coordinate index and its shape (unit there)."""
    from ..asymptotics import mode_names

    free = model.undamped().unforced()
    if free.massless_junction:
        raise InputError(
            f"{model.id}: exact backbones of a model with a massless junction are not available (its turning points "
            "are constrained); allowed: a model without one, or the asymptotic backbone (--source asymptotic)"
        )
    stepper = variational_stepper(free, "dop853")
    if stepper is None:
        raise InputError(f"{model.id}: exact backbones need the compiled variational equations (numba); none here")
    lin = free.linearization()
    names = mode_names(free)
    if mode not in names:
        raise InputError(f"mode={mode!r} is not a mode of {model.id}; allowed: {', '.join(names)}")
    j = names.index(mode)
    w = float(lin.frequencies[j])
    if not w > 0:
        raise InputError(f"mode {mode} of {model.id} has no positive linear frequency ({w:g}): no oscillation")
    c = model.coordinates.index(mode)
    phi = lin.modes[:, j] / lin.modes[c, j]
    n = model.n
    fastest = float(np.max(np.abs(lin.frequencies)))
    steps = int(max(16, 2 ** math.ceil(math.log2(max(1.0, 8 * fastest / (2 * w))))))
    return _Flow(free, lin.q0, np.full(n, top), math.pi / w, top * w, steps, stepper), c, phi


def _resonant(free: Model, mode: str) -> str:
    """Why a mode's normal mode may not continue from zero amplitude: another linear frequency at an
    integer multiple of its own (an internal resonance), said as a clause; "" when none is."""
    from ..asymptotics import mode_names

    names = mode_names(free)
    w = free.natural_frequencies()
    own = float(w[names.index(mode)])
    for name, wk in zip(names, w):
        ratio = float(wk) / own
        if name != mode and ratio > 1.5 and abs(ratio - round(ratio)) < 1e-3:
            return (
                f" (ω[{name}] = {ratio:.4f} × ω[{mode}]: an exact internal resonance, where no single-mode orbit "
                f"leaves the equilibrium; detune it, or start from mode {name}, whose period doublings lead to the coupled orbits)"
            )
    return ""


def _end_notes(branches: list[ExactBranch], mode: str, c: int, max_points: int) -> list[str]:
    """A warning for each branch cut short by the budget or stalled."""
    warnings = []
    for b in branches:
        if b.end == "truncated":
            warnings.append(
                f"the {b.origin} branch of {mode} reached the budget of {max_points} orbits and stops short"
            )
        elif b.end == "stalled":
            warnings.append(
                f"the {b.origin} branch of {mode} stalled at amplitude {b.points[-1].amplitudes[c]:.6g} "
                "(the corrector failed at the smallest step): it may go on beyond"
            )
    return warnings


def _trace(
    problem: _Problem, first: BackbonePoint, direction: np.ndarray, h: float, c: int, top: float, budget: list[int]
) -> Traced[BackbonePoint]:
    """One way along a family from ``first``, within the amplitude ``top`` and the period bound."""

    def inside(p: BackbonePoint) -> bool:
        a = float(p.amplitudes[c])
        return bool(np.isfinite(a) and a <= top and 0 < p.unknowns[-1] <= LONGEST)

    traced: Traced[BackbonePoint] = trace(
        problem, first, direction, Steps(h, h, h / 64, grow_within=4, shrink_beyond=8, second_order=True),
        inside=inside, max_points=max(2, budget[0]),
    )  # fmt: skip
    budget[0] -= len(traced.points)
    return traced


def _through(traced: Traced[BackbonePoint]) -> list[BackbonePoint]:
    """A trace's points and, where it left the range, the first point beyond (the curve reaches the
    range's end)."""
    return traced.points + ([traced.beyond] if traced.beyond is not None else [])


def _steps_needed(flow: _Flow, p: BackbonePoint) -> int:
    """The steps per half-period that integrate the orbit ``p`` to 1e-11 (doubling from the flow's)."""
    steps = flow.steps
    z = p.unknowns
    while steps < 1 << 16:
        a, b = replace(flow, steps=steps).half(z), replace(flow, steps=2 * steps).half(z)
        if a is None or b is None:
            return 2 * steps
        if np.max(np.abs(a[0] - b[0])) <= 1e-11 * (1.0 + np.max(np.abs(b[0]))):
            return steps
        steps *= 2
    return steps


def _events(points: list[BackbonePoint], branch: int, c: int) -> list[BackboneEvent]:
    """Period doublings (det(M + I) changes sign), branch points (the bordered Jacobian's
    determinant changes sign) and turns of the frequency between consecutive orbits."""
    if len(points) < 2:
        return []
    mu = np.array([p.multipliers for p in points])
    doubling = np.real(np.prod(1 + mu, axis=1))
    turn = np.array([p.tangent[-1] for p in points])
    turn = np.where(np.abs(turn) > FLAT, turn, 0.0)  # a family of constant frequency does not turn
    bordered = np.array([_bordered(p) for p in points])
    out = []
    for kind, values in (("period-doubling", doubling), ("branch-point", bordered), ("turn", turn)):
        for k in np.flatnonzero(sign_changes(values)):
            a, b = points[k], points[k + 1]
            s = crossing(values[k], values[k + 1])
            out.append(
                BackboneEvent(
                    kind, branch, int(k),
                    float((1 - s) * a.amplitudes[c] + s * b.amplitudes[c]),
                    float((1 - s) * a.frequency + s * b.frequency),
                    float((1 - s) * a.energy + s * b.energy),
                    float(s),
                )
            )  # fmt: skip
    return sorted(out, key=lambda e: (e.branch, e.index))


def _bordered(p: BackbonePoint) -> float:
    """det [∂G/∂z; tᵀ] at an orbit: changes sign where another family of the same half-period crosses."""
    return float(np.linalg.det(np.vstack([p.jacobian, p.tangent])))


def _switch(
    flow: _Flow,
    a: BackbonePoint,
    b: BackbonePoint,
    event: BackboneEvent,
    h: float,
    c: int,
    top: float,
    budget: list[int],
) -> Traced[BackbonePoint] | None:
    """The family crossing the backbone between orbits ``a`` and ``b``: at a period doubling, of twice
    the period (the doubled problem, where the backbone run twice is a branch point); at a branch
    point, of the same one. Its start is the second null direction of the (doubled) problem's
    Jacobian at the crossing, corrected a step away."""
    multiple = 2 if event.kind == "period-doubling" else 1
    problem = _Problem(flow, multiple)
    s = event.fraction
    base = (1 - s) * a.unknowns + s * b.unknowns
    tangent = (b.unknowns - a.unknowns) / np.linalg.norm(b.unknowns - a.unknowns)

    at = flow.residual(base, multiple)
    if at is None:
        return None
    J = at[1]  # [∂G/∂u ∂G/∂τ] at the crossing, one integration
    v = second_direction(lambda u, l: J[:, :-1], lambda u, l: J[:, -1], base[:-1], float(base[-1]), tangent)
    for step in (h, h / 4):
        for sign in (1.0, -1.0):
            got = problem.correct(base + sign * step * v, sign * v)
            if got is None:
                continue
            p = got.point
            if np.linalg.norm(p.unknowns - base) < 0.1 * step:
                continue
            along = p.tangent if np.dot(p.tangent, sign * v) > 0 else -p.tangent
            return _trace(problem, p, along, h, c, top, budget)
    return None
