"""The one result type of pendviz: a trajectory of a model's state on a time grid."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

SUCCESS = 0
"""Status: the run reached ``t_end``."""
FAILED = -1
"""Status: the run stopped early (solver failure, step size underflow or a non-finite state)."""
INTERRUPTED = 2
"""Status: the run was interrupted (Ctrl-C, SIGTERM) and holds everything computed so far."""


@dataclass(frozen=True)
class Trajectory:
    """Samples of a model's motion.

    Attributes
    ----------
    t : (N,) ndarray
        Times, in the model's time unit (s, or dimensionless τ).
    y : (N, state_size) ndarray
        States, ordered as ``names``.
    q, qd : (N, n) ndarray
        The coordinates, ordered as ``coordinates``, and their rates (for a massless junction,
        computed from the state).
    names, coordinates : tuple of str
        State names and coordinate names.
    model_id : str
    parameters : dict of str to float
        The run's parameter values.
    status : int
        :data:`SUCCESS`, :data:`FAILED` or :data:`INTERRUPTED`.
    message : str
        What happened, naming the time where the run stopped early.
    nfev : int
        Right-hand-side evaluations.
    method : str
        The integration method.
    settings : dict
        The solver's settings (rtol, atol, dt, ...).
    extra : dict
        Anything else the producer knows (see below).
    time_unit : str
    units : tuple of str
    """

    t: np.ndarray
    y: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    names: tuple[str, ...]
    coordinates: tuple[str, ...]
    model_id: str
    parameters: dict[str, float]
    status: int = SUCCESS
    message: str = ""
    nfev: int = 0
    method: str = ""
    settings: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)
    """Anything else a producer knows (a replay: the file, pivot path, whether it was recovered)."""
    time_unit: str = ""
    """``"s"`` or ``"dimensionless"`` (τ); empty where unknown."""
    units: tuple[str, ...] = ()
    """Each coordinate's unit (``"rad"``, ``"m"``, ``"dimensionless"``...); empty where unknown."""

    @property
    def success(self) -> bool:
        return self.status == SUCCESS

    def __len__(self) -> int:
        return int(self.t.shape[0])


@dataclass(frozen=True)
class Chunk:
    """A piece of a run.

    Attributes
    ----------
    t : (N,) ndarray
        Sample times, model time units.
    y : (N, state_size) ndarray
    nfev : int
        Right-hand-side evaluations for these samples.
    status : int or None
        Set on the last chunk only (SUCCESS, FAILED or INTERRUPTED).
    message : str
        Set on the last chunk only.
    model : Model or None
        On the first chunk after the run's parameters changed (a live stream re-tuned: the run goes
        on from its last sample with that model).
    """

    t: np.ndarray
    y: np.ndarray
    nfev: int
    status: int | None = None
    message: str = ""
    model: Any = None
