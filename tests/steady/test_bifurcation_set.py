"""Bifurcation sets in two parameters: Duffing's fold curves and cusp against the first-order
closed form, the exact fold curves against the exact one-parameter folds at several forcings, the
regions' stable counts, the files and the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.errors import InputError
from pendviz.periodic import exact_folds, periodic
from pendviz.steady import BifurcationSet, bifurcation_set
from tests.components import rerun_cli

MU, ALPHA = 0.01, 0.1
K = 3 * ALPHA / 8
P = np.linspace(0.95, 1.12, 100)
Q = np.linspace(0.001, 0.05, 21)


@pytest.fixture(scope="module")
def duffing() -> tuple[pendviz.Model, BifurcationSet]:
    model = pendviz.load_model("duffing", alpha=ALPHA, mu=MU, F=0.02)
    result = bifurcation_set(model, "Omega", P, "F", Q, resonances=["Omega ≈ ω[x]"])
    return model, exact_folds(model, result, P)


def test_the_fold_curve_is_the_closed_forms_and_meets_at_its_cusp(
    duffing: tuple[pendviz.Model, BifurcationSet],
) -> None:
    """On G(A) = A[μ² + (σ − kA)²] − F²/4 = 0 (A = a², σ = Ω − 1, k = 3α/8) every point of the
    asymptotic fold curve has dG/dA = 0 too; both folds are one curve, through the cusp at
    σ = √3 μ, A = 2σ/(3k), F² = 4A[μ² + (σ − kA)²] (Nayfeh & Mook §4.1.3)."""
    _, result = duffing
    (curve,) = [c for c in result.curves if c.source == "asymptotic"]
    assert curve.kind == "fold" and curve.values.size > 100
    s, F = curve.values - 1.0, curve.values2
    A = np.sum(curve.states**2, axis=1)
    assert np.max(np.abs(A * (MU**2 + (s - K * A) ** 2) - F**2 / 4)) < 1e-12
    assert np.max(np.abs(MU**2 + (s - K * A) ** 2 - 2 * K * A * (s - K * A))) < 1e-10
    sc = np.sqrt(3) * MU
    Ac = 2 * sc / (3 * K)
    Fc = 2 * np.sqrt(Ac * (MU**2 + (sc - K * Ac) ** 2))
    (cusp,) = [p for p in result.cusps if p["source"] == "asymptotic"]
    assert abs(cusp["value"] - (1 + sc)) < 1e-6 and abs(cusp["value2"] / Fc - 1) < 1e-5
    assert curve.values2.min() == pytest.approx(Fc, rel=1e-4)  # the curve turns at the cusp


def test_exact_fold_curve_passes_through_the_exact_one_parameter_folds(
    duffing: tuple[pendviz.Model, BifurcationSet],
) -> None:
    """At three forcings the exact fold curve, cut at that F, gives the folds `periodic` finds on
    its one-parameter curve there (to 1e-5 in Ω); its cusp lies below the smallest of them."""
    model, result = duffing
    (curve,) = [c for c in result.curves if c.source == "exact"]
    for F in (0.02, 0.03, 0.045):
        k = np.flatnonzero((curve.values2[:-1] - F) * (curve.values2[1:] - F) <= 0)
        s = (F - curve.values2[k]) / (curve.values2[k + 1] - curve.values2[k])
        cut = np.sort(curve.values[k] + s * (curve.values[k + 1] - curve.values[k]))
        one = np.sort([b.value for b in periodic(model.with_parameters(F=F), "Omega", P, double=False).folds()])
        assert cut.size == one.size == (1 if F > 0.04 else 2), (F, cut, one)  # at 0.045 the upper fold is past 1.12
        assert np.max(np.abs(cut - one)) < 1e-5, (F, cut, one)
    (cusp,) = [p for p in result.cusps if p["source"] == "exact"]
    assert 0.0125 < cusp["value2"] < 0.0135 and abs(cusp["value"] - 1.0175) < 1e-3


def test_regions_count_two_stable_states_inside_the_hysteresis_and_one_outside(
    duffing: tuple[pendviz.Model, BifurcationSet],
) -> None:
    _, result = duffing
    (curve,) = [c for c in result.curves if c.source == "asymptotic"]
    regions = result.regions
    values, rows = np.array(regions["values"]), np.array(regions["stable"])
    for i, F in enumerate(regions["values2"]):
        k = np.flatnonzero((curve.values2[:-1] - F) * (curve.values2[1:] - F) <= 0)
        folds = np.sort(curve.values[k])
        if folds.size == 2:
            inside = (values > folds[0] + 0.003) & (values < folds[1] - 0.003)
            outside = (values < folds[0] - 0.003) | (values > folds[1] + 0.003)
            assert np.all(rows[i][inside] == 2) and np.all(rows[i][outside] == 1), F
        elif F < 0.0125:
            assert np.all(rows[i] == 1), F  # below the cusp: one stable state everywhere


def test_the_document_round_trips(duffing: tuple[pendviz.Model, BifurcationSet], tmp_path: Path) -> None:
    _, result = duffing
    doc = json.loads(result.save(tmp_path / "s.json").read_text())
    assert doc["schema"] == "pendviz.bifurcation-set/1"
    assert {"kind", "source", "values", "values2"} <= set(doc["curves"][0]) and len(doc["cusps"]) == 2
    back = BifurcationSet.load(tmp_path / "s.json")
    assert [c.kind for c in back.curves] == [c.kind for c in result.curves]
    assert np.array_equal(back.curves[0].values2, result.curves[0].values2) and back.regions == result.regions


def test_bad_arguments_are_refused_by_name() -> None:
    model = pendviz.load_model("duffing")
    with pytest.raises(InputError, match="vary2='Omega' is the first parameter again"):
        bifurcation_set(model, "Omega", P, "Omega", Q)
    with pytest.raises(InputError, match="range of F: needs at least two different finite values"):
        bifurcation_set(model, "Omega", P, "F", [0.01, 0.01])
    with pytest.raises(InputError, match="vary2='nosuch' is not a parameter of duffing"):
        bifurcation_set(model, "Omega", P, "nosuch", Q)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary2", "Omega", "--range2", "0:1"], "--vary2 'Omega' is --vary again"),
        (["--vary2", "F", "--range2", "0.1:0.1"], "START = STOP"),
        (["--vary2", "nosuch", "--range2", "0:1"], "is not a parameter of duffing"),
    ],
)
def test_bad_input_on_the_command_line_is_one_line_and_exit_2(args: list[str], message: str, tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "bifurcation-set", "duffing", "--vary", "Omega", "--range", "0.9:1.1:50",
         *args, "--json", str(tmp_path / "s.json")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert not (tmp_path / "s.json").exists()


def test_the_verb_writes_json_png_and_a_verified_rrd(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "bifurcation-set", "duffing", f"--set=mu={MU}", f"--set=alpha={ALPHA}",
         "-r", "Omega ≈ ω[x]", "--vary", "Omega", "--range", "0.95:1.12:60", "--vary2", "F", "--range2", "0.001:0.05:9",
         "--json", str(tmp_path / "s.json"), "--png", str(tmp_path / "s.png"), "--rrd", str(tmp_path / "s.rrd")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "cusp (asymptotic) at Omega = 1.0173" in out.stdout, out.stdout
    assert len(json.loads((tmp_path / "s.json").read_text())["regions"]["stable"]) == 9
    assert (tmp_path / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    verify = subprocess.run([rerun_cli(), "rrd", "verify", str(tmp_path / "s.rrd")], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    from rerun.chunk import RrdReader

    entities = {ch.entity_path for ch in RrdReader(str(tmp_path / "s.rrd")).stream()}
    assert {"/set/regions", "/set/fold0", "/set/points"} <= entities, entities
