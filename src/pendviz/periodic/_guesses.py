"""The first guesses of a periodic curve's orbits: states reached by simulation at the range's
ends, and states of the multiple-scales motion along every branch of its response curve."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model
from ..solve import simulate
from ._shooting import Flow

PHASES = 8
"""Phases tried per asymptotic amplitude when seeding (the orbit's phase is not in the slow flow's
amplitude)."""

SEED_RTOL = 1e-7
"""Relative tolerance of the simulated seeds' transients: a seed is only the corrector's first
guess, which it takes to the orbit to 1e-10 (trbp's two transients of 300 periods: 13 ms at
1e-9, 8 ms at 1e-7, their ends 5e-7 apart)."""


def simulated_guesses(
    model: Model, vary: str, ends: tuple[float, float], multiple: int, transient: float
) -> list[tuple[np.ndarray, float, str, int]]:
    """The state at phase 0 after ``transient`` forcing periods from the default initial state,
    at each end of the range."""
    out = []
    for value in ends:
        m = model.with_parameters(**{vary: value})
        T = Flow.at(m, multiple, 2).T
        periods = max(1, int(transient / multiple))
        run = simulate(m, t_end=periods * T, dt=T, rtol=SEED_RTOL, atol=1e-10)
        if run.success and np.all(np.isfinite(run.y[-1])):
            out.append((run.y[-1].copy(), value, "simulation", -1 - len(out)))
    return out


def asymptotic_guesses(
    model: Model, vary: str, values: np.ndarray, resonances: str | Sequence[str], order: int, warnings: list[str]
) -> tuple[list[tuple[np.ndarray, float, str, int]], tuple[Any, Any] | None]:
    """Orbits guessed from the multiple-scales response curve: at a few points of each branch,
    the reconstructed motion's state at t = 0 (the excitation's phase 0), then as fallbacks the
    modal amplitudes at :data:`PHASES` common phases (the Newton corrections find the exact
    orbits; a group stops at its first guess that converges)."""
    from ..asymptotics import asymptotic
    from ..steady import analysed_in_range, frequency_response

    try:
        res = asymptotic(analysed_in_range(model, vary, values), resonances=resonances, order=order)
        curve = frequency_response(res, vary, values, points=min(len(values), 200))
    except (InputError, ValueError, np.linalg.LinAlgError) as e:
        warnings.append(f"no asymptotic seeds: {str(e).splitlines()[0]}")
        return [], None
    if model.massless_junction:
        warnings.append("no asymptotic seeds: the state of a massless junction is not reconstructed here")
        return [], (res, curve)
    out = []
    group = 0
    modes = modes_of(curve.variables)
    w, n = np.asarray(res.frequencies, dtype=float), model.state_size
    for branch in curve.branches:
        for k in np.linspace(0, len(branch.values) - 1, min(5, len(branch.values))).astype(int):
            a = np.array([branch.amplitudes[name][k] for name in curve.amplitude_names])
            if not np.any(a > 0):
                continue
            y = _reconstructed(res, modes, branch.states[k], len(curve.amplitude_names))
            if y is not None:
                out.append((y[:n], float(branch.values[k]), "asymptotic", group))
            for theta in np.linspace(0, 2 * np.pi, PHASES, endpoint=False):
                eta = a[: len(w)] * np.cos(theta)
                rate = -a[: len(w)] * w * np.sin(theta)
                q = res.q0 + res.modes @ eta
                y = np.concatenate([q, res.modes @ rate])[:n]
                out.append((y, float(branch.values[k]), "asymptotic", group))
            group += 1
    return out, (res, curve)


def modes_of(variables: Sequence[str]) -> list[int]:
    """The mode index of each Cartesian variable ``p<j>`` / ``q<j>`` of a response curve (the p's
    first, then the q's, of the same modes)."""
    return [int(v[1:]) - 1 for v in variables[: len(variables) // 2]]


def _reconstructed(res: Any, modes: list[int], x: np.ndarray, r: int) -> np.ndarray | None:
    """The state at t = 0 of the multiple-scales motion at the steady state ``x`` = (p, q) of
    ``modes`` (the others at rest): A_j(0) = (p_j − i q_j)/2 in the reconstruction; None where it is
    not finite."""
    k = len(modes)
    A = np.zeros((1, r), dtype=complex)
    A[0, modes] = (x[:k] - 1j * x[k:]) / 2
    with np.errstate(all="ignore"):
        y = res.states(np.zeros(1), A)[0][0]
    return y if np.isfinite(y).all() else None
