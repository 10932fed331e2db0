"""Live streams: a run sent as it is computed to a running Rerun viewer (gRPC) and/or to Foxglove
(its WebSocket protocol), paced to the wall clock, optionally recorded to files at the same time.
The run comes from the same assembler as ``record``'s and goes through the same sinks: what a live
viewer shows is what the files hold."""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..models import Model
from ..scene import SceneSpec
from ..sinks import FoxgloveServer, Piece, RerunSink, RerunWatch, RunInfo, Sink, check_rerun, merge_pieces
from ..solve import MAX_STEPS, Chunk
from ._record import RecordResult, record_run, stem_for
from ._run import assemble

if TYPE_CHECKING:
    from ._run import Overlay

WALL_RATE = 30.0
"""Pieces sent per wall-clock second when paced (each holds the samples due in that time)."""
LOOKAHEAD = 0.5
"""Wall seconds of samples integrated ahead of the clock when paced."""
MAX_SPEED = 1e6
"""The largest ``speed`` (model time units per wall second); 0 is as fast as it computes."""


BATCH_SAMPLES = 1024
BATCH_SECONDS = 1.0
"""A stream's files get its pieces joined: at most this many samples, or this many wall seconds,
per write (a live piece holds a thirtieth of a second; written one by one, each is a chunk per
entity and the .rrd grows tenfold)."""


class Batched:
    """A file sink fed a stream's small pieces joined into larger ones (:func:`merge_pieces`);
    what it holds goes out before any event, sync or close."""

    def __init__(self, sink: Sink) -> None:
        self.sink = sink
        self._held: list[Piece] = []
        self._samples = 0
        self._since = 0.0

    def begin(self, spec: SceneSpec, info: RunInfo) -> None:
        self.sink.begin(spec, info)

    def write(self, piece: Piece) -> None:
        if not self._held:
            self._since = time.monotonic()
        self._held.append(piece)
        self._samples += piece.t.size
        if self._samples >= BATCH_SAMPLES or time.monotonic() - self._since >= BATCH_SECONDS:
            self._release()

    def _release(self) -> None:
        if self._held:
            held, self._held, self._samples = self._held, [], 0
            self.sink.write(merge_pieces(held))

    def event(self, t: float, level: str, text: str) -> None:
        self._release()
        self.sink.event(t, level, text)

    def annotate(self, name: str, data: dict[str, Any]) -> None:
        self._release()
        self.sink.annotate(name, data)

    def unsynced(self) -> int:
        return sum(p.y.nbytes * 8 for p in self._held) + self.sink.unsynced()

    def sync(self) -> None:
        self._release()
        self.sink.sync()

    def close(self) -> None:
        try:
            self._release()
        finally:
            self.sink.close()


@dataclass(frozen=True)
class StreamResult:
    """What ``stream`` sent and wrote.

    Attributes
    ----------
    record : RecordResult
        The run's outcome (samples, last time, status, message) and the files written with ``out``
        (``record.paths``; empty without).
    targets : tuple of str
        Where the stream went (the Rerun URL, ``spawned viewer``, the Foxglove ``ws://`` URL).
    lag_max, lag_mean : float
        The largest and the mean lateness of a piece behind the wall clock, seconds (0 at speed 0).
    wall : float
        Wall-clock seconds from the first piece to the end.
    """

    record: RecordResult
    targets: tuple[str, ...]
    lag_max: float
    lag_mean: float
    wall: float


class LiveParameters:
    """A stream's parameters as a live viewer may change them (Foxglove's Parameters panel): each
    accepted change makes the model with the new values, which the run takes from its next chunk
    (:meth:`take`, its ``retune``) and goes on with from its current state."""

    def __init__(self, model: Model) -> None:
        self.model = model
        self._pending: Model | None = None
        self._lock = threading.Lock()

    def values(self) -> dict[str, float]:
        with self._lock:
            return dict(self.model.parameters)

    def set(self, asked: dict[str, Any]) -> None:
        """Accept ``asked`` (name → number) or raise :class:`InputError` naming the bad value."""
        values: dict[str, float] = {}
        for name, value in asked.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(f"{name}={value!r} is not a finite number; allowed: a finite number")
            values[name] = float(value)
        with self._lock:
            model = self.model.with_parameters(**values)  # an unknown name or a value out of range: refused
            self.model = self._pending = model

    def take(self) -> Model | None:
        """The model of the last accepted change not yet taken (None: no change)."""
        with self._lock:
            pending, self._pending = self._pending, None
            return pending


