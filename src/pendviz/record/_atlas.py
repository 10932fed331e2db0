"""The atlas of a periodic curve: for orbits spread along its branches, the machine's motion over
one period (each body's closed path), its pose at the excitation's phase 0 and its springs there,
with the orbit's parameter value, amplitude, stability and multipliers — what a recording needs to
walk the branch in 3D (:func:`pendviz.sinks.write_periodic_rrd`). Integrated here, drawn there."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models import Model
from ..scene import SceneSpec, build_scene, compute_frames, spring_strips
from ..solve import simulate

ATLAS_ORBITS = 240
"""The most orbits an atlas holds: a longer curve is walked at every k-th orbit (the atlas says
so), each orbit one integrated period."""
ORBIT_SAMPLES = 96
"""Samples of each orbit's period (the bodies' closed paths)."""


@dataclass(frozen=True)
class AtlasOrbit:
    """One orbit of the walk: where it is on the curve and how the machine moves on it (plane frame,
    model length unit).

    Attributes
    ----------
    branch, index : int
    value, amplitude : float
        The varied parameter and the curve's amplitude there.
    stable : bool
    period : float
        Model time units.
    multipliers : complex ndarray
    paths, body_pos, body_quat : ndarray
    springs : list of ndarray
    """

    branch: int
    index: int
    value: float
    amplitude: float
    stable: bool
    period: float
    multipliers: np.ndarray
    paths: np.ndarray
    """(bodies, ORBIT_SAMPLES + 1, 3) each body's path over the period (closed: last = first)."""
    body_pos: np.ndarray
    """(bodies, 3) the bodies at phase 0."""
    body_quat: np.ndarray
    """(bodies, 4) their orientations (x, y, z, w)."""
    springs: list[np.ndarray]
    """Each spring's coil at phase 0, (points, 3)."""


@dataclass
class Atlas:
    """The walk along a curve's branches, in order (branch 0 first).

    Attributes
    ----------
    spec : SceneSpec
    vary, coordinate : str
        The varied parameter and the coordinate whose amplitude the curve draws.
    orbits : list of AtlasOrbit
    stride, budget : int
    failed : list of str
    spectrum : str
    """

    spec: SceneSpec
    vary: str
    coordinate: str
    orbits: list[AtlasOrbit]
    stride: int = 1
    """Every this many orbits of each branch are in the walk (1: all)."""
    budget: int = ATLAS_ORBITS
    """The most orbits the walk holds."""
    failed: list[str] = field(default_factory=list)
    """Orbits left out: their period did not integrate."""
    spectrum: str = "|multipliers|"
    """What the card's numbers are: the Floquet multipliers' moduli, or (a response curve's atlas)
    the slow flow's eigenvalues."""

    def notes(self) -> list[str]:
        """What the atlas leaves out, in words (empty when it holds every orbit)."""
        out = [f"the 3D walk holds one orbit in every {self.stride} (at most {self.budget})"] if self.stride > 1 else []
        if self.failed:
            out.append(f"{len(self.failed)} orbit(s) left out of the 3D walk: {'; '.join(self.failed[:3])}")
        return out


