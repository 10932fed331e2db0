"""Bifurcation sets in two parameters: the curves of folds and Hopf points of the slow flow
continued in (P, Q) on their extended systems (``_fold_curves``), their cusps,
Bogdanov–Takens and fold–Hopf points, and the number of stable steady states in each region of
the plane; saved as a versioned JSON document that loads back."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import load_document, save_document
from ..models import Model
from ._fold_curves import TwoParameterFlow, fold_codim_two, trace_curve
from ._response import frequency_response

SET_SCHEMA = "pendviz.bifurcation-set/1"
"""The JSON document's ``"schema"``."""

SEEDS = 7
"""The fewest values of the second parameter (spread over its range, its ends included) at which
one-parameter curves are computed: each seeds the curves and gives a row of the regions' counts.
A fold curve that exists somewhere in the range is met at one of them unless it lives within a
sixth of the range."""

MAX_POINTS = 4000
"""Budget of points per traced curve."""

REGION_ROWS = 41
"""Most values of the second parameter at which one-parameter curves are computed (the shading's rows)."""


@dataclass
class SetCurve:
    """One curve of a bifurcation set.

    Attributes
    ----------
    kind : str
        "fold", "hopf" or "branch-point" of the slow flow; "fold", "period-doubling",
        "neimark-sacker" or "branch-point" of the exact orbits.
    source : str
        "asymptotic" or "exact".
    values, values2 : (N,) ndarray
        The first and the second parameter along it, in their units.
    states : (N, m) ndarray
        The states there: the slow flow's, or the exact orbit's at phase 0.
    end : str
        How its trace ended.
    """

    kind: str
    source: str
    values: np.ndarray
    values2: np.ndarray
    states: np.ndarray
    end: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind, "source": self.source, "values": self.values.tolist(),
            "values2": self.values2.tolist(), "states": self.states.tolist(),
        }  # fmt: skip


@dataclass
class BifurcationSet:
    """Curves of bifurcations in the plane of two parameters (:func:`bifurcation_set`).

    Attributes
    ----------
    model_id : str
    vary, vary2 : str
        The two parameters (first: the one-parameter curves' own).
    range, range2 : (float, float)
        Their ranges.
    curves : list of SetCurve
    points : list of dict
        Codimension-2 points: ``kind`` ("cusp", "bogdanov-takens", "fold-hopf"; of the exact
        Neimark–Sacker curves "resonance-1:1" … "resonance-1:4"), ``value``,
        ``value2``, ``source``.
    regions : dict
        ``values`` (P grid), ``values2`` (Q grid), ``stable`` ([Q][P] number of stable steady
        states of the slow flow).
    warnings : list of str
    parameters : dict of str to float
    """

    model_id: str
    vary: str
    vary2: str
    range: tuple[float, float]
    range2: tuple[float, float]
    curves: list[SetCurve] = field(default_factory=list)
    points: list[dict[str, Any]] = field(default_factory=list)
    regions: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    parameters: dict[str, float] = field(default_factory=dict)

    @property
    def cusps(self) -> list[dict[str, Any]]:
        return [p for p in self.points if p["kind"] == "cusp"]

    def to_dict(self) -> dict[str, Any]:
        """The file's document (schema :data:`SET_SCHEMA`)."""
        return {
            "schema": SET_SCHEMA, "model": self.model_id, "vary": self.vary, "vary2": self.vary2,
            "range": list(self.range), "range2": list(self.range2),
            "curves": [c.to_dict() for c in self.curves], "cusps": self.cusps, "points": list(self.points),
            "regions": self.regions, "warnings": list(self.warnings), "parameters": dict(self.parameters),
        }  # fmt: skip

    def save(self, path: str | Path) -> Path:
        """Write the :meth:`to_dict` document to the ``.json`` ``path``, atomically; returns it."""
        return save_document(path, self.to_dict)

    @classmethod
    def load(cls, path: str | Path) -> BifurcationSet:
        """A set saved by :meth:`save` (or ``pendviz bifurcation-set --json``)."""
        doc = load_document(path, SET_SCHEMA, "curves")
        try:
            a = lambda v: np.asarray(v, dtype=float)  # noqa: E731
            out = cls(
                doc["model"], doc["vary"], doc["vary2"], tuple(doc["range"]), tuple(doc["range2"]),
                [SetCurve(c["kind"], c["source"], a(c["values"]), a(c["values2"]), a(c["states"])) for c in doc["curves"]],
                list(doc.get("points", [])), dict(doc.get("regions", {})), list(doc.get("warnings", [])),
                dict(doc.get("parameters", {})),
            )  # fmt: skip
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{path}: not a bifurcation set ({type(e).__name__}: {e})") from None
        return out


