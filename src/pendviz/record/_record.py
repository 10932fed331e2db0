"""Recording a run: model → integrator chunks → scene frames → sinks, streaming (peak memory does
not grow with t_end), with events for start, end, divergence and interruption."""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..files import check_folder, write_text_atomic
from ..models import Model
from ..sinks import FoxgloveServer, McapSink, ProcessSink, RunInfo, Sink, ViewerGone, WriteFailed, rerun_sink
from ..solve import FAILED, INTERRUPTED, MAX_SAMPLES, MAX_STEPS, SUCCESS, Chunk, OverlaySource
from ._pump import ErrorCounter, Pump
from ._room import DiskFull, guarded
from ._run import Run, assemble, default_t_end

if TYPE_CHECKING:
    from ..startup import WriterProcess
    from ._run import Overlay

CHUNK_SAMPLES = 4096
"""Samples integrated and written per chunk: each sink call costs ≈ 0.1 ms per entity whatever its
length (4× fewer calls than 1024 doubled .rrd throughput); a killed writer loses at most one."""


@dataclass(frozen=True)
class RecordResult:
    """What ``record`` wrote.

    Attributes
    ----------
    paths : tuple of Path
        The files written (``.rrd``, ``.mcap``).
    samples : int
    t_last : float
        The last sample's time, model time units.
    status : int
        SUCCESS, FAILED or INTERRUPTED.
    message : str
    accuracy : dict or None
    validity : float or None
    layout : Path or None
    """

    paths: tuple[Path, ...]
    samples: int
    t_last: float
    status: int
    message: str
    accuracy: dict[str, dict[str, float]] | None = None
    """With an asymptotic overlay: RMS and max error of its coordinates against the run's."""
    validity: float | None = None
    """With an asymptotic overlay: the largest validity figure ρ along it (believable below
    :data:`pendviz.asymptotics.VALIDITY_LIMIT`)."""
    layout: Path | None = None
    """The Foxglove layout written beside the ``.mcap`` (``STEM.layout.json``)."""


def output_paths(stem: str | Path, *, rrd: bool, mcap: bool, create_folder: bool = False) -> tuple[Path, ...]:
    """``STEM.rrd`` and/or ``STEM.mcap``, checked writable before any work (``create_folder``:
    make a missing folder, as for the default ``recordings/``).

    Parameters
    ----------
    stem : str or Path
        The recording's stem (a ``.rrd`` or ``.mcap`` suffix is dropped; another is refused).
    rrd, mcap : bool
        Which formats are written.
    create_folder : bool
        Make a missing folder instead of refusing.

    Returns
    -------
    tuple of Path
        ``STEM.rrd`` and/or ``STEM.mcap``; :class:`InputError` where the folder is missing or
        cannot be written, a path is a directory, or neither format is asked for.
    """
    stem = Path(stem)
    if stem.suffix.lower() in (".rrd", ".mcap"):
        stem = stem.with_suffix("")
    elif stem.suffix:
        raise InputError(f"output {str(stem)!r} has an unknown format; allowed: a stem, STEM.rrd or STEM.mcap")
    if not (rrd or mcap):
        raise InputError("nothing to write: rrd and mcap are both False")
    paths = tuple(
        p
        for p, want in ((stem.with_name(stem.name + ".rrd"), rrd), (stem.with_name(stem.name + ".mcap"), mcap))
        if want
    )
    folder = stem.parent if str(stem.parent) else Path(".")
    check_folder(folder, create=create_folder)
    for p in paths:
        if p.is_dir():
            raise InputError(f"output {str(p)!r} is a directory")
    return paths


