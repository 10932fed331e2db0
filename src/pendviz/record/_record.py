"""Recording a run: model → integrator chunks → scene frames → sinks, streaming (peak memory does
not grow with t_end), with events for start, end, divergence and interruption."""

from __future__ import annotations

import contextlib
import math
import signal
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model, check_finite_state
from ..scene import build_scene, compute_frames
from ..sinks import McapSink, OverlayPiece, Piece, RerunSink, RunInfo
from ..solve import FAILED, INTERRUPTED, SUCCESS, integrate
from ..version import __version__

CHUNK_SAMPLES = 4096
"""Samples integrated and written per chunk: each sink call costs ≈ 0.1 ms per entity whatever its
length (4× fewer calls than 1024 doubled .rrd throughput); a killed writer loses at most one."""
TRAIL_RATE = 10.0
"""The trail is re-drawn at most this many times per model time unit."""


@dataclass(frozen=True)
class RecordResult:
    """What ``record`` wrote."""

    paths: tuple[Path, ...]
    samples: int
    t_last: float
    status: int
    message: str
    accuracy: dict[str, dict[str, float]] | None = None
    """With an asymptotic overlay: RMS and max error of its coordinates against the run's."""


def default_t_end(model: Model) -> float:
    """Ten periods of the slowest linear mode (the default of ``pendviz record``)."""
    w = model.natural_frequencies()
    w = w[w > 0]
    return float(10 * 2 * math.pi / w.min()) if w.size else 20.0


def output_paths(stem: str | Path, *, rrd: bool, mcap: bool, create_folder: bool = False) -> tuple[Path, ...]:
    """``STEM.rrd`` and/or ``STEM.mcap``, checked writable before any work (``create_folder``:
    make a missing folder, as for the default ``recordings/``)."""
    stem = Path(stem)
    if stem.suffix.lower() in (".rrd", ".mcap"):
        stem = stem.with_suffix("")
    elif stem.suffix:
        raise InputError(f"output {str(stem)!r} has an unknown format; allowed: a stem, STEM.rrd or STEM.mcap")
    if not (rrd or mcap):
        raise InputError("nothing to write: --no-rrd and --no-mcap together")
    paths = tuple(
        p
        for p, want in ((stem.with_name(stem.name + ".rrd"), rrd), (stem.with_name(stem.name + ".mcap"), mcap))
        if want
    )
    folder = stem.parent if str(stem.parent) else Path(".")
    if create_folder and not folder.exists():
        folder.mkdir(parents=True)
    if not folder.is_dir():
        raise InputError(f"output folder {str(folder)!r} does not exist")
    import os

    if not os.access(folder, os.W_OK):
        raise InputError(f"output folder {str(folder)!r} is not writable")
    for p in paths:
        if p.is_dir():
            raise InputError(f"output {str(p)!r} is a directory")
    return paths


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[list[int]]:
    """Inside, SIGTERM raises KeyboardInterrupt like Ctrl-C; yields a list that receives the signal."""
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    def handler(signum: int, frame: Any) -> None:
        received.append(signum)
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, handler)
    old_int = signal.getsignal(signal.SIGINT)

    def on_int(signum: int, frame: Any) -> None:
        received.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, on_int)
    try:
        yield received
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
    y0: Any = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    progress: Callable[[float], None] | None = None,
    chunk_size: int = CHUNK_SAMPLES,
    asymptotic: Any = None,
) -> RecordResult:
    """Simulate ``model`` and write ``STEM.rrd`` and ``STEM.mcap`` (default stem
    ``recordings/<model id>``).

    Samples are every ``dt`` (default 1/fps); springs, trails and arrows are drawn at ``fps``
    (one model time unit = 1 s). Ctrl-C and SIGTERM stop the run and leave valid files holding
    everything computed so far (status ``INTERRUPTED``); a diverging run is recorded up to the
    divergence (status ``FAILED``). Bad input raises :class:`InputError` before anything is written.

    ``asymptotic``: an :class:`pendviz.asymptotics.Asymptotic` of ``model`` (or True for
    ``asymptotic(model)``) adds its approximate solution from the same initial state: series
    ``plots/<coordinate>/asymptotic``, modal amplitudes and phases, translucent ghost bodies, and an
    accuracy report (RMS and max error against the run) in the events, the file's metadata and
    ``RecordResult.accuracy``.
    """
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise InputError(f"fps={fps!r} is out of range; allowed: finite and > 0")
    if t_end is None:
        t_end = default_t_end(model)
    step = float(dt) if dt is not None else 1.0 / fps
    display_every = max(1, int(round((1.0 / fps) / step))) if step > 0 else 1
    y_start = model.default_initial_state() if y0 is None else check_finite_state(model, y0)
    stream = integrate(
        model, t_end=t_end, y0=y_start, dt=step, method=method, rtol=rtol, atol=atol, chunk_size=chunk_size
    )
    if not (rrd or mcap):
        raise InputError("nothing to write: --no-rrd and --no-mcap together")
    first = next(stream)  # validates every argument before a file or folder is created
    paths = output_paths(
        Path("recordings") / model.id if out is None else out, rrd=rrd, mcap=mcap, create_folder=out is None
    )
    spec = build_scene(model, t_end=float(t_end))
    overlay, tally, overlay_info = _overlay(model, asymptotic, y_start)
    solver = {"method": method, "rtol": rtol, "atol": atol, "dt": step, "t0": 0.0, "t_end": float(t_end), "fps": fps}
    info = RunInfo(
        model.id,
        model.title,
        dict(model.parameters),
        model.state_names,
        model.coordinates,
        tuple(e.name for e in model.excitations),
        tuple(float(v) for v in y_start),
        solver,
        model.time_unit,
        __version__,
        display_every,
        extra={
            **({"asymptotic": overlay_info} if overlay_info else {}),
            **({"truncate": model.metadata["truncate"]} if model.metadata.get("truncate") else {}),
        },
    )
    sinks: list[Any] = []
    for p in paths:
        sinks.append(RerunSink(p) if p.suffix == ".rrd" else McapSink(p))
    samples, t_last = 0, 0.0
    status, message = SUCCESS, ""
    trail = _Trail()
    with _sigterm_as_interrupt() as received:
        try:
            for s in sinks:
                s.begin(spec, info)
                s.event(0.0, "info", f"start: {model.id}, t_end = {t_end:g}, method {method}")
            chunk = first
            while True:
                if chunk.t.size:
                    piece = _piece(model, spec, chunk, samples, display_every, trail, overlay, tally)
                    for s in sinks:
                        s.write(piece)
                    samples += chunk.t.size
                    t_last = float(chunk.t[-1])
                    if progress:
                        progress(t_last)
                if chunk.status is not None:
                    status, message = chunk.status, chunk.message
                    break
                chunk = next(stream)
        except KeyboardInterrupt:
            status, message = INTERRUPTED, f"interrupted at t = {t_last:.9g}"
        finally:
            with _signals_blocked():
                level = {SUCCESS: "info", FAILED: "error", INTERRUPTED: "warning"}.get(status, "info")
                text = {SUCCESS: "end", FAILED: "divergence", INTERRUPTED: "interrupted"}.get(status, "end")
                for s in sinks:
                    with contextlib.suppress(Exception):
                        s.event(t_last, level, f"{text}: {message or 'done'}")
                    if tally is not None and tally.count:
                        with contextlib.suppress(Exception):
                            s.event(t_last, "info", tally.text())
                            s.annotate("accuracy", {"window": [0.0, t_last], **tally.report()})
                    s.close()
    if status == INTERRUPTED and received:
        message = f"{message} (signal {signal.Signals(received[0]).name})"
    accuracy = tally.report() if tally is not None and tally.count else None
    return RecordResult(paths, samples, t_last, status, message, accuracy)


