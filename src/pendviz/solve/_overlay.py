"""What a run can be paired with: an overlay source gives another motion of the same model on the
run's sample times (the multiple-scales approximation, an exact periodic orbit, a recorded
overlay). It lives here, below every output, so that analyses produce overlays and outputs draw
them without either importing the other."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np


class OverlaySamples(Protocol):
    """The overlay on a chunk's N samples (r = 0 for an overlay without modes).

    Attributes
    ----------
    y : (N, state size) ndarray
        The approximate state in the model's state layout.
    amplitudes : (N, r) ndarray
        Modal amplitudes.
    phases : (N, r) ndarray
        Modal phases, rad.
    """

    @property
    def y(self) -> np.ndarray: ...
    @property
    def amplitudes(self) -> np.ndarray: ...
    @property
    def phases(self) -> np.ndarray: ...


class OverlaySource(Protocol):
    """Anything that gives the overlay on successive chunks of times (ascending, each chunk after
    the previous one) and describes itself for the recording: the asymptotic stream
    (:class:`pendviz.asymptotics.OverlayStream`) and an exact periodic orbit.

    Methods
    -------
    advance(t)
        The :class:`OverlaySamples` at the times ``t`` (N,), model time units.
    describe()
        Plain data stored with the run: at least ``"modes"`` and ``"label"``.
    """

    def advance(self, t: np.ndarray) -> OverlaySamples:
        """The overlay at the times ``t`` (N,), model time units."""
        ...

    def describe(self) -> dict[str, Any]:
        """Plain data stored with the run (``RunInfo.extra["asymptotic"]``): at least ``"modes"``
        (the names of the modal amplitudes, possibly empty) and ``"label"`` (how plots name it)."""
        ...


@dataclass
class Samples:
    """Overlay samples as plain arrays (for sources other than the asymptotic stream).

    Attributes
    ----------
    y : (N, state size) ndarray
        The state in the model's state layout.
    amplitudes : (N, r) ndarray
        Modal amplitudes (r may be 0).
    phases : (N, r) ndarray
        Modal phases, rad.
    """

    y: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
