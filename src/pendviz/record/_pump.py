"""The pump: a run's integrator chunks (or recorded samples) turned into :class:`Piece` s —
scene frames, energy, excitation values, display and trail frames, the asymptotic overlay and
its ghost — and fed to sinks. ``record`` pumps into the Rerun and MCAP sinks, the viewer into its
timeline: one code path for every output."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ..models import Model
from ..scene import Extent, SceneSpec, compute_frames, frames_extent
from ..sinks import OverlayPiece, Piece, Sink
from ..solve import Chunk, OverlaySamples, OverlaySource, Samples

TRAIL_RATE = 10.0
"""The trail is re-drawn at most this many times per model time unit."""


class ErrorCounter(Protocol):
    """Accumulates the overlay's error against the run and returns it per sample (N, n); reports
    it at the end (e.g. :class:`pendviz.asymptotics.ErrorTally`).

    Attributes
    ----------
    count : int
        Samples counted so far.

    Methods
    -------
    add(q_run, q_overlay)
        Count N more samples (both (N, n)); returns the error per sample, (N, n).
    text()
        The report as one line.
    report()
        Per coordinate: RMS and max error, the half-range, the max relative to it.
    """

    count: int

    def add(self, q_run: np.ndarray, q_overlay: np.ndarray) -> np.ndarray: ...

    def text(self) -> str:
        """The report as one line."""
        ...

    def report(self) -> dict[str, dict[str, float]]:
        """Per coordinate: RMS and max error, the half-range, the max relative to it."""
        ...


@dataclass
class RecordedOverlay:
    """An overlay read back from a recording: its coordinates ``q`` (N, n) on the recording's
    samples, served chunk by chunk (rates and modal amplitudes are not recorded: zeros).

    Attributes
    ----------
    q : (N, n) ndarray
        The overlay's coordinates on the recording's samples.
    state_size : int
        The model's state size (the rates are filled with zeros).
    """

    q: np.ndarray
    state_size: int
    _next: int = 0

    def advance(self, t: np.ndarray) -> OverlaySamples:
        """The recorded overlay's next ``t.size`` samples (the times are the recording's)."""
        lo, self._next = self._next, self._next + t.size
        q = self.q[lo : self._next]
        none = np.zeros((t.size, 0))
        return Samples(np.hstack([q, np.zeros((t.size, self.state_size - q.shape[1]))]), none, none)

    def describe(self) -> dict[str, Any]:
        return {"kind": "recorded", "label": "recorded overlay", "modes": []}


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


def fps_of(every: int, t: np.ndarray) -> float:
    """Display frames per model time unit, from the sample spacing."""
    dt = float(t[1] - t[0])
    return 1.0 / (every * dt) if dt > 0 else TRAIL_RATE


class Pump:
    """Turns successive samples of one run into pieces (global sample numbering, trails and the
    overlay carried across chunks).

    Parameters
    ----------
    model : Model
        The run's model.
    spec : SceneSpec
        Its scene (:func:`pendviz.scene.build_scene`).
    display_every : int
        Springs, trails and arrows are drawn every this many samples (≥ 1).
    overlay : OverlaySource, optional
        The approximate solution to pair with the run.
    tally : ErrorCounter, optional
        Counts the overlay's error; without one the error is overlay minus run.

    Attributes
    ----------
    samples : int
        Samples pumped so far.
    t_last : float
        Time of the last sample pumped (model time unit).
    """

    def __init__(
        self,
        model: Model,
        spec: SceneSpec,
        *,
        display_every: int = 1,
        overlay: OverlaySource | None = None,
        tally: ErrorCounter | None = None,
    ) -> None:
        self.model, self.spec, self.every = model, spec, max(1, int(display_every))
        self.overlay, self.tally = overlay, tally
        self.samples = 0
        self.t_last = 0.0
        self._trail = _Trail()
        self._extent: Extent | None = None

    def piece(self, t: np.ndarray, y: np.ndarray) -> Piece:
        """The next piece: samples ``t`` (N,) and states ``y`` (N, state size) of the run."""
        model, spec, every, step0 = self.model, self.spec, self.every, self.samples
        frames = compute_frames(model, spec, t, y)
        ghost = self._ghost(t, y) if self.overlay is not None else None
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
        trails = self._trail.segments(last, [k for k in display.tolist() if (step0 + k) % trail_every == 0])
        self.samples += t.size
        if t.size:
            self.t_last = float(t[-1])
        if display.size:
            self._extent = frames_extent(spec, frames, display).union(self._extent)
        return Piece(step0, t, y, qd, energy, exc, frames, display, trails, ghost, self._extent)

    def _ghost(self, t: np.ndarray, y: np.ndarray) -> OverlayPiece:
        assert self.overlay is not None
        n = self.model.n
        approx = self.overlay.advance(t)
        ya = np.where(np.isfinite(approx.y), approx.y, np.nan)
        gframes = compute_frames(self.model, self.spec, t, np.nan_to_num(ya, nan=0.0))
        error = self.tally.add(y[:, :n], ya[:, :n]) if self.tally is not None else ya[:, :n] - y[:, :n]
        return OverlayPiece(ya, approx.amplitudes, approx.phases, gframes.body_pos, gframes.body_quat, error)

    def run(
        self,
        chunks: Iterable[Chunk],
        sinks: Sequence[Sink],
        *,
        progress: Callable[[float], None] | None = None,
        stop: Callable[[], bool] | None = None,
        guard: Callable[[], AbstractContextManager[None]] | None = None,
    ) -> tuple[int | None, str]:
        """Pump every chunk into every sink until a chunk carries a status; returns (status,
        message), or (None, "") when ``stop()`` said to stop first (checked before each chunk).
        ``guard()`` is entered around each piece's making and writing (e.g. to hold signals back
        until every sink has the piece)."""
        for chunk in chunks:
            if stop is not None and stop():
                return None, ""
            if chunk.model is not None:
                with guard() if guard is not None else contextlib.nullcontext():
                    self.retune(chunk.model, sinks)
            if chunk.t.size:
                with guard() if guard is not None else contextlib.nullcontext():
                    piece = self.piece(chunk.t, chunk.y)
                    for s in sinks:
                        s.write(piece)
                if progress:
                    progress(self.t_last)
            if chunk.status is not None:
                return chunk.status, chunk.message
        return None, ""

    def retune(self, model: Model, sinks: Sequence[Sink]) -> None:
        """Go on with ``model`` (the same system, other parameter values): the change is an event
        in every sink; an overlay made for the old values stops, and says so."""
        old = self.model.parameters
        changed = ", ".join(f"{k}={v:g} (was {old[k]:g})" for k, v in model.parameters.items() if old.get(k) != v)
        text = f"parameters changed at t = {self.t_last:.9g}: {changed or 'none'}"
        if self.overlay is not None:
            self.overlay, self.tally = None, None
            text += "; the overlay, made for the old values, stops here"
        self.model = model
        for s in sinks:
            s.event(self.t_last, "info", text)

    def arrays(self, t: np.ndarray, y: np.ndarray, sinks: Sequence[Sink], *, size: int = 2048) -> None:
        """Pump given samples (a replayed recording) into every sink in pieces of ``size``."""
        for start in range(0, t.size, size):
            piece = self.piece(t[start : start + size], y[start : start + size])
            for s in sinks:
                s.write(piece)
