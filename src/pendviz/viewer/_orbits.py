"""The viewer's periodic-orbit picker (``pendviz serve MODEL --periodic FILE.json``): the curve of a
``pendviz periodic --json`` document as a plot, a branch and an orbit to pick on it (the cursor on
the curve, the orbit's value, stability, period and multipliers), and a button that animates that
orbit: the model at the orbit's parameters run from the orbit's state, the exact orbit as its
ghost (an unstable orbit's run leaves its ghost as time goes on)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError

STABLE, UNSTABLE, CURSOR = "#1f5fd0", "#d03030", "#000000"


class OrbitPicker:
    """The GUI folder of the picker, bound to ``viewer`` (which animates the chosen orbit with
    :meth:`animate`)."""

    def __init__(self, viewer: Any, doc: dict[str, Any]) -> None:
        branches = doc.get("branches") or []
        if doc.get("model") != viewer.model.id or not branches:
            raise InputError(
                f"--periodic: the document holds {len(branches)} branch(es) of {doc.get('model')!r}; "
                f"allowed: `pendviz periodic {viewer.model.id} --json` output with at least one branch"
            )
        self.viewer, self.doc, self.vary = viewer, doc, str(doc["vary"])
        self.coordinate = _main_coordinate(doc)
        gui = viewer.server.gui
        self.folder = gui.add_folder("Periodic orbits")
        with self.folder:
            labels = tuple(f"{i}: {b.get('kind', '')}, {len(b['values'])} orbits" for i, b in enumerate(branches))
            self.branch = gui.add_dropdown("Branch", options=labels, initial_value=labels[0])
            self.orbit = gui.add_slider(
                "Orbit", min=0, max=max(1, len(branches[0]["values"]) - 1), step=1, initial_value=0
            )
            self.card = gui.add_markdown("")
            self.button = gui.add_button("Animate this orbit")
            self.plot = gui.add_uplot(
                data=self._data(0, 0),
                series=(
                    {"label": self.vary},
                    {"label": f"{self.coordinate} stable", "stroke": STABLE, "width": 1.5},
                    {"label": "unstable", "stroke": UNSTABLE, "width": 1.5, "dash": [5, 3]},
                    {"label": "orbit", "stroke": CURSOR, "width": 0, "points": {"show": True, "size": 9}},
                ),
                title=f"{self.coordinate} amplitude against {self.vary}",
                aspect=1.4,
                scales=self._scales(),
            )
        self.branch.on_update(lambda _: self._branch_changed())
        self.orbit.on_update(lambda _: self._show())
        self.button.on_click(lambda event: self._animate(event.client))
        self._show()

    def remove(self) -> None:
        """Take the picker off the page (a new curve replaces it)."""
        self.folder.remove()

    def _scales(self) -> dict[str, Any]:
        """A numeric x axis, and a fixed y range over every branch (uPlot's own range would be
        poisoned by the NaN that leave gaps between the stable and unstable parts)."""
        top = max(float(np.nanmax(np.abs(b["amplitudes"][self.coordinate]))) for b in self.doc["branches"])
        return {"x": {"time": False}, "y": {"auto": False, "range": (0.0, 1.1 * top if top > 0 else 1.0)}}

    def _index(self) -> tuple[int, int]:
        b = int(str(self.branch.value).split(":", 1)[0])
        n = len(self.doc["branches"][b]["values"])
        return b, min(max(int(self.orbit.value), 0), n - 1)

    def _branch_changed(self) -> None:
        b, _ = self._index()
        self.orbit.max = max(1, len(self.doc["branches"][b]["values"]) - 1)
        self.orbit.value = 0
        self._show()

    def _data(self, b: int, k: int) -> tuple[np.ndarray, ...]:
        """The branch's curve (stable and unstable parts as two series, NaN elsewhere) and the
        cursor at orbit k, on the branch's values."""
        branch = self.doc["branches"][b]
        x = np.array(branch["values"], dtype=float)
        a = np.array(branch["amplitudes"][self.coordinate], dtype=float)
        stable = np.array(branch["stable"], dtype=bool)
        cursor = np.full(x.size, np.nan)
        cursor[k] = a[k]
        order = np.argsort(x, kind="stable")  # uPlot wants x ascending: a fold's turn shows as both sides
        return x[order], np.where(stable, a, np.nan)[order], np.where(~stable, a, np.nan)[order], cursor[order]

    def _show(self) -> None:
        b, k = self._index()
        branch = self.doc["branches"][b]
        mu = [abs(complex(re, im)) for re, im in branch["multipliers"][k]]
        self.card.content = (
            f"**{self.vary} = {branch['values'][k]:.6g}**, "
            f"{'stable' if branch['stable'][k] else '**unstable**'}, period {branch['period'][k]:.6g}  \n"
            f"{self.coordinate} amplitude {branch['amplitudes'][self.coordinate][k]:.4g}; "
            f"|multipliers| {', '.join(f'{m:.4g}' for m in sorted(mu, reverse=True))}"
        )
        self.plot.data = self._data(b, k)

    def _animate(self, client: Any) -> None:
        b, k = self._index()
        try:
            self.viewer.animate_orbit(self.doc, b, k)
        except InputError as e:
            self.viewer._notify(client, "Not animated", str(e))


def _main_coordinate(doc: dict[str, Any]) -> str:
    """The coordinate the curve is drawn in: the comparison's, else the one of largest amplitude."""
    comparison = doc.get("comparison") or {}
    if comparison.get("coordinate"):
        return str(comparison["coordinate"])
    amplitudes = doc["branches"][0]["amplitudes"]
    return max(amplitudes, key=lambda c: float(np.nanmax(np.abs(amplitudes[c]))) if len(amplitudes[c]) else 0.0)
