"""Backbones of every mode, exact and from multiple scales, side by side: :func:`backbones` and its
result :class:`Backbones`, saved as a versioned JSON document (or a CSV table) that loads back."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import load_document, save_document
from ..models import Model
from ._backbone import MAX_POINTS, BackboneEvent, exact_backbone

BACKBONE_SCHEMA = "pendviz.backbones/1"
"""The JSON document's ``"schema"``."""

MAX_COUNT = 2000
"""Largest ``count`` (orbits asked per backbone)."""


@dataclass
class Backbone:
    """One backbone curve: frequency and energy against the amplitude of its mode's coordinate.

    Attributes
    ----------
    mode : str
        The mode, named by its dominant coordinate.
    source : str
        ``"exact"`` (conservative periodic orbits of the full equations) or ``"asymptotic"``
        (the multiple-scales backbone, single mode).
    origin : str
        Where an exact branch starts: ``"linear mode"`` or the bifurcation it leaves.
    amplitude, frequency, energy : (N,) ndarray
        Half the peak-to-peak excursion of the mode's coordinate (its unit), the frequency 2π/T
        (rad per model time unit), the total energy (the model's energy unit; asymptotic: at the
        first-order motion's turning point).
    amplitudes : dict of str to (N,) ndarray
        Exact only: every coordinate's half peak-to-peak excursion.
    stable : (N,) bool ndarray or None
        Exact only: every Floquet multiplier on the unit circle.
    states : (N, state_size) ndarray or None
        Exact only: each orbit's state at t = 0, a turning point (every rate zero).
    period : (N,) ndarray or None
        Exact only, model time units.
    multipliers : list of complex ndarray
        Exact only: each orbit's Floquet multipliers.
    end : str
        How an exact branch's trace ended (left the range, stalled, truncated by the budget).
    """

    mode: str
    source: str
    amplitude: np.ndarray
    frequency: np.ndarray
    energy: np.ndarray
    origin: str = ""
    amplitudes: dict[str, np.ndarray] = field(default_factory=dict)
    stable: np.ndarray | None = None
    states: np.ndarray | None = None
    period: np.ndarray | None = None
    end: str = ""
    multipliers: list[np.ndarray] = field(default_factory=list)
    """Exact only: each orbit's Floquet multipliers over one period (complex)."""

    def to_dict(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "mode": self.mode,
            "source": self.source,
            "amplitude": self.amplitude.tolist(),
            "frequency": self.frequency.tolist(),
            "energy": self.energy.tolist(),
        }
        if self.source == "exact":
            assert self.stable is not None and self.states is not None and self.period is not None
            doc.update(
                origin=self.origin,
                end=self.end,
                amplitudes={k: v.tolist() for k, v in self.amplitudes.items()},
                stable=self.stable.tolist(),
                period=self.period.tolist(),
                state=self.states.tolist(),
                multipliers=[[[float(m.real), float(m.imag)] for m in mu] for mu in self.multipliers],
            )
        return doc

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Backbone:
        arr = lambda k: np.asarray(d[k], dtype=float)  # noqa: E731
        exact = d["source"] == "exact"
        return cls(
            d["mode"], d["source"], arr("amplitude"), arr("frequency"), arr("energy"), d.get("origin", ""),
            {k: np.asarray(v, dtype=float) for k, v in d.get("amplitudes", {}).items()},
            np.asarray(d["stable"], dtype=bool) if exact else None,
            arr("state") if exact else None, arr("period") if exact else None, d.get("end", ""),
            [np.asarray(m, dtype=float).reshape(-1, 2) @ np.array([1.0, 1j]) for m in d.get("multipliers", [])],
        )  # fmt: skip


