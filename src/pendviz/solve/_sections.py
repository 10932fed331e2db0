"""Poincaré sections: crossings of a hyperplane of the state space, and stroboscopic samples."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..errors import InputError, unknown
from ..models import Model, check_finite_state
from . import _compiled
from ._limits import MAX_STEPS, STEPS_PER_CALL
from ._simulate import BLOWUP, SIMULATE_CHUNK, integrate, positive, run_settings, trajectory_from_chunks
from ._trajectory import FAILED, INTERRUPTED, SUCCESS, Trajectory


def section(
    model: Model,
    *,
    t_end: float,
    variable: str,
    value: float = 0.0,
    direction: int = 1,
    y0: Sequence[float] | np.ndarray | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_crossings: int = 100_000,
    t_transient: float = 0.0,
    max_steps: int = MAX_STEPS,
    progress: Callable[[float], None] | None = None,
) -> Trajectory:
    """The states where ``variable`` (a state name) crosses ``value`` (``direction`` +1 upwards,
    −1 downwards, 0 both), found on the dense output of the compiled DOP853 (needs numba).
    Crossings before ``t_transient`` are dropped. A run past ``max_steps`` steps ends as failed;
    Ctrl-C ends it as interrupted, with the crossings found so far. ``progress(t)`` is called as
    the run advances (every :data:`STEPS_PER_CALL` steps).

    Parameters
    ----------
    model : Model
        The model.
    t_end : float
        End time, model time units.
    variable : str
        A state name.
    value : float
        The crossing value.
    direction : int
        +1, −1 or 0.
    y0 : (state_size,) array_like, optional
        Initial state.
    rtol, atol : float
        Tolerances.
    max_crossings : int
        Budget of crossings kept.
    t_transient : float
        Crossings before it are dropped.
    max_steps : int
        Budget of solver steps.
    progress : callable, optional
        ``progress(t)``.

    Returns
    -------
    Trajectory
        One sample per crossing.
    """

    if variable not in model.state_names:
        raise unknown(f"state variable of {model.id}", variable, model.state_names)
    if direction not in (-1, 0, 1):
        raise InputError(f"direction={direction!r}; allowed: -1, 0, 1")
    if not _compiled.available():
        raise InputError("Poincaré sections by crossing need numba (pip install numba)")
    t_end = positive("t_end", t_end)
    k = _compiled.kernels(model)
    p = _compiled.parameters(model)
    y = (model.default_initial_state() if y0 is None else check_finite_state(model, y0)).copy()
    f = np.empty(model.state_size)
    k.rhs(0.0, y, p, f)
    st = np.array([0.0, k.first_step(0.0, y, f, t_end, np.inf, rtol, atol, p, 7), 0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    w = np.zeros(model.state_size)
    w[model.state_names.index(variable)] = 1.0
    out_t, out_y = np.empty(max_crossings), np.empty((max_crossings, model.state_size))
    code, count, interrupted = 2, 0, False
    while code == 2 and st[7] < max_steps:
        budget = min(STEPS_PER_CALL, max_steps - int(st[7]))
        try:
            code, found = k.dop853_section(
                st, y, f, t_end, w, float(value), int(direction), out_t[count:], out_y[count:], rtol, atol, np.inf,
                BLOWUP, p, budget,
            )  # fmt: skip
        except KeyboardInterrupt:
            interrupted = True
            break
        count += found
        if progress is not None:
            progress(float(st[0]))
    keep = out_t[:count] >= t_transient
    t, ys = out_t[:count][keep], out_y[:count][keep]
    status = INTERRUPTED if interrupted else SUCCESS if code in (0, 1) else FAILED
    message = f"{count} crossings of {variable} = {value:g} up to t = {st[0]:.9g}" + _ending(
        code, interrupted, max_steps
    )
    qd = ys[:, model.n :] if not model.massless_junction else np.array([model.velocities(a, b) for a, b in zip(t, ys)])
    return Trajectory(
        t=t,
        y=ys,
        q=ys[:, : model.n].copy(),
        qd=np.asarray(qd).reshape(-1, model.n),
        names=model.state_names,
        coordinates=model.coordinates,
        model_id=model.id,
        parameters=dict(model.parameters),
        status=status,
        message=message,
        nfev=int(st[6]),
        method="DOP853",
        settings={"variable": variable, "value": value, "direction": direction, "rtol": rtol},
        time_unit=model.time_unit,
        units=tuple(c.unit for c in model.coordinate_info),
    )


def _ending(code: int, interrupted: bool, max_steps: int) -> str:
    """How a section's run ended, for its message (nothing when it reached t_end)."""
    if interrupted:
        return " (interrupted)"
    return {
        -2: " (diverged)",
        -1: " (step size too small)",
        2: f" (the step budget of {max_steps:,} ran out; allowed: raise max_steps)",
    }.get(code, "")


def stroboscopic(
    model: Model,
    *,
    period: float,
    periods: int,
    y0: Sequence[float] | np.ndarray | None = None,
    skip: int = 0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    progress: Callable[[float], None] | None = None,
) -> Trajectory:
    """States sampled once per ``period`` (e.g. the forcing period) for ``periods`` periods,
    dropping the first ``skip`` (the transient); ``progress(t)`` is called every 32 periods
    (after the transient, which is one stretch).

    Parameters
    ----------
    model : Model
        The model.
    period : float
        The strobe period, model time units.
    periods : int
        Periods sampled after the transient.
    y0 : (state_size,) array_like, optional
        Initial state.
    skip : int
        Periods dropped first.
    rtol, atol : float
        Tolerances.
    progress : callable, optional
        ``progress(t)``.

    Returns
    -------
    Trajectory
        One sample per period.
    """
    period = positive("period", period)
    if periods < 1 or skip < 0 or skip >= periods:
        raise InputError(f"periods={periods}, skip={skip}; allowed: periods >= 1 and 0 <= skip < periods")
    grid = period * np.arange(skip, periods + 1)
    chunks = []
    size = SIMULATE_CHUNK if progress is None else 32  # without a bar: one compiled call, as simulate makes
    for chunk in integrate(model, t_end=float(grid[-1]), t_eval=grid, y0=y0, rtol=rtol, atol=atol, chunk_size=size):
        chunks.append(chunk)
        if progress is not None and chunk.t.size:
            progress(float(chunk.t[-1]))
    settings = run_settings(0.0, float(grid[-1]), None, rtol, atol, "DOP853", "auto")
    return trajectory_from_chunks(model, chunks, method="DOP853", settings=settings)