class _Interrupts:
    """SIGINT and SIGTERM as KeyboardInterrupt, held back inside :meth:`critical` (a piece being
    written to every sink) and raised at its end: the files always hold whole pieces, and the
    samples reported are the samples written."""

    def __init__(self) -> None:
        self.received: list[int] = []
        self._deferring = False
        self._pending = False

    def handler(self, signum: int, frame: Any) -> None:
        self.received.append(signum)
        if self._deferring:
            self._pending = True
            return
        raise KeyboardInterrupt

    @contextlib.contextmanager
    def critical(self) -> Iterator[None]:
        self._deferring = True
        try:
            yield
        finally:
            self._deferring = False
        if self._pending:
            self._pending = False
            raise KeyboardInterrupt


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[_Interrupts]:
    """Inside, SIGTERM raises KeyboardInterrupt like Ctrl-C (held back in ``critical()``)."""
    interrupts = _Interrupts()
    if threading.current_thread() is not threading.main_thread():
        yield interrupts
        return
    old_term = signal.signal(signal.SIGTERM, interrupts.handler)
    old_int = signal.signal(signal.SIGINT, interrupts.handler)
    try:
        yield interrupts
    finally:
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGINT, old_int)


@contextlib.contextmanager
def _signals_blocked() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN), signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old[0])
        signal.signal(signal.SIGTERM, old[1])


def record(
    model: Model,
    *,
    t_end: float | None = None,
    out: str | Path | None = None,
    rrd: bool = True,
    mcap: bool = True,
    dt: float | None = None,
    fps: float = 30.0,
    y0: Sequence[float] | np.ndarray | None = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    progress: Callable[[float], None] | None = None,
    chunk_size: int = CHUNK_SAMPLES,
    overlay: Overlay = None,
    max_samples: int = MAX_SAMPLES,
    max_steps: int = MAX_STEPS,
    writer: WriterProcess | None = None,
) -> RecordResult:
    """Simulate ``model`` and write ``STEM.rrd`` and ``STEM.mcap`` (default stem
    ``recordings/<model id>``).

    Samples are every ``dt`` (default 1/fps); springs, trails and arrows are drawn at ``fps``
    (one model time unit = 1 s). Ctrl-C and SIGTERM stop the run and leave valid files holding
    everything computed so far (status ``INTERRUPTED``); a diverging run is recorded up to the
    divergence (status ``FAILED``), so is a run past ``max_steps`` solver steps. Bad input, and more
    than ``max_samples`` samples, raise :class:`InputError` before anything is written. The files
    are written as ``STEM.partial.*`` and renamed over ``STEM.*`` once closed (none if interrupted
    before the first sample: ``paths`` is empty and older recordings of the name stay).

    ``overlay``: True or an :class:`pendviz.asymptotics.Asymptotic` of ``model`` adds the
    multiple-scales approximate solution from the same state (series, modal amplitudes and
    phases, ghost bodies) and an accuracy report (events, metadata, ``RecordResult.accuracy``);
    any other overlay source (e.g. an exact periodic orbit, :class:`pendviz.periodic.OrbitOverlay`)
    is drawn the same way. ``writer``: a Rerun writer process started earlier
    (:func:`pendviz.sinks.prestart_rerun`) that writes the .rrd.


    Parameters
    ----------
    model : Model
        What is simulated.
    t_end : float, optional
        End time, model time units (default :func:`default_t_end`: ten periods of the slowest mode).
    out : str or Path, optional
        The files' stem (default ``recordings/<model id>``; the folder is made if missing).
    rrd, mcap : bool
        Which formats are written (at least one).
    dt : float, optional
        Sample interval, model time units (default ``1 / fps``).
    fps : float
        Display rate of springs, trails and arrows, frames per model time unit.
    y0 : (state_size,) array_like, optional
        Initial state (default the model's).
    method : str
        ``"DOP853"``, ``"RK45"`` (adaptive, ``rtol``/``atol``) or ``"RK4"`` (fixed ``dt``).
    rtol, atol : float
        The adaptive integrator's tolerances.
    progress : callable, optional
        ``progress(t)`` after each chunk.
    chunk_size : int
        Samples per chunk written.
    overlay : bool, Asymptotic or overlay source, optional
        What is drawn beside the run (above).
    max_samples, max_steps : int
        Budgets: samples of the run, and solver steps.
    writer : WriterProcess, optional
        A prestarted Rerun writer process.

    Returns
    -------
    RecordResult
        ``paths`` written, ``samples``, ``t_last``, ``status`` (``SUCCESS`` 0, ``FAILED`` -1,
        ``INTERRUPTED`` 2), ``message``, ``layout`` (the Foxglove layout), and with an
        asymptotic overlay ``accuracy`` and ``validity``.
    Examples
    --------
    >>> import numpy as np, pendviz
    >>> model = pendviz.load_model("duffing")
    >>> result = record(model, t_end=1.0, out="d")
    >>> [p.name for p in result.paths], result.samples, result.status
    (['d.rrd', 'd.mcap'], 31, 0)
    >>> back = pendviz.replay.load("d.mcap")  # the same states, bit for bit
    >>> bool(np.array_equal(back.y, pendviz.simulate(model, t_end=1.0, dt=1 / 30).y))
    True
    """
    if not (rrd or mcap):
        raise InputError("nothing to write: rrd and mcap are both False")
    run = assemble(
        model, t_end=default_t_end(model) if t_end is None else t_end, dt=dt, fps=fps, y0=y0, method=method,
        rtol=rtol, atol=atol, chunk_size=chunk_size, overlay=overlay, max_samples=max_samples, max_steps=max_steps,
    )  # fmt: skip
    return record_run(run, stem_for(model, out), rrd=rrd, mcap=mcap, progress=progress, writer=writer)


