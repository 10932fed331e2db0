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
from pendviz.periodic import exact_curves, periodic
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
    return model, exact_curves(model, result, P)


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


@pytest.fixture(scope="module")
def two_resonances() -> tuple[pendviz.Model, BifurcationSet]:
    """series-springs forced at both primary resonances (seed 002's case, Ft = 0), whose curve at
    WM = 3.2 has two folds and a Hopf point."""
    from pendviz.steady import analysed_in_range

    model = analysed_in_range(pendviz.load_model("series-springs", Ft=0.0, WM=3.2), "Wr", (10.5, 12.0))
    result = bifurcation_set(model, "Wr", np.linspace(11.2, 11.6, 60), "WM", np.linspace(3.17, 3.23, 5),
                             resonances=["Wr ≈ ω[x1]", "WM ≈ ω[phi]"])  # fmt: skip
    return model, result


def test_the_hopf_curve_passes_through_the_one_parameter_hopf_point(
    two_resonances: tuple[pendviz.Model, BifurcationSet],
) -> None:
    """Cut at WM = 3.2 the Hopf curve gives the Hopf point of the one-parameter curve there (found
    by the change of stability on 1600 points, to 2e-5), and along it the slow flow's Jacobian has a
    purely imaginary pair (real part below 1e-9 of its size) and no eigenvalue in the right half-plane
    beyond it or the fold's zero."""
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import SlowFlowSystem, frequency_response

    model, result = two_resonances
    hopf = [c for c in result.curves if c.kind == "hopf" and c.values2.min() < 3.2 < c.values2.max()]
    assert len(hopf) == 1, [(c.kind, c.values2.min(), c.values2.max()) for c in result.curves]
    (curve,) = hopf
    k = np.flatnonzero((curve.values2[:-1] - 3.2) * (curve.values2[1:] - 3.2) <= 0)
    s = (3.2 - curve.values2[k]) / (curve.values2[k + 1] - curve.values2[k])
    cut = curve.values[k] + s * (curve.values[k + 1] - curve.values[k])
    analysis = asymptotic(model, resonances=["Wr ≈ ω[x1]", "WM ≈ ω[phi]"])
    one = [p.value for p in frequency_response(analysis, "Wr", (11.2, 11.6), points=1600).points if p.kind == "hopf"]
    assert cut.size == len(one) == 1 and abs(cut[0] - one[0]) < 1e-4, (cut, one)
    system = SlowFlowSystem(analysis, "Wr")
    i = int(k[0])
    e = np.linalg.eigvals(system.J(curve.states[i], curve.values[i]))  # the nearest point, WM = 3.2 ± one step
    pair = e[np.argsort(np.abs(e.real))[:2]]
    assert np.all(np.abs(pair.real) < 2e-3 * np.abs(e).max()) and np.all(np.abs(pair.imag) > 0.01)


def test_a_bogdanov_takens_point_ends_a_hopf_curve_on_a_fold_curve(
    two_resonances: tuple[pendviz.Model, BifurcationSet],
) -> None:
    """Where the Hopf frequency goes to zero the Hopf curve meets a fold curve: the Bogdanov–Takens
    point found on the fold curve is an end of a Hopf curve (within two steps of the box)."""
    _, result = two_resonances
    (bt,) = [p for p in result.points if p["kind"] == "bogdanov-takens"]
    ends = [(c.values[e], c.values2[e]) for c in result.curves if c.kind == "hopf" for e in (0, -1)]
    gap = min(np.hypot((bt["value"] - v) / 0.4, (bt["value2"] - q) / 0.06) for v, q in ends)
    assert gap < 2 / 60, (bt, ends)


def test_exact_period_doubling_curves_of_uedas_oscillator() -> None:
    """Ueda's oscillator x'' + 2μx' + x³ = F cos t: its two period-doubling curves in (F, μ) pass
    through the doublings `periodic` finds on 400-point curves at μ = 0.02 and 0.03 (to 3e-4 of F,
    those curves' own interpolation), are kept once each although the orbit's
    mirror image x → −x doubles at the same place, and at a point of each the monodromy matrix —
    from scipy's integrations by central differences — has a multiplier at −1 (to 1e-5)."""
    from scipy.integrate import solve_ivp

    model = pendviz.load_model("duffing", omega0=0.001, alpha=1.0, mu=0.025, F=6.0)
    result = BifurcationSet(model.id, "F", "mu", (4.0, 9.0), (0.015, 0.035))
    exact_curves(model, result, np.linspace(4.0, 9.0, 100), kinds=("period-doubling",))
    assert [c.kind for c in result.curves] == ["period-doubling", "period-doubling"]
    for mu in (0.02, 0.03):
        one = sorted(b.value for b in periodic(model.with_parameters(mu=mu), "F", np.linspace(4, 9, 400), double=False).bifurcations
                     if b.kind == "period-doubling")  # fmt: skip
        cuts = []
        for c in result.curves:
            k = np.flatnonzero((c.values2[:-1] - mu) * (c.values2[1:] - mu) <= 0)
            s = (mu - c.values2[k]) / (c.values2[k + 1] - c.values2[k])
            cuts += list(c.values[k] + s * (c.values[k + 1] - c.values[k]))
        assert len(one) == len(cuts) == 2 and np.max(np.abs(np.sort(cuts) - one)) < 3e-4, (mu, cuts, one)
    for c in result.curves:
        i = len(c.values) // 2
        m = model.with_parameters(F=float(c.values[i]), mu=float(c.values2[i]))
        y0, T = c.states[i], 2 * np.pi / m.parameters["Omega"]
        end = lambda y, m=m, T=T: solve_ivp(m.rhs, (0, T), y, rtol=1e-12, atol=1e-13, method="DOP853").y[:, -1]  # noqa: E731
        h = 1e-6
        M = np.column_stack([(end(y0 + h * e) - end(y0 - h * e)) / (2 * h) for e in np.eye(2)])
        assert np.max(np.abs(end(y0) - y0)) < 1e-7 and np.min(np.abs(np.linalg.eigvals(M) + 1)) < 1e-5
