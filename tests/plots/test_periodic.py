"""The periodic-orbit PNG, read from the matplotlib figure: a long title wraps inside the figure
(a model's parameters ran off both sides), the legend names each kind of line once however
many branches draw it, and the curve's warnings are printed under it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pendviz
from pendviz.periodic import compare, periodic
from pendviz.plots import periodic_png
from pendviz.plots._periodic import TITLE_WIDTH


def test_the_title_wraps_and_the_legend_names_each_line_once(tmp_path: Path) -> None:
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    curve = periodic(model, "Omega", np.linspace(1.05, 1.12, 30), resonances=["Omega ≈ ω[x]"])
    assert len(curve.branches) == 2 and all(b.stable.any() for b in curve.branches)  # both draw a stable line
    result, asymptotic = curve.reference
    curve.warnings.append("a branch reached max_points = 20000 before leaving the range: it is truncated there")
    title = "duffing: periodic orbits against Omega, " + ", ".join(f"p{k}={k / 7:g}" for k in range(30))
    fig = periodic_png(tmp_path / "p.png", curve, "x", comparison=compare(curve, asymptotic, result), title=title)
    top = fig.axes[0]
    lines = top.get_title().splitlines()
    assert len(lines) > 1 and max(len(line) for line in lines) <= TITLE_WIDTH
    assert " ".join(lines) == title
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert len(labels) == len(set(labels)) and "exact, period 1T, stable" in labels
    assert any("note: a branch reached max_points" in t.get_text() for t in fig.texts)  # said on the figure
    assert (tmp_path / "p.png").stat().st_size > 10_000
