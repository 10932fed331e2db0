"""``pendviz.periodic``: exact periodic responses of the full equations against a varied
parameter — every branch reachable from the seeds (a simulated steady state at each end of the
range and the orbits the multiple-scales curve predicts, stable or not), continued through folds,
with Floquet stability, bifurcations and the doubled branch at each period doubling."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..errors import InputError
from ..models import Model
from ._branch import OrbitPoint, Tracer
from ._curve import PeriodicBranch, PeriodicCurve
from ._detect import Bifurcation, detect
from ._excursions import excursions as _amplitudes
from ._guesses import asymptotic_guesses, simulated_guesses
from ._parallel import trace_groups
from ._period import period_mismatch
from ._shooting import Flow, initial_steps
from ._shooting import newton as shoot

MAX_POINTS = 20_000
"""Budget of orbits per branch (a branch that needs more is truncated, with a warning)."""


def periodic(
    model: Model,
    vary: str,
    values: Sequence[float] | np.ndarray,
    *,
    multiple: int = 1,
    seeds: str = "auto",
    resonances: str | Sequence[str] = "auto",
    order: int = 3,
    transient: float = 300.0,
    max_points: int = MAX_POINTS,
    double: bool = True,
    segments: int | None = None,
    workers: int | None = 1,
    scheduler: str | None = None,
    progress: Callable[[str], None] | None = None,
) -> PeriodicCurve:
    """Periodic orbits of period ``multiple`` × the forcing period for ``vary`` over [min, max]
    of ``values`` (``len(values)`` sets the step: about that many orbits across the range).

    ``seeds``: ``"simulation"`` (the steady state reached after ``transient`` forcing periods
    from the default initial state, at both ends of the range), ``"asymptotic"`` (the orbits
    predicted by the multiple-scales curve with ``resonances`` and ``order``: every branch, its
    unstable parts too, each amplitude tried at :data:`PHASES` phases) or ``"auto"`` (both). Each
    seed not on a branch already found is continued both ways; with ``double``, the doubled
    branch leaves each period doubling. ``workers`` > 1 (``None``: all cores) or a Dask
    ``scheduler`` trace the seeds' branches in parallel (built-in models; the same branches as
    one by one). ``segments``: shooting segments per period (1: single shooting; None: single
    unless the first orbit's largest multiplier exceeds 1e3 or the period holds more than 50
    periods of the fastest mode, then multiple shooting with 4 or 8 segments).


    Parameters
    ----------
    model : Model
        A forced model.
    vary : str
        The parameter continued.
    values : sequence of float
        Its range (min to max) and, by its length, the step.
    multiple : int
        The orbits' period in forcing periods.
    seeds, resonances, order, transient : see above
        Where the branches start.
    max_points : int
        Budget of orbits per call.
    double : bool
        Follow the doubled branch from each period doubling.
    segments : int, optional
        Shooting segments per period.
    workers : int, optional
        Processes (None: all cores).
    scheduler : str, optional
        A Dask scheduler address.
    progress : callable, optional
        ``progress(text)`` as branches are traced.

    Returns
    -------
    PeriodicCurve
        Branches of orbits (state at phase 0, period, Floquet multipliers, stability, decay rate),
        their bifurcations, and the warnings of anything cut short.
    Examples
    --------
    >>> import numpy as np, pendviz
    >>> model = pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02)
    >>> curve = periodic(model, "Omega", np.linspace(0.95, 1.08, 60), seeds="simulation")
    >>> [(b.kind, round(b.value, 3)) for b in curve.bifurcations]  # exact folds of the full equations
    [('fold', 1.035), ('fold', 1.026)]
    >>> path = curve.save("orbits.json")  # any orbit of it: pendviz record duffing --orbit orbits.json:0:K
    >>> len(type(curve).load(path).branches[0].points) == len(curve.branches[0].points)
    True
    """
    if segments is not None and segments not in (1, 2, 4, 8):
        raise InputError(f"segments={segments!r} is not allowed; allowed: 1, 2, 4, 8 or None (automatic)")
    vals = np.asarray(values, dtype=float)
    checked = model.check_sweep(vary, vals)
    lo, hi = float(checked.min()), float(checked.max())
    if seeds not in ("auto", "simulation", "asymptotic"):
        raise InputError(f"seeds={seeds!r} is unknown; allowed: auto, simulation, asymptotic")
    if not isinstance(multiple, int) or not 1 <= multiple <= 8:
        raise InputError(f"multiple={multiple!r} is out of range; allowed: an integer in [1, 8]")
    if not isinstance(max_points, int) or max_points < 10:
        raise InputError(f"max_points={max_points!r} is out of range; allowed: an integer >= 10")
    start = model.with_parameters(**{vary: lo})
    Flow.at(start, multiple, 2)  # refuses an unforced or incommensurate model before any work
    _check_period_along(model, vary, lo, hi)
    steps = initial_steps(start, multiple)
    curve = PeriodicCurve(model.id, vary, parameters=dict(model.parameters))
    guesses = simulated_guesses(model, vary, (lo, hi), multiple, transient) if seeds != "asymptotic" else []
    if seeds != "simulation":
        more, curve.reference = asymptotic_guesses(model, vary, vals, resonances, order, curve.warnings)
        guesses += more
        if curve.reference is not None and (why := period_mismatch(*curve.reference, vary, multiple)):
            curve.warnings.append(why)
    if not guesses:
        raise InputError(f"no periodic orbit to start from in {vary} = [{lo:g}, {hi:g}]")
    largest = max(guesses, key=lambda g: float(np.max(np.abs(g[0]))))
    steps = Flow.at(model.with_parameters(**{vary: largest[1]}), multiple, steps).refined(largest[0]).steps
    y_scale = max(1e-6, float(np.max(np.abs(largest[0]))))
    step = 1.0 / max(10, len(vals))
    for _ in range(RETRACES + 1):  # again with finer steps where an orbit found needs them
        tracer = Tracer(model, vary, lo, hi, multiple, steps, y_scale, step, 2 * step, max_points)
        _trace_all(tracer, guesses, curve, segments, workers, scheduler, progress)
        if (steps := _steps_needed(tracer, curve)) == tracer.steps:
            break
    else:
        curve.warnings.append(
            f"the largest orbits need {steps} DOP853 steps per period to integrate to 1e-11, more than the "
            f"{tracer.steps} they were traced with after {RETRACES} refinements: they close less accurately"
        )
    if double:
        _double(curve, model, vary, lo, hi, curve.steps, y_scale, len(vals), max_points, progress)
    curve.warnings += tracer.warnings
    if not curve.branches:
        curve.warnings.append(
            f"no seed converged to a periodic orbit in {vary} = [{lo:g}, {hi:g}] (the motion may not settle on one: "
            "quasi-periodic or chaotic); nothing to continue"
        )
    return curve


def _trace_all(
    tracer: Tracer,
    guesses: list[tuple[np.ndarray, float, str, int]],
    curve: PeriodicCurve,
    segments: int | None,
    workers: int | None,
    scheduler: str | None,
    progress: Callable[[str], None] | None,
) -> None:
    """The curve's branches from every seed (its branches and bifurcations replaced), one by one
    or in parallel."""
    tracer.segments = _segments(tracer, guesses, segments)
    curve.branches, curve.bifurcations, curve.steps, curve.segments = [], [], tracer.steps, tracer.segments
    if workers == 1 and scheduler is None:
        _trace_seeds(tracer, guesses, curve, tracer.multiple, progress)
        return
    for origin, seed, points in trace_groups(tracer, guesses, workers=workers, scheduler=scheduler, progress=progress):
        if not _on_curve(seed, curve, tracer):
            _keep(curve, tracer, points, f"from {origin}", tracer.multiple)


RETRACES = 2
"""Times the branches are traced again with doubled steps per period when the largest orbit of
one needs them (the steps are refined on the largest guess, which may be far smaller)."""


def _steps_needed(tracer: Tracer, curve: PeriodicCurve) -> int:
    """The DOP853 steps per period that integrate the largest orbit of every branch to 1e-11
    (:meth:`Flow.refined`): the tracer's own unless one needs more."""
    steps = tracer.steps
    for b in curve.branches:
        p = max(b.points, key=lambda q: float(np.max(np.abs(q.state))))
        flow = tracer.flow(p.value)
        steps = max(steps, Flow(flow.model, flow.T, tracer.steps, flow.stepper).refined(p.state).steps)
    return steps


