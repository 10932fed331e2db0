"""Basins of attraction: every initial state of a grid in two state coordinates (the others at
the model's initial state, forcing phase 0) integrated in batch for K forcing periods, and labelled
by the attractor its stroboscopic states settle onto — a periodic orbit of p forcing periods
(p ≤ :data:`MAX_ORBIT_PERIODS`, told apart by the states it visits), unbounded (the integration
failed or blew up), or unclassified (not settled within K periods: raise K, or the motion is not
periodic)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import json_text, write_text_atomic
from ..models import Model
from ..solve import INTERRUPTED, SUCCESS, simulate_batch

MAX_CELLS = 250_000
"""The most grid cells of one call (each is one trajectory)."""
MAX_PERIODS = 20_000
"""The most forcing periods each trajectory is integrated."""
MAX_ORBIT_PERIODS = 4
"""The longest orbit recognised, in forcing periods (a period-doubled orbit is 2)."""
TAIL = 2 * MAX_ORBIT_PERIODS
"""Stroboscopic states kept per trajectory after the last one (the settling test reads them)."""
CHUNK = 1024
"""Trajectories integrated per batch call (the progress steps; Ctrl-C keeps the finished ones)."""
SCHEMA = 1


@dataclass(frozen=True)
class Attractor:
    """Where cells end.

    Attributes
    ----------
    kind : str
        "periodic", "unbounded" or "unclassified".
    cells : int
        How many cells end there.
    period : float or None
        Model time units.
    periods : int or None
        Forcing periods.
    state : (state_size,) ndarray or None
        The stroboscopic state at forcing phase 0.
    points : (periods, state_size) ndarray or None
        Every stroboscopic state of the orbit.
    """

    kind: str
    cells: int
    period: float | None = None
    periods: int | None = None
    state: np.ndarray | None = None
    points: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"kind": self.kind, "cells": self.cells}
        if self.kind == "periodic":
            assert self.state is not None and self.points is not None
            # stable by construction: an open set of cells settles onto it
            out |= {"period": self.period, "periods": self.periods, "state": self.state.tolist(), "stable": True}
        return out


@dataclass
class Basins:
    """The labelled grid (:func:`pendviz.chaos.basins`).

    Attributes
    ----------
    model_id : str
    parameters : dict of str to float
    axes : dict of str to (N,) ndarray
        The two grid axes (a coordinate or a rate), in their units (``units``).
    periods : int
        Forcing periods integrated per cell.
    forcing_period : float
        Model time units.
    tolerance : float
        Matching tolerance of the stroboscopic states.
    attractors : list of Attractor
    labels : (N1, N2) int ndarray
        ``labels[i, j]``: the index in ``attractors`` of the cell at the i-th value of the first axis
        and the j-th of the second, or -1 where it was not computed.
    complete : bool
        False for an interrupted call; ``message`` says how far it got.
    message : str
    state_names : tuple of str
    units : dict of str to str
    """

    model_id: str
    parameters: dict[str, float]
    axes: dict[str, np.ndarray]
    periods: int
    forcing_period: float
    tolerance: float
    attractors: list[Attractor]
    labels: np.ndarray
    complete: bool = True
    message: str = ""
    state_names: tuple[str, ...] = field(default_factory=tuple)
    units: dict[str, str] = field(default_factory=dict)
    """Each axis's unit (a coordinate's, or its rate's: the coordinate's per time unit)."""

    def fractions(self) -> list[float]:
        """The share of the computed cells in each attractor's basin."""
        done = max(1, int((self.labels >= 0).sum()))
        return [float((self.labels == k).sum()) / done for k in range(len(self.attractors))]

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (schema :data:`SCHEMA`): axes, attractors, labels (null where not
        computed), the settings and whether it is complete."""
        return {
            "schema": SCHEMA,
            "model": self.model_id,
            "parameters": self.parameters,
            "state_names": list(self.state_names),
            "axes": {k: v.tolist() for k, v in self.axes.items()},
            "units": self.units,
            "periods": self.periods,
            "forcing_period": self.forcing_period,
            "tolerance": self.tolerance,
            "attractors": [a.to_dict() for a in self.attractors],
            "fractions": self.fractions(),
            "labels": [[int(v) if v >= 0 else None for v in row] for row in self.labels],
            "complete": self.complete,
            "message": self.message,
        }

    def save(self, path: str | Path) -> Path:
        """Write :meth:`to_dict` as JSON to ``path`` (atomically); the path."""
        write_text_atomic(Path(path), json_text(self.to_dict()))
        return Path(path)


def parse_axis(text: str, names: Sequence[str]) -> tuple[str, np.ndarray]:
    """One axis of a basins grid from its command-line form.

    Parameters
    ----------
    text : str
        ``COORD=LO:HI:N``: a state name, the range and the number of values (at least 2).
    names : sequence of str
        The model's state names.

    Returns
    -------
    tuple of (str, (N,) ndarray)
        The state name and N values from LO to HI; :class:`InputError` naming the bad part and
        what is allowed.
    """
    name, sep, spec = text.partition("=")
    name = name.strip()
    if not sep or name not in names:
        raise InputError(
            f"grid {text!r}: unknown state {name!r}; allowed: COORD=LO:HI:N with COORD one of {', '.join(names)}"
        )
    parts = spec.split(":")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except (IndexError, ValueError):
        raise InputError(f"grid {text!r} is not COORD=LO:HI:N; allowed: e.g. x=-2:2:41") from None
    if len(parts) != 3 or not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi or n < 2:
        raise InputError(f"grid {text!r} is an empty range; allowed: LO < HI, finite, and N >= 2")
    return name, np.linspace(lo, hi, n)


def basins(
    model: Model,
    grid: Mapping[str, Sequence[float] | np.ndarray],
    *,
    periods: int = 200,
    tolerance: float = 1e-4,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Basins:
    """Label every cell of a two-coordinate grid of initial states by the attractor it reaches.

    Parameters
    ----------
    model : Model
        A model with an active excitation (its common period is the strobe).
    grid : mapping of str to (N,) array_like
        Two state names (coordinates or rates, e.g. ``x`` and ``x_dot``) and their values; the
        other state components are the model's initial state's.
    periods : int
        Forcing periods integrated per cell (1..:data:`MAX_PERIODS`); the settling test reads the
        last :data:`TAIL` + 1 stroboscopic states.
    tolerance : float
        Settled: the stroboscopic states repeat after p periods to ``tolerance`` × (1 + |state|)
        (max norm; angles compared modulo 2π). Two cells share an attractor where their orbits'
        states agree to ten times that.
    rtol, atol : float
        The integrator's tolerances (DOP853).
    scheduler : str, optional
        A Dask scheduler address (``tcp://HOST:PORT``): the batches of :data:`CHUNK` cells run on
        its workers (each integrates its batch on all its cores; built-in models only: a worker
        loads the model by id), with the same labels as here.
    progress : callable, optional
        ``progress(done, total)`` after each batch of cells.

    Returns
    -------
    Basins
        The attractors (periodic ones first, by basin size), the labels, and whether every cell
        was computed (Ctrl-C keeps the finished batches).
    """
    from ..periodic import forcing_period

    (a, xs), (b, ys) = _axes(model, grid)
    if not 1 <= int(periods) <= MAX_PERIODS:
        raise InputError(f"periods={periods} is out of range; allowed: 1..{MAX_PERIODS}")
    if periods <= TAIL:
        raise InputError(f"periods={periods} leaves no transient; allowed: more than {TAIL}")
    if not tolerance > 0:
        raise InputError(f"tolerance={tolerance} is out of range; allowed: > 0")
    T = forcing_period(model)
    names = list(model.state_names)
    i, j = names.index(a), names.index(b)
    base = model.default_initial_state()
    states = np.repeat(base[None, :], xs.size * ys.size, axis=0)
    states[:, i] = np.repeat(xs, ys.size)
    states[:, j] = np.tile(ys, xs.size)
    strobe = T * np.arange(periods - TAIL, periods + 1)
    angles = np.array([k < model.n and model.coordinate_info[k].unit == "rad" for k in range(model.state_size)])
    finals = np.full((len(states), TAIL + 1, model.state_size), np.nan)
    ok = np.zeros(len(states), dtype=bool)
    done, complete = 0, True
    if scheduler is not None:
        done, complete = _on_cluster(model, states, strobe, rtol, atol, scheduler, finals, ok, progress)
    try:
        for start in range(0 if scheduler is None else len(states), len(states), CHUNK):
            part = states[start : start + CHUNK]
            batch = simulate_batch(model, t_end=float(strobe[-1]), t_eval=strobe, y0=list(part), rtol=rtol, atol=atol)
            if (batch.status == INTERRUPTED).any():  # Ctrl-C inside the compiled loop: the batch is unfinished
                complete = False
                break
            done = start + len(part)
            finals[start:done], ok[start:done] = batch.y, batch.status == SUCCESS
            if progress is not None:
                progress(done, len(states))
    except KeyboardInterrupt:  # between batches: what finished stays
        complete = False
    attractors, flat = _classify(finals[:done], ok[:done], angles, tolerance, T)
    labels = np.full(len(states), -1, dtype=np.int64)
    labels[:done] = flat
    message = "" if complete else f"interrupted: {done} of {len(states)} cells computed; the others are unlabelled"
    return Basins(
        model.id, dict(model.parameters), {a: xs, b: ys}, int(periods), T, float(tolerance), attractors,
        labels.reshape(xs.size, ys.size), complete, message, tuple(names), {a: _unit(model, a), b: _unit(model, b)},
    )  # fmt: skip


def batch_task(
    model_id: str,
    parameters: dict[str, float],
    truncate: int | None,
    y0: list[list[float]],
    strobe: list[float],
    rtol: float,
    atol: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One batch of cells in a worker: the model loaded by id, the stroboscopic states and statuses.

    Parameters
    ----------
    model_id : str
        A built-in model.
    parameters : dict of str to float
        Its parameter values.
    truncate : int, optional
        Its Taylor truncation order.
    y0 : list of list of float
        The cells' initial states.
    strobe : list of float
        The output times.
    rtol, atol : float
        The integrator's tolerances.

    Returns
    -------
    (ndarray, ndarray)
        States (cells, times, state size) and each cell's status.
    """
    from ..models import load_model

    model = load_model(model_id, truncate=truncate, **parameters)
    batch = simulate_batch(model, t_end=float(strobe[-1]), t_eval=np.asarray(strobe), y0=y0, rtol=rtol, atol=atol)
    return batch.y, batch.status


def _on_cluster(
    model: Model,
    states: np.ndarray,
    strobe: np.ndarray,
    rtol: float,
    atol: float,
    scheduler: str,
    finals: np.ndarray,
    ok: np.ndarray,
    progress: Callable[[int, int], None] | None,
) -> tuple[int, bool]:
    """The batches on a Dask cluster, filled into ``finals`` and ``ok`` in order; (cells done in
    one run from the start, complete)."""
    from ..models import model_ids
    from ..solve import Interrupted, run_tasks

    if model.id not in model_ids():
        raise InputError(
            f"a Dask scheduler's workers load the model by id; {model.id!r} is not built in; allowed: no --scheduler"
        )
    truncate = model.metadata.get("truncate")
    starts = list(range(0, len(states), CHUNK))
    tasks = [(model.id, dict(model.parameters), truncate, states[a : a + CHUNK].tolist(), strobe.tolist(), rtol, atol)
             for a in starts]  # fmt: skip
    each = (lambda d, t: progress(min(d * CHUNK, len(states)), len(states))) if progress else None
    results = run_tasks(batch_task, tasks, scheduler=scheduler, progress=each)
    done = 0
    for a, r in zip(starts, results):
        if isinstance(r, Interrupted) or isinstance(r, BaseException) or (r[1] == INTERRUPTED).any():
            if isinstance(r, BaseException) and not isinstance(r, Interrupted):
                raise InputError(f"a batch failed on the cluster: {type(r).__name__}: {r}")
            return done, False
        y, status = r
        finals[a : a + len(y)], ok[a : a + len(y)] = y, status == SUCCESS
        done = a + len(y)
    return done, True


def _unit(model: Model, name: str) -> str:
    """The unit of state component ``name``: its coordinate's, or for a rate that per time unit."""
    k = model.state_names.index(name)
    unit = model.coordinate_info[k % model.n].unit
    if k < model.n:
        return unit
    plain, timeless = unit in ("", "1", "dimensionless"), model.time_unit == "dimensionless"
    if plain:
        return "dimensionless" if timeless else f"1/{model.time_unit}"
    return f"{unit} per unit time" if timeless else f"{unit}/{model.time_unit}"


def _axes(model: Model, grid: Mapping[str, Any]) -> list[tuple[str, np.ndarray]]:
    axes = [(str(k), np.asarray(v, dtype=float)) for k, v in grid.items()]
    if len(axes) != 2:
        raise InputError(f"grid has {len(axes)} axes; allowed: exactly two state names")
    for name, values in axes:
        if name not in model.state_names:
            raise InputError(f"grid axis {name!r} is unknown; allowed: {', '.join(model.state_names)}")
        if values.ndim != 1 or values.size < 2 or not np.all(np.isfinite(values)):
            raise InputError(f"grid axis {name!r} needs at least two finite values")
    cells = axes[0][1].size * axes[1][1].size
    if cells > MAX_CELLS:
        raise InputError(
            f"the grid has {cells:,} cells, over the budget of {MAX_CELLS:,}; allowed: fewer points per axis"
        )
    return axes


def _classify(
    finals: np.ndarray, ok: np.ndarray, angles: np.ndarray, tolerance: float, T: float
) -> tuple[list[Attractor], np.ndarray]:
    """(attractors, each cell's index among them) from each cell's last stroboscopic states: all
    cells at once, one pass per attractor found (the first cell not yet labelled founds the next,
    every cell of its period whose last state lies on its orbit joins it)."""
    UNBOUNDED, UNCLASSIFIED = -2, -3
    bad = ~ok | ~np.isfinite(finals).all(axis=(1, 2))
    period = _settled_periods(np.where(bad[:, None, None], 0.0, finals), angles, tolerance)
    label = np.where(bad, UNBOUNDED, UNCLASSIFIED).astype(np.int64)
    pending = ~bad & (period > 0)
    found: list[tuple[int, np.ndarray]] = []  # (p, the orbit's stroboscopic states)
    while pending.any():
        p = int(period[np.argmax(pending)])
        points = finals[np.argmax(pending), -p:]
        cells = np.flatnonzero(pending & (period == p))
        last = finals[cells, -1]
        d = np.abs(_wrap(last[:, None, :] - points[None, :, :], angles)).max(axis=2).min(axis=1)
        scale = tolerance * (1 + np.abs(finals[cells, -p:]).max(axis=(1, 2)))
        joined = cells[d < 10 * scale]
        label[joined], pending[joined] = len(found), False
        found.append((p, points))
    counts = np.bincount(label[label >= 0], minlength=len(found))
    order = np.argsort(-counts, kind="stable")
    attractors = [
        Attractor("periodic", int(counts[k]), found[k][0] * T, found[k][0], found[k][1][-1].copy(), found[k][1].copy())
        for k in order
    ]
    out = label.copy()
    if found:
        rank = np.empty(len(found), dtype=np.int64)
        rank[order] = np.arange(len(found))
        out[label >= 0] = rank[label[label >= 0]]
    for kind, code in (("unbounded", UNBOUNDED), ("unclassified", UNCLASSIFIED)):
        if (label == code).any():
            out[label == code] = len(attractors)
            attractors.append(Attractor(kind, int((label == code).sum())))
    return attractors, out


def _wrap(d: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Differences of states with the angles' taken modulo 2π into (−π, π] (in place)."""
    d[..., angles] = (d[..., angles] + np.pi) % (2 * np.pi) - np.pi
    return d


def _settled_periods(finals: np.ndarray, angles: np.ndarray, tolerance: float) -> np.ndarray:
    """Per cell, the least p ≤ :data:`MAX_ORBIT_PERIODS` after which its stroboscopic states repeat
    (every pair p apart among the last :data:`TAIL` + 1, to ``tolerance`` × (1 + its largest
    |state|)), or 0."""
    scale = tolerance * (1 + np.abs(finals).max(axis=(1, 2)))
    period = np.zeros(len(finals), dtype=np.int64)
    for p in range(MAX_ORBIT_PERIODS, 0, -1):  # the least p that holds is written last
        repeats = np.abs(_wrap(finals[:, p:] - finals[:, :-p], angles)).max(axis=(1, 2)) < scale
        period[repeats] = p
    return period