def stem_for(model: Model, out: str | Path | None) -> tuple[Path, bool]:
    """(stem, whether its folder may be made) for ``out``: a stem, a folder (``DIR/`` or an
    existing one: ``DIR/<model id>``) or None (``recordings/<model id>``)."""
    given = Path(out) if out is not None else None
    folder = given is None or str(out).endswith(("/", os.sep)) or given.is_dir()
    return ((given or Path("recordings")) / model.id if folder or given is None else given), folder


def record_run(
    run: Run,
    stem: tuple[Path, bool] | None,
    *,
    rrd: bool = True,
    mcap: bool = True,
    progress: Callable[[float], None] | None = None,
    live: Sequence[Sink] = (),
    chunks: Iterator[Chunk] | None = None,
    foxglove: FoxgloveServer | None = None,
    wrap_rrd: Callable[[Sink], Sink] | None = None,
    writer: WriterProcess | None = None,
) -> RecordResult:
    """Pump an assembled run into ``STEM.rrd``/``STEM.mcap`` (``stem`` from :func:`stem_for`;
    None: no files) and into the ``live`` sinks; ``chunks`` replaces the run's own (e.g. paced
    to the wall clock); ``foxglove``: a live server that the MCAP sink's channels also feed
    (without files, a sink of its own); ``wrap_rrd``: what the .rrd sink is wrapped in (a
    stream joins its small pieces for it: each Rerun call is a chunk per entity in the file; the
    MCAP sink shares its channels with the live server and takes every piece as it comes);
    ``writer``: the writer process the .rrd sink runs in (else in this process)."""
    paths = output_paths(stem[0], rrd=rrd, mcap=mcap, create_folder=stem[1]) if stem is not None else ()
    if run.failed_at_start is not None:  # the initial state alone: nothing a viewer could draw
        message = f"{run.failed_at_start}; nothing recorded (the initial state is out of bounds)"
        return RecordResult((), 0, 0.0, FAILED, message)
    partial = [partial_path(p) for p in paths]  # renamed over paths once closed
    files: list[Sink] = [rerun_sink(q, writer) if q.suffix == ".rrd" else McapSink(q, live=foxglove) for q in partial]
    files.sort(key=lambda s: isinstance(s, ProcessSink))  # closed last: this process's files close meanwhile
    sinks = [wrap_rrd(s) if wrap_rrd is not None and not isinstance(s, McapSink) else s for s in files]
    if foxglove is not None and not any(q.suffix == ".mcap" for q in partial):
        sinks.insert(0, McapSink(None, live=foxglove))
    sinks = [*live, *sinks]
    pump = run.pump()
    guarded_chunks = guarded(chunks if chunks is not None else run.chunks(), partial, sinks)
    horizon = f"{run.t_end:g}" if run.t_end is not None else "none (until stopped)"
    start = f"start: {run.model.id}, t_end = {horizon}, method {run.solver['method']}"
    status, message, failed = pump_into(pump, guarded_chunks, sinks, run.spec, run.info(), start, progress, run.tally)
    if failed is not None:
        return _write_failed(partial, failed, pump.samples, pump.t_last)
    if status == INTERRUPTED and pump.samples == 0:
        return _nothing_computed(partial, pump.t_last, message)
    paths = _publish(partial, beside_older(paths, status))
    layout = _foxglove_layout(sinks, paths)
    tally = run.tally
    accuracy = tally.report() if tally is not None and tally.count else None
    validity = _worst_validity(run.overlay)
    return RecordResult(paths, pump.samples, pump.t_last, status, message, accuracy, validity, layout)


