"""The Python backend: scipy's adaptive methods stepped one step at a time (so a run that fails,
is interrupted or hands over to the compiled integrator keeps everything computed so far), and
classical RK4 over the generated code."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator
from typing import Any, Protocol

import numpy as np

from ..models import Model
from ._compiled import jacobian
from ._limits import BLOWUP, MAX_STEPS, out_of_steps
from ._trajectory import FAILED, INTERRUPTED, SUCCESS, Chunk

POLL_STEPS = 200
"""scipy steps between two looks at a :class:`Handoff` (a look is one ``stat``)."""


class Handoff(Protocol):
    """Where a scipy run stops for another integrator: when :meth:`due` says so, :func:`adaptive`
    stores the solver's time, state, steps taken and evaluations made, and ends."""

    t: float | None
    y: np.ndarray
    steps: int
    nfev: int

    def due(self) -> bool: ...


def safe(model: Model) -> Callable[[float, np.ndarray], np.ndarray]:
    nan = np.full(model.state_size, np.nan)

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        try:
            return model.rhs(t, y)
        except (OverflowError, ValueError, ZeroDivisionError, np.linalg.LinAlgError):
            return nan

    return fun


class Buffer:
    def __init__(self, model: Model, chunk_size: int) -> None:
        self.model, self.size = model, chunk_size
        self.t: list[float] = []
        self.y: list[np.ndarray] = []

    def add(self, t: float, y: np.ndarray) -> None:
        self.t.append(t)
        self.y.append(self.model.project_state(t, y) if self.model.massless_junction else y)

    def full(self) -> bool:
        return len(self.t) >= self.size

    def take(self, nfev: int, status: int | None = None, message: str = "") -> Chunk:
        n = self.model.state_size
        y = np.array(self.y, dtype=float).reshape(-1, n)
        chunk = Chunk(np.array(self.t, dtype=float), y, nfev, status, message)
        self.t, self.y = [], []
        return chunk


def diverged(y: np.ndarray) -> bool:
    return not bool(np.all(np.isfinite(y))) or float(np.abs(y).max()) > BLOWUP


def adaptive(
    model: Model,
    y0: np.ndarray,
    t0: float,
    t_end: float,
    grid: np.ndarray | None,
    method: str,
    rtol: float,
    atol: float,
    max_step: float,
    chunk_size: int,
    max_steps: int = MAX_STEPS,
    handover: Handoff | None = None,
) -> Iterator[Chunk]:
    """scipy's ``method`` from ``(t0, y0)`` to ``t_end``, sampled at ``grid`` (else at its steps),
    in chunks. With ``handover``: every :data:`POLL_STEPS` steps, if ``handover.due()``, it stops
    after yielding what it holds and leaves the solver's exact state in ``handover``."""
    from scipy import integrate as si

    solver_class = {"DOP853": si.DOP853, "RK45": si.RK45, "Radau": si.Radau, "LSODA": si.LSODA}[method]
    fun = safe(model)
    buffer = Buffer(model, chunk_size)
    options: dict[str, Any] = {}
    if method in ("Radau", "LSODA"):
        options["jac"] = functools.partial(jacobian, model)  # analytic (generated) Jacobian for the implicit methods
    next_index = 0
    if grid is None or grid[0] == t0:
        buffer.add(t0, y0.copy())
        next_index = 1
    try:  # a state scipy cannot start from (non-finite derivatives or Jacobian) is a failed run
        solver = solver_class(fun, t0, y0, t_end, rtol=rtol, atol=atol, max_step=max_step, **options)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
        yield buffer.take(0, FAILED, f"solver failed at t = {t0:.9g}: {e}")
        return
    status, message = SUCCESS, f"reached t_end = {t_end:g}"
    steps = 0
    try:
        while solver.status == "running":
            if steps >= max_steps:
                status, message = FAILED, out_of_steps(max_steps, solver.t)
                break
            steps += 1
            t_old = solver.t
            err = solver.step()
            if solver.status == "failed":
                status, message = FAILED, f"solver failed at t = {t_old:.9g}: {err}"
                break
            if diverged(solver.y):
                status, message = FAILED, f"diverged (non-finite or > {BLOWUP:g} state) at t = {solver.t:.9g}"
                break
            if grid is None:
                buffer.add(solver.t, solver.y.copy())
            else:
                stop = int(np.searchsorted(grid, solver.t, side="right"))
                if stop > next_index:
                    dense = solver.dense_output()
                    ts = grid[next_index:stop]
                    ys = dense(ts).T
                    for ti, yi in zip(ts, ys):
                        buffer.add(float(ti), yi)
                    next_index = stop
            if buffer.full():
                yield buffer.take(solver.nfev)
            if handover is not None and steps % POLL_STEPS == 0 and solver.status == "running" and handover.due():
                if buffer.t:
                    yield buffer.take(solver.nfev)
                handover.t, handover.y, handover.steps, handover.nfev = solver.t, solver.y.copy(), steps, solver.nfev
                return
    except KeyboardInterrupt:
        status, message = INTERRUPTED, f"interrupted at t = {solver.t:.9g}"
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:  # e.g. a non-finite Jacobian
        status, message = FAILED, f"solver failed at t = {solver.t:.9g}: {e}"
    yield buffer.take(solver.nfev, status, message)


def rk4(model: Model, y: np.ndarray, t0: float, t_end: float, dt: float, chunk_size: int) -> Iterator[Chunk]:
    f = safe(model)
    buffer = Buffer(model, chunk_size)
    buffer.add(t0, y.copy())
    n_steps = int(math.floor((t_end - t0) / dt + 1e-9))
    last = t_end - (t0 + n_steps * dt)
    steps = [dt] * n_steps + ([last] if last > 1e-9 * dt else [])
    t, nfev = t0, 0
    status, message = SUCCESS, f"reached t_end = {t_end:g}"
    try:
        for k, h in enumerate(steps):
            k1 = f(t, y)
            k2 = f(t + h / 2, y + h / 2 * k1)
            k3 = f(t + h / 2, y + h / 2 * k2)
            k4 = f(t + h, y + h * k3)
            nfev += 4
            y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t_new = t0 + (k + 1) * dt if k < n_steps else t_end
            if diverged(y_new):
                status, message = FAILED, f"diverged (non-finite or > {BLOWUP:g} state) at t = {t_new:.9g}"
                break
            t, y = t_new, y_new
            buffer.add(t, y.copy())
            if buffer.full():
                yield buffer.take(nfev)
    except KeyboardInterrupt:
        status, message = INTERRUPTED, f"interrupted at t = {t:.9g}"
    yield buffer.take(nfev, status, message)
