"""Response curves own their files: ``save`` writes a versioned JSON document (or a CSV table) and
``load`` gives the curve back, from the API as from the CLI; a file that is no curve is one error."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.asymptotics import asymptotic
from pendviz.errors import InputError
from pendviz.periodic import PeriodicCurve
from pendviz.steady import ResponseCurve, frequency_response

DUFFING = {"alpha": 0.1, "mu": 0.01, "F": 0.02}


@pytest.fixture(scope="module")
def response() -> ResponseCurve:
    res = asymptotic(pendviz.load_model("duffing", **DUFFING), resonances=["Omega ≈ ω[x]"])
    return frequency_response(res, "Omega", (0.95, 1.08), points=120)


def test_a_response_curve_round_trips_through_its_json(response: ResponseCurve, tmp_path: Path) -> None:
    """save → load gives every branch's values, amplitudes, fixed points, both stability verdicts,
    eigenvalues and validity, the folds and the modes' labels back exactly; the document names its
    schema, model and parameters."""
    path = response.save(tmp_path / "r.json")
    doc = json.loads(path.read_text())
    assert doc["schema"] == "pendviz.response-curve/1" and doc["model"] == "duffing"
    assert doc["parameters"]["F"] == 0.02 and doc["resonances"] == ["Omega ≈ ω[x]"]
    back = ResponseCurve.load(path)
    assert len(back.branches) == len(response.branches) and back.vary == "Omega"
    for a, b in zip(response.branches, back.branches):
        assert a.kind == b.kind
        np.testing.assert_array_equal(a.values, b.values)
        np.testing.assert_array_equal(a.states, b.states)
        np.testing.assert_array_equal(a.stable, b.stable)
        np.testing.assert_array_equal(a.stable_rh, b.stable_rh)
        np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)
        for name in a.amplitudes:
            np.testing.assert_array_equal(a.amplitudes[name], b.amplitudes[name])
    assert sorted((p.kind, p.value) for p in back.points) == sorted((p.kind, p.value) for p in response.points)
    assert len(back.folds) == 2 and back.modes == response.modes


def test_the_cli_s_json_loads_the_same_way(tmp_path: Path) -> None:
    """`frequency-response --json` writes the library's document: ResponseCurve.load reads it."""
    import subprocess
    import sys

    args = ["frequency-response", "duffing", *[f"--set={k}={v}" for k, v in DUFFING.items()], "-r", "Omega ≈ ω[x]"]
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", *args, "--vary", "Omega", "--range", "0.95:1.08:120", "--json", "c.json",
         "--csv", "c.csv"], capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    curve = ResponseCurve.load(tmp_path / "c.json")
    assert len(curve.folds) == 2 and curve.parameters["F"] == 0.02
    rows = (tmp_path / "c.csv").read_text().splitlines()
    assert rows[0].startswith("branch,kind,value,stable") and len(rows) == 1 + sum(
        len(b.values) for b in curve.branches
    )


def test_a_file_that_is_no_curve_is_one_clear_error(tmp_path: Path) -> None:
    """Another document, a newer schema, a format without a writer: InputError naming the file."""
    (tmp_path / "x.json").write_text(json.dumps({"hello": 1}))
    with pytest.raises(InputError, match="no pendviz.response-curve document"):
        ResponseCurve.load(tmp_path / "x.json")
    (tmp_path / "y.json").write_text(json.dumps({"schema": "pendviz.periodic-curve/9", "branches": []}))
    with pytest.raises(InputError, match="up to version 1"):
        PeriodicCurve.load(tmp_path / "y.json")
    with pytest.raises(InputError, match="unknown format"):
        PeriodicCurve("duffing", "Omega").save(tmp_path / "z.txt")