def _trace_seeds(
    tracer: Tracer,
    guesses: list[tuple[np.ndarray, float, str, int]],
    curve: PeriodicCurve,
    multiple: int,
    progress: Callable[[str], None] | None,
) -> None:
    """Correct each guess; continue each orbit not on a branch yet. Guesses that differ only in
    phase (consecutive, same value and origin) stop at the first that converges."""
    settled = None
    for y0, value, origin, group in guesses:
        if group == settled or not tracer.lo <= value <= tracer.hi:
            continue
        seed = tracer.start(y0, value)
        if seed is None:
            continue
        settled = group
        if _on_curve(seed, curve, tracer):
            continue
        points = tracer.both_ways(seed)
        index = _keep(curve, tracer, points, f"from {origin}", multiple)
        if progress:
            progress(f"branch {index + 1}: {len(points)} orbits from {origin}")


def _check_period_along(model: Model, vary: str, lo: float, hi: float) -> None:
    """Refuse a parameter whose change breaks the excitations' common period (one excitation
    frequency varied against others held fixed: quasi-periodic forcing between rational ratios)."""
    from ._period import base_frequency

    h = 1e-7 * max(1.0, abs(lo), hi - lo)
    try:
        base_frequency(model.with_parameters(**{vary: lo + h}))
    except InputError:
        raise InputError(
            f"varying {vary} changes the ratios of {model.id}'s excitation frequencies: the forcing has no common "
            f"period along the range; allowed: switch the other excitations off (amplitude 0) or vary another parameter"
        ) from None


