"""The bifurcation PNG says on the figure what its points are not (a strobe that is no Poincaré
section was a warning on stderr and in the JSON only), and its long titles wrap."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pendviz import plots


def test_the_diagram_prints_its_notes_and_wraps_its_title(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    seen: list[list[str]] = []
    save = Figure.savefig

    def record(fig: Figure, *args, **kwargs):
        seen.append([t.get_text() for t in fig.texts] + [ax.get_title() for ax in fig.axes])
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    note = "strobing at the period of Wt = 3 is no Poincaré section: Wr = 8 is not a whole multiple of it, " * 2
    values = np.linspace(2.9, 3.4, 4)
    points = [np.random.default_rng(k).normal(size=(20, 6)) for k in range(4)]
    plots.bifurcation(
        tmp_path / "b.png", values, points, 0, ("Wt (rad/s)", "x1"), "series-springs: " + "x" * 150, [note]
    )
    texts = seen[0]
    assert any(" ".join(t.split()) == " ".join(f"note: {note}".split()) for t in texts), texts
    title = texts[-1]
    assert "\n" in title and max(len(line) for line in title.splitlines()) <= 100
    assert (tmp_path / "b.png").stat().st_size > 5_000
