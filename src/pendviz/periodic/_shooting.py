"""Single shooting: the state after one period y(T; y₀, λ) and its monodromy matrix ∂y(T)/∂y₀ from
one integration of the state and its variational equations (the model's compiled fixed-step DOP853 with the
generated Jacobian), and Newton's method on y(T) − y₀ = 0."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..models import Model
from ..solve import simulate, variational_stepper
from ._period import forcing_period

STEP_LIMIT = 1 << 16
"""At most this many DOP853 steps per period (the refinement stops there and says so)."""


@dataclass
class Flow:
    """The period map at one parameter value: ``model`` with the value set, its period ``T`` and
    the DOP853 ``steps`` per period."""

    model: Model
    T: float
    steps: int
    stepper: Callable[[float, np.ndarray, np.ndarray, float, int], bool]

    @classmethod
    def at(cls, model: Model, multiple: int, steps: int) -> Flow:
        """The flow of ``model``: the compiled variational equations, or (no kernel Jacobian, as
        for a massless junction, or no numba) finite differences of the adaptive integrator."""
        stepper = variational_stepper(model, "dop853") or _difference_stepper(model)
        return cls(model, forcing_period(model, multiple), steps, stepper)

    def map(self, y0: np.ndarray, *, monodromy: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """(y(T), ∂y(T)/∂y₀ or None) from y(0) = y₀; NaN state when the run stops being finite."""
        return self.segment(y0, 0, 1, monodromy=monodromy)

    def segment(
        self, y0: np.ndarray, index: int, segments: int, *, monodromy: bool = True
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """(state, monodromy block) at the end of segment ``index`` of ``segments`` (equal arcs of
        the period; ``steps`` divisible by ``segments``) from ``y0`` at its start."""
        n = y0.size
        y = np.array(y0, dtype=float)
        Q = np.eye(n) if monodromy else np.zeros((n, 0))
        count = self.steps // segments
        h = self.T / self.steps
        if not self.stepper(index * count * h, y, Q, h, count):
            return np.full(n, np.nan), None
        return y, (Q if monodromy else None)

    def refined(self, y0: np.ndarray, tol: float = 1e-11) -> Flow:
        """This flow with its steps doubled until y(T) changes by less than ``tol`` (relative)
        when they double again."""
        flow = self
        while flow.steps < STEP_LIMIT:
            a = flow.map(y0, monodromy=False)[0]
            finer = Flow(flow.model, flow.T, 2 * flow.steps, flow.stepper)
            b = finer.map(y0, monodromy=False)[0]
            if not np.all(np.isfinite(b)):
                return finer
            if np.max(np.abs(a - b)) <= tol * (1.0 + np.max(np.abs(b))):
                return flow
            flow = finer
        return flow


def _difference_stepper(model: Model) -> Callable[[float, np.ndarray, np.ndarray, float, int], bool]:
    """A stepper with the variational stepper's interface from ``solve.simulate`` (DOP853, rtol
    1e-12): the state at t + m·h, and Q replaced by central differences of the flow along its
    columns (2k + 1 integrations; the steps do not matter, the integration is adaptive)."""

    def flow(y: np.ndarray, t0: float, t1: float) -> np.ndarray:
        run = simulate(model, t_end=t1, t0=t0, y0=y, t_eval=[t0, t1], rtol=1e-12, atol=1e-13)
        return run.y[-1] if run.success and len(run) == 2 else np.full(y.size, np.nan)

    def step(t: float, y: np.ndarray, Q: np.ndarray, h: float, m: int) -> bool:
        t1 = t + h * m
        end = flow(y, t, t1)
        for j in range(Q.shape[1]):
            d = Q[:, j]
            size = float(np.linalg.norm(d))
            if size == 0.0:
                continue
            eps = 1e-6 * (1.0 + float(np.max(np.abs(y)))) / size
            Q[:, j] = (flow(y + eps * d, t, t1) - flow(y - eps * d, t, t1)) / (2 * eps)
        y[:] = end
        return bool(np.all(np.isfinite(end)) and np.all(np.isfinite(Q)))

    return step


def initial_steps(model: Model, multiple: int) -> int:
    """A first guess of DOP853 steps per period: 4 per period of the fastest linear mode or
    excitation, at least 16 — order 8 integrates trbp's period to 5e-12 so — refined by
    :meth:`Flow.refined` on the largest guess, and checked on the largest orbit of every branch
    found."""
    w = model.natural_frequencies()
    fastest = float(np.max(np.abs(w))) if w.size else 0.0
    T = forcing_period(model, multiple)
    return int(max(16, 2 ** math.ceil(math.log2(max(1.0, 4 * T * fastest / (2 * math.pi))))))


def newton(
    flow: Flow, y0: np.ndarray, *, tol: float = 1e-10, iterations: int = 30
) -> tuple[np.ndarray, np.ndarray] | None:
    """A periodic orbit y₀ with y(T) = y₀ near the guess (at fixed parameters), with its monodromy
    matrix, or None when Newton does not converge."""
    y = np.array(y0, dtype=float)
    n = y.size
    for _ in range(iterations):
        yT, M = flow.map(y)
        if M is None or not np.all(np.isfinite(yT)):
            return None
        g = yT - y
        if np.max(np.abs(g)) <= tol * (1.0 + np.max(np.abs(y))):
            return y, M
        try:
            step = np.linalg.solve(M - np.eye(n), -g)
        except np.linalg.LinAlgError:
            return None
        y = y + step
        if not np.all(np.isfinite(y)) or np.max(np.abs(y)) > 1e8:
            return None
    return None