@dataclass
class Backbones:
    """The backbones of a model's modes (:func:`backbones`).

    Attributes
    ----------
    model_id : str
    parameters : dict of str to float
        The model's parameter values (damping and forcing as given; the backbones have them off).
    range : (float, float)
        The amplitude range asked, the mode coordinate's unit.
    curves : list of Backbone
        Exact branches and asymptotic curves, mode by mode.
    events : list of dict
        Bifurcations on the exact branches: ``kind`` ("period-doubling", "branch-point", "turn"),
        ``mode``, ``branch`` (index into ``curves``), ``amplitude``, ``frequency``, ``energy``, and
        ``ratios``: each other linear frequency over the frequency there.
    warnings : list of str
        What was cut short or could not be computed.
    """

    model_id: str
    parameters: dict[str, float]
    range: tuple[float, float]
    curves: list[Backbone] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """The file's document (schema :data:`BACKBONE_SCHEMA`)."""
        return {
            "schema": BACKBONE_SCHEMA,
            "model": self.model_id,
            "range": list(self.range),
            "backbones": [c.to_dict() for c in self.curves],
            "events": list(self.events),
            "warnings": list(self.warnings),
            "parameters": dict(self.parameters),
        }

    def csv(self) -> str:
        """One row per point: curve, mode, source, amplitude, frequency, energy, stable (blank: asymptotic)."""
        rows = ["curve,mode,source,amplitude,frequency,energy,stable"]
        for i, c in enumerate(self.curves):
            for k in range(c.amplitude.size):
                stable = "" if c.stable is None else str(int(c.stable[k]))
                rows.append(f"{i},{c.mode},{c.source},{c.amplitude[k]!r},{c.frequency[k]!r},{c.energy[k]!r},{stable}")
        return "\n".join(rows) + "\n"

    def save(self, path: str | Path) -> Path:
        """Write by ``path``'s suffix, atomically: ``.json`` the :meth:`to_dict` document (loads
        back with :meth:`load`), ``.csv`` the :meth:`csv` table. Returns the path."""
        return save_document(path, self.to_dict, self.csv)

    @classmethod
    def load(cls, path: str | Path) -> Backbones:
        """Backbones saved by :meth:`save` (or ``pendviz backbone --json``)."""
        doc = load_document(path, BACKBONE_SCHEMA, "backbones")
        try:
            lo, hi = (float(v) for v in doc["range"])
            return cls(
                doc["model"], dict(doc.get("parameters", {})), (lo, hi),
                [Backbone.from_dict(c) for c in doc["backbones"]], list(doc.get("events", [])),
                list(doc.get("warnings", [])),
            )  # fmt: skip
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{path}: not a backbones document ({type(e).__name__}: {e})") from None


def backbones(
    model: Model,
    modes: str | Sequence[str] | None = None,
    amplitudes: tuple[float, float] = (0.0, 1.0),
    count: int = 40,
    *,
    exact: bool = True,
    asymptotic: bool = True,
    order: int = 3,
    switch: bool = True,
    max_points: int = MAX_POINTS,
    progress: Callable[[str], None] | None = None,
) -> Backbones:
    """Backbone curves (nonlinear normal modes) of ``model`` with its damping and forcing removed:
    for each mode, its exact conservative periodic orbits continued in amplitude from the linear
    mode (with the branches that leave its period doublings and branch points: internal
    resonances), beside the multiple-scales backbone.

    Parameters
    ----------
    model : Model
        Any model without a massless junction (exact); damping, forcing and pivot motion are
        switched off.
    modes : str or sequence of str, optional
        The modes, each named by its dominant coordinate (:func:`pendviz.asymptotics.mode_names`);
        None: every mode.
    amplitudes : (float, float)
        The range of the mode coordinate's amplitude (half its peak-to-peak excursion), its unit;
        0 ≤ A0 < A1.
    count : int
        About this many orbits per backbone over the range (2 to :data:`MAX_COUNT`).
    exact, asymptotic : bool
        Which backbones to compute.
    order : int
        The multiple-scales order of the asymptotic backbone.
    switch : bool
        Follow the branches leaving the exact backbone's period doublings and branch points.
    max_points : int
        Budget of exact orbits per mode.
    progress : callable, optional
        ``progress(text)`` as branches are traced.

    Returns
    -------
    Backbones
        The curves, the exact branches' bifurcations, and warnings.

    Examples
    --------
    >>> import numpy as np, pendviz
    >>> from scipy.special import ellipk
    >>> result = backbones(pendviz.load_model("duffing", alpha=0.1), "x", (0.0, 1.0), 20)
    >>> exact = result.curves[0]  # then the multiple-scales curve
    >>> A, w = exact.amplitude[-1], exact.frequency[-1]
    >>> elliptic = np.pi * np.sqrt(1 + 0.1 * A**2) / (2 * ellipk(0.1 * A**2 / (2 * (1 + 0.1 * A**2))))
    >>> bool(abs(w - elliptic) < 1e-9)  # the conservative Duffing's exact frequency at that amplitude
    True
    """
    lo, hi = (float(a) for a in amplitudes)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo < hi):
        raise InputError(f"amplitude range {lo:g}:{hi:g} is not allowed; allowed: 0 <= A0 < A1, finite")
    if not isinstance(count, int) or not 2 <= count <= MAX_COUNT:
        raise InputError(f"count={count!r} is out of range; allowed: an integer in [2, {MAX_COUNT}]")
    if not (exact or asymptotic):
        raise InputError("neither the exact nor the asymptotic backbone asked; allowed: at least one")
    from ..asymptotics import mode_names

    names = mode_names(model)
    chosen = names if modes is None else [modes] if isinstance(modes, str) else list(modes)
    for m in chosen:
        if m not in names:
            raise InputError(f"mode={m!r} is not a mode of {model.id}; allowed: {', '.join(names)}")
    result = Backbones(model.id, dict(model.parameters), (lo, hi))
    w = model.natural_frequencies()
    for mode in chosen:
        if exact:
            _add_exact(result, model, mode, hi, count, switch, max_points, progress, names, w)
        if asymptotic:
            _add_asymptotic(result, model, mode, lo, hi, count, order)
    return result


