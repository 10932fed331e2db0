"""The frames the viewer plays: pieces of the run pumped ahead of playback by a background worker
(the same :class:`pendviz.record.Pump` as ``record``'s; the timeline is its sink)."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models import Model
from ..record import Pump, RecordedOverlay, assemble, resolve_overlay
from ..scene import Extent, Frames, SceneSpec, initial_extent
from ..sinks import OverlayPiece, Piece, RunInfo
from ..solve import OverlaySource


@dataclass
class Timeline:
    """Samples pumped so far (t, y, frames, overlay) for one model and parameter set; a sink of
    the pump. ``generation`` identifies the run, so a worker for an outdated run stops adding to
    it."""

    model: Model
    spec: SceneSpec
    t_end: float
    generation: int
    t: list[np.ndarray] = field(default_factory=list)
    y: list[np.ndarray] = field(default_factory=list)
    frames: list[Frames] = field(default_factory=list)
    ghost: list[OverlayPiece | None] = field(default_factory=list)
    """Per chunk, the asymptotic overlay with its ghost poses (None where there is none)."""
    done: bool = False
    message: str = ""
    ghost_message: str = ""
    """Why there is no ghost although one was asked for (the asymptotic engine's error)."""
    ghost_reported: bool = False
    done_reported: bool = False
    """Whether the viewer has said that the run is complete (once, after framing it)."""
    y0: np.ndarray | None = None
    """The run's initial state (what Record starts from)."""
    run_extent: Extent | None = None
    """The box the machine filled in the samples so far (world coordinates)."""
    lock: threading.Lock = field(default_factory=threading.Lock)

    # --- the Sink protocol ----------------------------------------------------------------
    def begin(self, spec: SceneSpec, info: RunInfo) -> None:
        """Nothing to set up: the timeline was made for its scene."""

    def write(self, piece: Piece) -> None:
        """Keep a piece of the run."""
        with self.lock:
            self.t.append(piece.t)
            self.y.append(piece.y)
            self.frames.append(piece.frames)
            self.ghost.append(piece.overlay)
            if piece.extent is not None:
                self.run_extent = piece.extent

    def event(self, t: float, level: str, text: str) -> None:
        """The run's end or divergence: shown as the timeline's message."""
        self.message = text

    def annotate(self, name: str, data: dict[str, Any]) -> None:
        """Plain-data records are not shown in the viewer."""

    def unsynced(self) -> int:
        return 0

    def sync(self) -> None:
        """Nothing to put on disk."""

    def close(self) -> None:
        self.done = True

    @property
    def extent(self) -> Extent:
        """What the camera frames: the run's extent so far, or before any sample the machine's
        reach at rest."""
        return self.run_extent if self.run_extent is not None else initial_extent(self.spec)

    @property
    def ghost_q(self) -> list[np.ndarray | None]:
        """Per chunk, the overlay's coordinates (for the plots)."""
        return [None if g is None else g.y[:, : self.model.n] for g in self.ghost]

    def _chunk_at(self, time: float) -> tuple[int, int]:
        """(chunk, index) of the last sample at or before ``time`` (call with the lock held)."""
        starts = [float(c[0]) for c in self.t]
        c = max(0, int(np.searchsorted(starts, time, side="right")) - 1)
        return c, max(0, int(np.searchsorted(self.t[c], time, side="right")) - 1)

    def _window(self, time: float, span: float) -> list[tuple[int, int, int]]:
        """(chunk, lo, hi) of the samples in [time − span, time], oldest first (lock held);
        touches only the chunks in the window."""
        out = []
        for c in range(len(self.t) - 1, -1, -1):
            t = self.t[c]
            if t[-1] < time - span:
                break
            if t[0] > time:
                continue
            out.append((c, int(np.searchsorted(t, time - span)), int(np.searchsorted(t, time, side="right"))))
        return out[::-1]

    def ghost_at(self, time: float) -> tuple[np.ndarray, np.ndarray] | None:
        """Ghost body positions (B, 3) and quaternions (B, 4) at the last sample at or before
        ``time``, or None."""
        with self.lock:
            if not self.t:
                return None
            c, k = self._chunk_at(time)
            g = self.ghost[c]
            return None if g is None else (g.body_pos[:, k], g.body_quat[:, k])

    @property
    def t_last(self) -> float:
        with self.lock:
            return float(self.t[-1][-1]) if self.t else 0.0

    def locate(self, time: float) -> tuple[Frames, int, float, np.ndarray] | None:
        """(frames chunk, index in it, sample time, state) of the last sample at or before ``time``."""
        with self.lock:
            if not self.t:
                return None
            c, k = self._chunk_at(time)
            return self.frames[c], k, float(self.t[c][k]), self.y[c][k]

    def recent_overlay(self, time: float, span: float) -> np.ndarray | None:
        """The overlay's coordinates on the samples of ``recent(time, span)`` (NaN where a chunk has
        none), or None when no chunk has an overlay."""
        with self.lock:
            if not any(g is not None for g in self.ghost):
                return None
            ghost_q = self.ghost_q
            empty = np.full((0, self.model.n), np.nan)
            parts = [
                (g[lo:hi] if (g := ghost_q[c]) is not None else np.full((hi - lo, self.model.n), np.nan))
                for c, lo, hi in self._window(time, span)
            ] or [empty]
        return np.concatenate(parts)

    def recent(self, time: float, span: float, body: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Times and states in [time − span, time] (for plots), or with ``body`` the times and
        that body's positions (for trails)."""
        with self.lock:
            window = self._window(time, span)
            ts = [self.t[c][lo:hi] for c, lo, hi in window]
            vs = [
                self.frames[c].body_pos[body][lo:hi] if body is not None else self.y[c][lo:hi] for c, lo, hi in window
            ]
        if not ts:
            width = 3 if body is not None else self.model.state_size
            return np.zeros(0), np.zeros((0, width))
        return np.concatenate(ts), np.concatenate(vs)


def fill(
    timeline: Timeline,
    current: Callable[[], int],
    *,
    dt: float,
    y0: Sequence[float] | np.ndarray,
    method: str = "DOP853",
    ghost: bool = False,
    chunk_size: int = 32,
    overlay: OverlaySource | None = None,
) -> None:
    """Pump the run into ``timeline`` chunk by chunk until done or ``current()`` names another
    run. Chunks are small so that the first frame shows at once. With ``ghost``, the
    multiple-scales approximation from the same state is computed alongside (its frames are the
    translucent ghost); if the engine refuses the model, ``timeline.ghost_message`` says why.
    ``overlay``: another ghost instead (e.g. an exact periodic orbit)."""
    model = timeline.model
    if ghost and overlay is None:
        try:
            overlay, _ = resolve_overlay(model, True, np.asarray(y0, dtype=float))
        except Exception as e:  # the animation goes on without the ghost
            timeline.ghost_message = str(e).splitlines()[0] if str(e) else type(e).__name__
    try:
        run = assemble(
            model, t_end=timeline.t_end, dt=dt, fps=1.0 / dt, y0=y0, method=method, chunk_size=chunk_size,
            overlay=overlay, spec=timeline.spec,
        )  # fmt: skip
        status, message = run.pump().run(run.chunks(), [timeline], stop=lambda: current() != timeline.generation)
        if status is not None:
            timeline.message = message
    finally:
        timeline.close()


def from_arrays(
    model: Model, spec: SceneSpec, t: np.ndarray, y: np.ndarray, generation: int, ghost_q: np.ndarray | None = None
) -> Timeline:
    """A complete timeline from given samples (a replayed recording), with the recorded overlay's
    coordinates ``ghost_q`` as the ghost, pumped like a run."""
    tl = Timeline(model, spec, float(t[-1]) if t.size else 0.0, generation)
    overlay = RecordedOverlay(ghost_q, y.shape[1]) if ghost_q is not None else None
    Pump(model, spec, overlay=overlay).arrays(t, y, [tl])
    tl.close()
    tl.message = "replay"
    tl.y0 = y[0].copy() if len(y) else None
    return tl
