"""Response curves as a PNG (matplotlib, the ``plots`` extra): stable branches solid, unstable
dashed, points beyond the expansion's validity faded, folds (×), Hopf (○), pitchforks (□) and
other branch points (◇) marked, numerical sweep points on top."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ._notes import draw_notes, notes_height

if TYPE_CHECKING:
    from ..steady import ResponseCurve


def _nonzero(curve: ResponseCurve, name: str) -> bool:
    return any(bool(np.any(np.abs(np.nan_to_num(b.amplitudes[name])) > 0)) for b in curve.branches)


def _branches(ax: Any, curve: ResponseCurve, name: str) -> None:
    """Stable solid, unstable dashed; points beyond the expansion's validity faded (legend note)."""
    from ..asymptotics import VALIDITY_LIMIT

    seen: set[str] = set()
    for b in curve.branches:
        a = b.amplitudes[name]
        believed = b.validity < VALIDITY_LIMIT
        for stable, style in ((True, "-"), (False, "--")):
            for trusted in (True, False):
                mask = (b.stable == stable) & (believed == trusted)
                # one point of overlap with the next segment keeps the line unbroken where the
                # stability or the validity changes (a fold's few points were left undrawn)
                mask = mask | np.concatenate([[False], mask[:-1]])
                if not mask.any():
                    continue
                label = ("stable" if stable else "unstable") if trusted else f"beyond validity (ρ ≥ {VALIDITY_LIMIT:g})"
                ax.plot(
                    b.values,
                    np.where(mask, a, np.nan),
                    style,
                    color="C0" if stable else "C3",
                    lw=1.4,
                    alpha=1.0 if trusted else 0.25,
                    label=None if label in seen else label,
                )
                seen.add(label)


def response_png(
    path: Path,
    curve: ResponseCurve,
    mode_names: list[str],
    numerical: Sequence[Any] | None,
    title: str,
    x_label: str | None = None,
) -> None:
    """One panel per modal amplitude that is not zero on every branch (those are named in the
    title instead), named as the papers name it (a₃ for ψ₃'s mode, in ψ₃'s unit) with the mode's
    share; ``x_label`` names the varied parameter with its unit (default: its name). The curve's
    warnings (and the sweeps') are printed under the panels.

    Parameters
    ----------
    path : Path
        The PNG written.
    curve : ResponseCurve
        The curve.
    mode_names : list of str
        The modes' names (the curve's amplitudes in order).
    numerical : sequence of sweeps, optional
        Numerical sweeps drawn as points.
    title : str
        The figure's title.
    x_label : str, optional
        The varied parameter's label.

    Returns
    -------
    None
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("PNG figures need matplotlib; allowed: install pendviz[plots]") from None
    drawn = [j for j, name in enumerate(curve.amplitude_names) if _nonzero(curve, name)] or [0]
    zero = [curve.amplitude_names[j] for j in range(len(curve.amplitude_names)) if j not in drawn]
    r = len(drawn)
    labels = {label.amplitude: label for label in curve.modes}
    notes = [*curve.warnings, *(w for sweep in numerical or () for w in getattr(sweep, "warnings", []))]
    fig, axes = plt.subplots(r, 1, figsize=(7, 2.6 * r + 0.6 + notes_height(notes)), sharex=True, squeeze=False)
    for row, j in enumerate(drawn):
        name = curve.amplitude_names[j]
        ax = axes[row, 0]
        _branches(ax, curve, name)
        for kind, marker in (("fold", "x"), ("hopf", "o"), ("pitchfork", "s"), ("branch point", "D")):
            pts = [p for p in curve.points if p.kind == kind]
            if pts:
                ax.plot(
                    [p.value for p in pts],
                    [p.amplitudes[name] for p in pts],
                    marker,
                    color="k",
                    ms=6,
                    mfc="none",
                    label=kind,
                )
        if numerical is not None:
            coord = mode_names[j]
            for sweep, marker in zip(numerical, ("^", "v")):
                ax.plot(
                    sweep.values,
                    sweep.harmonic[coord],
                    marker,
                    ms=4,
                    color="C2" if marker == "^" else "C1",
                    label=f"numerical {sweep.direction} ({coord})",
                )
        label = labels.get(name)
        if label is not None:
            ax.set_ylabel(label.axis())
            ax.set_title(label.caption(), fontsize=8)
        else:
            ax.set_ylabel(f"{name}, mode {mode_names[j]} (its dominant coordinate's unit)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel(x_label or curve.vary)
    zero = [labels[z].paper if z in labels else z for z in zero]
    fig.suptitle(title + (f"\n({', '.join(zero)}: zero on every branch, not drawn)" if zero else ""), fontsize=10)
    fig.tight_layout(rect=draw_notes(fig, notes))
    fig.savefig(path, dpi=120)
    plt.close(fig)
