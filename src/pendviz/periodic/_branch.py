"""Pseudo-arclength continuation of periodic orbits in (y₀, λ): predictor along the tangent (the
null vector of [M − I, ∂G/∂λ]), Newton corrector on the hyperplane normal to it, step control by
the corrector's iterations, in coordinates scaled so that the parameter range and the state's size
are both of order one."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..models import Model
from ._shooting import Flow


@dataclass
class OrbitPoint:
    """One periodic orbit: the varied value, the state at the excitation's phase 0 (t = 0), the
    period, the Floquet multipliers, and the unit tangent of the branch in scaled (y₀, λ)."""

    value: float
    state: np.ndarray
    period: float
    multipliers: np.ndarray
    tangent: np.ndarray

    @property
    def stable(self) -> bool:
        """Every Floquet multiplier inside the unit circle."""
        return bool(np.max(np.abs(self.multipliers)) < 1.0)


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
    warnings: list[str] = field(default_factory=list)
    _flows: dict[float, Flow] = field(default_factory=dict)

    @property
    def weights(self) -> np.ndarray:
        n = self.model.state_size
        return np.concatenate([np.full(n, 1.0 / self.y_scale), [1.0 / (self.hi - self.lo)]])

    def flow(self, value: float) -> Flow:
        if value not in self._flows:
            if len(self._flows) > 64:
                self._flows.clear()
            model = self.model.with_parameters(**{self.vary: value})
            self._flows[value] = Flow.at(model, self.multiple, self.steps)
        return self._flows[value]

    def residual(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(G = y(T) − y₀, ∂G/∂(y₀, λ) (n × n+1), monodromy) at X = (y₀, λ), or None."""
        n = X.size - 1
        y, lam = X[:n], float(X[n])
        width = self.hi - self.lo
        if not self.lo - width <= lam <= self.hi + width:
            return None  # the corrector left the range far behind: a failed step
        try:
            yT, M = self.flow(lam).map(y)
        except InputError:  # a value the parameter does not allow
            return None
        if M is None or not np.all(np.isfinite(yT)):
            return None
        h = 1e-7 * max(1.0, abs(lam))
        try:
            yh, _ = self.flow(lam + h).map(y, monodromy=False)
        except InputError:
            h = -h
            yh, _ = self.flow(lam + h).map(y, monodromy=False)
        if not np.all(np.isfinite(yh)):
            return None
        J = np.column_stack([M - np.eye(n), (yh - yT) / h])
        return yT - y, J, M

    def tangent(self, J: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """The unit null vector of J in scaled coordinates, oriented like ``previous``."""
        Js = J / self.weights
        _, _, vt = np.linalg.svd(Js)
        t = vt[-1]
        return t if np.dot(t, previous) >= 0 else -t

    def correct(
        self, Z0: np.ndarray, direction: np.ndarray, iterations: int = 12
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
        """Newton from the scaled prediction Z0 held on the hyperplane through Z0 normal to
        ``direction``: (scaled point, ∂G/∂X, monodromy, iterations) or None."""
        w = self.weights
        Z = Z0.copy()
        for k in range(1, iterations + 1):
            out = self.residual(Z / w)
            if out is None:
                return None
            g, J, M = out
            y = Z[:-1] / w[:-1]
            if np.max(np.abs(g)) <= 1e-10 * (1.0 + np.max(np.abs(y))) and k > 1:
                return Z, J, M, k
            A = np.vstack([J / w, direction])
            try:
                dZ = np.linalg.solve(A, -np.concatenate([g, [np.dot(direction, Z - Z0)]]))
            except np.linalg.LinAlgError:
                return None
            Z = Z + dZ
            if not np.all(np.isfinite(Z)):
                return None
        return None

    def point(self, Z: np.ndarray, J: np.ndarray, M: np.ndarray, previous: np.ndarray) -> OrbitPoint:
        w = self.weights
        X = Z / w
        lam = float(X[-1])
        return OrbitPoint(lam, X[:-1].copy(), self.flow(lam).T, np.linalg.eigvals(M), self.tangent(J, previous))

    def start(self, y0: np.ndarray, value: float) -> OrbitPoint | None:
        """The orbit through the corrected guess (y₀, value), with λ held fixed."""
        w = self.weights
        Z0 = np.concatenate([y0, [value]]) * w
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
        w = self.weights
        points = [first]
        t = sign * first.tangent
        h = self.step
        while len(points) < self.max_points:
            last = points[-1]
            Z_last = np.concatenate([last.state, [last.value]]) * w
            out = self.correct(Z_last + h * t, t)
            if out is None:
                if h <= self.step * 1e-3:
                    self.warnings.append(
                        f"the corrector did not converge near {self.vary} = {last.value:.6g}: the branch stops there"
                    )
                    return points
                h /= 2
                continue
            Z, J, M, iterations = out
            p = self.point(Z, J, M, t)
            t = p.tangent
            if not self.lo <= p.value <= self.hi:
                end = self._boundary(last, p)
                if end is not None:
                    points.append(end)
                return points
            points.append(p)
            h = min(self.max_step, h * 1.5) if iterations <= 3 else (h / 2 if iterations > 6 else h)
        self.warnings.append(
            f"a branch reached max_points = {self.max_points} before leaving the range at {self.vary} = "
            f"{points[-1].value:.6g}: it is truncated there (raise max_points)"
        )
        return points

    def _boundary(self, inside: OrbitPoint, outside: OrbitPoint) -> OrbitPoint | None:
        """The orbit at the range's end crossed between two points (λ held at the bound)."""
        bound = self.hi if outside.value > self.hi else self.lo
        s = (bound - inside.value) / (outside.value - inside.value)
        guess = inside.state + s * (outside.state - inside.state)
        p = self.start(guess, bound)
        if p is not None:
            p.tangent = p.tangent if np.dot(p.tangent, inside.tangent) >= 0 else -p.tangent
        return p

    def both_ways(self, seed: OrbitPoint) -> list[OrbitPoint]:
        """The branch through ``seed`` continued in both directions, ordered along the branch."""
        back = self.trace(seed, -1.0)
        ahead = self.trace(seed, 1.0)
        return back[::-1] + ahead[1:]


def check_range(model: Model, vary: str, values: np.ndarray) -> tuple[float, float]:
    """(lo, hi) of ``values`` after checking the name and both ends like ``--set``."""
    if vary not in model.parameters:
        raise InputError(f"vary={vary!r} is not a parameter of {model.id}; allowed: {', '.join(model.parameters)}")
    if values.size < 2 or not np.all(np.isfinite(values)) or values.min() == values.max():
        raise InputError(f"range of {vary}: needs N >= 2 different finite values")
    info = model.parameter_info[vary]
    for v in (values.min(), values.max()):
        info.check(float(v))
    return float(values.min()), float(values.max())