def _segments(tracer: Tracer, guesses: list[tuple[np.ndarray, float, str, int]], asked: int | None) -> int:
    """The shooting segments: as asked, else 1 unless the first orbit found is strongly unstable
    (largest multiplier > 1e3: 4 segments, > 1e8: 8) or long (> 50 periods of the fastest mode: 4)."""
    if asked is not None:
        return asked
    w = tracer.model.natural_frequencies()
    long = bool(w.size) and tracer.flow(tracer.lo).T * float(np.max(np.abs(w))) / (2 * np.pi) > 50
    for y0, value, _, _ in guesses:
        if tracer.lo <= value <= tracer.hi and (seed := tracer.start(y0, value)) is not None:
            largest = float(np.max(np.abs(seed.multipliers)))
            return 8 if largest > 1e8 else 4 if largest > 1e3 or long else 1
    return 4 if long else 1


def _keep(curve: PeriodicCurve, tracer: Tracer, points: list[OrbitPoint], kind: str, multiple: int) -> int:
    """Add a traced branch with its amplitudes and bifurcations; returns its index."""
    index = len(curve.branches)
    curve.branches.append(PeriodicBranch(kind, multiple, points, _amplitudes(tracer, points)))
    curve.bifurcations += detect(points, index, tracer.weights)
    return index


