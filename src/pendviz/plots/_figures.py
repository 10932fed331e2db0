"""The figures (see the package docstring); each writes one PNG and returns its path."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ._notes import draw_notes, notes_height

if TYPE_CHECKING:
    from ..solve import Trajectory


def _plt() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("figures need matplotlib; allowed: install pendviz[plots]") from None
    return plt


def _save(
    fig: Any, path: str | Path, *, rect: tuple[float, float, float, float] = (0, 0, 1, 1), dpi: int = 110
) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)
    return path


def time_label(run: Trajectory) -> str:
    """The time axis: τ for the dimensionless models, t (s) for the others."""
    return {"dimensionless": "τ (dimensionless)", "s": "t (s)"}.get(run.time_unit, "t")


def coordinate_label(run: Trajectory, c: str, *, rate: bool = False) -> str:
    """``c (unit)`` (or its rate's), the unit from the run; ``dimensionless`` for ξ-like ones."""
    i = run.coordinates.index(c)
    unit = run.units[i] if i < len(run.units) else ""
    if rate and unit:
        per = "τ" if run.time_unit == "dimensionless" else "s"
        unit = f"1/{per}" if unit == "dimensionless" else f"{unit}/{per}"
    name = f"{c}'" if rate else c
    return f"{name} ({unit})" if unit else name


def time_histories(path: str | Path, run: Trajectory, title: str, *, coordinates: list[str] | None = None) -> Path:
    """One panel per coordinate of a :class:`Trajectory`.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    run : Trajectory
        The run.
    title : str
        The figure's title.
    coordinates : list of str, optional
        The coordinates drawn (default all).

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    names = coordinates or list(run.coordinates)
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 1.9 * len(names) + 0.6), sharex=True, squeeze=False)
    for ax, c in zip(axes[:, 0], names):
        ax.plot(run.t, run.q[:, run.coordinates.index(c)], lw=0.8)
        ax.set_ylabel(coordinate_label(run, c))
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(time_label(run))
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def compare(
    path: str | Path, numeric: Trajectory, approx: Trajectory, title: str, *, window: float | None = None
) -> Path:
    """Numerical and asymptotic coordinates on the same axes, with their difference. With
    ``window`` (time units) and a longer run: the first ``window`` of the lines on the left, and
    on the right the envelope (the range in each of 200 bins) of both over the whole run, so a long
    run does not fill the panel with a solid band.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    numeric : Trajectory
        The numerical run.
    approx : Trajectory
        The approximate solution on the same times.
    title : str
        The figure's title.
    window : float, optional
        The span of the left panels, model time units.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    n = len(numeric.coordinates)
    k = min(len(numeric), len(approx))
    long = window is not None and k > 1 and numeric.t[k - 1] - numeric.t[0] > window
    cols = 2 if long else 1
    fig, axes = plt.subplots(n, cols, figsize=(8 if cols == 1 else 11, 2.0 * n + 0.6), sharex="col", squeeze=False)
    shown = int(np.searchsorted(numeric.t[:k], numeric.t[0] + window, side="right")) if long else k  # type: ignore[operator]
    for i, c in enumerate(numeric.coordinates):
        ax = axes[i, 0]
        ax.plot(numeric.t[:shown], numeric.q[:shown, i], lw=1.2, label="numerical")
        ax.plot(approx.t[:shown], approx.q[:shown, i], "--", lw=1.0, label="multiple scales")
        ax.plot(approx.t[:shown], approx.q[:shown, i] - numeric.q[:shown, i], lw=0.7, color="C3", label="difference")
        ax.set_ylabel(coordinate_label(numeric, c))
        ax.grid(alpha=0.3)
        if long:
            env = axes[i, 1]
            for run, colour, label in ((numeric, "C0", "numerical"), (approx, "C1", "multiple scales")):
                t, lo, hi = _envelope(run.t[:k], run.q[:k, i])
                env.fill_between(t, lo, hi, color=colour, alpha=0.35, lw=0, label=f"{label}, range per bin")
            env.set_ylabel(coordinate_label(numeric, c))
            env.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel(time_label(numeric))
    if long:
        axes[0, 0].set_title(f"first {window:g} time units", fontsize=9)
        axes[0, 1].set_title("envelope over the whole run", fontsize=9)
        axes[0, 1].legend(fontsize=7, loc="upper right")
        axes[-1, 1].set_xlabel(time_label(numeric))
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def _envelope(t: np.ndarray, x: np.ndarray, bins: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bin centres and the smallest and largest value in each of ``bins`` equal time bins."""
    edges = np.linspace(t[0], t[-1], bins + 1)
    index = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, bins - 1)
    lo, hi = np.full(bins, np.nan), np.full(bins, np.nan)
    np.fmin.at(lo, index, x)
    np.fmax.at(hi, index, x)
    return (edges[:-1] + edges[1:]) / 2, lo, hi


def modulation(path: str | Path, approx: Trajectory, title: str) -> Path:
    """Modal amplitudes a_j(t) and phases β_j(t) of an approximate run, each amplitude named as
    the papers name it (a₃ for ψ₃'s mode) in its dominant coordinate's unit.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    approx : Trajectory
        An approximate run (its ``modulation`` holds a_j and β_j).
    title : str
        The figure's title.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    names = approx.extra["mode_names"]
    labels = approx.extra.get("mode_labels") or []
    fig, axes = plt.subplots(2, 1, figsize=(8, 4.6), sharex=True)
    for j, m in enumerate(names):
        label = labels[j] if j < len(labels) else None
        a = f"{label.paper}: {label.symbol}'s mode ({label.unit})" if label else f"a[{m}]"
        axes[0].plot(approx.t, approx.extra["amplitudes"][:, j], label=a)
        axes[1].plot(approx.t, np.unwrap(approx.extra["phases"][:, j]), label=f"β[{m}]")
    units = sorted({label.unit for label in labels}) or ["dominant coordinate's unit"]
    axes[0].set_ylabel(f"modal amplitude ({', '.join(units)})")
    axes[1].set_ylabel("phase (rad)")
    axes[1].set_xlabel(time_label(approx))
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def phase_planes(path: str | Path, run: Trajectory, title: str) -> Path:
    """Each coordinate against its rate, one panel per coordinate.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    run : Trajectory
        The run.
    title : str
        The figure's title.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    n = len(run.coordinates)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.2), squeeze=False)
    for i, (ax, c) in enumerate(zip(axes[0], run.coordinates)):
        ax.plot(run.q[:, i], run.qd[:, i], lw=0.6)
        ax.set_xlabel(coordinate_label(run, c))
        ax.set_ylabel(coordinate_label(run, c, rate=True))
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def curves_3d(path: str | Path, run: Trajectory, title: str) -> Path:
    """(t, q_i, q_i') curves, one 3D axes per coordinate.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    run : Trajectory
        The run.
    title : str
        The figure's title.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    n = len(run.coordinates)
    fig = plt.figure(figsize=(3.6 * n, 3.6))
    for i, c in enumerate(run.coordinates):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        ax.plot(run.t, run.q[:, i], run.qd[:, i], lw=0.6)
        ax.set_xlabel(time_label(run))
        ax.set_ylabel(coordinate_label(run, c))
        ax.set_zlabel(coordinate_label(run, c, rate=True))
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def poincare(path: str | Path, points: np.ndarray, x: int, y: int, labels: tuple[str, str], title: str) -> Path:
    """Poincaré points in the plane of two state components.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    points : (P, state_size) ndarray
        The Poincaré points.
    x, y : int
        The state components drawn.
    labels : tuple of str
        The axes' labels (with units).
    title : str
        The figure's title.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(4.6, 4.2))
    ax.plot(points[:, x], points[:, y], ".", ms=2)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.grid(alpha=0.3)
    fig.suptitle(textwrap.fill(title, 60), fontsize=9)
    return _save(fig, path)


def bifurcation(
    path: str | Path,
    values: np.ndarray,
    points: Sequence[np.ndarray],
    index: int,
    labels: tuple[str, str],
    title: str,
    notes: Sequence[str] = (),
) -> Path:
    """Poincaré points of state component ``index`` against the varied parameter (one column of
    points per value); ``notes`` (what the points are not: no Poincaré section, a value that
    diverged) are printed under the diagram, in red.

    Parameters
    ----------
    path : str or Path
        The PNG written (its folder is made if missing).
    values : (V,) ndarray
        The parameter's values.
    points : sequence of (P, state_size) ndarray
        Each value's Poincaré points.
    index : int
        The state component drawn.
    labels : tuple of str
        The axes' labels (with units).
    title : str
        The figure's title.
    notes : sequence of str
        What the diagram does not hold.

    Returns
    -------
    Path
        ``path``.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4 + notes_height(notes)))
    for v, p in zip(values, points):
        if len(p):
            ax.plot(np.full(len(p), v), p[:, index], ",k")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.set_title(textwrap.fill(title, 100), fontsize=9)
    return _save(fig, path, rect=draw_notes(fig, notes), dpi=120)