def bifurcation_set(
    model: Model,
    vary: str,
    values: Sequence[float] | np.ndarray,
    vary2: str,
    values2: Sequence[float] | np.ndarray,
    *,
    resonances: str | Sequence[str] = "auto",
    order: int = 3,
    max_points: int = MAX_POINTS,
    progress: Callable[[str], None] | None = None,
) -> BifurcationSet:
    """The folds and Hopf points of the slow flow's steady states continued in two parameters.

    One-parameter curves in ``vary`` at values of ``vary2`` across its range give the starts; each fold
    and Hopf point not yet on a curve is continued both ways on its extended system (exact
    derivatives) across the box of the two ranges; the cusps, Bogdanov–Takens and fold–Hopf points
    on the fold curves are located by their test functions; the stable steady states are counted
    on a grid of the box (the regions).

    Parameters
    ----------
    model : Model
        A forced model.
    vary : str
        The first parameter (the one-parameter curves'), e.g. a forcing frequency.
    values : sequence of float
        Its range (min to max); its length sets the step (about that many points across the box).
    vary2 : str
        The second parameter (a slow-flow parameter: a forcing amplitude, a damping, a frequency).
    values2 : sequence of float
        Its range (min to max); its length (at least :data:`SEEDS`, at most :data:`REGION_ROWS`) is
        the number of one-parameter curves computed, which seed the curves and shade the regions.
    resonances, order
        The multiple-scales analysis (as :func:`pendviz.asymptotic`).
    max_points : int
        Budget of points per curve.
    progress : callable, optional
        ``progress(text)``.

    Returns
    -------
    BifurcationSet
        The curves, the codimension-2 points, the regions' stable counts and warnings.
    """
    from ..asymptotics import asymptotic

    if vary == vary2:
        raise InputError(f"vary2={vary2!r} is the first parameter again; allowed: a second, different parameter")
    p_values = model.check_sweep(vary, values)
    try:
        q_values = model.check_sweep(vary2, values2)
    except InputError as e:
        raise InputError(str(e).replace("vary=", "vary2=", 1)) from None
    lo, hi, lo2, hi2 = float(p_values.min()), float(p_values.max()), float(q_values.min()), float(q_values.max())
    if not isinstance(max_points, int) or max_points < 10:
        raise InputError(f"max_points={max_points!r} is out of range; allowed: an integer >= 10")
    out = BifurcationSet(model.id, vary, vary2, (lo, hi), (lo2, hi2), parameters=dict(model.parameters))
    step = 1.0 / max(10, len(p_values))
    rows = np.linspace(lo2, hi2, max(SEEDS, min(REGION_ROWS, len(q_values))))
    curves = []  # one one-parameter curve per row: the seeds, and the regions' counts
    for i, q in enumerate(rows):
        if progress:
            progress(f"one-parameter curve {i + 1} of {len(rows)}")
        res = asymptotic(model.with_parameters(**{vary2: float(q)}), resonances=resonances, order=order)
        curves.append(frequency_response(res, vary, (lo, hi), points=len(p_values)))
        if i == 0:
            flow = TwoParameterFlow(res, vary, vary2)
    seeds = [
        ("hopf" if p.kind == "hopf" else "fold", _state_at(curve, p), p.value, float(q))
        for q, curve in zip(rows, curves)
        for p in curve.points
        if p.kind in ("fold", "hopf", "pitchfork", "branch point")  # J singular at all but Hopf points
    ]
    widths = (hi - lo, hi2 - lo2)
    for kind, x, lam, q in seeds:
        if _on_curves(out.curves, kind, x, lam, q, widths, step):
            continue
        if kind == "fold":
            X0, c = flow.fold_start(x, lam, q), None
        else:
            started = flow.hopf_start(x, lam, q)
            if started is None:
                continue
            X0, c = started
        points = trace_curve(flow, kind, X0, c, (lo, hi, lo2, hi2), step, max_points)
        if len(points) < 2:
            out.warnings.append(f"the {kind} at {vary} = {lam:.6g}, {vary2} = {q:.6g} did not continue")
            continue
        m = flow.n
        X = np.array([p.X for p in points])
        middle = X[len(X) // 2]
        if _on_curves(out.curves, kind, middle[:m], float(middle[-2]), float(middle[-1]), widths, step):
            continue  # the seed was off the curve it converged onto, one traced already
        codim2, symmetric = fold_codim_two(flow, points) if kind == "fold" else ([], False)
        named = "branch-point" if symmetric else kind  # pitchforks of a symmetric system
        out.curves.append(SetCurve(named, "asymptotic", X[:, -2], X[:, -1], X[:, :m]))
        if len(points) >= max_points:
            out.warnings.append(f"a {named} curve reached the budget of {max_points} points and stops short")
        if not symmetric:
            for c2 in codim2:
                if lo <= c2.lam <= hi and lo2 <= c2.mu <= hi2:
                    out.points.append({"kind": c2.kind, "value": c2.lam, "value2": c2.mu, "source": "asymptotic"})
        if progress:
            progress(f"{named} curve {len(out.curves)}: {len(points)} points")
    out.regions = _regions(curves, rows, p_values)
    return out


def _state_at(curve: Any, point: Any) -> np.ndarray:
    """The slow-flow state of the branch point nearest ``point`` (value and amplitudes)."""
    best, state = np.inf, None
    for b in curve.branches:
        d = (b.values - point.value) ** 2
        for name, a in point.amplitudes.items():
            d = d + (b.amplitudes[name] - a) ** 2
        k = int(np.argmin(d))
        if d[k] < best:
            best, state = float(d[k]), b.states[k]
    assert state is not None
    return np.asarray(state, dtype=float)


def _on_curves(
    curves: list[SetCurve], kind: str, x: np.ndarray, lam: float, q: float, widths: tuple[float, float], step: float
) -> bool:
    """Whether a seed lies on a curve of its kind already traced (within two steps, scaled, state included)."""
    for c in curves:
        if (c.kind == "hopf") != (kind == "hopf"):
            continue
        xs = max(1e-12, float(np.abs(c.states).max()))
        d = np.sqrt(((c.values - lam) / widths[0]) ** 2 + ((c.values2 - q) / widths[1]) ** 2
                    + np.sum(((c.states - x) / xs) ** 2, axis=1))  # fmt: skip
        if d.min() < 2 * step:
            return True
    return False


def _regions(curves: list[Any], rows: np.ndarray, p_grid: np.ndarray) -> dict[str, Any]:
    """The number of stable steady states at each (P, Q) of the grid, from each row's one-parameter curve."""
    P = np.linspace(float(p_grid.min()), float(p_grid.max()), min(200, len(p_grid)))
    counts = []
    for curve in curves:
        count = np.zeros(P.size, dtype=int)
        for b in curve.branches:
            v, s = b.values, b.stable
            both = s[:-1] & s[1:]
            lo_, hi_ = np.minimum(v[:-1], v[1:]), np.maximum(v[:-1], v[1:])
            inside = (P[:, None] >= lo_[None, :]) & (P[:, None] < hi_[None, :]) & both[None, :]
            count += inside.sum(axis=1)
        counts.append(count.tolist())
    return {"values": P.tolist(), "values2": rows.tolist(), "stable": counts}