def _write_failed(partial: list[Path], failed: WriteFailed, samples: int, t_last: float) -> RecordResult:
    """A sink could not write: the files keep their partial names (an older complete recording of
    the name stays), and the result names those that exist (a writer that died at once made none)."""
    left = tuple(q for q in partial if q.exists())
    names = " and ".join(str(q) for q in left)
    # a writer in another process may fail while the run goes on: its file ends at the failure
    kept = f"{names} {'holds' if len(left) == 1 else 'hold'} it up to the failed write (recovered when read)"
    message = (
        f"{failed}; the run stopped at t = {t_last:.9g}; {kept if left else 'no file holds the run'}, "
        "older recordings of this name untouched"
    )
    return RecordResult(left, samples, t_last, FAILED, message)


def _nothing_computed(partial: list[Path], t_last: float, message: str) -> RecordResult:
    """An interrupt before the first sample: the partial files go (an empty one would replace an
    older recording of the name, and no reader can load it) and nothing is published."""
    for q in partial:
        q.unlink(missing_ok=True)
    return RecordResult((), 0, t_last, INTERRUPTED, f"{message} before the first sample")


def _foxglove_layout(sinks: list[Sink], paths: tuple[Path, ...]) -> Path | None:
    """Write the MCAP sink's Foxglove layout as ``STEM.layout.json`` beside the published
    ``STEM.mcap`` (atomically: an older layout stays until the new one is complete)."""
    mcap = next((p for p in paths if p.suffix == ".mcap"), None)
    text: str | None = None
    for s in sinks:  # the MCAP sink's (with a file: the file's; without, the live server's)
        layout = getattr(s, "layout", None)
        if callable(layout) and isinstance(found := layout(), str):
            text = found
            break
    if mcap is None or text is None:
        return None
    target = mcap.with_name(mcap.stem + ".layout.json")
    write_text_atomic(target, text)
    return target


