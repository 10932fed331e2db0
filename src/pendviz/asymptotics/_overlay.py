"""The approximate solution produced chunk by chunk alongside a numerical run (for recordings and
the viewer), and the running accuracy tally of overlay against run."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._result import Asymptotic


@dataclass(frozen=True)
class OverlayChunk:
    """The approximate motion on a chunk's grid.

    Attributes
    ----------
    y
        states (N, state size) in the model's layout (coordinates, then rates or reduced rates).
    amplitudes
        a_j(t) (N, r), the modal amplitudes.
    phases
        β_j(t) (N, r), rad, wrapped to (−π, π].
    """

    y: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray


class OverlayStream:
    """Integrates the slow flow across successive grids, continuing from the last amplitudes:
    the asymptotic :class:`~pendviz.solve.OverlaySource`.

    Parameters
    ----------
    result : Asymptotic
        The multiple-scales result whose slow flow and reconstruction are used.
    y0 : (state size,) array_like
        The run's initial state; the overlay's amplitudes and phases are matched to it at ``t0``.
    t0 : float
        The time of ``y0`` (model time unit).

    Attributes
    ----------
    worst_validity : float
        The largest validity figure ρ met so far (see :meth:`Asymptotic.validity`).
    """

    def __init__(self, result: Asymptotic, y0: Sequence[float] | np.ndarray, t0: float = 0.0):
        self.result = result
        rec = result.reconstruction
        eta0, rate0 = result.modal_state(y0, float(t0))
        self._A = rec.match(float(t0), eta0, rate0)
        self._t = float(t0)
        self.n = result.model.n
        self.worst_validity = 0.0

    def advance(self, t: np.ndarray) -> OverlayChunk:
        t = np.asarray(t, dtype=float)
        rec = self.result.reconstruction
        grid = t if t.size and t[0] == self._t else np.concatenate([[self._t], t])
        A = rec.integrate(grid, self._A) if grid.size > 1 else np.array([self._A])
        if grid is not t:
            A = A[1:]
        if t.size:
            self._A, self._t = A[-1], float(t[-1])
        y, _, _ = self.result.states(t, A)
        if len(A):
            rho = self.result.validity(A)
            self.worst_validity = max(self.worst_validity, float(np.nanmax(rho, initial=0.0)))
        return OverlayChunk(y, 2 * np.abs(A), np.angle(A))

    def describe(self) -> dict[str, Any]:
        """The analysis behind the overlay, stored with a recording (``RunInfo.extra["asymptotic"]``):
        order, resonances, ordering, modes with their linear frequencies (rad per model time
        unit), the analysis's warnings."""
        result = self.result
        return {
            "order": result.order,
            "resonances": [r.relation for r in result.used],
            "ordering": result.ordering,
            "modes": list(result.mode_names),
            "frequencies": [float(w) for w in result.frequencies],
            "warnings": list(result.warnings),
        }


OVERLAY_TOLERANCE = 0.2
"""The overlay accuracy report warns when the overlay misses the run by more than this fraction of
a coordinate's half-range."""


@dataclass
class ErrorTally:
    """RMS and max error of the overlay's coordinates against the run's, accumulated over chunks
    (the :class:`~pendviz.record.ErrorCounter` of the asymptotic overlay). Arrays are empty
    before the first chunk.

    Attributes
    ----------
    coordinates : tuple of str
        The coordinates' names (n of them).
    count : int
        Samples counted so far.
    sq : (n,) ndarray
        Sum of the squared errors.
    worst : (n,) ndarray
        The largest absolute error.
    low, high : (n,) ndarray
        The run's smallest and largest value of each coordinate (its range scales the error).
    """

    coordinates: tuple[str, ...]
    count: int = 0
    sq: np.ndarray = field(default_factory=lambda: np.zeros(0))
    worst: np.ndarray = field(default_factory=lambda: np.zeros(0))
    low: np.ndarray = field(default_factory=lambda: np.zeros(0))
    high: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def add(self, q_run: np.ndarray, q_overlay: np.ndarray) -> np.ndarray:
        err = q_overlay - q_run
        if not self.sq.size:
            self.sq = np.zeros(err.shape[1])
            self.worst = np.zeros(err.shape[1])
            self.low = np.full(err.shape[1], np.inf)
            self.high = np.full(err.shape[1], -np.inf)
        if len(q_run):
            self.low = np.minimum(self.low, q_run.min(axis=0))
            self.high = np.maximum(self.high, q_run.max(axis=0))
        ok = np.all(np.isfinite(err), axis=1)
        e = err[ok]
        self.sq += (e**2).sum(axis=0)
        self.count += int(ok.sum())
        if e.size:
            self.worst = np.maximum(self.worst, np.abs(e).max(axis=0))
        return err

    def report(self) -> dict[str, dict[str, float]]:
        if not self.count:
            return {}
        rms = np.sqrt(self.sq / self.count)
        amplitude = (self.high - self.low) / 2
        return {
            c: {
                "rms": float(r),
                "max": float(m),
                "amplitude": float(a),
                "relative_max": float(m / a) if a > 0 else float("nan"),
            }
            for c, r, m, a in zip(self.coordinates, rms, self.worst, amplitude)
        }

    def text(self) -> str:
        rep = self.report()
        return "asymptotic overlay vs numerical run: " + ", ".join(
            f"{c} rms {v['rms']:.3g} max {v['max']:.3g}" for c, v in rep.items()
        )
