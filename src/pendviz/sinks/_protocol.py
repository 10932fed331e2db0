"""What every sink receives: the run's description, then pieces of the run with their scene frames."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from ..scene import Extent, Frames, SceneSpec


@dataclass(frozen=True)
class RunInfo:
    """Plain data describing a recorded run (stored in every file).

    Attributes
    ----------
    model_id, title : str
        The model's id and title.
    parameters : dict of str to float
        The run's parameter values.
    state_names, coordinates, excitations : tuple of str
        The state's names (coordinates then rates), the coordinates' and the loads' names.
    initial_state : tuple of float
        The state at the run's start, ordered as ``state_names``.
    solver : dict
        The solver's method and settings (rtol, atol, dt, ...).
    time_unit : str
        ``"s"`` or ``"dimensionless"``.
    version : str
        The pendviz version that recorded it.
    display_every : int
        Springs, trails and arrows are drawn every this many samples.
    extra : dict
        Anything else the run carries (the overlay's description under ``"asymptotic"``, ...).
    """

    model_id: str
    title: str
    parameters: dict[str, float]
    state_names: tuple[str, ...]
    coordinates: tuple[str, ...]
    excitations: tuple[str, ...]
    initial_state: tuple[float, ...]
    solver: dict[str, Any]
    time_unit: str
    version: str
    display_every: int = 1
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Piece:
    """A piece of the run: N samples with their state, energy, excitation values and geometry.

    Attributes
    ----------
    step0 : int
        Global index of the first sample.
    t : (N,) ndarray
        Times (model time unit).
    y : (N, state size) ndarray
        States, ordered as ``RunInfo.state_names``.
    qd : (N, n) ndarray
        The coordinates' rates.
    energy : (N,) ndarray
        Kinetic plus potential energy (model energy unit).
    excitations : (N, E) ndarray
        Each load's value.
    frames : Frames
        The scene's poses at the samples.
    display : (D,) ndarray of int
        Indices (into this piece) of the samples at the display rate.
    trail : dict of int to (K, 3) ndarray
        Display samples (indices into this piece) at which the trail of the last body and the
        excitation arrows are re-drawn (at most ``TRAIL_RATE`` per model time unit), with the trail
        body's positions from the previous such sample to this one, both included (one position
        at the run's first).
    overlay : OverlayPiece or None
        The asymptotic overlay, when the run has one (``RunInfo.extra["asymptotic"]`` describes it).
    extent : Extent or None
        The box the machine has filled from the run's start to this piece's last sample (world
        coordinates; None before any): the sinks frame their 3D views on the last piece's.
    """

    step0: int
    t: np.ndarray
    y: np.ndarray
    qd: np.ndarray
    energy: np.ndarray
    excitations: np.ndarray
    frames: Frames
    display: np.ndarray
    trail: dict[int, np.ndarray]
    overlay: OverlayPiece | None = None
    extent: Extent | None = None


@dataclass(frozen=True)
class OverlayPiece:
    """The asymptotic overlay on a piece's samples: the approximate state, the modal amplitudes
    and phases, the ghost bodies' poses and the error against the numerical coordinates.

    Attributes
    ----------
    y : (N, state size) ndarray
        The approximate state in the model's state layout.
    amplitudes : (N, r) ndarray
        Modal amplitudes (r = 0 for an overlay without modes).
    phases : (N, r) ndarray
        Modal phases, rad.
    body_pos : (B, N, 3) ndarray
        The ghost bodies' origins in the plane frame.
    body_quat : (B, N, 4) ndarray
        Their orientations (x, y, z, w).
    error : (N, n) ndarray
        Overlay minus run, per coordinate.
    """

    y: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    body_pos: np.ndarray
    body_quat: np.ndarray
    error: np.ndarray


class Sink(Protocol):
    """A destination of recorded runs (Rerun file, MCAP file, viewer), called in this order:
    ``begin`` once, then ``write``, ``event`` and ``annotate`` as the run goes, ``close`` once.

    Methods
    -------
    begin(spec, info)
        The scene (:class:`~pendviz.scene.SceneSpec`) and the run's :class:`RunInfo`.
    write(piece)
        One :class:`Piece` of the run.
    event(t, level, text)
        A message at model time ``t`` (``level`` "info", "warning" or "error").
    annotate(name, data)
        A named plain-data record about the run.
    unsynced()
        Bytes given since the last ``sync`` that may not be in the file yet.
    sync()
        Returns once the file holds what was written.
    close()
        Finishes the file (or the stream); a failure raises :class:`WriteFailed`.
    """

    def begin(self, spec: SceneSpec, info: RunInfo) -> None: ...

    def write(self, piece: Piece) -> None: ...

    def event(self, t: float, level: str, text: str) -> None: ...

    def annotate(self, name: str, data: dict[str, Any]) -> None:
        """Store a named plain-data record about the run (e.g. the overlay's accuracy)."""

    def unsynced(self) -> int:
        """An upper bound of the bytes this sink was given since its last ``sync`` that may not be
        in its file yet (0 for a sink without a file)."""
        ...

    def sync(self) -> None:
        """Return once what was written so far is in the file (a file sink), so that the file's
        size on disk counts all of it: the room left is judged on it."""

    def close(self) -> None: ...


LAG_FACTOR = 4
"""A Rerun file grows by at most this many times a piece's :func:`drawn_bytes` (measured: 0.5–1.14
over the seven seed models at 1/30 and 1/300 s, with and without an overlay)."""


def drawn_bytes(piece: Piece, coil_points: int) -> int:
    """The bytes of ``piece``'s arrays and of the coils and segments drawn at its display samples
    (``coil_points`` points each, over all springs and dampers), as float64: what a file sink
    encodes from it before compression."""
    f, ov = piece.frames, piece.overlay
    arrays = [piece.t, piece.y, piece.qd, piece.energy, piece.excitations, f.plane_quat, f.body_pos, f.body_quat]
    arrays += [f.load_origin, f.load_vector, *f.points.values(), *piece.trail.values()]
    if ov is not None:
        arrays += [ov.y, ov.amplitudes, ov.phases, ov.body_pos, ov.body_quat, ov.error]
    return sum(a.nbytes for a in arrays) + piece.display.size * coil_points * 3 * 8


def time_ns(t: np.ndarray) -> np.ndarray:
    """Model time → integer nanoseconds (one model time unit = 1 s), rounded to nearest.

    Parameters
    ----------
    t : ndarray
        Model times.

    Returns
    -------
    ndarray of int64
        Nanoseconds.
    """
    return np.rint(np.asarray(t, dtype=float) * 1e9).astype(np.int64)


TRAIL_SECONDS = 3.0
"""How long a trail segment stays drawn (model time units, 1 unit = 1 s): the MCAP entities'
lifetime and the rerun trail entity's visible time range."""


def trail_segments(piece: Piece) -> list[tuple[int, np.ndarray]]:
    """The trail segments to draw: each trail frame k of ``piece`` (ascending) with the trail
    body's positions since the previous trail frame, where it moved. Each output keeps the recent
    ones on screen (MCAP: a lifetime; rerun: a visible time range)."""
    return [(k, seg) for k, seg in sorted(piece.trail.items()) if len(seg) > 1]


def merge_pieces(pieces: list[Piece]) -> Piece:
    """Consecutive pieces of one run as one (the samples, frames, display and trail samples and
    overlay joined; the extent the last one's): a file sink writes fewer, larger chunks.

    Parameters
    ----------
    pieces : list of Piece
        Consecutive pieces.

    Returns
    -------
    Piece
        One piece holding them all.
    """
    if len(pieces) == 1:
        return pieces[0]
    offsets = np.cumsum([0] + [p.t.size for p in pieces[:-1]])
    f = [p.frames for p in pieces]

    def cat(arrays: list[np.ndarray], axis: int = 0) -> np.ndarray:
        return np.concatenate(arrays, axis=axis)

    frames = type(f[0])(
        cat([x.t for x in f]),
        cat([x.plane_quat for x in f]),
        {k: cat([x.points[k] for x in f]) for k in f[0].points},
        cat([x.body_pos for x in f], 1),
        cat([x.body_quat for x in f], 1),
        cat([x.load_origin for x in f], 1),
        cat([x.load_vector for x in f], 1),
    )
    overlay = None
    if all(p.overlay is not None for p in pieces):
        ov = [p.overlay for p in pieces if p.overlay is not None]
        overlay = OverlayPiece(
            cat([o.y for o in ov]), cat([o.amplitudes for o in ov]), cat([o.phases for o in ov]),
            cat([o.body_pos for o in ov], 1), cat([o.body_quat for o in ov], 1), cat([o.error for o in ov]),
        )  # fmt: skip
    return Piece(
        pieces[0].step0,
        cat([p.t for p in pieces]),
        cat([p.y for p in pieces]),
        cat([p.qd for p in pieces]),
        cat([p.energy for p in pieces]),
        cat([p.excitations for p in pieces]),
        frames,
        cat([p.display + o for p, o in zip(pieces, offsets)]).astype(pieces[0].display.dtype),
        {int(k + o): seg for p, o in zip(pieces, offsets) for k, seg in p.trail.items()},
        overlay,
        pieces[-1].extent,
    )
