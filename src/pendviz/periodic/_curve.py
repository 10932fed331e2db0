"""The periodic curve's types and its files: branches of exact periodic orbits with their
Floquet multipliers, the bifurcations between them, saved as a versioned JSON document (or a CSV
table) that loads back."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import load_document, save_document
from ._branch import OrbitPoint
from ._detect import Bifurcation

PERIODIC_SCHEMA = "pendviz.periodic-curve/1"
"""The JSON document's ``"schema"`` (a file without one is the same layout, written before it was
versioned)."""


@dataclass
class PeriodicBranch:
    """One continued branch of periodic orbits.

    Attributes
    ----------
    kind : str
        Where it was seeded: "simulation", "asymptotic", or "period-doubled" (leaving a period doubling).
    multiple : int
        Its period in forcing periods (2 after a period doubling).
    points : list of OrbitPoint
        The orbits, in the order of the continuation.
    amplitudes : dict of str to (N,) ndarray
        Per coordinate, half the peak-to-peak excursion over each orbit (the coordinate's unit).
    """

    kind: str
    multiple: int
    points: list[OrbitPoint]
    amplitudes: dict[str, np.ndarray]
    """Per coordinate, half the peak-to-peak excursion over the orbit."""

    @property
    def values(self) -> np.ndarray:
        return np.array([p.value for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([p.stable for p in self.points])

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "multiple": self.multiple,
            "values": self.values.tolist(),
            "period": [p.period for p in self.points],
            "state": [p.state.tolist() for p in self.points],
            "amplitudes": {k: v.tolist() for k, v in self.amplitudes.items()},
            "multipliers": [[[float(m.real), float(m.imag)] for m in p.multipliers] for p in self.points],
            "stable": self.stable.tolist(),
            "decay_rate": [p.decay_rate for p in self.points],
            "neutral": [p.neutral for p in self.points],
        }


@dataclass
class PeriodicCurve:
    """Periodic orbits of the full equations of ``model_id`` against ``vary``
    (:func:`pendviz.periodic.periodic`); ``save``/``load`` as JSON (or CSV by suffix).

    Attributes
    ----------
    model_id, vary : str
    branches : list of PeriodicBranch
    bifurcations : list of Bifurcation
        Folds, period doublings, Neimark–Sacker and branch points located on the branches.
    warnings : list of str
        What is incomplete (a branch cut at its budget, a seed that did not converge).
    segments : int
    steps : int
    reference : (Asymptotic, ResponseCurve) or None
    parameters : dict of str to float
    comparison : dict or None
    """

    model_id: str
    vary: str
    branches: list[PeriodicBranch] = field(default_factory=list)
    bifurcations: list[Bifurcation] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    segments: int = 1
    """Shooting segments per period (1: single shooting)."""
    steps: int = 0
    """DOP853 steps per forcing period of the shooting (refined until y(T) changes < 1e-11)."""
    reference: tuple[Any, Any] | None = None
    """(Asymptotic, ResponseCurve): the multiple-scales analysis and its curve over the same range,
    when the asymptotic seeds were made."""
    parameters: dict[str, float] = field(default_factory=dict)
    """The model's parameter values (the varied one at the model's own value)."""
    comparison: dict[str, Any] | None = None
    """The asymptotic-vs-exact report as plain data (:meth:`Comparison.to_dict`), once made or
    loaded."""

    def folds(self) -> list[Bifurcation]:
        return [b for b in self.bifurcations if b.kind == "fold"]

    def to_dict(self) -> dict[str, Any]:
        """The curve as the file's document (schema :data:`PERIODIC_SCHEMA`): every branch's
        orbits (value, period, state at the excitation's phase 0, amplitudes, multipliers as
        [re, im], stability), the bifurcations, the parameter values, the comparison if made."""
        doc = {
            "schema": PERIODIC_SCHEMA,
            "model": self.model_id,
            "vary": self.vary,
            "steps_per_period": self.steps,
            "segments": self.segments,
            "branches": [b.to_dict() for b in self.branches],
            "bifurcations": [b.to_dict() for b in self.bifurcations],
            "warnings": list(self.warnings),
            "parameters": dict(self.parameters),
        }
        if self.comparison is not None:
            doc["comparison"] = self.comparison
        return doc

    def csv(self) -> str:
        """One row per orbit: branch, multiple, value, period, stable, the amplitudes, the decay rate."""
        names = list(self.branches[0].amplitudes) if self.branches else []
        lines = ["branch,multiple,value,period,stable," + ",".join(names) + ",decay_rate"]
        for i, b in enumerate(self.branches):
            for k, p in enumerate(b.points):
                amps = ",".join(repr(float(b.amplitudes[n][k])) for n in names)
                lines.append(f"{i},{b.multiple},{p.value!r},{p.period!r},{int(p.stable)},{amps},{p.decay_rate!r}")
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path) -> Path:
        """Write the curve by ``path``'s suffix, atomically: ``.json`` the :meth:`to_dict`
        document (loads back with :meth:`load`; ``pendviz record --orbit FILE:B:K`` animates any
        of its orbits), ``.csv`` the :meth:`csv` table. Returns the path."""
        return save_document(path, self.to_dict, self.csv)

    @classmethod
    def load(cls, path: str | Path) -> PeriodicCurve:
        """A curve saved by :meth:`save` (or ``pendviz periodic --json``): its orbits, multipliers
        and bifurcations (the branches' tangents are not stored: zeros)."""
        doc = load_document(path, PERIODIC_SCHEMA, "branches")
        try:
            curve = cls(
                doc["model"], doc["vary"], warnings=list(doc.get("warnings", [])),
                segments=int(doc.get("segments", 1)), steps=int(doc.get("steps_per_period", 0)),
                parameters=dict(doc.get("parameters", {})), comparison=doc.get("comparison"),
            )  # fmt: skip
            for b in doc["branches"]:
                points = []
                for k, value in enumerate(b["values"]):
                    state = np.asarray(b["state"][k], dtype=float)
                    mult = np.asarray(b["multipliers"][k], dtype=float).reshape(-1, 2)
                    multipliers = mult[:, 0] + 1j * mult[:, 1]
                    points.append(
                        OrbitPoint(float(value), state, float(b["period"][k]), multipliers, np.zeros(state.size + 1))
                    )
                amplitudes = {c: np.asarray(v, dtype=float) for c, v in b["amplitudes"].items()}
                curve.branches.append(PeriodicBranch(b["kind"], int(b["multiple"]), points, amplitudes))
            for p in doc.get("bifurcations", []):
                curve.bifurcations.append(
                    Bifurcation(
                        p["kind"], float(p["value"]), int(p["branch"]), np.asarray(p["state"], dtype=float), np.zeros(0)
                    )
                )
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise InputError(f"{path}: not a periodic curve ({type(e).__name__}: {e})") from None
        return curve
