"""A response-curve PNG names each panel's amplitude as the papers do (a₃ for ψ₃'s mode, with its
unit and modal share), read from the matplotlib figure, not the pixels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz import plots
from pendviz.asymptotics import asymptotic
from pendviz.steady import frequency_response


def test_trbp_third_link_panel_is_a3_in_rad(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    seen: list[tuple[str, str]] = []
    save = Figure.savefig

    def record(fig: Figure, *args, **kwargs):
        seen.extend((ax.get_ylabel(), ax.get_title()) for ax in fig.axes)
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    model = pendviz.load_model("trbp", f1=0.0, f2=0.0, f3=0.001, mu2=0.004)
    res = asymptotic(model, ordering="paper", resonances=["P3 ≈ ω[psi3]"])
    curve = frequency_response(res, "sigma3", (-0.03, 0.01), points=40)
    assert [m.paper for m in curve.modes] == ["a₂", "a₃", "a₁"]
    assert curve.to_dict()["modes"]["a2"]["paper"] == "a₃"
    plots.response_png(tmp_path / "r.png", curve, res.mode_names, None, "trbp")
    assert seen == [("a₃ (rad)", "a₃ = a2: ψ₃'s mode (100% of its kinetic energy in ψ₃)")]


def test_the_curves_warnings_are_printed_on_the_figure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """What the curve does not hold (here its branch budget) is said on the PNG, not only in the
    text and the JSON."""
    from matplotlib.figure import Figure

    seen: list[str] = []
    save = Figure.savefig

    def record(fig: Figure, *args, **kwargs):
        seen.extend(t.get_text() for t in fig.texts)
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    curve = frequency_response(asymptotic(model, resonances=["Omega ≈ ω[x]"]), "Omega", (0.95, 1.12), points=40)
    curve.warnings.append("the curve reached its budget of 24 branches: branches beyond them may be missing")
    plots.response_png(tmp_path / "r.png", curve, ["x"], None, "duffing")
    assert any("note: the curve reached its budget of 24 branches" in t for t in seen), seen


def test_the_branch_is_drawn_unbroken_where_its_stability_changes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Between any two consecutive points of a branch some line is drawn: a stable and an unstable
    stretch join (each stopped at its last point, and a fold's few points were left out: the
    series-springs page showed its folds in mid-air)."""
    from matplotlib.figure import Figure

    drawn: list[np.ndarray] = []
    save = Figure.savefig

    def record(fig: Figure, *args, **kwargs):
        drawn.extend(np.asarray(line.get_ydata(), dtype=float) for line in fig.axes[0].get_lines())
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    curve = frequency_response(asymptotic(model, resonances=["Omega ≈ ω[x]"]), "Omega", (0.95, 1.12), points=12)
    branch = curve.branches[0]
    assert not branch.stable.all() and branch.stable.any()
    plots.response_png(tmp_path / "r.png", curve, ["x"], None, "duffing")
    n = len(branch.values)
    lines = [y for y in drawn if len(y) == n]
    for k in range(n - 1):
        assert any(np.isfinite(y[k]) and np.isfinite(y[k + 1]) for y in lines), k