def _add_exact(
    result: Backbones,
    model: Model,
    mode: str,
    hi: float,
    count: int,
    switch: bool,
    max_points: int,
    progress: Callable[[str], None] | None,
    names: list[str],
    w: np.ndarray,
) -> None:
    lo = result.range[0]
    c = model.coordinates.index(mode)
    try:
        branches, events, warnings = exact_backbone(model, mode, hi, count, max_points=max_points, switch=switch,
                                                    progress=progress)  # fmt: skip
    except InputError as e:
        result.warnings.append(f"exact backbone of {mode}: {e}")
        return
    first = len(result.curves)
    for b in branches:
        keep = [p for p in b.points if p.amplitudes[c] >= lo]
        result.curves.append(
            Backbone(
                mode, "exact",
                np.array([p.amplitudes[c] for p in keep]), np.array([p.frequency for p in keep]),
                np.array([p.energy for p in keep]), b.origin,
                {name: np.array([p.amplitudes[i] for p in keep]) for i, name in enumerate(model.coordinates)},
                np.array([p.stable for p in keep], dtype=bool), np.array([p.state for p in keep]).reshape(len(keep), -1),
                np.array([p.period for p in keep]), b.end, [p.multipliers for p in keep],
            )
        )  # fmt: skip
    result.events += [_event(e, mode, first, names, w) for e in events]
    result.warnings += [f"exact backbone of {mode}: {text}" for text in warnings]


def _event(e: BackboneEvent, mode: str, first: int, names: list[str], w: np.ndarray) -> dict[str, Any]:
    ratios = {n: float(wk / e.frequency) for n, wk in zip(names, w) if n != mode and e.frequency > 0}
    return {
        "kind": e.kind, "mode": mode, "branch": first + e.branch, "amplitude": e.amplitude,
        "frequency": e.frequency, "energy": e.energy, "ratios": ratios,
    }  # fmt: skip


def _add_asymptotic(result: Backbones, model: Model, mode: str, lo: float, hi: float, count: int, order: int) -> None:
    """The multiple-scales backbone of ``mode`` (:func:`pendviz.steady.backbone`), its energy at the
    first-order motion's turning point q_eq + a φ (φ the mode shape, unit in the mode's coordinate)."""
    from ..asymptotics import asymptotic
    from ..steady import backbone

    free = model.undamped().unforced()
    try:
        analysis = asymptotic(free, order=order)  # near-resonances declared: no small denominators
        a = np.linspace(lo, hi, count)
        freq = backbone(analysis, mode, a.tolist())
    except InputError as e:
        result.warnings.append(f"asymptotic backbone of {mode}: {e}")
        return
    lin = free.linearization()
    j = analysis.mode_names.index(mode)
    c = model.coordinates.index(mode)
    phi = lin.modes[:, j] / lin.modes[c, j]
    zero = np.zeros(model.state_size - model.n)
    energy = np.array([free.energy(0.0, np.concatenate([lin.q0 + ak * phi, zero])) for ak in a])
    result.curves.append(Backbone(mode, "asymptotic", a, np.asarray(freq, dtype=float), energy))