class Pacer:
    """Splits chunks into pieces of :data:`WALL_RATE` per wall second and holds each back until
    its last sample is due (``speed`` model time units per wall second; 0: no pacing). :meth:`seen`
    measures how late a piece was once the sinks had it."""

    def __init__(self, speed: float, step: float) -> None:
        self.speed, self.step = speed, step
        self.per_piece = max(1, int(round(speed / (WALL_RATE * step)))) if speed > 0 else 0
        self._wall0: float | None = None
        self._t0 = 0.0
        self.lags: list[float] = []
        self.first_wall: float | None = None

    def due(self, t: float) -> float:
        assert self._wall0 is not None
        return self._wall0 + (t - self._t0) / self.speed

    def paced(self, chunks: Iterator[Chunk]) -> Iterator[Chunk]:
        for chunk in chunks:
            if self.first_wall is None:
                self.first_wall = time.monotonic()
            if self.speed == 0 or chunk.t.size == 0:
                yield chunk
                continue
            if self._wall0 is None:
                self._wall0, self._t0 = time.monotonic(), float(chunk.t[0])
            n = chunk.t.size
            for lo in range(0, n, self.per_piece):
                hi = min(n, lo + self.per_piece)
                delay = self.due(float(chunk.t[hi - 1])) - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                last = hi == n
                yield Chunk(
                    chunk.t[lo:hi], chunk.y[lo:hi], chunk.nfev if last else 0,
                    chunk.status if last else None, chunk.message if last else "", chunk.model if lo == 0 else None,
                )  # fmt: skip

    def seen(self, t: float) -> None:
        """The sinks have every sample up to ``t``."""
        if self.speed > 0 and self._wall0 is not None:
            self.lags.append(max(0.0, time.monotonic() - self.due(t)))


def _check_targets(speed: float, rerun: str | None, spawn: bool, foxglove: int | None) -> None:
    """:class:`InputError` for a bad speed, no target, two Rerun viewers, a spawn without a
    display, an unreachable Rerun viewer."""
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and 0 <= speed <= MAX_SPEED):
        raise InputError(f"speed={speed!r} is out of range; allowed: 0 (as fast as it computes) to {MAX_SPEED:g}")
    if rerun is None and not spawn and foxglove is None:
        raise InputError("nothing to stream to; allowed: rerun=URL, spawn=True and/or foxglove=PORT")
    if rerun is not None and spawn:
        raise InputError("rerun=URL and spawn=True together; allowed: one Rerun viewer per stream")
    if spawn and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("spawn needs a display (DISPLAY is not set); allowed: rerun=URL of a viewer running elsewhere")
    if rerun is not None:
        check_rerun(rerun)