def _overlay(model: Model, asymptotic: Any, y0: np.ndarray) -> tuple[Any, Any, dict[str, Any]]:
    if asymptotic is None or asymptotic is False:
        return None, None, {}
    from ..asymptotics import Asymptotic, ErrorTally, OverlayStream
    from ..asymptotics import asymptotic as analyse

    result = analyse(model) if asymptotic is True else asymptotic
    if not isinstance(result, Asymptotic) or result.model.id != model.id:
        raise InputError("asymptotic must be True or an Asymptotic of the recorded model")
    if result.model.parameters != model.parameters:
        raise InputError("the asymptotic analysis was made for other parameter values than the recorded model's")
    info = {
        "order": result.order,
        "resonances": [r.relation for r in result.used],
        "ordering": result.ordering,
        "modes": list(result.mode_names),
        "frequencies": [float(w) for w in result.frequencies],
        "warnings": list(result.warnings),
    }
    return OverlayStream(result, y0), ErrorTally(model.coordinates), info


class _Trail:
    """The trail body's positions since the last trail frame, carried from chunk to chunk."""

    def __init__(self) -> None:
        self.since: np.ndarray | None = None  # None before the first trail frame

    def segments(self, positions: np.ndarray, ends: list[int]) -> dict[int, np.ndarray]:
        """For each trail frame k of this chunk (ascending sample indices), the positions from the
        previous trail frame to k, both included (views of one array); the first trail frame of
        the run gets its single position."""
        history = positions if self.since is None else np.concatenate([self.since, positions])
        off = len(history) - len(positions)
        out: dict[int, np.ndarray] = {}
        previous = None if self.since is None else 0
        for k in ends:
            out[k] = history[off + k : off + k + 1] if previous is None else history[previous : off + k + 1]
            previous = off + k
        if previous is not None:
            self.since = history[previous:].copy()
        return out


def _piece(
    model: Model, spec: Any, chunk: Any, step0: int, every: int, trail: _Trail, overlay: Any = None, tally: Any = None
) -> Piece:
    t, y = chunk.t, chunk.y
    frames = compute_frames(model, spec, t, y)
    ghost = None
    if overlay is not None:
        approx = overlay.advance(t)
        ya = np.where(np.isfinite(approx.y), approx.y, np.nan)
        gframes = compute_frames(model, spec, t, np.nan_to_num(ya, nan=0.0))
        error = tally.add(y[:, : model.n], ya[:, : model.n])
        ghost = OverlayPiece(ya, approx.amplitudes, approx.phases, gframes.body_pos, gframes.body_quat, error)
    if model.massless_junction:
        qd = np.array([model.velocities(ti, yi) for ti, yi in zip(t.tolist(), y)]).reshape(-1, model.n)
    else:
        qd = y[:, model.n :]
    energy = model.energy_many(t, y[:, : model.n], qd)
    exc = model.excitation_values_many(t)
    indices = np.arange(step0, step0 + t.size)
    display = np.nonzero(indices % every == 0)[0]
    names = [b.name for b in spec.bodies]
    last = frames.body_pos[names.index(spec.trail_body)] if spec.trail_body in names else frames.points["origin"]
    trail_every = max(every, int(round(every * (fps_of(every, t) / TRAIL_RATE)))) if t.size > 1 else every
    trails = trail.segments(last, [k for k in display.tolist() if (step0 + k) % trail_every == 0])
    return Piece(step0, t, y, qd, energy, exc, frames, display, trails, ghost)


def fps_of(every: int, t: np.ndarray) -> float:
    """Display frames per model time unit, from the sample spacing."""
    dt = float(t[1] - t[0])
    return 1.0 / (every * dt) if dt > 0 else TRAIL_RATE
