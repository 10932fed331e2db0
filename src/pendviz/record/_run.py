"""The run assembler: one place that turns a model, its initial state, the solver's settings and
an overlay into what every output consumes — validated integrator chunks, the scene, the run's
description and a pump. ``record`` (files), the viewer (its timeline) and ``stream`` (live
viewers) all start here, so a run looks the same wherever it goes."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ..errors import InputError
from ..models import Model, check_finite_state, source_of
from ..scene import DRAWABLE, SceneSpec, build_scene
from ..sinks import RunInfo
from ..solve import FAILED, MAX_SAMPLES, MAX_STEPS, SUCCESS, Chunk, OverlaySource, integrate
from ..version import __version__
from ._pump import ErrorCounter, Pump

if TYPE_CHECKING:  # imported when used: the multiple-scales engine costs 0.4 s of start-up
    from typing import TypeAlias

    from ..asymptotics import Asymptotic

    Overlay: TypeAlias = OverlaySource | Asymptotic | bool | None
    """What ``overlay=`` takes: an overlay source (e.g. :class:`pendviz.periodic.OrbitOverlay`), an
    :class:`pendviz.asymptotics.Asymptotic` of the model, True (the model's multiple-scales
    analysis with its default resonances) or None/False (no overlay)."""

SEGMENT_SAMPLES = 1 << 16
"""A run without an end is integrated in segments of this many samples, each from the last state
of the one before (the samples and their times are those of one run on the same grid)."""


def default_t_end(model: Model) -> float:
    """Ten periods of the slowest linear mode (the default of ``pendviz record``), model time units.

    Parameters
    ----------
    model : Model
        The model (its linearization about the initial state gives the slowest mode).

    Returns
    -------
    float
        Ten periods 2π/ω of the slowest mode, model time units.
    """
    w = model.natural_frequencies()
    w = w[w > 0]
    return float(10 * 2 * math.pi / w.min()) if w.size else 20.0


@dataclass
class Run:
    """An assembled run, ready to be pumped into sinks.

    Attributes
    ----------
    model
        the bound model.
    y0
        the initial state (state size,).
    t_end
        the final time (model time units), or None for a run that goes on until stopped.
    step
        the sample interval (model time units).
    fps
        display frames per model time unit (springs, trails and arrows are drawn at it).
    solver
        the solver's settings as stored with the run (method, rtol, atol, dt, t0, t_end, fps).
    spec
        the static scene.
    overlay
        the overlay source paired with the run, or None.
    tally
        what accumulates the overlay's error against the run (the asymptotic overlay's
        accuracy report), or None.
    failed_at_start
        why the run could not take a single step (the initial state is out of bounds: diverged
        at t = 0), or None: there is nothing to draw or record.
    """

    model: Model
    y0: np.ndarray
    t_end: float | None
    step: float
    fps: float
    solver: dict[str, Any]
    spec: SceneSpec
    overlay: OverlaySource | None
    tally: ErrorCounter | None
    _chunks: Iterator[Chunk] = field(repr=False, default_factory=lambda: iter(()))
    failed_at_start: str | None = None

    @property
    def display_every(self) -> int:
        """Springs, trails and arrows are drawn every this many samples."""
        return max(1, int(round((1.0 / self.fps) / self.step))) if self.step > 0 else 1

    def chunks(self) -> Iterator[Chunk]:
        """The integrator's chunks (the first one already computed: the arguments were valid).
        Call once."""
        return self._chunks

    def pump(self, *, display_every: int | None = None) -> Pump:
        """A pump of this run's samples (display frames every ``display_every`` samples, default
        :attr:`display_every`) with its overlay and tally."""
        every = self.display_every if display_every is None else display_every
        return Pump(self.model, self.spec, display_every=every, overlay=self.overlay, tally=self.tally)

    def info(self) -> RunInfo:
        """The run's description, stored in every file and sent to every live viewer."""
        model = self.model
        extra: dict[str, Any] = {"reference": model.reference}
        source = source_of(model.id)
        if source:  # a model declared in a file: replay and view find it there
            extra["model_file"] = source
        extra["units"] = {c["name"]: c.get("unit", "") for c in model.metadata["coordinates"]}
        if self.overlay is not None:
            extra["asymptotic"] = self.overlay.describe()
        if model.metadata.get("truncate"):
            extra["truncate"] = model.metadata["truncate"]
        return RunInfo(
            model.id,
            model.title,
            dict(model.parameters),
            model.state_names,
            model.coordinates,
            tuple(e.name for e in model.excitations),
            tuple(float(v) for v in self.y0),
            self.solver,
            model.time_unit,
            __version__,
            self.display_every,
            extra=extra,
        )