def _on_curve(p: OrbitPoint, curve: PeriodicCurve, tracer: Tracer) -> bool:
    """Whether orbit ``p`` lies on a branch already found: where the branch passes within two
    steps of it (scaled), its orbit at p's value, corrected from between the two points that
    bracket that value, is p's orbit. The scale is one for the whole state, so a small coordinate
    can tell two orbits apart that the distance alone cannot (the 2:1 pendulum's swinging orbits
    beside the θ ≡ 0 ones, whose spring rate is up to 40 times larger)."""
    w = tracer.weights
    Z = p.unknowns * w
    close = 1e-6 * (1.0 + float(np.max(np.abs(p.state))))
    for b in curve.branches:
        if b.multiple != tracer.multiple:
            continue
        pts = np.array([q.unknowns for q in b.points]) * w
        near = np.linalg.norm(pts - Z, axis=1) < 2 * tracer.max_step
        if len(b.points) == 1 and near[0]:
            if np.max(np.abs(b.points[0].state - p.state)) <= close:
                return True
        values = b.values
        for k in np.flatnonzero((values[:-1] - p.value) * (values[1:] - p.value) <= 0):
            if not (near[k] or near[k + 1]):
                continue
            s = 0.0 if values[k + 1] == values[k] else (p.value - values[k]) / (values[k + 1] - values[k])
            q = tracer.start((1 - s) * b.points[k].state + s * b.points[k + 1].state, p.value)
            if q is not None and np.max(np.abs(q.state - p.state)) <= close:
                return True
    return False


def _at_doubling(found: Bifurcation, doubling: Bifurcation, width: float) -> bool:
    """Whether a bifurcation of a doubled branch is the period doubling it leaves, seen from it:
    any branch point, and the turn in λ at the doubling itself (the doubled orbit and its copy one
    forcing period later are the two halves of a pitchfork there, both on one side)."""
    return found.kind == "branch-point" or (found.kind == "fold" and abs(found.value - doubling.value) < 1e-3 * width)


def _double(
    curve: PeriodicCurve,
    model: Model,
    vary: str,
    lo: float,
    hi: float,
    steps: int,
    y_scale: float,
    count: int,
    max_points: int,
    progress: Callable[[str], None] | None,
) -> None:
    """At each period doubling of a period-1 branch, the doubled branch (period 2T) continued
    away from it."""
    for bif in [b for b in curve.bifurcations if b.kind == "period-doubling"]:
        parent = curve.branches[bif.branch]
        if parent.multiple != 1:
            continue
        tracer = Tracer(
            model,
            vary,
            lo,
            hi,
            2,
            2 * steps,
            y_scale,
            1.0 / max(10, count),
            2.0 / max(10, count),
            max_points,
            curve.segments,
        )
        flow = tracer.flow(bif.value)
        found = shoot(Flow(flow.model, flow.T / 2, steps, flow.stepper), bif.state)
        if found is None:
            continue
        y_star, M = found
        mu, vecs = np.linalg.eig(M)
        v = np.real(vecs[:, int(np.argmin(np.abs(mu + 1)))])
        v /= np.linalg.norm(v)
        for eps in (1e-2, 3e-3):
            Z0 = tracer.scaled(y_star + eps * y_scale * v, bif.value)
            Z_star = tracer.scaled(y_star, bif.value)
            if Z0 is None or Z_star is None:
                continue
            direction = (Z0 - Z_star) / np.linalg.norm(Z0 - Z_star)
            out = tracer.correct(Z0, direction)
            if out is None:
                continue
            Z, J, Mm, _ = out
            seed = tracer.point(Z, J, Mm, direction)
            if np.linalg.norm((seed.state - y_star) / y_scale) < 1e-4:
                continue  # fell back onto the period-1 orbit
            points = tracer.both_ways(seed)
            index = len(curve.branches)
            curve.branches.append(PeriodicBranch("period-doubled", 2, points, _amplitudes(tracer, points)))
            curve.bifurcations += [
                b for b in detect(points, index, tracer.weights) if not _at_doubling(b, bif, hi - lo)
            ]
            curve.warnings += tracer.warnings
            if progress:
                progress(
                    f"branch {index + 1}: {len(points)} period-2 orbits from the period doubling at {bif.value:.6g}"
                )
            break
