"""Numerical integration of a model: scipy's adaptive methods stepped one step at a time (so a run
that fails or is interrupted keeps everything computed so far), and the papers' fixed-step
classical Runge-Kutta method."""

from __future__ import annotations

import math
from collections.abc import Generator, Iterator, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model, check_finite_state, lost_inertia
from . import _compiled, _warmup
from ._limits import BLOWUP, MAX_STEPS
from ._python import adaptive, diverged, rk4
from ._trajectory import FAILED, SUCCESS, Chunk, Trajectory

METHODS = ("DOP853", "RK45", "Radau", "LSODA", "rk4")
"""Integration methods: scipy's adaptive ones and fixed-step classical RK4 (needs ``dt``)."""

MAX_SAMPLES = 20_000_000
"""Budget of samples of one run (``dt`` grid or rk4 steps), checked before anything is allocated:
20 million rows of a 6-state model are 1 GB in memory. Raise it with ``max_samples=``
(``--max-samples``)."""


def positive(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}={value!r} is not a number; allowed: > 0") from None
    if not math.isfinite(x) or x <= 0:
        raise InputError(f"{name}={value!r} is out of range; allowed: finite and > 0")
    return x


def sample_grid(t0: float, t_end: float, t_eval: Any, dt: float | None, method: str) -> np.ndarray | None:
    if t_eval is not None:
        if method == "rk4":
            raise InputError("t_eval is not allowed with method='rk4'; it samples every step dt")
        grid = np.asarray(t_eval, dtype=float).reshape(-1)
        if grid.size == 0 or not np.all(np.isfinite(grid)) or np.any(np.diff(grid) < 0):
            raise InputError("t_eval must be a non-empty, finite, increasing list of times")
        if grid[0] < t0 or grid[-1] > t_end:
            raise InputError(f"t_eval must lie in [{t0:g}, {t_end:g}]")
        return grid
    if method == "rk4":  # it samples every step: no grid
        return None
    if dt is not None:
        n = int(math.floor((t_end - t0) / dt + 1e-9))
        grid = t0 + dt * np.arange(n + 1)
        if t_end - grid[-1] > 1e-9 * dt:
            grid = np.append(grid, t_end)
        return grid
    return None


BACKENDS = ("auto", "compiled", "python")
"""``compiled``: numba kernels and integrators (DOP853, rk4); ``python``: scipy's solvers and the
pure-Python RK4 over the generated code; ``auto``: compiled where numba is installed and the
method and model allow it."""