def assemble(
    model: Model,
    *,
    t_end: float | None,
    dt: float | None = None,
    fps: float = 30.0,
    y0: Sequence[float] | np.ndarray | None = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    chunk_size: int = 4096,
    overlay: Overlay = None,
    max_samples: int = MAX_SAMPLES,
    max_steps: int = MAX_STEPS,
    spec: SceneSpec | None = None,
    retune: Callable[[], Model | None] | None = None,
) -> Run:
    """Validate a run's settings and start it.

    Parameters
    ----------
    model : Model
        The bound model.
    t_end : float or None
        Final time (model time units, > 0); None: the run goes on until the consumer stops
        (integrated in segments of :data:`SEGMENT_SAMPLES`, memory bounded).
    dt : float, optional
        Sample interval (model time units); default ``1 / fps``.
    fps : float
        Display frames per model time unit (> 0).
    y0 : array (state size,), optional
        Initial state; default the model's.
    method, rtol, atol, max_steps
        The integrator's (see :func:`pendviz.solve.integrate`).
    chunk_size : int
        Samples per chunk.
    overlay : OverlaySource, Asymptotic, bool or None
        An overlay source (e.g. :class:`pendviz.periodic.OrbitOverlay`), an
        :class:`pendviz.asymptotics.Asymptotic` of the model, True (the model's multiple-scales
        analysis) or None/False.
    max_samples : int
        Sample budget of a run with an end (a run without one is bounded per segment).
    spec : SceneSpec, optional
        The scene, where the caller has built it already.
    retune : callable, optional
        Asked after each chunk for a model with other parameter values (None: no change); the run
        goes on from its last sample with it (a live stream's parameters changed from a viewer).

    Returns
    -------
    Run
        With its first chunk computed. Bad input raises :class:`~pendviz.errors.InputError`
        before anything is written.
    """
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise InputError(f"fps={fps!r} is out of range; allowed: finite and > 0")
    if t_end is not None and not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise InputError(f"t_end={t_end!r} is out of range; allowed: finite and > 0, or None (until stopped)")
    step = float(dt) if dt is not None else 1.0 / fps
    y_start = model.default_initial_state() if y0 is None else check_finite_state(model, y0)
    options: dict[str, Any] = {"method": method, "rtol": rtol, "atol": atol, "max_steps": max_steps}
    if retune is not None:
        stream = _retunable(model, y_start, step, chunk_size, options, t_end, max_samples, retune)
    elif t_end is None:
        stream = _endless(model, y_start, step, chunk_size, options)
    else:
        stream = integrate(
            model, t_end=t_end, y0=y_start, dt=step, max_samples=max_samples, chunk_size=chunk_size, **options
        )
    first = next(stream)  # validates every argument before a file or folder is created
    source, tally = resolve_overlay(model, overlay, y_start)
    horizon = float(t_end) if t_end is not None else None
    scene = spec if spec is not None else build_scene(model, t_end=horizon or default_t_end(model))
    solver = {"method": method, "rtol": rtol, "atol": atol, "dt": step, "t0": 0.0, "t_end": horizon, "fps": fps}
    run = Run(model, y_start, horizon, step, float(fps), solver, scene, source, tally)
    run._chunks = _prepend(first, stream)
    if first.status == FAILED and not np.all(np.abs(y_start) <= DRAWABLE):  # nan fails the test too
        run.failed_at_start = first.message
    return run


def _prepend(first: Chunk, rest: Iterator[Chunk]) -> Iterator[Chunk]:
    yield first
    if first.status is None:
        yield from rest


