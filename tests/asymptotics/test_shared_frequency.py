"""Excitations that share a frequency act on a mode together: series-springs' transverse force
(Wt) and moment (WM) at Wt = WM = 3 rad/s both drive the bar's mode near ω_φ = 3.16."""

from __future__ import annotations

import numpy as np
import sympy as sp

import pendviz
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.steady import frequency_response

LOADS = ("Fr", "Ft", "M0", "a", "b")


def _model(**extra: float) -> pendviz.Model:
    base = pendviz.load_model("series-springs")
    return base.with_parameters(**{k: base.parameters[k] * 0.1 for k in LOADS}, **extra)


def _error(model: pendviz.Model, resonances: list[str] | str) -> tuple[float, pendviz.asymptotics.Asymptotic]:
    t = np.linspace(0.0, 60.0, 3000)
    run = pendviz.simulate(model, t_end=t[-1], t_eval=t, rtol=1e-11, atol=1e-13)
    res = asymptotic(model, resonances=resonances)
    err = accuracy(res.approximate(t), run)
    return max(v["max"] / (np.ptp(run.q[:, i]) / 2) for i, v in enumerate(err.values())), res


def test_the_moment_at_the_shared_frequency_enters_the_slow_flow_and_the_overlay_improves():
    """Declaring 'Wt ≈ ω[phi]' keeps the moment M0 (WM = Wt) in the slow flow, says so, and the
    overlay error falls against the same analysis with the moment's frequency a hair away (then
    non-resonant, left out): 9.9 % → 6.6 %. 'auto' does the same; declaring both is accepted."""
    tied, res = _error(_model(), ["Wt ≈ ω[phi]"])
    apart, other = _error(_model(WM=3.0 * (1 + 1e-9)), ["Wt ≈ ω[phi]"])
    M0 = sp.Symbol("M0")
    assert any(eq.has(M0) for eq in res.cartesian().equations.values())
    assert not any(eq.has(M0) for eq in other.cartesian().equations.values())
    assert any("WM = Wt: the excitation at WM is expressed through Wt" in w for w in res.warnings)
    assert tied < 0.75 * apart, (tied, apart)
    auto, res_auto = _error(_model(), "auto")
    assert "Wt ≈ ω[phi]" in [r.relation for r in res_auto.used] and abs(auto - tied) < 0.01
    both = asymptotic(_model(), resonances=["Wt ≈ ω[phi]", "WM ≈ ω[phi]"])
    assert [r.relation for r in both.used] == ["Wt ≈ ω[phi]"]


def test_a_response_curve_through_the_shared_frequency_keeps_both_loads():
    """Varying Wt moves the shared frequency: the curve exists (no 'dependent relations' refusal)
    and away from the peak (at Wt = 2.8, nearly linear) the response grows with the moment in the
    ratio of the two loads' forcing terms (0.161·Ft + 0.164·M0 over 0.161·Ft, ≈ 1.25)."""
    peaks = []
    for scale in (0.0, 1.0):
        model = _model()
        model = model.with_parameters(M0=model.parameters["M0"] * scale)
        curve = frequency_response(asymptotic(model, resonances=["Wt ≈ ω[phi]"]), "Wt", np.linspace(2.8, 3.4, 150))
        first = curve.branches[0]
        assert first.values[0] == 2.8
        peaks.append(float(first.amplitudes["a1"][0]))
    assert 1.15 < peaks[1] / peaks[0] < 1.35, peaks


def test_a_whole_multiple_is_expressed_through_its_base_frequency_with_the_same_motion():
    """A moment at WM = 2·Wt is one harmonic of Wt in the expansion (said in a warning); where no
    declared relation couples the two, the approximate motion equals that of the analysis with
    WM a hair off (two separate frequencies), to round-off."""
    t = np.linspace(0.0, 60.0, 600)
    tied = asymptotic(_model(WM=6.0), resonances=["Wt ≈ ω[phi]"])
    apart = asymptotic(_model(WM=6.0 * (1 + 1e-9)), resonances=["Wt ≈ ω[phi]"])
    assert any("WM = 2·Wt" in w for w in tied.warnings) and not any("WM" in w for w in apart.warnings)
    np.testing.assert_allclose(tied.approximate(t).q, apart.approximate(t).q, atol=1e-8)
