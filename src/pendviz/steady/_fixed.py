"""Every steady state of a slow flow at its analysed parameter values: all real fixed points of
the Cartesian modulation equations (the roots of a polynomial system, by homotopy), each with its
amplitudes and stability."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..asymptotics import Asymptotic
from ._homotopy import MAX_PATHS
from ._seeds import steady_states
from ._stability import stability
from ._systems import SlowFlowSystem


@dataclass(frozen=True)
class FixedPoint:
    """One steady state of the slow flow.

    Attributes
    ----------
    amplitudes : dict of str to float
        Modal amplitude a_j of every mode (units of its dominant coordinate).
    state : (2k,) ndarray
        The Cartesian variables (p, q of the modes in declared relations).
    stable : bool
        Every eigenvalue of the slow flow's Jacobian has a negative real part.
    eigenvalues : complex ndarray
        Of that Jacobian, 1/model time unit.
    validity : float
        The validity figure ρ there (believable below ``VALIDITY_LIMIT``).
    """

    amplitudes: dict[str, float]
    state: np.ndarray
    stable: bool
    eigenvalues: np.ndarray
    validity: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "amplitudes": self.amplitudes,
            "state": self.state.tolist(),
            "stable": self.stable,
            "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues],
            "validity": self.validity,
        }


def fixed_points(result: Asymptotic, *, max_paths: int = MAX_PATHS) -> list[FixedPoint]:
    """Every real steady state of ``result``'s Cartesian slow flow, largest amplitude first
    (phase-shifted copies of one response, as the k of a 1/k subharmonic, listed once).

    Raises :class:`InputError` when the homotopy needs more than ``max_paths`` paths (see
    :data:`pendviz.steady.MAX_PATHS`).

    Parameters
    ----------
    result : Asymptotic
        A multiple-scales solution with at least one resonance.
    max_paths : int
        Budget of homotopy paths.

    Returns
    -------
    list of FixedPoint
        Each steady state's modal amplitudes, Cartesian state, stability, eigenvalues and
        validity figure.
    """
    sys = SlowFlowSystem(result, None)
    (states,), _ = steady_states(sys, np.zeros(1), max_paths)
    out: list[FixedPoint] = []
    for x in states:
        amps = sys.amplitudes(x)[0]
        if any(np.abs(amps - np.array(list(p.amplitudes.values()))).max() < 1e-7 * (1 + amps.max()) for p in out):
            continue
        s = stability(sys.J(x, 0.0))
        rho = float(result.validity(amps / 2)[0])
        out.append(FixedPoint(dict(zip(sys.amplitude_names, amps.tolist())), x, s.stable_eigen, s.eigenvalues, rho))
    return sorted(out, key=lambda p: -max(p.amplitudes.values(), default=0.0))
