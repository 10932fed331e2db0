"""The response curve's types: branches of steady states with their stability, and special points."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..asymptotics import VALIDITY_LIMIT, ModeLabel
from ..errors import InputError
from ..files import load_document, save_document

NEUTRAL = 1e-10
"""Relative to the spectral radius, the slowest eigenvalue's real part below which a steady state is
neutral (the tolerance the stability tests use: such a point is not called stable)."""

RESPONSE_SCHEMA = "pendviz.response-curve/1"
"""The JSON document's ``"schema"``: its name and version (a file without one is the same layout,
written before it was versioned)."""


@dataclass
class Branch:
    """One branch of steady states of the slow flow.

    Attributes
    ----------
    kind : str
    values : (N,) ndarray
        The varied parameter, in its unit.
    amplitudes : dict of str to (N,) ndarray
        Each mode's amplitude a_j (the unit of its dominant coordinate).
    states : (N, 2k) ndarray
    stable, stable_rh : (N,) bool ndarray
        By the eigenvalues; by Routh–Hurwitz.
    eigenvalues : (N, 2k) complex ndarray
        Of the slow flow's Jacobian, 1/model time unit.
    validity : (N,) ndarray
    """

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

    @property
    def decay_rate(self) -> np.ndarray:
        """(N,) −max Re λ of the slow flow's eigenvalues at each point (1/model time unit): how
        fast a perturbed stable state returns (e-folding time 1/decay_rate); negative where
        unstable, NaN where the eigenvalues are not known."""
        eig = np.asarray(self.eigenvalues)
        if eig.ndim != 2 or eig.shape[1] == 0:
            return np.full(len(self.values), np.nan)
        return -np.real(eig).max(axis=1)

    @property
    def neutral(self) -> np.ndarray:
        """(N,) points whose slowest eigenvalue's real part is indistinguishable from zero (within
        :data:`NEUTRAL` of the spectral radius): neither stable nor unstable to this precision."""
        eig = np.asarray(self.eigenvalues)
        if eig.ndim != 2 or eig.shape[1] == 0:
            return np.zeros(len(self.values), dtype=bool)
        radius = np.abs(eig).max(axis=1)
        return np.abs(np.real(eig).max(axis=1)) <= NEUTRAL * np.where(radius > 0, radius, 1.0)


@dataclass
class Point:
    """A special point of a response curve.

    Attributes
    ----------
    kind : str
    value : float
        The varied parameter there, in its unit.
    amplitudes : dict of str to float
        Each mode's amplitude a_j there.
    """

    kind: str
    """``"fold"`` (saddle-node), ``"hopf"``, ``"pitchfork"`` (two mirror-image branches leave) or
    ``"branch point"`` (any other crossing of branches)."""
    value: float
    amplitudes: dict[str, float]


@dataclass
class ResponseCurve:
    """A frequency- or force-response curve of the slow flow
    (:func:`pendviz.steady.frequency_response`); ``save``/``load`` as JSON (or CSV by suffix).

    Attributes
    ----------
    vary : str
    variables : list of str
        The slow flow's Cartesian variables.
    amplitude_names : list of str
        ``a1``, ``a2``, ... in mode order.
    branches : list of Branch
    points : list of Point
        Folds, Hopf, pitchfork and branch points.
    warnings : list of str
    modes : list of ModeLabel
    system : object
    model_id : str
    parameters : dict of str to float
    mode_names, resonances : list of str
    """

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
    model_id: str = ""
    parameters: dict[str, float] = field(default_factory=dict)
    """The model's parameter values the analysis was made at."""
    mode_names: list[str] = field(default_factory=list)
    """The analysis's modes (their dominant coordinates), in amplitude order."""
    resonances: list[str] = field(default_factory=list)
    """The resonance relations the analysis treats."""

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "system": None}

    def steady_state_at(self, state: np.ndarray, value: float) -> np.ndarray | None:
        """The steady state (p, q, like a branch's ``states``) at ``value`` that Newton on the slow
        flow reaches from ``state`` (interpolated between two points of a branch, say): the curve's
        own there, not the interpolation's; None without the system or where Newton fails."""
        if self.system is None:
            return None
        from ..continuation import newton

        x = newton(self.system.F, self.system.J, np.asarray(state, dtype=float), float(value))
        return None if x is None or not np.all(np.isfinite(x)) else x

    @property
    def folds(self) -> list[Point]:
        return [p for p in self.points if p.kind == "fold"]

    @property
    def hopf(self) -> list[Point]:
        return [p for p in self.points if p.kind == "hopf"]

    def to_dict(self) -> dict[str, Any]:
        """The curve as plain data (the ``"asymptotic"`` part of :meth:`document`): every branch
        with its values, amplitudes, fixed points (``states``), stability by both tests,
        eigenvalues ([re, im] pairs), the slowest decay rate (``decay_rate``, 1/model time unit;
        NaN as null) with the ``neutral`` points, and validity; the special points; the modes'
        labels."""
        return {
            "vary": self.vary,
            "variables": list(self.variables),
            "amplitude_names": list(self.amplitude_names),
            "branches": [
                {
                    "kind": b.kind,
                    "values": b.values.tolist(),
                    "amplitudes": {k: v.tolist() for k, v in b.amplitudes.items()},
                    "stable": b.stable.tolist(),
                    "stable_routh_hurwitz": b.stable_rh.tolist(),
                    "validity": b.validity.tolist(),
                    "decay_rate": b.decay_rate.tolist(),
                    "neutral": b.neutral.tolist(),
                    "states": np.asarray(b.states, dtype=float).tolist(),
                    "eigenvalues": np.stack([np.real(b.eigenvalues), np.imag(b.eigenvalues)], axis=-1).tolist(),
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
                m.amplitude: {
                    "coordinate": m.coordinate, "unit": m.unit, "kinetic_share": m.share, "paper": m.paper,
                    "symbol": m.symbol,
                }
                for m in self.modes
            },
            "warnings": list(self.warnings),
        }  # fmt: skip

    def document(self, numerical: Any = None) -> dict[str, Any]:
        """The file's document (schema :data:`RESPONSE_SCHEMA`): the model, the varied parameter,
        the parameter values, the modes and resonances, the curve (``"asymptotic"``) and, given
        the up and down :class:`~pendviz.steady.Sweep` s, the numerical sweeps (``"numerical"``)."""
        doc: dict[str, Any] = {
            "schema": RESPONSE_SCHEMA,
            "model": self.model_id,
            "vary": self.vary,
            "parameters": dict(self.parameters),
            "mode_names": list(self.mode_names),
            "resonances": list(self.resonances),
            "asymptotic": self.to_dict(),
        }
        if numerical is not None:
            doc["numerical"] = {
                s.direction: {
                    "values": s.values.tolist(),
                    "amplitudes": {k: v.tolist() for k, v in s.harmonic.items()},
                    "peak": {k: v.tolist() for k, v in s.peak.items()},
                    "measured_at": {c: str(s.ratios.get(c, 1)) for c in s.harmonic},
                    "warnings": s.warnings,
                }
                for s in numerical
            }
        return doc

    def csv(self) -> str:
        """One row per point: branch, kind, value, the two stability verdicts, validity, amplitudes,
        the slowest decay rate."""
        names = self.amplitude_names
        lines = ["branch,kind,value,stable,stable_routh_hurwitz,validity," + ",".join(names) + ",decay_rate"]
        for i, b in enumerate(self.branches):
            decay = b.decay_rate
            for k in range(len(b.values)):
                lines.append(
                    f"{i},{b.kind},{b.values[k]!r},{int(b.stable[k])},{int(b.stable_rh[k])},{float(b.validity[k])!r},"
                    + ",".join(repr(float(b.amplitudes[n][k])) for n in names)
                    + f",{float(decay[k])!r}"
                )
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path, numerical: Any = None) -> Path:
        """Write the curve by ``path``'s suffix, atomically: ``.json`` the :meth:`document`
        (loads back with :meth:`load`), ``.csv`` the :meth:`csv` table. Returns the path."""
        return save_document(path, lambda: self.document(numerical), self.csv)

    @classmethod
    def load(cls, path: str | Path) -> ResponseCurve:
        """A curve saved by :meth:`save` (or ``pendviz frequency-response --json``); the numerical
        sweeps stay in the file (``json.load`` reads them). Without the slow-flow system:
        :meth:`steady_state_at` gives None."""
        doc = load_document(path, RESPONSE_SCHEMA, "asymptotic")
        c = doc["asymptotic"]
        try:
            curve = cls(
                doc["vary"], list(c.get("variables", [])), list(c.get("amplitude_names", [])),
                warnings=list(c.get("warnings", [])), model_id=doc.get("model", ""),
                parameters=dict(doc.get("parameters", {})), mode_names=list(doc.get("mode_names", [])),
                resonances=list(doc.get("resonances", [])),
            )  # fmt: skip
            for b in c["branches"]:
                eig = np.asarray(b.get("eigenvalues", []), dtype=float)
                curve.branches.append(
                    Branch(
                        b["kind"], np.asarray(b["values"], dtype=float),
                        {k: np.asarray(v, dtype=float) for k, v in b["amplitudes"].items()},
                        np.asarray(b.get("states", []), dtype=float), np.asarray(b["stable"], dtype=bool),
                        np.asarray(b["stable_routh_hurwitz"], dtype=bool),
                        eig[..., 0] + 1j * eig[..., 1] if eig.size else eig, np.asarray(b["validity"], dtype=float),
                    )
                )  # fmt: skip
            for key, kind in (
                ("folds", "fold"),
                ("hopf", "hopf"),
                ("pitchforks", "pitchfork"),
                ("branch_points", "branch point"),
            ):
                curve.points += [Point(kind, float(p["value"]), dict(p["amplitudes"])) for p in c.get(key, [])]
            curve.modes = [
                ModeLabel(
                    a, m["coordinate"], m.get("symbol", m["coordinate"]), m["unit"], m["kinetic_share"], m["paper"]
                )
                for a, m in c.get("modes", {}).items()
            ]
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise InputError(f"{path}: not a response curve ({type(e).__name__}: {e})") from None
        return curve