def stream(
    model: Model,
    *,
    rerun: str | None = None,
    spawn: bool = False,
    foxglove: int | None = None,
    host: str = "127.0.0.1",
    out: str | Path | None = None,
    rrd: bool = True,
    mcap: bool = True,
    speed: float = 1.0,
    fps: float = 30.0,
    t_end: float | None = None,
    dt: float | None = None,
    y0: Sequence[float] | np.ndarray | None = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    overlay: Overlay = None,
    max_steps: int = MAX_STEPS,
    progress: Callable[[float], None] | None = None,
    ready: Callable[[tuple[str, ...]], None] | None = None,
    live_parameters: bool = True,
) -> StreamResult:
    """Stream a run of ``model`` live as it is computed.

    Parameters
    ----------
    model : Model
        The bound model.
    rerun : str, optional
        A running Rerun viewer or proxy, ``rerun+http://HOST:PORT/proxy`` (checked reachable first).
    spawn : bool
        Start Rerun's native viewer for it (needs a display).
    foxglove : int, optional
        Serve Foxglove's WebSocket protocol on ``host:foxglove`` (0: a free port) with the topics
        and schemas of the ``.mcap``; Foxglove: Open connection › ``ws://HOST:PORT``.
    host : str
        The address the Foxglove server binds (default loopback only).
    out : str or Path, optional
        Also record the run to ``STEM.rrd``/``STEM.mcap`` (as ``record``'s ``out``).
    rrd, mcap : bool
        Which files ``out`` writes.
    speed : float
        Model time units per wall second (1: real time; 0: as fast as it computes; ≤ 1e6).
    fps : float
        Display frames (springs, trails, arrows) per model time unit, and the default sample rate.
    t_end : float, optional
        Final time (model time units); None: until Ctrl-C or SIGTERM (memory bounded).
    dt, y0, method, rtol, atol, overlay, max_steps
        As for :func:`pendviz.record.record`.
    progress : callable, optional
        Called with the model time reached after each piece.
    ready : callable, optional
        Called with the targets once every live sink is open (before the first sample is sent).
    live_parameters : bool
        With ``foxglove``: its clients may change the parameters (Foxglove's Parameters panel);
        the run goes on from its current state with the new values (from its next chunk, within
        half a second of wall time), an event in the stream and the files says so, and a value
        out of range is refused with a status message.

    Returns
    -------
    StreamResult
        Ctrl-C ends the stream with status ``INTERRUPTED`` and the files (``out``) valid; a viewer
        that goes away ends it with status ``FAILED`` and a message naming it. Bad input, an
        unreachable viewer and a port in use raise :class:`~pendviz.errors.InputError` before
        anything is sent or written.

    Examples
    --------
    >>> import pendviz
    >>> live = stream(pendviz.load_model("duffing"), foxglove=0, t_end=1.0, speed=0)  # ws:// on a free port
    >>> live.record.samples, live.record.status, live.targets[0].startswith("ws://127.0.0.1:")
    (31, 0, True)
    """
    _check_targets(speed, rerun, spawn, foxglove)
    step = float(dt) if dt is not None else 1.0 / fps if isinstance(fps, (int, float)) and fps > 0 else 1.0
    ahead = max(32, min(4096, int(speed * LOOKAHEAD / step))) if speed > 0 else 4096
    tuning = LiveParameters(model) if foxglove is not None and live_parameters else None
    run = assemble(
        model, t_end=t_end, dt=dt, fps=fps, y0=y0, method=method, rtol=rtol, atol=atol, chunk_size=ahead,
        overlay=overlay, max_steps=max_steps, retune=tuning.take if tuning is not None else None,
    )  # fmt: skip
    server = FoxgloveServer(foxglove, host, parameters=tuning) if foxglove is not None else None
    pacer = Pacer(float(speed), run.step)
    try:
        live: list[Sink] = [RerunSink(url=rerun, spawn=spawn)] if rerun is not None or spawn else []
        targets = ([rerun or "spawned Rerun viewer"] if live else []) + ([server.url] if server is not None else [])
        watch = RerunWatch(rerun) if rerun is not None else None

        def seen(t: float) -> None:
            pacer.seen(t)
            if watch is not None:
                watch.check(t)
            if progress is not None:
                progress(t)

        def announced(chunks: Iterator[Chunk]) -> Iterator[Chunk]:
            if ready is not None:
                ready(tuple(targets))
            yield from chunks

        stem = stem_for(model, out) if out is not None else None
        result = record_run(
            run, stem, rrd=rrd, mcap=mcap, progress=seen, live=live,
            chunks=pacer.paced(announced(run.chunks())), foxglove=server, wrap_rrd=Batched,
        )  # fmt: skip
    finally:
        if server is not None:
            server.stop()
    lags = pacer.lags
    wall = time.monotonic() - pacer.first_wall if pacer.first_wall is not None else 0.0
    return StreamResult(result, tuple(targets), max(lags, default=0.0), float(np.mean(lags)) if lags else 0.0, wall)