def pump_into(
    pump: Pump,
    chunks: Iterator[Any],
    sinks: list[Sink],
    spec: Any,
    info: RunInfo,
    start: str,
    progress: Callable[[float], None] | None,
    tally: ErrorCounter | None,
) -> tuple[int, str, WriteFailed | None]:
    """Open the sinks, pump the run into them and close them, whatever stops it: (status,
    message naming the signal that interrupted it, the first write failure)."""
    status, message = SUCCESS, ""
    with _sigterm_as_interrupt() as interrupts:
        try:
            for s in sinks:
                s.begin(spec, info)
                s.event(0.0, "info", start)
            ended, text = pump.run(chunks, sinks, progress=progress, guard=interrupts.critical)
            status, message = (ended, text) if ended is not None else (status, message)
        except KeyboardInterrupt:
            status, message = INTERRUPTED, f"interrupted at t = {pump.t_last:.9g}"
        except DiskFull as e:
            status, message = FAILED, f"{e}; stopped at t = {pump.t_last:.9g}"
        except WriteFailed as e:
            status, message = FAILED, str(e)
        except ViewerGone as e:
            status, message = FAILED, str(e)
        finally:
            with _signals_blocked():
                failed = _close(sinks, status, message, pump.t_last, tally)
    if status == INTERRUPTED and interrupts.received:
        message = f"{message} (signal {signal.Signals(interrupts.received[0]).name})"
    return status, message, failed


def _worst_validity(overlay: OverlaySource | None) -> float | None:
    """The multiple-scales overlay's largest validity figure (None for any other overlay)."""
    if overlay is None:
        return None
    from ..asymptotics import OverlayStream

    return overlay.worst_validity if isinstance(overlay, OverlayStream) else None


FAILED_TAGS = {FAILED: "failed", INTERRUPTED: "interrupted"}
"""The name a run that did not end well takes beside an older recording: ``STEM.failed.rrd``
(diverged, out of steps, a viewer gone), ``STEM.interrupted.rrd`` (Ctrl-C, SIGTERM)."""


def beside_older(paths: tuple[Path, ...], status: int) -> tuple[Path, ...]:
    """Where a run's files are published: ``paths`` for a complete run, or where no recording of
    the stem exists yet; else (a failed or interrupted run beside an older recording, which it
    must not replace) ``STEM.failed.*`` or ``STEM.interrupted.*``."""
    tag = FAILED_TAGS.get(status)
    if tag is None or not any(p.exists() for p in paths):
        return paths
    return tuple(p.with_name(f"{p.stem}.{tag}{p.suffix}") for p in paths)


def _publish(partial: list[Path], paths: tuple[Path, ...]) -> tuple[Path, ...]:
    """Complete and closed: the files replace any older ones of their names (signals held off).
    Returns those written: a run interrupted while its sinks opened may not have created them all."""
    with _signals_blocked():
        written = tuple(p for q, p in zip(partial, paths) if q.exists())
        for q, p in zip(partial, paths):
            if q.exists():
                os.replace(q, p)
    return written


def partial_path(path: Path) -> Path:
    """Where a recording is written until it is closed: ``STEM.partial.rrd`` beside ``STEM.rrd``
    (renamed over it on success, divergence or interruption; a killed writer leaves it, readable,
    and the older ``STEM.rrd`` untouched).

    Parameters
    ----------
    path : Path
        The finished recording's path (``STEM.rrd`` or ``STEM.mcap``).

    Returns
    -------
    Path
        ``STEM.partial.rrd`` / ``STEM.partial.mcap`` beside it.
    """
    return path.with_name(f"{path.stem}.partial{path.suffix}")


def _close(
    sinks: list[Sink], status: int, message: str, t_last: float, tally: ErrorCounter | None
) -> WriteFailed | None:
    """The closing events (end, divergence or interruption; the overlay's accuracy), then close
    every sink; a sink that fails to log still gets closed. Returns the first write failure."""
    failed = None
    level = {SUCCESS: "info", FAILED: "error", INTERRUPTED: "warning"}.get(status, "info")
    text = {SUCCESS: "end", FAILED: "divergence", INTERRUPTED: "interrupted"}.get(status, "end")
    for s in sinks:
        with contextlib.suppress(Exception):
            s.event(t_last, level, f"{text}: {message or 'done'}")
        if tally is not None and tally.count:
            with contextlib.suppress(Exception):
                s.event(t_last, "info", tally.text())
                s.annotate("accuracy", {"window": [0.0, t_last], **tally.report()})
        try:
            s.close()
        except WriteFailed as e:
            failed = failed or e
    return failed