def _endless(
    model: Model, y0: np.ndarray, step: float, chunk_size: int, options: dict[str, Any], start: int = 0
) -> Iterator[Chunk]:
    """Chunks of a run without an end from sample ``start`` (state ``y0`` there): segments of
    :data:`SEGMENT_SAMPLES` samples on the grid ``k · step``, each from the last state of the one
    before (its repeated first sample dropped)."""
    done, y = start, y0
    while True:
        t0, t1 = done * step, (done + SEGMENT_SAMPLES) * step
        repeated = done > start  # the segment's first sample is the last one of the segment before
        for chunk in integrate(
            model, t_end=t1, t0=t0, y0=y, dt=step, max_samples=SEGMENT_SAMPLES + 1, chunk_size=chunk_size, **options
        ):
            t, ys = chunk.t, chunk.y
            if repeated and t.size:
                t, ys, repeated = t[1:], ys[1:], False
            if chunk.status not in (None, SUCCESS):
                yield Chunk(t, ys, chunk.nfev, chunk.status, chunk.message)
                return
            if t.size:
                y = ys[-1]
                yield Chunk(t, ys, chunk.nfev)
        done += SEGMENT_SAMPLES


def _retunable(
    model: Model,
    y0: np.ndarray,
    step: float,
    chunk_size: int,
    options: dict[str, Any],
    t_end: float | None,
    max_samples: int,
    retune: Callable[[], Model | None],
) -> Iterator[Chunk]:
    """Chunks of a run whose parameters may change as it goes: ``retune()``, asked after each
    chunk, returns a model with other values (or None); the run then goes on from its last sample
    with it, on the same grid, the next chunk carrying it (:attr:`pendviz.solve.Chunk.model`)."""
    done, y, switched = 0, y0, None
    while True:
        if t_end is None:
            chunks = _endless(model, y, step, chunk_size, options, start=done)
        else:
            chunks = integrate(model, t_end=t_end, t0=done * step, y0=y, dt=step,
                               max_samples=max_samples - done, chunk_size=chunk_size, **options)  # fmt: skip
        repeated = done > 0  # a restart's first sample is the last one before it
        for chunk in chunks:
            t, ys = chunk.t, chunk.y
            if repeated and t.size:
                t, ys, repeated = t[1:], ys[1:], False
            yield Chunk(t, ys, chunk.nfev, chunk.status, chunk.message, model=switched)
            switched = None
            if chunk.status is not None:
                return
            if t.size:
                done, y = int(round(float(t[-1]) / step)), ys[-1]
            new = retune()
            if new is not None:
                model = switched = new
                break
        else:
            return


def resolve_overlay(model: Model, overlay: Overlay, y0: np.ndarray) -> tuple[OverlaySource | None, ErrorCounter | None]:
    """The overlay source and its error tally for ``overlay=`` (see :func:`assemble`): the
    multiple-scales approximation from ``y0`` with an accuracy tally, another source as given
    (its error is overlay minus run), or none.

    Parameters
    ----------
    model : Model
        The run's model.
    overlay : bool, Asymptotic or overlay source, optional
        What ``record(overlay=)`` was given.
    y0 : (state_size,) ndarray
        The run's initial state.

    Returns
    -------
    tuple of (overlay source or None, ErrorCounter or None)
        The source and, for the multiple-scales overlay, its accuracy tally.
    """
    if overlay is None or overlay is False:
        return None, None
    if overlay is True or type(overlay).__name__ == "Asymptotic":
        from ..asymptotics import Asymptotic, ErrorTally, OverlayStream
        from ..asymptotics import asymptotic as analyse

        result = analyse(model) if overlay is True else overlay
        if not isinstance(result, Asymptotic) or result.model.id != model.id:
            raise InputError("overlay must be True, an Asymptotic of the recorded model or an overlay source")
        if result.model.parameters != model.parameters:
            raise InputError("the asymptotic analysis was made for other parameter values than the recorded model's")
        return OverlayStream(result, y0), ErrorTally(model.coordinates)
    if callable(getattr(overlay, "advance", None)) and callable(getattr(overlay, "describe", None)):
        return cast("OverlaySource", overlay), None
    raise InputError(
        f"overlay={type(overlay).__name__} is not allowed; allowed: True, an Asymptotic, an overlay source "
        "(advance(t) and describe()) or None"
    )
