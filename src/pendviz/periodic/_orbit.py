"""An exact periodic orbit as the ghost of a run: its states on the run's samples, from the orbit's
state at phase 0 and its period (one period integrated once, interpolated at t mod T)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model
from ..solve import Samples, simulate

SAMPLES = 4096
"""Samples of the one integrated period (linear interpolation between them: error ~ (T/4096)²)."""


class OrbitOverlay:
    """The periodic orbit through ``state`` (at t = 0, the excitation's phase 0) of period
    ``period``, for the pump's ``overlay``: ``advance(t)`` gives its states at the times ``t``.

    Parameters
    ----------
    model : Model
        The model at the orbit's parameter values.
    state : (state_size,) array
        The orbit's state at t = 0.
    period : float
        Model time units.
    label : str
        How the overlay names itself.
    """

    def __init__(
        self, model: Model, state: Sequence[float] | np.ndarray, period: float, label: str = "periodic orbit"
    ) -> None:
        y0 = np.asarray(state, dtype=float)
        if y0.size != model.state_size or not np.all(np.isfinite(y0)) or not (np.isfinite(period) and period > 0):
            raise InputError(f"an orbit of {model.id} needs {model.state_size} finite state values and a period > 0")
        run = simulate(model, t_end=float(period), y0=y0, dt=float(period) / SAMPLES, rtol=1e-11, atol=1e-12)
        if not run.success:
            raise InputError(f"the orbit diverged within its period: {run.message}")
        closure = float(np.max(np.abs(run.y[-1] - y0)))
        if closure > 1e-6 * (1.0 + float(np.max(np.abs(y0)))):
            raise InputError(f"the state does not return after one period (by {closure:.3g}): not a periodic orbit")
        self.period = float(period)
        self.label = label
        self._t, self._y = run.t, run.y

    def advance(self, t: np.ndarray) -> Samples:
        tau = np.mod(np.asarray(t, dtype=float), self.period)
        y = np.column_stack([np.interp(tau, self._t, self._y[:, k]) for k in range(self._y.shape[1])])
        none = np.zeros((len(tau), 0))
        return Samples(y, none, none)

    def describe(self) -> dict[str, Any]:
        """The overlay's description stored with a recording (the sinks' ``asymptotic`` record)."""
        return {"kind": "periodic orbit", "label": self.label, "order": None, "modes": [], "period": self.period}


def orbit_from_json(doc: dict[str, Any], branch: int, index: int) -> tuple[dict[str, float], np.ndarray, float, str]:
    """(parameters, state, period, label) of orbit ``index`` of branch ``branch`` of a
    ``pendviz periodic --json`` document.

    Parameters
    ----------
    doc : dict
        A ``pendviz periodic --json`` document (or :meth:`PeriodicCurve.to_dict`).
    branch, index : int
        Which branch, and which orbit along it.

    Returns
    -------
    tuple of (dict, ndarray, float, str)
        The parameters of the orbit, its state at phase 0, its period (model time units) and a
        label naming it; :class:`InputError` for an index out of range.
    """
    try:
        b = doc["branches"][branch]
        value = float(b["values"][index])
        state = np.array(b["state"][index], dtype=float)
        period = float(b["period"][index])
        parameters = {**doc["parameters"], doc["vary"]: value}
        stable = "stable" if b["stable"][index] else "unstable"
    except (KeyError, IndexError, TypeError, ValueError):
        count = len(doc.get("branches", [])) if isinstance(doc, dict) else 0
        raise InputError(
            f"orbit {branch}:{index} is not in the document ({count} branch(es)); allowed: BRANCH:INDEX of its branches"
        ) from None
    label = f"periodic orbit, {stable}, {doc['vary']} = {value:.6g}"
    return parameters, state, period, label
