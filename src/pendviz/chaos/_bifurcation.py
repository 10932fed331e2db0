"""Bifurcation diagrams: stroboscopic Poincaré points (once per forcing period, after a transient)
of one coordinate against a varied parameter; every value an independent task (same initial
state), so they run on any executor with identical results."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..models import Model


@dataclass
class Bifurcation:
    """A stroboscopic (Poincaré) bifurcation diagram.

    Attributes
    ----------
    vary : str
    values : (N,) ndarray
        The varied parameter, in its unit.
    points : list of ndarray
        Per value, the Poincaré points (periods × state size).
    state_names : tuple of str
    warnings : list of str
    """

    vary: str
    values: np.ndarray
    points: list[np.ndarray]
    """Per value, the Poincaré points (periods × state size)."""
    state_names: tuple[str, ...]
    warnings: list[str]


def poincare_task(
    model_id: str,
    parameters: dict[str, float],
    truncate: int | None,
    vary: str,
    value: float,
    frequency: str,
    periods: int,
    skip: int,
) -> list[list[float]]:
    from ..models import load_model
    from ..solve import INTERRUPTED, Interrupted, stroboscopic

    model = load_model(model_id, truncate=truncate, **{**parameters, vary: value})
    omega = float({**model.parameters, **model.derived}[frequency])
    run = stroboscopic(model, period=2 * math.pi / omega, periods=periods + skip, skip=skip)
    if run.status == INTERRUPTED:
        raise Interrupted()
    if not run.success:
        raise RuntimeError(f"{vary} = {value:.6g}: {run.message}")
    return run.y.tolist()


def off_strobe(model: Model, frequency: str) -> list[str]:
    """The active excitations (``"name = value"``) that are no whole multiple of ``frequency``:
    strobing at its period is then no Poincaré section.

    Parameters
    ----------
    model : Model
        The model.
    frequency : str
        The excitation frequency strobed at.

    Returns
    -------
    list of str
        ``"name = value"`` of each excitation that breaks the section (empty: a section).
    """
    from ..asymptotics import excitation_frequencies

    exc = excitation_frequencies(model)
    w = exc.get(frequency) or float(model.parameters.get(frequency, 0.0))
    return [f"{k} = {v:g}" for k, v in exc.items() if w > 0 and abs(v / w - round(v / w)) > 1e-9 * v / w]


def _not_a_section(model: Model, frequency: str) -> list[str]:
    """A warning when strobing at ``frequency``'s period is no Poincaré section: another excitation
    is not a whole multiple of it (quasi-periodic motion then fills a cloud like chaos)."""
    off = off_strobe(model, frequency)
    w = float({**model.parameters, **model.derived}.get(frequency, 0.0))  # the strobe's frequency, named below
    if not off:
        return []
    return [
        f"strobing at the period of {frequency} = {w:g} is no Poincaré section: {', '.join(off)} is not a whole "
        "multiple of it, so a cloud of points cannot tell chaos from quasi-periodic motion"
    ]


def bifurcation(
    model: Model,
    vary: str,
    values: Sequence[float] | np.ndarray,
    *,
    frequency: str | None = None,
    periods: int = 100,
    skip: int = 200,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Any = None,
) -> Bifurcation:
    """The bifurcation diagram of ``model`` against ``vary``: at each value the stroboscopic
    (Poincaré) points after a transient, values in parallel on local cores or a Dask cluster.

    Parameters
    ----------
    model : Model
        A forced model.
    vary : str
        The parameter varied.
    values : sequence of float
        Its values (each validated).
    frequency : str, optional
        The excitation frequency strobed at (default the one ``vary`` measures).
    periods : int
        Poincaré points kept per value.
    skip : int
        Periods discarded first (the transient).
    workers : int, optional
        Processes (None: all cores).
    scheduler : str, optional
        A Dask scheduler address.
    progress : callable, optional
        Called as values finish.

    Returns
    -------
    Bifurcation
        The values, each value's Poincaré points and the warnings (no section, a value that
        diverged, an interruption).
    """
    from ..solve import Interrupted, run_tasks

    vals = model.check_sweep(vary, values).tolist()
    if frequency is None:
        from ..steady import measured_frequency

        frequency = measured_frequency(model, vary)
    tasks = [
        (model.id, dict(model.parameters), model.metadata.get("truncate"), vary, v, frequency, periods, skip)
        for v in vals
    ]
    out = run_tasks(poincare_task, tasks, workers=workers, scheduler=scheduler, progress=progress)
    points, warnings = [], _not_a_section(model, frequency)
    for v, r in zip(vals, out):
        if isinstance(r, Exception):
            if not isinstance(r, Interrupted):
                warnings.append(f"{vary} = {v:.6g}: {r}")
            points.append(np.zeros((0, model.state_size)))
        else:
            points.append(np.array(r))
    if any(isinstance(r, Interrupted) for r in out):
        count = sum(not isinstance(r, Exception) for r in out)
        warnings.append(f"interrupted (Ctrl-C): {count} of {len(vals)} values computed, the others left empty")
    return Bifurcation(vary, np.array(vals), points, model.state_names, warnings)
