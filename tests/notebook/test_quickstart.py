"""examples/notebooks/quickstart.ipynb, executed by a real Jupyter kernel (nbclient): each result
displays itself — equations as LaTeX, curves and runs as figures, the recording in Rerun's
notebook viewer."""

from __future__ import annotations

import base64
import shutil
from pathlib import Path

import pytest

from tests.components import require

NOTEBOOK = Path(__file__).parents[2] / "examples" / "notebooks" / "quickstart.ipynb"


@pytest.fixture(scope="module")
def executed(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    try:
        import nbclient
        import nbformat
    except ImportError:
        require("nbclient and nbformat (the test extra)", None)
    folder = tmp_path_factory.mktemp("nb")
    shutil.copy(NOTEBOOK, folder / NOTEBOOK.name)
    nb = nbformat.read(folder / NOTEBOOK.name, as_version=4)
    nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(folder)}}
    ).execute()
    return nb, folder


def _outputs(nb, marker: str) -> list[dict]:  # type: ignore[no-untyped-def]
    cell = next(c for c in nb.cells if c.cell_type == "code" and marker in c.source)
    assert not any(o.output_type == "error" for o in cell.outputs), cell.outputs
    return [o for o in cell.outputs if o.output_type in ("execute_result", "display_data")]


def test_the_model_shows_its_derived_equations(executed) -> None:  # type: ignore[no-untyped-def]
    latex = _outputs(executed[0], "model  #")[0]["data"]["text/latex"]
    assert r"\cos{\left(\Omega t \right)}" in latex and "M_{11}" in latex and "f_{1}" in latex


def test_the_analysis_shows_its_modulation_equations(executed) -> None:  # type: ignore[no-untyped-def]
    latex = _outputs(executed[0], "res = asymptotic")[0]["data"]["text/latex"]
    assert r"\dot{a_{1}}" in latex and r"\dot{\gamma_{1}}" in latex and latex.count("aligned") == 4


@pytest.mark.parametrize("marker", ["curve = frequency_response", "run = pendviz.simulate"])
def test_curves_and_runs_show_as_figures(executed, marker: str) -> None:  # type: ignore[no-untyped-def]
    png = base64.b64decode(_outputs(executed[0], marker)[0]["data"]["image/png"])
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_the_curve_has_its_two_folds(executed) -> None:  # type: ignore[no-untyped-def]
    text = _outputs(executed[0], "p.kind")[0]["data"]["text/plain"]
    assert text.count("'fold'") == 2


def test_the_recording_plays_in_rerun_s_notebook_viewer(executed) -> None:  # type: ignore[no-untyped-def]
    outputs = _outputs(executed[0], "show(result)")
    widgets = [o for o in outputs if "rerun_notebook.Viewer" in o["data"].get("text/plain", "")]
    assert len(widgets) == 1, outputs  # one viewer: show() displays it and returns nothing
    assert (executed[1] / "recordings" / "duffing.rrd").exists()


def test_the_exact_periodic_orbits_show_as_a_figure(executed) -> None:  # type: ignore[no-untyped-def]
    """The cell the notebook's first line promises: the exact orbits, a figure of their curve."""
    png = base64.b64decode(_outputs(executed[0], "exact = periodic")[0]["data"]["image/png"])
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
