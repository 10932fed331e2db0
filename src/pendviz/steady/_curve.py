"""The response curve's types: branches of steady states with their stability, and special points."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..asymptotics import VALIDITY_LIMIT, ModeLabel


@dataclass
class Branch:
    """One branch: parameter values, modal amplitudes a_j and stability at each point."""

    kind: str
    """``"trivial"``, ``"from linear"``, ``"from branch point"``, ``"from all-solutions seed"`` (a
    branch through a steady state found at a seed value and on no branch before) or ``"isola"``
    (such a branch that closes on itself)."""
    values: np.ndarray
    amplitudes: dict[str, np.ndarray]
    states: np.ndarray
    """(N, 2k) fixed points (p, q of the k modes in declared relations, in that order)."""
    stable: np.ndarray
    """By the eigenvalues."""
    stable_rh: np.ndarray
    """By Routh–Hurwitz."""
    eigenvalues: np.ndarray
    validity: np.ndarray
    """The validity figure ρ of each point (see :meth:`pendviz.asymptotics.Asymptotic.validity`):
    believable where ρ < :data:`pendviz.asymptotics.VALIDITY_LIMIT`."""


@dataclass
class Point:
    kind: str
    """``"fold"`` (saddle-node), ``"hopf"``, ``"pitchfork"`` (two mirror-image branches leave) or
    ``"branch point"`` (any other crossing of branches)."""
    value: float
    amplitudes: dict[str, float]


@dataclass
class ResponseCurve:
    """A frequency- or force-response curve of the slow flow."""

    vary: str
    variables: list[str]
    amplitude_names: list[str]
    branches: list[Branch] = field(default_factory=list)
    points: list[Point] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    """What is incomplete about the curve (a branch cut at its point budget)."""
    modes: list[ModeLabel] = field(default_factory=list)
    """How figures name each amplitude (the papers' a₃ for ψ₃'s mode), in the order of
    ``amplitude_names``."""
    system: Any = field(default=None, repr=False, compare=False)
    """The slow flow's fixed-point system the curve solves (for :meth:`steady_state_at`; not pickled)."""

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "system": None}

    def steady_state_at(self, state: np.ndarray, value: float) -> np.ndarray | None:
        """The steady state (p, q, like a branch's ``states``) at ``value`` that Newton on the slow
        flow reaches from ``state`` (interpolated between two points of a branch, say): the curve's
        own there, not the interpolation's; None without the system or where Newton fails."""
        if self.system is None:
            return None
        from ._continuation import newton

        x = newton(self.system.F, self.system.J, np.asarray(state, dtype=float), float(value))
        return None if x is None or not np.all(np.isfinite(x)) else x

    @property
    def folds(self) -> list[Point]:
        return [p for p in self.points if p.kind == "fold"]

    @property
    def hopf(self) -> list[Point]:
        return [p for p in self.points if p.kind == "hopf"]

    def to_dict(self) -> dict[str, Any]:
        return {
            "branches": [
                {
                    "kind": b.kind,
                    "values": b.values.tolist(),
                    "amplitudes": {k: v.tolist() for k, v in b.amplitudes.items()},
                    "stable": b.stable.tolist(),
                    "stable_routh_hurwitz": b.stable_rh.tolist(),
                    "validity": b.validity.tolist(),
                }
                for b in self.branches
            ],
            "folds": [{"value": p.value, "amplitudes": p.amplitudes} for p in self.folds],
            "hopf": [{"value": p.value, "amplitudes": p.amplitudes} for p in self.hopf],
            "pitchforks": [
                {"value": p.value, "amplitudes": p.amplitudes} for p in self.points if p.kind == "pitchfork"
            ],
            "branch_points": [
                {"value": p.value, "amplitudes": p.amplitudes} for p in self.points if p.kind == "branch point"
            ],
            "validity_limit": VALIDITY_LIMIT,
            "modes": {
                m.amplitude: {"coordinate": m.coordinate, "unit": m.unit, "kinetic_share": m.share, "paper": m.paper}
                for m in self.modes
            },
            "warnings": list(self.warnings),
        }
