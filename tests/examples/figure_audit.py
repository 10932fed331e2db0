"""The figures an example saves, seen as matplotlib objects: run the example under :data:`AUDIT`
(``python -c AUDIT EXAMPLE ARGS...``), whose last stdout line is ``AUDIT [...]``, then
:func:`check_figures` on what it recorded."""

from __future__ import annotations

import json
from typing import Any

# Run in the example's process: every Figure.savefig records its axes' labels and whether each
# panel has any non-zero data, then saves as usual.
AUDIT = """
import json, runpy, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
from matplotlib.figure import Figure
found = []
original = Figure.savefig
def savefig(self, fname, *a, **k):
    panels = []
    for ax in self.axes:
        data = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
        nonzero = any(np.nanmax(np.abs(d)) > 0 for d in data if d.size) if data else bool(ax.collections or ax.images)
        panels.append({"x": ax.get_xlabel(), "y": ax.get_ylabel(), "nonzero": bool(nonzero), "shared_x": bool(ax.get_shared_x_axes().get_siblings(ax)[1:])})
    found.append({"file": str(fname), "panels": panels})
    return original(self, fname, *a, **k)
Figure.savefig = savefig
sys.argv = sys.argv[1:]
import os
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))  # as `python EXAMPLE` does
try:
    runpy.run_path(sys.argv[0], run_name="__main__")
finally:
    print("AUDIT " + json.dumps(found))
"""

UNITS = ("(rad", "(m", "(s", "(dimensionless", "(1/", "(N", "rad/", "(J", "per unit τ", "(%")
"""What an axis label's unit starts with (in parentheses), or a rate's unit."""


def parse(stdout: str) -> list[dict[str, Any]]:
    return json.loads(next(line for line in stdout.splitlines() if line.startswith("AUDIT "))[6:])


def check_figures(audit: list[dict[str, Any]]) -> None:
    """Every panel of every saved figure: some non-zero data; a y label with a unit, and an x label
    with a unit unless the panel shares its x axis with one below that has it."""
    assert audit, "the example saved no figure"
    for figure in audit:
        for panel in figure["panels"]:
            assert panel["nonzero"], f"an all-zero panel in {figure['file']}"
            labels = [panel["y"]] + ([panel["x"]] if panel["x"] or not panel["shared_x"] else [])
            for label in labels:
                text = label.replace("[", "(")
                assert any(u in text for u in UNITS), f"{figure['file']}: axis label {label!r} has no unit"
