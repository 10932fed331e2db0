"""Frequency-response curves of the slow flow against closed forms and against sweeps of the full
equations; eigenvalue and Routh–Hurwitz stability agree everywhere."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz.asymptotics import asymptotic
from pendviz.steady import frequency_response, hurwitz_determinants, numerical_sweeps, stability

W0, ALPHA, MU = 1.0, 0.1, 0.01


def _duffing(F: float):
    model = pendviz.load_model("duffing", omega0=W0, alpha=ALPHA, mu=MU, F=F, Omega=1.0)
    return model, asymptotic(model, resonances=["Omega ≈ ω[x]"])


def _agree(curve) -> None:
    for b in curve.branches:
        assert np.array_equal(b.stable, b.stable_rh), "eigenvalues and Routh–Hurwitz disagree"


def test_duffing_branches_satisfy_the_closed_form_and_its_stability():
    """[μ² + (σ − 3αa²/8ω₀)²] a² = F²/(4ω₀²) at every point; stable iff
    μ² + (σ − 3αa²/8ω₀)(σ − 9αa²/8ω₀) > 0 (Nayfeh & Mook §4.1); folds where da/dσ is infinite."""
    F = 0.02
    _, res = _duffing(F)
    curve = frequency_response(res, "Omega", (0.95, 1.08), points=400)
    _agree(curve)
    assert len(curve.branches) == 1
    b = curve.branches[0]
    s, a = b.values - W0, b.amplitudes["a1"]
    k = 3 * ALPHA / (8 * W0)
    assert np.abs((MU**2 + (s - k * a**2) ** 2) * a**2 - F**2 / (4 * W0**2)).max() < 1e-12
    closed = MU**2 + (s - k * a**2) * (s - 3 * k * a**2) > 0
    assert np.array_equal(closed, b.stable)
    assert not b.stable.all() and b.stable.any()
    folds = sorted(p.value for p in curve.folds)
    assert len(folds) == 2
    for p in curve.folds:  # ∂G/∂(a²) = 0 on G = 0 with G = [μ² + (σ − k a²)²] a² − F²/4ω₀²
        sig, a2 = p.value - W0, p.amplitudes["a1"] ** 2
        dG = MU**2 + (sig - k * a2) ** 2 - 2 * k * a2 * (sig - k * a2)
        assert abs(dG) < 2e-3 * MU**2 * 100


def test_below_critical_forcing_the_curve_is_single_valued():
    _, res = _duffing(0.002)
    curve = frequency_response(res, "Omega", (0.95, 1.08), points=300)
    _agree(curve)
    assert not curve.folds
    assert np.all(np.diff(curve.branches[0].values) > 0) and curve.branches[0].stable.all()


def test_numerical_sweeps_jump_near_the_predicted_folds():
    """Above critical forcing the up-sweep drops near the upper fold, the down-sweep jumps up near
    the lower one (within two sweep steps)."""
    model, res = _duffing(0.02)
    folds = sorted(p.value for p in frequency_response(res, "Omega", (0.95, 1.08), points=400).folds)
    values = np.linspace(0.95, 1.08, 53)
    step = values[1] - values[0]
    up, down = numerical_sweeps(model, "Omega", values, workers=2)
    ju = int(np.argmax(np.abs(np.diff(up.harmonic["x"]))))
    jd = int(np.argmax(np.abs(np.diff(down.harmonic["x"]))))
    assert abs(0.5 * (up.values[ju] + up.values[ju + 1]) - folds[1]) < 2 * step
    assert abs(0.5 * (down.values[jd] + down.values[jd + 1]) - folds[0]) < 2 * step
    assert up.harmonic["x"][ju] > 3 * up.harmonic["x"][ju + 1]  # a jump, not a slope
    # where the amplitude is small the first-harmonic amplitude is the asymptotic one (to the
    # method's own O(σ/ω) at these detunings)
    curve = frequency_response(res, "Omega", (0.95, 1.08), points=400)
    b = curve.branches[0]
    low = b.values < folds[0]  # the single-valued part below the folds
    for v, h in zip(up.values[:5], up.harmonic["x"][:5]):
        assert h == pytest.approx(np.interp(v, b.values[low], b.amplitudes["a1"][low]), rel=0.04)


def test_elastic_pendulum_saturation_curve_has_its_branch_points():
    """Forced at the spring frequency (2:1): the single-mode branch (a_θ = 0) and the coupled
    branches leaving it at two pitchforks (the swing's phase symmetry breaks: mirror-image branches);
    stability verdicts agree."""
    model = pendviz.load_model("elastic-pendulum", F=0.1, cu=0.1, ctheta=0.02, Omega=5.4249)
    res = asymptotic(model, resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"], order=2)
    curve = frequency_response(res, "Omega", (5.2, 5.65), points=300)
    _agree(curve)
    kinds = [b.kind for b in curve.branches]
    assert kinds[0] == "from linear" and "from branch point" in kinds
    assert len([p for p in curve.points if p.kind == "pitchfork"]) >= 2
    single = curve.branches[0]
    assert np.abs(single.amplitudes["a1"]).max() < 1e-9  # swing not excited on it
    coupled = next(b for b in curve.branches if b.kind == "from branch point")
    assert coupled.amplitudes["a1"].max() > 1e-3


def test_series_springs_primary_curve_matches_the_full_equations_at_small_amplitude():
    """seed 002's system, primary resonance of the (damped) spring mode under the radial force,
    other excitations off: asymptotic and numerical first-harmonic amplitudes of x1 agree within
    5 % for |σ| ≤ 2 % of ω."""
    model = pendviz.load_model("series-springs", Ft=0.0, M0=0.0, a=0.0, b=0.0, Fr=0.5, Wr=11.0)
    w = model.natural_frequencies()[1]
    res = asymptotic(model, resonances=["Wr ≈ ω[x1]"])
    curve = frequency_response(res, "Wr", (w - 0.5, w + 0.5), points=200)
    _agree(curve)
    values = np.linspace(w - 0.2, w + 0.1, 4)
    up, _ = numerical_sweeps(model, "Wr", values, workers=1, transient=100, measure=10)
    b = curve.branches[0]
    j = res.mode_names.index("x1")
    assert np.all(np.diff(b.values) > 0)  # single-valued here
    for v, h in zip(up.values, up.harmonic["x1"]):
        assert h == pytest.approx(np.interp(v, b.values, b.amplitudes[f"a{j + 1}"]), rel=0.05)


def test_trbp_curve_has_stable_and_unstable_branches():
    """trbp, seed 000's ordering, primary resonance of link 3 (f₃ = 0.001, μ₂ = 0.004): the curve
    a₃(σ₃) bends to lower frequency (softening) and has an unstable part between two folds."""
    res = asymptotic(
        pendviz.load_model("trbp", f1=0.0, f2=0.0, f3=0.001, mu2=0.004), ordering="paper", resonances=["P3 ≈ ω[psi3]"]
    )
    curve = frequency_response(res, "sigma3", (-0.03, 0.01), points=300)
    _agree(curve)
    b = curve.branches[0]
    assert b.stable.any() and not b.stable.all()
    assert len(curve.folds) == 2


def test_routh_hurwitz_determinants_by_hand():
    """s³ + 6s² + 11s + 6 = (s+1)(s+2)(s+3): Δ = (6, 60, 360); a Hopf-type matrix is marginal."""
    assert hurwitz_determinants(np.array([6.0, 11.0, 6.0])) == pytest.approx([6, 60, 360])
    J = np.array([[0.0, 1.0], [-1.0, 0.0]])
    s = stability(J)
    assert not s.stable_eigen and not s.stable_rh
    s = stability(np.array([[-1.0, 2.0], [-2.0, -1.0]]))
    assert s.stable_eigen and s.stable_rh


def test_backbones_duffing_and_pendulum():
    """Duffing: ω = ω₀ + 3αa²/(8ω₀), the closed form; the elastic pendulum's swing (away from 2:1)
    softens like a pendulum's."""
    from pendviz.steady import backbone

    res = asymptotic(pendviz.load_model("duffing", omega0=1.3, alpha=0.2, mu=0.0, F=0.0), resonances="none")
    a = np.array([0.0, 0.1, 0.5, 1.0])
    assert backbone(res, "x", a) == pytest.approx(1.3 + 3 * 0.2 * a**2 / (8 * 1.3), rel=1e-12)
    swing = asymptotic(pendviz.load_model("elastic-pendulum", k=40.0), resonances="none")
    w = backbone(swing, "theta", [0.0, 0.1, 0.2])
    assert w[0] > w[1] > w[2]


def test_trbp_asymptotic_and_numerical_curves_agree_at_small_amplitude():
    """trbp (modal ordering, printed inertia groups, moment f₃ = 0.0005 on link 3, μ₂ = 0.02):
    the first-harmonic amplitude of ψ₃ from up-sweeps of the full equations matches a(σ₃) of the
    slow flow within 6 % across the resonance."""
    model = pendviz.load_model("trbp", f1=0.0, f2=0.0, f3=0.0005, mu2=0.02, sigma3=0.0)
    res = asymptotic(model, resonances=["P3 ≈ ω[psi3]"])
    curve = frequency_response(res, "sigma3", (-0.04, 0.03), points=300)
    _agree(curve)
    b = curve.branches[0]
    j = res.mode_names.index("psi3")
    values = np.linspace(-0.04, 0.03, 8)
    up, _ = numerical_sweeps(model, "sigma3", values, workers=1, transient=100, measure=10)
    for v, h in zip(up.values, up.harmonic["psi3"]):
        assert h == pytest.approx(np.interp(v, b.values, b.amplitudes[f"a{j + 1}"]), rel=0.06)


def test_a_diverging_sweep_value_is_a_warning_and_the_rest_is_kept():
    """A softening Duffing oscillator forced hard escapes its well at some frequencies: those values
    are warnings naming them (NaN amplitudes), the others are measured."""
    model = pendviz.load_model("duffing", alpha=-0.5, mu=0.05, F=0.3, Omega=0.9)
    up, down = numerical_sweeps(model, "Omega", np.linspace(0.5, 1.5, 6), workers=1, transient=30, measure=5)
    bad = np.isnan(up.harmonic["x"])
    assert bad.any() and (~bad).any()
    assert len(up.warnings) == int(bad.sum()) and all("Omega = " in w and "diverged" in w for w in up.warnings)


@pytest.mark.parametrize("vary", ["omega0", "alpha"])
def test_structural_parameter_curves_satisfy_the_closed_form(vary):
    """Varying a structural parameter (ω₀ or α) re-derives the slow flow along the range: every
    point still satisfies [μ² + (σ − 3αa²/8ω₀)²] a² = F²/(4ω₀²) with σ = Ω − ω₀, stability is the
    closed form's, eigenvalues and Routh–Hurwitz agree, and the hysteresis folds are found."""
    mu, F, W, alpha = 0.01, 0.02, 1.02, 0.1
    model = pendviz.load_model("duffing", alpha=alpha, mu=mu, F=F, Omega=W, omega0=1.0)
    res = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    span = (0.97, 1.03) if vary == "omega0" else (0.0, 0.3)
    curve = frequency_response(res, vary, span, points=200)
    _agree(curve)
    b = curve.branches[0]
    w0 = b.values if vary == "omega0" else np.ones_like(b.values)
    al = b.values if vary == "alpha" else np.full_like(b.values, alpha)
    a, s = b.amplitudes["a1"], W - w0
    assert np.abs((mu**2 + (s - 3 * al * a**2 / (8 * w0)) ** 2) * a**2 - F**2 / (4 * w0**2)).max() < 1e-9
    closed = mu**2 + (s - 3 * al * a**2 / (8 * w0)) * (s - 9 * al * a**2 / (8 * w0)) > 0
    assert np.array_equal(closed, b.stable)
    assert len(curve.folds) == 2


def _ascending(x: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    order = np.argsort(x)
    return x[order], a[order]


def test_the_sweeps_measure_the_swing_of_a_2to1_pendulum_at_half_the_forcing():
    """The elastic pendulum forced at its spring frequency saturates: the spring's amplitude drops
    and the swing θ takes the energy at Ω/2. Measured at Ω, the swing read ≈ 0 on every value; at
    the frequency of its mode (Ω/2, from the relations) it follows the stable coupled branch within
    10 %, as the spring does."""
    from fractions import Fraction

    model = pendviz.load_model("elastic-pendulum", F=0.1, cu=0.1, ctheta=0.02, Omega=5.4249)
    res = asymptotic(model, resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"], order=2)
    ratios = {res.mode_names[j]: k for j, k in res.response_ratios("Omega").items()}
    assert ratios == {"theta": Fraction(1, 2), "u": Fraction(1)}
    values = np.linspace(5.35, 5.5, 6)
    up, _ = numerical_sweeps(model, "Omega", values, transient=100, measure=20, workers=1, ratios=ratios)
    assert up.ratios == {"theta": Fraction(1, 2)}
    curve = frequency_response(res, "Omega", (5.2, 5.65), points=300)
    swinging = [(b.values[on], b.amplitudes["a1"][on]) for b in curve.branches
                if (on := b.stable & (b.amplitudes["a1"] > 1e-3)).sum() > 1]  # fmt: skip
    for v, swing in zip(values, up.harmonic["theta"]):
        expected = [float(np.interp(v, *_ascending(x, a))) for x, a in swinging if x.min() <= v <= x.max()]
        assert expected and swing > 0.1 and min(abs(swing - e) for e in expected) < 0.1 * swing, (v, swing, expected)
