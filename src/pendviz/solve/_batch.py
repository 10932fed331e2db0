"""Many trajectories in one call: parameter sets and/or initial states, integrated on all cores
by the compiled DOP853 (or one by one through ``simulate`` where numba is unavailable)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model
from . import _compiled
from ._limits import MAX_STEPS, STEPS_PER_CALL
from ._simulate import BLOWUP, MAX_SAMPLES, sample_grid, simulate, use_compiled
from ._trajectory import FAILED, INTERRUPTED, SUCCESS


@dataclass(frozen=True)
class Batch:
    """Results of a batch of B runs on one time grid of K samples.

    Attributes
    ----------
    t : (K,) ndarray
        The common sample times (model time unit).
    y : (B, K, state size) ndarray
        ``y[b, k]``: the state of run b at ``t[k]`` (NaN after a failure).
    status : (B,) ndarray of int
        ``SUCCESS``, ``FAILED`` or ``INTERRUPTED`` per run.
    nfev : (B,) ndarray of int
        Right-hand-side evaluations per run.
    parameters : list of dict of str to float
        Each run's parameter values.
    """

    t: np.ndarray
    y: np.ndarray
    status: np.ndarray
    nfev: np.ndarray
    parameters: list[dict[str, float]]


def simulate_batch(
    model: Model,
    *,
    t_end: float,
    t_eval: Any = None,
    dt: float | None = None,
    y0: Sequence[Any] | None = None,
    parameters: Sequence[Mapping[str, float]] | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    max_step: float = math.inf,
    backend: str = "auto",
    threads: int | None = None,
) -> Batch:
    """Integrate B trajectories of ``model`` onto one time grid (``t_eval`` or every ``dt``).

    ``y0`` gives B initial states and/or ``parameters`` B sets of overrides (each validated like
    ``load_model``); a single one of them is repeated. ``threads`` caps the cores used.

    Parameters
    ----------
    model : Model
    t_end : float
        Final time (model time unit); every trajectory starts at 0.
    t_eval : (N,) array_like, optional
        The common output times; else every ``dt``.
    dt : float, optional
        The output interval.
    y0 : sequence of (state_size,) array_like, optional
        B initial states.
    parameters : sequence of mapping, optional
        B sets of parameter overrides.
    rtol, atol, max_step : float
        As :func:`simulate` (DOP853).
    backend : str
        ``"auto"``, ``"compiled"`` (threads over the trajectories) or ``"python"``.
    threads : int, optional
        The most cores used (default: all).

    Returns
    -------
    Batch
        ``t`` (N,), ``y`` (B, N, state_size) (NaN after a trajectory's failure), ``status`` (B,),
        ``nfev`` (B,), the parameters of each.
    """
    if y0 is None and parameters is None:
        raise InputError("simulate_batch needs y0= or parameters= (a list of initial states or overrides)")
    count = len(y0) if y0 is not None else len(parameters)  # type: ignore[arg-type]
    if parameters is not None and y0 is not None and len(parameters) != count:
        raise InputError(f"y0 has {count} states but parameters has {len(parameters)} sets")
    models = [model.with_parameters(**dict(p)) for p in parameters] if parameters is not None else [model] * count
    states = [m.default_initial_state() if y0 is None else np.asarray(y0[i], dtype=float) for i, m in enumerate(models)]
    grid = sample_grid(0.0, float(t_end), t_eval, dt, "DOP853")
    if grid is None:
        raise InputError("simulate_batch needs a common time grid: give t_eval or dt")
    if count * grid.size > MAX_SAMPLES:
        raise InputError(
            f"{count} trajectories of {grid.size} samples are {count * grid.size:.3g} samples, over the budget of "
            f"{MAX_SAMPLES:,}; allowed: fewer trajectories, a coarser grid or a shorter run"
        )
    params = [dict(m.parameters) for m in models]
    if not use_compiled(model, "DOP853", backend):
        runs = [
            simulate(m, t_end=t_end, y0=s, t_eval=grid, rtol=rtol, atol=atol, max_step=max_step, backend="python")
            for m, s in zip(models, states)
        ]
        y = np.full((count, grid.size, model.state_size), np.nan)
        for b, r in enumerate(runs):
            y[b, : len(r)] = r.y
        return Batch(grid, y, np.array([r.status for r in runs]), np.array([r.nfev for r in runs]), params)
    out, status, nfev = _compiled_batch(model, models, states, grid, float(t_end), rtol, atol, max_step, threads)
    codes = np.select([status == 1, status == 3], [SUCCESS, INTERRUPTED], FAILED)
    return Batch(grid, out, codes, nfev.astype(np.int64), params)


def _compiled_batch(
    model: Model,
    models: list[Model],
    states: list[np.ndarray],
    grid: np.ndarray,
    t_end: float,
    rtol: float,
    atol: float,
    max_step: float,
    threads: int | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The compiled DOP853 over all rows in parallel (numba prange): (states, status, nfev), status
    1 done, 3 interrupted (Ctrl-C: the rows advance :data:`STEPS_PER_CALL` steps per call, so it
    acts within a fraction of a second), 4 out of steps, else failed."""
    from numba import get_num_threads, set_num_threads, set_parallel_chunksize

    count = len(models)
    Y0 = np.array([np.asarray(s, dtype=float) for s in states])
    P = np.array([_compiled.parameters(m) for m in models])
    # a massless junction's rows run with the kernels each would get alone (damped-only or with
    # the algebraic projection): the same compiled code, so the same bits as one by one
    algebraic = np.array([m.massless_junction and m.algebraic_junction for m in models], dtype=bool)
    out = np.full((count, grid.size, model.state_size), np.nan)
    status = np.full(count, 3, dtype=np.int64)
    nfev = np.zeros(count)
    previous = get_num_threads()
    if threads is not None:
        set_num_threads(max(1, min(int(threads), previous)))
    chunk = set_parallel_chunksize(1)
    try:
        for rows in (np.flatnonzero(~algebraic), np.flatnonzero(algebraic)):
            if rows.size:
                k = _compiled.kernels(model, algebraic=bool(algebraic[rows[0]]))
                args = (
                    np.ascontiguousarray(Y0[rows]),
                    np.ascontiguousarray(P[rows]),
                    t_end,
                    grid,
                    rtol,
                    atol,
                    max_step,
                )
                part_out, part_status, part_nfev, interrupted = _advance(k, *args)
                out[rows], status[rows], nfev[rows] = part_out, part_status, part_nfev
                if interrupted:
                    break
    finally:
        set_parallel_chunksize(chunk)
        set_num_threads(previous)
    return out, status, nfev


def _advance(
    k: Any, Y0: np.ndarray, P: np.ndarray, t_end: float, grid: np.ndarray, rtol: float, atol: float, max_step: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Rows of one kernel from start to end, :data:`STEPS_PER_CALL` steps per row and call:
    (states, status, nfev, whether Ctrl-C ended it)."""
    count, n = Y0.shape
    ST, Y, F = np.zeros((count, 8)), np.empty((count, n)), np.empty((count, n))
    FD, YO, OUT_T = np.zeros((count, 7, n)), np.zeros((count, n)), np.empty((count, grid.size))
    out = np.full((count, grid.size, n), np.nan)
    written, code = np.zeros(count, dtype=np.int64), np.full(count, 2, dtype=np.int64)
    max_step = float(max_step) if math.isfinite(max_step) else np.inf
    interrupted = False
    try:
        k.dop853_batch_start(Y0, P, 0.0, t_end, grid, float(rtol), float(atol), max_step, ST, Y, F, out, written)
        while (code == 2).any():
            k.dop853_batch_advance(
                P, t_end, grid, float(rtol), float(atol), max_step, BLOWUP, ST, Y, F, FD, YO, OUT_T, out, written,
                code, STEPS_PER_CALL, MAX_STEPS,
            )  # fmt: skip
    except KeyboardInterrupt:
        interrupted = True
        code[code == 2] = 3
    for b in range(count):
        out[b, written[b] :] = np.nan
    return out, code, ST[:, 6].copy(), interrupted
