"""Pseudo-arclength continuation of periodic orbits in (y₀, λ) by the continuation core
(:func:`pendviz.continuation.trace`) on the shooting residual: second-order predictor along the
tangent (the null vector of [M − I, ∂G/∂λ]), Newton corrector on the hyperplane normal to it
(compiled where the law of the parameters allows), step control by the corrector's iterations, in
coordinates scaled so that the parameter range and the state's size are both of order one."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..continuation import Corrected, Steps, null_direction, trace
from ..errors import InputError
from ..models import Model
from ._corrector import CompiledCorrector
from ._shooting import Flow

FLOWS = 4096
"""Period maps kept per tracer (one per value met: a branch's orbits' models are there again for
their excursions; a few kB each)."""

RESIDUAL_TOL = 1e-10
"""The corrector's residual test: max |G| below this times (1 + the state's size)."""

STEP_TOL = 1e-8
"""A Newton step of the corrector below this (scaled unknowns, relative) ends it: the next residual
is of order STEP_TOL² times the curvature of the shooting map, under the 1e-10 residual test."""

NEUTRAL = 1e-8
"""|ln|μ|| of the largest multiplier below which an orbit is neutral (the multipliers are accurate
to about the monodromy matrix's integration tolerance): neither stable nor unstable."""

GROWTH = 1.5
"""A branch whose orbit outgrows the state's scale by this factor takes that orbit's size as its
scale while it is traced (the steps, scaled, then keep about the asked number of orbits)."""


@dataclass
class OrbitPoint:
    """One periodic orbit.

    Attributes
    ----------
    value : float
        The varied parameter, in its unit.
    state : (state_size,) ndarray
        The state at the excitation's phase 0 (t = 0).
    period : float
        Model time units.
    multipliers : complex ndarray
        The Floquet multipliers (eigenvalues of the monodromy matrix).
    tangent : (state_size + 1,) ndarray
        The branch's unit tangent in the scaled unknowns (y₀, λ).
    nodes : ndarray or None
    monodromy : ndarray or None
    """

    value: float
    state: np.ndarray
    period: float
    multipliers: np.ndarray
    tangent: np.ndarray
    nodes: np.ndarray | None = None
    """With multiple shooting, the state at the start of every segment (state first), flattened."""
    monodromy: np.ndarray | None = field(default=None, repr=False)
    """The monodromy matrix while ``multipliers`` waits to be computed with its branch's (see
    :func:`with_multipliers`); None once they are."""

    @property
    def unknowns(self) -> np.ndarray:
        """(nodes, λ): the point in the continuation's unknowns, unscaled."""
        return np.concatenate([self.state if self.nodes is None else self.nodes, [self.value]])

    @property
    def stable(self) -> bool:
        """Every Floquet multiplier inside the unit circle."""
        return bool(np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def decay_rate(self) -> float:
        """−max ln|μ| / T (1/model time unit): how fast a perturbed orbit returns to it (e-folding
        time 1/decay_rate); negative where unstable."""
        return float(-np.log(np.max(np.abs(self.multipliers))) / self.period)

    @property
    def neutral(self) -> bool:
        """The largest multiplier's modulus indistinguishable from 1 (within :data:`NEUTRAL`)."""
        return bool(abs(np.log(np.max(np.abs(self.multipliers)))) <= NEUTRAL)


def with_multipliers(points: list[OrbitPoint]) -> list[OrbitPoint]:
    """``points`` with the multipliers of those that wait for them: the eigenvalues of their
    monodromy matrices, in one call (one LAPACK run each, 60 µs of numpy overhead saved per orbit)."""
    todo = [p for p in points if p.monodromy is not None]
    if todo:
        for p, mu in zip(todo, np.linalg.eigvals(np.array([p.monodromy for p in todo]))):
            p.multipliers, p.monodromy = mu, None
    return points


@dataclass
class Tracer:
    """Continues orbits of ``model`` (period ``multiple`` × the forcing period) in ``vary`` over
    [lo, hi]: ``step`` and ``max_step`` are scaled arclengths (the range counts 1)."""

    model: Model
    vary: str
    lo: float
    hi: float
    multiple: int
    steps: int
    y_scale: float
    step: float
    max_step: float
    max_points: int
    segments: int = 1
    """Shooting segments per period: 1 is single shooting; more split the period into that many
    arcs whose ends must join (multiple shooting: better conditioned for long or unstable orbits)."""
    warnings: list[str] = field(default_factory=list)
    _flows: dict[float, Flow] = field(default_factory=dict)
    _traced: list[OrbitPoint] = field(default_factory=list)
    """The points of the branch's half already traced (their tangents follow its scale's growth)."""
    _compiled: list[CompiledCorrector | None] = field(default_factory=list)
    """The compiled corrector once looked up (empty before; [None] where there is none)."""

    _weights: tuple[tuple[float, int], np.ndarray] | None = field(default=None, repr=False)

    @property
    def weights(self) -> np.ndarray:
        """The scales of the unknowns (1/y_scale for the states, 1/(hi − lo) for λ; read-only)."""
        key = (self.y_scale, self.segments)
        if self._weights is None or self._weights[0] != key:
            n = self.model.state_size * self.segments
            w = np.concatenate([np.full(n, 1.0 / self.y_scale), [1.0 / (self.hi - self.lo)]])
            w.flags.writeable = False
            self._weights = (key, w)
        return self._weights[1]

    def scaled(self, y0: np.ndarray, value: float) -> np.ndarray | None:
        """The scaled unknowns of a guess: the segments' starts integrated from y₀ at ``value``."""
        flow = self.flow(value)
        nodes = [np.asarray(y0, dtype=float)]
        for i in range(self.segments - 1):
            end, _ = flow.segment(nodes[-1], i, self.segments, monodromy=False)
            if not np.all(np.isfinite(end)):
                return None
            nodes.append(end)
        return np.concatenate([*nodes, [value]]) * self.weights

    def flow(self, value: float) -> Flow:
        if value not in self._flows:
            if len(self._flows) > FLOWS:
                self._flows.clear()
            model = self.model.with_parameter(self.vary, value)
            self._flows[value] = Flow.at(model, self.multiple, self.steps)
        return self._flows[value]

    def residual(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(G, ∂G/∂X, monodromy) at X = (y₀ … y_{m−1}, λ) with G_i = y(t_{i+1}; y_i) − y_{i+1}
        (y_m = y₀; single shooting: G = y(T) − y₀, ∂G/∂X = [M − I, ∂G/∂λ]), or None."""
        m, n = self.segments, self.model.state_size
        nodes, lam = X[:-1].reshape(m, n), float(X[-1])
        width = self.hi - self.lo
        if not self.lo - width <= lam <= self.hi + width:
            return None  # the corrector left the range far behind: a failed step
        try:
            ends, blocks = self._arcs(lam, nodes, monodromy=True)
            h = 1e-7 * max(1.0, abs(lam))
            try:
                shifted, _ = self._arcs(lam + h, nodes, monodromy=False)
            except InputError:  # the parameter's bound: difference backwards
                h = -h
                shifted, _ = self._arcs(lam + h, nodes, monodromy=False)
        except InputError:  # a value the parameter does not allow
            return None
        if ends is None or shifted is None:
            return None
        if m == 1:  # single shooting: G = y(T) − y₀, ∂G/∂X = [M − I, ∂G/∂λ]
            M = blocks[0]
            J = np.empty((n, n + 1))
            J[:, :n] = M
            J[:, :n].flat[:: n + 1] -= 1.0
            J[:, n] = (shifted[0] - ends[0]) / h
            return ends[0] - nodes[0], J, M
        G = (ends - np.roll(nodes, -1, axis=0)).ravel()
        J = np.zeros((m * n, m * n + 1))
        M = np.eye(n)
        for i, block in enumerate(blocks):
            J[i * n : (i + 1) * n, i * n : (i + 1) * n] += block
            j = (i + 1) % m
            J[i * n : (i + 1) * n, j * n : (j + 1) * n] -= np.eye(n)
            M = block @ M
        J[:, -1] = (shifted - ends).ravel() / h
        return G, J, M

    def _arcs(self, lam: float, nodes: np.ndarray, *, monodromy: bool) -> tuple[np.ndarray | None, list[np.ndarray]]:
        """The end of every segment from its start (and its monodromy block), at ``lam``."""
        flow = self.flow(lam)
        ends, blocks = [], []
        for i, y in enumerate(nodes):
            end, block = flow.segment(y, i, self.segments, monodromy=monodromy)
            if not np.all(np.isfinite(end)) or (monodromy and block is None):
                return None, []
            ends.append(end)
            if block is not None:
                blocks.append(block)
        return np.array(ends), blocks

    def tangent(self, J: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """The unit null vector of J in scaled coordinates, oriented like ``previous``: from the
        bordered system [J; previousᵀ] v = e (an SVD where that is singular, as at a turn met
        with ``previous`` along λ)."""
        return null_direction(J / self.weights, previous)

    def correct(
        self, Z0: np.ndarray, direction: np.ndarray, iterations: int = 12
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
        """Newton from the scaled prediction Z0 held on the hyperplane through Z0 normal to
        ``direction``: (scaled point, ∂G/∂X, monodromy, iterations) or None.

        Converged when the residual is below 1e-10 (relative), or, as AUTO's EPSU/EPSL criteria,
        when a Newton step that shrank quadratically is below :data:`STEP_TOL`: the point is then
        that step's end (its residual, of the order of the step squared, is not integrated again),
        with ∂G/∂X and the monodromy matrix of the point before, :data:`STEP_TOL` away. Single
        shooting runs it compiled (:mod:`._corrector`) where the law of the parameters allows."""
        w = self.weights
        if self.segments == 1 and (compiled := self._corrector()) is not None:
            out = compiled.correct(Z0, direction, w, iterations)
            if out is None:
                return None
            try:
                self.model.check_parameter(self.vary, float(out[0][-1] / w[-1]))
            except InputError:  # the corrector ended on a value the model does not allow
                return None
            return out
        Z = Z0.copy()
        previous = np.inf
        for k in range(1, iterations + 1):
            out = self.residual(Z / w)
            if out is None:
                return None
            g, J, M = out
            y = Z[:-1] / w[:-1]  # every segment's start
            residual = float(np.max(np.abs(g)))
            if residual <= RESIDUAL_TOL * (1.0 + float(np.max(np.abs(y)))) and k > 1:
                return Z, J, M, k
            A = np.vstack([J / w, direction])
            try:
                dZ = np.linalg.solve(A, -np.concatenate([g, [np.dot(direction, Z - Z0)]]))
            except np.linalg.LinAlgError:
                return None
            Z = Z + dZ
            if not np.isfinite(Z).all():
                return None
            size = float(np.max(np.abs(dZ)))
            if k > 1 and size <= STEP_TOL * (1.0 + float(np.max(np.abs(Z)))) and size <= 1e-2 * previous:
                return Z, J, M, k
            previous = size
        return None

    def _corrector(self) -> CompiledCorrector | None:
        if not self._compiled:
            bounds = (self.lo, self.hi)
            tolerances = (STEP_TOL, RESIDUAL_TOL)
            self._compiled.append(
                CompiledCorrector.of(self.model, self.vary, bounds, self.flow, self.steps, tolerances)
            )
        return self._compiled[0]

    def period(self, value: float) -> float:
        """The period of the orbits at ``value``: the compiled corrector's law's, which it
        integrates over, or the period map's."""
        compiled = self._corrector() if self.segments == 1 else None
        return compiled.period(value) if compiled is not None else self.flow(value).T

    def kernel_parameters(self, value: float) -> np.ndarray | None:
        """The compiled kernels' parameters at ``value`` by the compiled corrector's law (those its
        orbits were integrated with), or None without one."""
        compiled = self._corrector() if self.segments == 1 else None
        return None if compiled is None else compiled.parameters(value)

    def point(
        self, Z: np.ndarray, J: np.ndarray, M: np.ndarray, previous: np.ndarray, *, later: bool = False
    ) -> OrbitPoint:
        """The orbit at the scaled point Z; ``later``: its multipliers wait in its monodromy matrix
        for :func:`with_multipliers`."""
        X = Z / self.weights
        lam = float(X[-1])
        n = self.model.state_size
        nodes = X[:-1].copy() if self.segments > 1 else None
        multipliers = np.empty(0, dtype=complex) if later else np.linalg.eigvals(M)
        point = OrbitPoint(lam, X[:n].copy(), self.period(lam), multipliers, self.tangent(J, previous), nodes)
        point.monodromy = M if later else None
        return point

    def start(self, y0: np.ndarray, value: float) -> OrbitPoint | None:
        """The orbit through the corrected guess (y₀, value), with λ held fixed."""
        Z0 = self.scaled(y0, value)
        if Z0 is None:
            return None
        e = np.zeros(Z0.size)
        e[-1] = 1.0
        out = self.correct(Z0, e)
        if out is None:
            return None
        Z, J, M, _ = out
        return self.point(Z, J, M, e)

    def trace(self, first: OrbitPoint, sign: float) -> list[OrbitPoint]:
        """The branch from ``first`` along ``sign`` × its tangent until λ leaves [lo, hi], the
        corrector fails at the smallest step (a warning), or ``max_points`` (a warning)."""
        return with_multipliers(self._trace(first, sign))

    def _trace(self, first: OrbitPoint, sign: float) -> list[OrbitPoint]:
        steps = Steps(
            first=self.step, largest=self.max_step, smallest=self.step * 1e-3, grow=1.5, grow_within=3,
            shrink_beyond=6, second_order=True,
        )  # fmt: skip
        traced = trace(
            _Shooting(self), first, sign * first.tangent, steps, inside=lambda p: self.lo <= p.value <= self.hi,
            max_points=self.max_points, settle=self._settle,
        )  # fmt: skip
        points = traced.points
        if traced.end == "left" and traced.beyond is not None:
            end = self._boundary(points[-1], traced.beyond)
            if end is not None:
                points.append(end)
        elif traced.end == "stalled":
            self.warnings.append(
                f"the corrector did not converge near {self.vary} = {points[-1].value:.6g}: the branch stops there"
            )
        elif traced.end == "truncated":
            self.warnings.append(
                f"a branch reached max_points = {self.max_points} before leaving the range at {self.vary} = "
                f"{points[-1].value:.6g}: it is truncated there (raise max_points)"
            )
        return points

    def _settle(self, points: list[OrbitPoint]) -> bool:
        """The branch's scale grown with its orbits (:meth:`_grown`): True where it changed."""
        return self._grown(points, points[-1].tangent) is not points[-1].tangent

    def _boundary(self, inside: OrbitPoint, outside: OrbitPoint) -> OrbitPoint | None:
        """The orbit at the range's end crossed between two points (λ held at the bound), its
        tangent along the direction of travel (``outside``'s)."""
        bound = self.hi if outside.value > self.hi else self.lo
        s = (bound - inside.value) / (outside.value - inside.value)
        guess = inside.state + s * (outside.state - inside.state)
        p = self.start(guess, bound)
        if p is not None:
            p.tangent = p.tangent if np.dot(p.tangent, outside.tangent) >= 0 else -p.tangent
        return p

    def both_ways(self, seed: OrbitPoint) -> list[OrbitPoint]:
        """The branch through ``seed`` continued in both directions, ordered along the branch,
        every tangent pointing along that order (the fold test and the fold's interpolation read
        the sign of its λ component)."""
        base, self._traced = self.y_scale, []
        back: list[OrbitPoint] = []
        ahead: list[OrbitPoint] = []
        try:
            back = self.trace(seed, -1.0)
            self._traced = back
            ahead = self.trace(seed, 1.0)
        finally:
            w = self.weights
            self.y_scale, self._traced = base, []
            if not np.array_equal(w, self.weights):
                for p in {id(q): q for q in [seed, *back, *ahead]}.values():
                    p.tangent = _rescaled(p.tangent, w, self.weights)
        for p in back[1:]:  # traced against the branch's order
            p.tangent = -p.tangent
        return back[::-1] + ahead[1:]

    def _grown(self, points: list[OrbitPoint], t: np.ndarray) -> np.ndarray:
        """The direction ``t`` (and every tangent of ``points``) in the scale of the branch's largest
        orbit, where the last one has outgrown the scale by :data:`GROWTH`; ``t`` unchanged otherwise.
        The scale is the state's, as the orbits first found set it, when a branch starts (see
        :meth:`both_ways`): a simulated seed off resonance is far smaller than the resonant orbits, and
        steps scaled by it would take many times the asked number of orbits up the resonance."""
        size = float(np.max(np.abs(points[-1].unknowns[:-1])))
        if size <= GROWTH * self.y_scale:
            return t
        w = self.weights
        self.y_scale = size
        for p in {id(q): q for q in [*self._traced, *points]}.values():
            p.tangent = _rescaled(p.tangent, w, self.weights)
        return _rescaled(t, w, self.weights)


@dataclass(frozen=True)
class _Shooting:
    """The tracer's shooting residual as a problem of :func:`pendviz.continuation.trace`: points are
    orbits, positions their unknowns scaled by the tracer's current weights."""

    tracer: Tracer

    def correct(self, prediction: np.ndarray, direction: np.ndarray) -> Corrected[OrbitPoint] | None:
        """The orbit from a scaled prediction on the hyperplane normal to ``direction``, its
        multipliers waiting in its monodromy matrix (:func:`with_multipliers`)."""
        out = self.tracer.correct(prediction, direction)
        if out is None:
            return None
        Z, J, M, iterations = out
        return Corrected(self.tracer.point(Z, J, M, direction, later=True), Z, iterations)

    def position(self, point: OrbitPoint) -> np.ndarray:
        return point.unknowns * self.tracer.weights

    def tangent(self, point: OrbitPoint) -> np.ndarray:
        return point.tangent


def _rescaled(t: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """The unit direction ``t`` of scaled coordinates X·old in scaled coordinates X·new."""
    v = t / old * new
    return v / np.linalg.norm(v)