def use_compiled(model: Model, method: str, backend: str) -> bool:
    if backend not in BACKENDS:
        raise InputError(f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    if backend == "python":
        return False
    ok = method in ("DOP853", "RK45", "rk4") and _compiled.supports(model) and _compiled.available()
    if backend == "compiled" and not ok:
        raise InputError(f"backend 'compiled' needs numba and method DOP853, RK45 or rk4; got method {method!r}")
    return ok


def integrate(
    model: Model,
    *,
    t_end: float,
    y0: Sequence[float] | np.ndarray | None = None,
    t_eval: Any = None,
    dt: float | None = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    t0: float = 0.0,
    max_step: float = math.inf,
    chunk_size: int = 2048,
    backend: str = "auto",
    max_samples: int = MAX_SAMPLES,
    max_steps: int = MAX_STEPS,
) -> Iterator[Chunk]:
    """Integrate ``model`` and yield the samples in chunks of about ``chunk_size`` rows.

    The samples are at ``t_eval``, else every ``dt``, else at the solver's own steps
    (``rk4``: every step ``dt``). The first sample is the initial state at ``t0``. A run that
    diverges or fails ends with a chunk whose ``status`` is ``FAILED`` and whose message names
    the time; Ctrl-C ends it with ``INTERRUPTED``. Bad arguments raise :class:`InputError`, so
    does a ``dt`` grid (or rk4 steps) of more than ``max_samples`` samples; a run sampled at its
    own steps ends as failed when it reaches ``max_samples``, an adaptive one after ``max_steps``
    steps (:data:`MAX_STEPS`).

    Parameters
    ----------
    model, t_end, y0, t_eval, dt, method, rtol, atol, t0, max_step, backend, max_samples, max_steps
        As :func:`simulate`.
    chunk_size : int
        Rows per chunk (about; Ctrl-C and the sinks are served between chunks).

    Yields
    ------
    Chunk
        ``t`` (n,), ``y`` (n, state_size), the function evaluations, the status and its message;
        the chunks joined are :func:`simulate`'s trajectory, bit for bit.
    """
    stream = _integrate(model, t_end, y0, t_eval, dt, method, rtol, atol, t0, max_step, chunk_size, backend,
                        max_samples, max_steps)  # fmt: skip
    for chunk in _capped(stream, max_samples):
        if chunk.status == FAILED and chunk.t.size and "mass matrix" not in chunk.message:
            why = _singular_mass(model, float(chunk.t[-1]), chunk.y[-1])
            chunk = Chunk(chunk.t, chunk.y, chunk.nfev, chunk.status, chunk.message + why)
        yield chunk


def _singular_mass(model: Model, t: float, y: np.ndarray) -> str:
    """Why a run cannot go on from the state ``y`` at ``t`` where the mass matrix there is
    (nearly) singular (the step size collapses whatever the solver), else ""."""
    found = lost_inertia(model, t, y[: model.n])
    if found is None:
        return ""
    w = found[0]
    return f" (the mass matrix is singular there: eigenvalues {w[0]:.3g} .. {w[-1]:.3g}; the machine has lost a degree of freedom)"


def _integrate(
    model: Model,
    t_end: float,
    y0: Sequence[float] | np.ndarray | None,
    t_eval: Any,
    dt: float | None,
    method: str,
    rtol: float,
    atol: float,
    t0: float,
    max_step: float,
    chunk_size: int,
    backend: str,
    max_samples: int,
    max_steps: int,
) -> Generator[Chunk, None, None]:
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; allowed: {', '.join(METHODS)}")
    t_end = float(t_end) if _finite(t_end) else _bad_time("t_end", t_end)
    t0 = float(t0) if _finite(t0) else _bad_time("t0", t0)
    if t_end <= t0:
        raise InputError(f"t_end={t_end:g} must be greater than t0={t0:g}")
    if dt is not None:
        dt = positive("dt", dt)
    if method == "rk4" and dt is None:
        raise InputError("method 'rk4' needs a step: give dt (e.g. dt=0.01)")
    rtol, atol = positive("rtol", rtol), positive("atol", atol)
    if dt is not None and t_eval is None:
        count = (t_end - t0) / dt + 1
        if count > max_samples:
            raise InputError(
                f"t_end/dt asks for {count:.3g} samples, over the budget of {max_samples:,}; allowed: a larger dt, "
                "a shorter run, or a larger max_samples (--max-samples)"
            )
    y = model.default_initial_state() if y0 is None else check_finite_state(model, y0)
    y = model.project_state(t0, y)
    grid = sample_grid(t0, t_end, t_eval, dt, method)
    if diverged(y):  # no step can start from it: the run has diverged already
        yield Chunk(
            np.array([t0]), y[None, :].copy(), 0, FAILED, f"diverged (non-finite or > {BLOWUP:g} state) at t = {t0:.9g}"
        )
        return
    if singular := _singular_mass(model, t0, y):  # no step can start from it either
        yield Chunk(np.array([t0]), y[None, :].copy(), 0, FAILED, f"cannot start at t = {t0:.9g}{singular}")
        return
    if use_compiled(model, method, backend):
        handover = _warmup.start(model, method) if backend == "auto" else None
        if handover is not None:  # a cold cache: scipy first, compiled once the cache holds it
            yield from _warmup.warm_start(
                model, y, t0, t_end, grid, method, rtol, atol, max_step, chunk_size, max_steps, handover
            )
            return
        if method == "rk4":
            stream = _compiled.rk4_chunks(model, y, t0, t_end, float(dt), BLOWUP, chunk_size)  # type: ignore[arg-type]
        else:
            stream = _compiled.dop853_chunks(
                model, y, t0, t_end, grid, rtol, atol, max_step, BLOWUP, chunk_size, method, max_steps
            )
        if model.massless_junction and model.algebraic_junction:  # report the exactly projected state
            for c in stream:
                ys = np.array([model.project_state(ti, yi) for ti, yi in zip(c.t.tolist(), c.y)]).reshape(c.y.shape)
                yield Chunk(c.t, ys, c.nfev, c.status, c.message)
        else:
            yield from stream
        return
    if method == "rk4":
        yield from rk4(model, y, t0, t_end, float(dt), chunk_size)  # type: ignore[arg-type]
    else:
        yield from adaptive(model, y, t0, t_end, grid, method, rtol, atol, max_step, chunk_size, max_steps)


def _finite(x: Any) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def _bad_time(name: str, value: Any) -> float:
    raise InputError(f"{name}={value!r} is not a finite number")


def _capped(stream: Generator[Chunk, None, None], max_samples: int) -> Iterator[Chunk]:
    """``stream`` up to ``max_samples`` rows: a run sampled at its own steps (whose count is not
    known before) that would hold more ends as failed there, saying so."""
    held = 0
    for chunk in stream:
        if held + len(chunk.t) > max_samples:
            keep = max_samples - held
            t_cut = float(chunk.t[keep - 1]) if keep > 0 else float(chunk.t[0])
            message = (
                f"{max_samples:,} samples by t = {t_cut:.9g}, the sample budget; allowed: a dt grid, a shorter run, "
                "or a larger max_samples (--max-samples)"
            )
            stream.close()
            yield Chunk(chunk.t[:keep], chunk.y[:keep], chunk.nfev, FAILED, message)
            return
        held += len(chunk.t)
        yield chunk


def trajectory_from_chunks(model: Model, chunks: list[Chunk], *, method: str, settings: dict[str, Any]) -> Trajectory:
    """Join chunks into a :class:`Trajectory`.

    Parameters
    ----------
    model : Model
        The model.
    chunks : list of Chunk
        The integrator's chunks, in order.
    method : str
        The integrator's name.
    settings : dict
        Its settings (recorded in the trajectory).

    Returns
    -------
    Trajectory
        The joined run, its status and message the last chunk's.
    """
    n = model.state_size
    t = np.concatenate([c.t for c in chunks]) if chunks else np.zeros(0)
    y = np.concatenate([c.y for c in chunks]) if chunks else np.zeros((0, n))
    last = chunks[-1] if chunks else Chunk(t, y, 0, FAILED, "no samples")
    if model.massless_junction:
        qd = np.array([model.velocities(ti, yi) for ti, yi in zip(t, y)]).reshape(-1, model.n)
    else:
        qd = y[:, model.n :].copy()
    return Trajectory(
        t=t,
        y=y,
        q=y[:, : model.n].copy(),
        qd=qd,
        names=model.state_names,
        coordinates=model.coordinates,
        model_id=model.id,
        parameters=dict(model.parameters),
        status=int(last.status if last.status is not None else SUCCESS),
        message=last.message,
        nfev=last.nfev,
        method=method,
        settings=settings,
        time_unit=model.time_unit,
        units=tuple(c.unit for c in model.coordinate_info),
    )


SIMULATE_CHUNK = 1 << 16
"""Samples per chunk when :func:`simulate` integrates (``integrate`` streams 2048 by default)."""


def simulate(
    model: Model,
    *,
    t_end: float,
    y0: Sequence[float] | np.ndarray | None = None,
    t_eval: Any = None,
    dt: float | None = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    t0: float = 0.0,
    max_step: float = math.inf,
    backend: str = "auto",
    max_samples: int = MAX_SAMPLES,
    max_steps: int = MAX_STEPS,
) -> Trajectory:
    """Integrate ``model`` from ``t0`` to ``t_end``.

    Parameters
    ----------
    model : Model
        Any pendviz model.
    t_end : float
        Final time, in the model's time unit.
    y0 : (state_size,) array_like, optional
        Initial state, coordinates then rates (default ``model.default_initial_state()``).
    t_eval : (N,) array_like, optional
        Output times; else every ``dt``; else the solver's own steps.
    dt : float, optional
        Output interval (adaptive methods) or the fixed step (``rk4``), model time unit.
    method : str
        One of :data:`METHODS`.
    rtol, atol : float
        Tolerances of the adaptive methods (relative; absolute, in the state's units).
    t0 : float
        Start time.
    max_step : float
        Largest step of the adaptive methods.
    backend : str
        ``"auto"`` (compiled where possible), ``"compiled"`` or ``"python"`` (scipy); see
        :data:`BACKENDS`.
    max_samples, max_steps : int
        The budgets of samples and solver steps (:data:`MAX_SAMPLES`, :data:`MAX_STEPS`).

    Returns
    -------
    Trajectory
        ``t`` (N,) and ``y`` (N, state_size). A diverging or failing run returns what it computed
        up to then, with ``status == FAILED`` and a message naming the time; Ctrl-C returns it
        with ``status == INTERRUPTED``.

    Examples
    --------
    >>> import pendviz
    >>> run = pendviz.simulate(pendviz.load_model("duffing"), t_end=10.0, dt=0.5)
    >>> len(run), float(run.t[-1]), run.y.shape, run.success
    (21, 10.0, (21, 2), True)
    """
    # one trajectory held whole: large chunks (fewer compiled calls and joins; results do not
    # depend on the chunking)
    chunks = list(
        integrate(
            model,
            t_end=t_end,
            y0=y0,
            t_eval=t_eval,
            dt=dt,
            method=method,
            rtol=rtol,
            atol=atol,
            t0=t0,
            max_step=max_step,
            backend=backend,
            chunk_size=SIMULATE_CHUNK,
            max_samples=max_samples,
            max_steps=max_steps,
        )
    )
    settings = run_settings(t0, t_end, dt, rtol, atol, method, backend)
    return trajectory_from_chunks(model, chunks, method=method, settings=settings)


def run_settings(
    t0: float, t_end: float, dt: float | None, rtol: float, atol: float, method: str, backend: str
) -> dict[str, Any]:
    """The ``settings`` a run's :class:`Trajectory` records."""
    return {"t0": t0, "t_end": float(t_end), "dt": dt, "rtol": rtol, "atol": atol, "method": method, "backend": backend}
