"""Numerical frequency-response sweeps of the full equations.

Rule for transients (documented in ``pendviz frequency-response --help``): at each value the run
starts from the previous value's final state (the first from the model's default initial state),
integrates ``transient`` periods of the measured frequency, which are discarded, then ``measure``
periods sampled 64 times a period. Steady amplitude per coordinate: the first-harmonic amplitude
2|⟨(q − ⟨q⟩) e^{−ikΩt}⟩| at the coordinate's response frequency kΩ (k = 1 unless ``ratios`` says:
1/3 for a 1/3 subharmonic, 1/2 for a 2:1 pendulum's swing; the periods measured rounded up to a
multiple of every k's denominator, so the projection is over whole periods) and the peak amplitude
(max − min)/2. Each value's run starts at the time t0 = φ/Ω where φ is the forcing phase the previous
run ended at, so the measured excitation's phase is continuous across the step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..models import Model

SAMPLES_PER_PERIOD = 64


@dataclass
class Sweep:
    """One direction of a numerical sweep.

    Attributes
    ----------
    direction : str
        "up" or "down".
    values : (N,) ndarray
        The varied parameter, in its unit.
    harmonic, peak : dict of str to (N,) ndarray
        Per coordinate, the first-harmonic amplitude at its response frequency and the peak excursion
        after the transient (the coordinate's unit).
    warnings : list of str
    ratios : dict of str to Fraction
    """

    direction: str
    values: np.ndarray
    harmonic: dict[str, np.ndarray]
    """First-harmonic amplitude per coordinate, at its response frequency (see :attr:`ratios`)."""
    peak: dict[str, np.ndarray]
    warnings: list[str] = field(default_factory=list)
    ratios: dict[str, Fraction] = field(default_factory=dict)
    """The coordinates measured at k × the excitation frequency, k ≠ 1 (the others at k = 1)."""


def sweep_task(
    model_id: str,
    parameters: dict[str, float],
    truncate: int | None,
    vary: str,
    values: list[float],
    frequency: str,
    transient: float,
    measure: float,
    rtol: float = 1e-9,
    ratios: dict[str, tuple[int, int]] | None = None,
) -> dict[str, Any]:
    """One sweep direction, as plain data (a task for an executor); ``ratios``: coordinate →
    (p, q), measured at p/q × the excitation frequency.

    Parameters
    ----------
    model_id : str
        The model, loaded again by id in the worker.
    parameters : dict
        Its parameter values.
    truncate : int, optional
        Its Taylor truncation order.
    vary : str
        The parameter swept.
    values : list of float
        The values in sweep order (up or down).
    frequency : str
        The excitation frequency measured at.
    transient, measure : float
        Forcing periods discarded, then measured, at each value.
    rtol : float
        The integrator's tolerance.
    ratios : dict, optional
        Coordinate → (p, q).

    Returns
    -------
    dict
        Plain data: the values, each coordinate's harmonic and peak amplitude, and how far the
        sweep got.
    """
    from ..models import load_model
    from ..solve import Interrupted

    base = load_model(model_id, truncate=truncate, **parameters)
    out: dict[str, Any] = {
        "values": list(values),
        "harmonic": {c: [] for c in base.coordinates},
        "peak": {c: [] for c in base.coordinates},
        "warnings": [],
    }
    try:
        _sweep_values(base, out, vary, values, frequency, transient, measure, rtol, ratios or {})
    except KeyboardInterrupt:  # Ctrl-C: hand back the values done
        done = min(len(v) for part in ("harmonic", "peak") for v in out[part].values())
        for part in ("harmonic", "peak"):
            out[part] = {c: v[:done] for c, v in out[part].items()}
        out["values"] = out["values"][:done]
        out["warnings"].append(f"interrupted (Ctrl-C) after {done} of {len(values)} values")
        raise Interrupted(out) from None
    return out


def _sweep_values(
    base: Model,
    out: dict[str, Any],
    vary: str,
    values: list[float],
    frequency: str,
    transient: float,
    measure: float,
    rtol: float,
    ratios: dict[str, tuple[int, int]],
) -> None:
    """Sweep ``values`` in order into ``out``; KeyboardInterrupt when Ctrl-C stops a run."""
    from ..solve import INTERRUPTED, simulate

    y = base.default_initial_state()
    phase = 0.0
    whole = math.lcm(*(q for _, q in ratios.values())) if ratios else 1
    measure = math.ceil(measure / whole) * whole  # whole periods of every response measured
    k = [ratios[c][0] / ratios[c][1] if c in ratios else 1.0 for c in base.coordinates]
    for v in values:
        model = base.with_parameters(**{vary: v})
        values_all = {**model.parameters, **model.derived}
        omega = float(values_all[frequency])
        period = 2 * math.pi / omega
        t0 = phase / omega
        t_start = t0 + transient * period
        n = int(round(measure * SAMPLES_PER_PERIOD))
        grid = t_start + np.arange(n + 1) * (period / SAMPLES_PER_PERIOD)
        run = simulate(
            model, t0=t0, t_end=float(grid[-1]), t_eval=np.concatenate([[t0], grid]), y0=y, rtol=rtol, atol=1e-12
        )
        grid = grid[:-1]
        if run.status == INTERRUPTED:
            raise KeyboardInterrupt
        if not run.success or len(run) < n + 2:
            out["warnings"].append(
                f"{vary} = {v:.6g}: the run diverged ({run.message}); restarted from the default state"
            )
            for c in base.coordinates:
                out["harmonic"][c].append(float("nan"))
                out["peak"][c].append(float("nan"))
            y, phase = base.default_initial_state(), 0.0
            continue
        q = run.q[1:-1]
        for i, c in enumerate(base.coordinates):
            x = q[:, i] - q[:, i].mean()
            out["harmonic"][c].append(float(2 * abs(np.mean(x * np.exp(-1j * k[i] * omega * grid)))))
            out["peak"][c].append(float((q[:, i].max() - q[:, i].min()) / 2))
        y = run.y[-1]
        phase = (omega * float(run.t[-1])) % (2 * math.pi)


def measured_frequency(model: Model, vary: str) -> str:
    """The excitation frequency a sweep of ``vary`` measures at: the one ``vary`` moves (itself, or
    e.g. trbp's P3 for σ3), else the first active excitation.

    Parameters
    ----------
    model : Model
        A forced model.
    vary : str
        The parameter swept.

    Returns
    -------
    str
        The name of the excitation frequency.
    """
    from ..asymptotics import excitation_frequencies, frequency_slopes
    from ..errors import InputError

    exc = excitation_frequencies(model)
    if model.parameter_info[vary].role == "frequency":
        for name, slope in frequency_slopes(model, vary).items():
            if name in exc and slope != 0:
                return name
    if not exc:
        raise InputError(f"{model.id} has no active excitation: nothing to measure a response at")
    return next(iter(exc))


def numerical_sweeps(
    model: Model,
    vary: str,
    values: Sequence[float] | np.ndarray,
    *,
    frequency: str | None = None,
    transient: float = 100.0,
    measure: float = 20.0,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Any = None,
    ratios: Mapping[str, Fraction] | None = None,
) -> tuple[Sweep, Sweep]:
    """Up- and down-sweeps of ``vary`` over ``values`` of the full equations (two independent tasks):
    at each value, integrate ``transient`` forcing periods from the state the last value ended in,
    then measure over ``measure`` periods.

    Parameters
    ----------
    model : Model
    vary : str
        The parameter swept.
    values : (N,) array_like
        Its values (each direction runs them all, sorted).
    frequency : str, optional
        The parameter that sets the excitation frequency (default: found from ``vary``).
    transient, measure : float
        Forcing periods integrated before and while measuring, at each value.
    workers : int, optional
        Local processes (default: one per core; 1: this process).
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a Dask cluster to run the two tasks on.
    progress : callable(done, total), optional
    ratios : mapping of str to Fraction, optional
        Coordinate → k: its first harmonic measured at k × the excitation frequency (the response
        frequency of the mode it stands for, :meth:`pendviz.asymptotics.Asymptotic.response_ratios`).

    Returns
    -------
    (Sweep, Sweep)
        Up, then down: per coordinate the first-harmonic amplitude and the peak, (N,) each, in the
        coordinate's unit.
    """
    from ..errors import InputError
    from ..solve import Interrupted, run_tasks

    vals = model.check_sweep(vary, values).tolist()
    if frequency is None:
        frequency = measured_frequency(model, vary)
    up = sorted(vals)
    measured = {c: Fraction(k) for c, k in (ratios or {}).items() if Fraction(k) != 1}
    unknown = [c for c in measured if c not in model.coordinates]
    if unknown or any(k <= 0 for k in measured.values()):
        raise InputError(f"ratios {measured}: allowed: coordinates of {model.id} with positive rational ratios")
    plain = {c: (k.numerator, k.denominator) for c, k in measured.items()}
    common = (model.id, dict(model.parameters), model.metadata.get("truncate"), vary)
    tasks = [(*common, order, frequency, transient, measure, 1e-9, plain) for order in (up, up[::-1])]
    results = run_tasks(sweep_task, tasks, workers=workers, scheduler=scheduler, progress=progress)
    sweeps = []
    for direction, r in zip(("up", "down"), results):
        if isinstance(r, Interrupted):  # what the sweep had done, or nothing
            empty = {"values": [], "harmonic": {c: [] for c in model.coordinates}, "peak": {}, "warnings": []}
            r = r.partial or {
                **empty,
                "warnings": [f"interrupted (Ctrl-C) before the {direction}-sweep handed back any value"],
            }
        elif isinstance(r, Exception):
            raise InputError(f"the {direction}-sweep failed: {r}") from None
        sweeps.append(
            Sweep(
                direction,
                np.array(r["values"]),
                {k: np.array(v) for k, v in r["harmonic"].items()},
                {k: np.array(v) for k, v in r["peak"].items()},
                list(r["warnings"]),
                dict(measured),
            )
        )
    return sweeps[0], sweeps[1]