def periodic_atlas(
    model: Model,
    curve: Any,
    coordinate: str,
    max_orbits: int = ATLAS_ORBITS,
    model_at: Callable[[float], Model] | None = None,
) -> Atlas:
    """The atlas of ``curve`` (a :class:`pendviz.periodic.PeriodicCurve` of ``model``).

    Parameters
    ----------
    model : Model
        The model the curve was continued for (its other parameters).
    curve : PeriodicCurve
        Branches of orbits with their states at phase 0 and periods.
    coordinate : str
        The coordinate whose amplitude places each orbit on the curve.
    max_orbits : int
        The budget of orbits (default :data:`ATLAS_ORBITS`).
    model_at : callable, optional
        The model an orbit at a value of the curve runs in (default: ``model`` with ``curve.vary``
        at that value; a backbone's orbits all run in the conservative model).

    Returns
    -------
    Atlas
    """
    total = sum(len(b.points) for b in curve.branches)
    stride = max(1, -(-total // max_orbits))
    spec = build_scene(model)
    atlas = Atlas(spec, curve.vary, coordinate, [], stride, budget=max_orbits)
    for i, branch in enumerate(curve.branches):
        for k in range(0, len(branch.points), stride):
            p = branch.points[k]
            at = model.with_parameters(**{curve.vary: p.value}) if model_at is None else model_at(p.value)
            orbit = _orbit(at, spec, p, ORBIT_SAMPLES)
            if orbit is None:
                atlas.failed.append(f"branch {i} at {curve.vary} = {p.value:.6g}")
                continue
            paths, pos, quat, springs = orbit
            amplitude = float(branch.amplitudes[coordinate][k])
            atlas.orbits.append(
                AtlasOrbit(i, k, p.value, amplitude, p.stable, p.period, p.multipliers, paths, pos, quat, springs)
            )
    return atlas


def _orbit(
    model: Model, spec: SceneSpec, point: Any, samples: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]] | None:
    """(closed body paths, body positions, orientations, springs) of one orbit, or None where its
    period does not integrate."""
    run = simulate(model, t_end=point.period, y0=point.state, dt=point.period / samples, rtol=1e-10, atol=1e-12)
    if not run.success or len(run.t) < 2:
        return None
    frames = compute_frames(model, spec, run.t, run.y)
    paths = np.concatenate([frames.body_pos, frames.body_pos[:, :1]], axis=1)
    return paths, frames.body_pos[:, 0], frames.body_quat[:, 0], spring_strips(spec, frames, 0)


@dataclass
class _WalkPoint:
    value: float
    state: np.ndarray
    period: float
    stable: bool
    multipliers: np.ndarray


@dataclass
class _WalkBranch:
    points: list[_WalkPoint]
    amplitudes: dict[str, np.ndarray]


@dataclass
class _Walk:
    branches: list[_WalkBranch]
    vary: str = "frequency"


def backbone_atlas(model: Model, result: Any, max_orbits: int = ATLAS_ORBITS) -> Atlas:
    """The atlas of a :class:`pendviz.periodic.Backbones` of ``model``: its exact orbits, each run in
    the conservative model over one period, placed by frequency and mode amplitude.

    Parameters
    ----------
    model : Model
        The model the backbones were computed for.
    result : Backbones
        Its backbones (the exact ones are walked).
    max_orbits : int
        The budget of orbits.

    Returns
    -------
    Atlas
    """
    free = model.undamped().unforced()
    branches = []
    for c in result.curves:
        if c.source != "exact" or c.amplitude.size == 0:
            continue
        points = [
            _WalkPoint(float(f), s, float(T), bool(st), np.asarray(mu))
            for f, s, T, st, mu in zip(c.frequency, c.states, c.period, c.stable, c.multipliers)
        ]
        branches.append(_WalkBranch(points, {"mode": c.amplitude}))
    return periodic_atlas(free, _Walk(branches), "mode", max_orbits, model_at=lambda _: free)


RESPONSE_ORBITS = 120
"""The most steady states a response curve's atlas holds (each needs its own multiple-scales
analysis at its parameter value: a longer curve is walked at every k-th point, and says so)."""


def response_atlas(
    model: Model, curve: Any, analysis_at: Callable[[float], Any], amplitude: str, max_orbits: int = RESPONSE_ORBITS
) -> Atlas:
    """The atlas of a response curve (:class:`pendviz.steady.ResponseCurve` of ``model``): at steady
    states spread along its branches, the machine's multiple-scales motion over one response period
    (the forcing period, or the smallest multiple of it, up to 4, after which the motion closes),
    its pose at the excitation's phase 0, placed on the curve by ``amplitude``; the stability is
    the slow flow's and the card's numbers are its eigenvalues.

    Parameters
    ----------
    model : Model
        The model the curve was computed for.
    curve : ResponseCurve
        The branches of steady states (their Cartesian states p, q).
    analysis_at : callable
        The multiple-scales analysis at a value of ``curve.vary``.
    amplitude : str
        The amplitude (of ``curve.amplitude_names``) that places each state on the curve.
    max_orbits : int
        The budget of states.

    Returns
    -------
    Atlas
    """
    from ..periodic import forcing_period

    total = sum(len(b.values) for b in curve.branches)
    stride = max(1, -(-total // max_orbits))
    spec = build_scene(model)
    atlas = Atlas(spec, curve.vary, amplitude, [], stride, budget=max_orbits, spectrum="slow-flow eigenvalues")
    k_active = len(curve.variables) // 2
    modes = [int(v[1:]) - 1 for v in curve.variables[:k_active]]
    r = len(curve.amplitude_names)
    for i, branch in enumerate(curve.branches):
        for k in range(0, len(branch.values), stride):
            value = float(branch.values[k])
            try:
                res = analysis_at(value)
                x = np.asarray(branch.states[k], dtype=float)
                A = np.zeros((1, r), dtype=complex)
                A[0, modes] = (x[:k_active] - 1j * x[k_active:]) / 2
                with np.errstate(all="ignore"):
                    y0 = res.states(np.zeros(1), A)[0][0]
                run = _closing(res, y0, forcing_period(res.model))
            except Exception as e:  # noqa: BLE001  (a state the reconstruction cannot reach is left out, and said)
                atlas.failed.append(f"branch {i} at {curve.vary} = {value:.6g} ({type(e).__name__})")
                continue
            if run is None:
                atlas.failed.append(f"branch {i} at {curve.vary} = {value:.6g}")
                continue
            t, y = run
            frames = compute_frames(res.model, spec, t, y)
            paths = np.concatenate([frames.body_pos, frames.body_pos[:, :1]], axis=1)
            eig = np.asarray(branch.eigenvalues[k]) if np.ndim(branch.eigenvalues) == 2 else np.zeros(0)
            atlas.orbits.append(
                AtlasOrbit(i, k, value, float(branch.amplitudes[amplitude][k]), bool(branch.stable[k]), float(t[-1]),
                           eig, paths, frames.body_pos[:, 0], frames.body_quat[:, 0], spring_strips(spec, frames, 0))
            )  # fmt: skip
    return atlas


def _closing(res: Any, y0: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(t, y) of the multiple-scales motion from ``y0`` over the smallest of 1–4 forcing periods
    after which it comes back (to 1 % of its excursion), else over one; None where it is not finite."""
    if not np.all(np.isfinite(y0)):
        return None
    best = None
    for multiple in (1, 2, 3, 4):
        t = np.linspace(0.0, multiple * T, multiple * ORBIT_SAMPLES + 1)
        run = res.approximate(t, y0)
        if len(run.t) < len(t):
            return None
        best = best or (run.t, run.y)
        size = float(np.max(np.abs(run.y - run.y.mean(axis=0)))) or 1.0
        if np.max(np.abs(run.y[-1] - run.y[0])) < 0.01 * size:
            return run.t, run.y
    return best
