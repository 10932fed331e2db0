"""The validity figure ρ of a multiple-scales answer: small where the expansion is accurate, past
the limit where it is not, present for every point of a curve, in the JSON, and faded in plots."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import pendviz
from pendviz.asymptotics import VALIDITY_LIMIT, accuracy, asymptotic
from pendviz.steady import fixed_points, frequency_response

from ..cli.test_cli import run


def test_duffing_validity_is_the_backbone_shift_and_grows_with_amplitude():
    """For x'' + … + αx³, the nonlinear slow-flow rate is 3αa²/(8ω) of the fast phase (a = 2|A|):
    ρ = 0.0375 a² with α = 0.1 — so ρ < 0.1 up to a ≈ 1.63 and beyond it past."""
    res = asymptotic(pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03, Omega=1.06))
    a = np.array([0.2, 1.0, 1.32, 2.0])
    rho = res.validity((a / 2).astype(complex)[:, None])
    assert np.allclose(rho, 3 * 0.1 * a**2 / 8, rtol=1e-9)
    assert [bool(r < VALIDITY_LIMIT) for r in rho] == [True, True, True, False]


def test_validity_separates_accurate_overlays_from_failed_ones():
    """The triple pendulum at its paper set (overlay error < 1 %) is well inside the limit; trbp at
    its printed set (the overlay misses by over 30 %) is flagged."""
    t = np.linspace(0.0, 30.0, 600)
    good = pendviz.load_model("triple-pendulum")
    approx = asymptotic(good).approximate(t)
    err = accuracy(approx, pendviz.simulate(good, t_end=30.0, t_eval=t, rtol=1e-11, atol=1e-13))
    assert max(v["relative_rms"] for v in err.values()) < 0.01
    assert approx.extra["validity"].max() < 0.2 * VALIDITY_LIMIT
    bad = pendviz.load_model("trbp")
    approx = asymptotic(bad, ordering="paper").approximate(t)
    err = accuracy(approx, pendviz.simulate(bad, t_end=30.0, t_eval=t))
    assert max(v["relative_rms"] for v in err.values()) > 0.3
    assert approx.extra["validity"].max() > VALIDITY_LIMIT


def test_every_curve_point_has_a_validity_and_the_spring_mode_curve_is_flagged(tmp_path: Path):
    """spring-pendulum's spring-mode resonance reaches a ≈ 1.9: its curve carries ρ per point,
    says in a warning how much lies beyond the limit, and the plot draws those points faded."""
    forced = pendviz.load_model("spring-pendulum", f2=0.0, f3=0.0)
    w = forced.natural_frequencies()[2]
    res = asymptotic(forced, resonances=["p1 ≈ ω[xi]"])
    curve = frequency_response(res, "p1", (w - 0.05, w + 0.05), points=120)
    doc = curve.to_dict()
    for b, d in zip(curve.branches, doc["branches"]):
        assert len(d["validity"]) == len(d["values"]) and np.all(np.isfinite(b.validity))
    assert doc["validity_limit"] == VALIDITY_LIMIT
    assert any("beyond the validity of the expansion" in w for w in curve.warnings)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pendviz.plots._response import _branches

    fig, ax = plt.subplots()
    _branches(ax, curve, "a3")
    faded = [line for line in ax.get_lines() if (line.get_alpha() or 1.0) < 1.0]
    assert faded and any("beyond validity" in str(line.get_label()) for line in faded)
    plt.close(fig)


def test_fixed_points_and_the_cli_report_validity(tmp_path: Path):
    """`pendviz asymptotic` prints ρ for each steady state and marks those beyond the limit; the
    JSON holds it per point."""
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03, Omega=1.3)
    points = fixed_points(asymptotic(model))
    assert all(0 <= p.validity for p in points)
    out = run(
        "asymptotic",
        "duffing",
        "--set",
        "F=0.3",
        "--set",
        "Omega=1.3",
        "-r",
        "Omega ≈ ω[x]",
        "--json",
        str(tmp_path / "a.json"),
    )
    assert out.returncode == 0, out.stderr
    doc = json.loads((tmp_path / "a.json").read_text())
    rho = [p["validity"] for p in doc["steady_states"]]
    assert rho and all(r >= 0 for r in rho)
    big = [p for p in doc["steady_states"] if p["validity"] >= VALIDITY_LIMIT]
    assert ("BEYOND VALIDITY" in out.stdout) == bool(big)
    assert big, "F = 0.3 at Ω = 1.3 drives the upper branch past a = 1.63"
