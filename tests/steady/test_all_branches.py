"""Every branch of a response curve, also those that touch neither the start of the range nor a
branch point: the nontrivial 1/3-subharmonic responses of a hard-forced Duffing oscillator, an
isola, and the upper branch of a softening resonance — each against an independent closed form."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

import pendviz
from pendviz.asymptotics import asymptotic
from pendviz.steady import fixed_points, frequency_response

MU, ALPHA, W0 = 0.01, 0.1, 1.0


def _subharmonic_roots(omega: float, F: float) -> list[float]:
    """Nayfeh & Mook §4.1.3: with Λ = F/(2(ω₀² − Ω²)) and Ω = 3ω₀ + σ, the nontrivial steady
    states satisfy μ² + (σ/3 − 3αΛ²/ω₀ − 3αa²/(8ω₀))² = 9α²Λ²a²/(16ω₀²), a quadratic in a²."""
    lam = F / (2 * (W0**2 - omega**2))
    c0 = (omega - 3 * W0) / 3 - 3 * ALPHA * lam**2 / W0
    k = 3 * ALPHA / (8 * W0)
    quad = [k * k, -2 * c0 * k - 9 * ALPHA**2 * lam**2 / (16 * W0**2), MU**2 + c0**2]
    ys = np.roots(quad)
    return sorted(float(np.sqrt(y.real)) for y in ys if abs(y.imag) < 1e-12 and y.real > 0)


def _subharmonic(F: float, omega: float):
    model = pendviz.load_model("duffing", mu=MU, alpha=ALPHA, omega0=W0, F=F, Omega=omega)
    return asymptotic(model, resonances=["Omega ≈ 3·ω[x]"])


def test_subharmonic_branches_match_the_closed_form_upper_stable_lower_unstable():
    """Varying Ω itself: the trivial branch and both nontrivial branches (joined at their fold),
    every point on the closed form; the larger response stable, the smaller unstable."""
    curve = frequency_response(_subharmonic(2.0, 3.2), "Omega", np.linspace(2.9, 3.5, 300))
    kinds = [b.kind for b in curve.branches]
    assert kinds[0] == "trivial" and len(kinds) == 2, kinds
    branch = curve.branches[1]
    checked = 0
    for omega, a, stable in zip(branch.values, branch.amplitudes["a1"], branch.stable):
        roots = _subharmonic_roots(float(omega), 2.0)
        if len(roots) != 2 or not 2.9 <= omega <= 3.5 or roots[1] - roots[0] < 1e-3:
            continue
        assert min(abs(a - r) for r in roots) < 1e-8 * a
        assert stable == (abs(a - roots[1]) < abs(a - roots[0]))
        checked += 1
    assert checked > 100
    # the fold: where the quadratic's discriminant vanishes
    fold = brentq(lambda w: len(_subharmonic_roots(w, 2.0)) - 1.5, 3.1, 3.3, xtol=1e-12)
    assert len(curve.folds) == 1 and abs(curve.folds[0].value - fold) < 1e-6


def test_an_isola_in_the_force_response_is_found_and_closed():
    """At fixed Ω the 1/3-subharmonic exists only for a window of forcing amplitudes (the Λ²
    detuning shift closes it): a detached closed branch in (F, a) that no continuation from F = 0
    or from a branch point reaches. Its every point and its two folds match the closed form."""
    omega = 3.3
    curve = frequency_response(_subharmonic(6.0, omega), "F", np.linspace(0.5, 15.0, 400))
    isolas = [b for b in curve.branches if b.kind == "isola"]
    assert len(isolas) == 1 and [b.kind for b in curve.branches if b.kind != "isola"] == ["trivial"]
    loop = isolas[0]
    assert np.allclose(loop.states[0], loop.states[-1])
    for F, a in zip(loop.values, loop.amplitudes["a1"]):
        roots = _subharmonic_roots(omega, float(F))
        assert roots and min(abs(a - r) for r in roots) < 1e-7 * max(a, 1e-3)

    def count(F: float) -> float:
        return len(_subharmonic_roots(omega, F)) - 1.5

    lo = brentq(count, 0.6, 5.0, xtol=1e-12)
    hi = brentq(count, 6.0, 14.9, xtol=1e-12)
    folds = sorted(p.value for p in curve.folds)
    assert len(folds) == 2 and abs(folds[0] - lo) < 1e-6 and abs(folds[1] - hi) < 1e-6


def test_softening_torque_resonance_has_its_upper_branch():
    """examples/11: the triple pendulum's first-mode torque resonance leans to lower frequencies;
    its upper branch reaches past the fold (Ω₁ > 2.4766), where the slow flow has a ≈ 0.057 at
    2.543 — the steady states computed directly at that Ω₁ are on the curve."""
    forced = pendviz.load_model("triple-pendulum", a=0.0, F0=0.0, M0=0.5, c1=0.05, c2=0.05, c3=0.05)
    w1 = forced.natural_frequencies()[0]
    res = asymptotic(forced, resonances=["Omega1 ≈ ω[phi1]"])
    curve = frequency_response(res, "Omega1", (w1 - 0.1, w1 + 0.1), points=200)
    beyond = [b for b in curve.branches if b.values.max() > 2.5]
    assert beyond, [(b.kind, b.values.max()) for b in curve.branches]
    at = pendviz.load_model("triple-pendulum", a=0.0, F0=0.0, M0=0.5, c1=0.05, c2=0.05, c3=0.05, Omega1=2.543)
    direct = fixed_points(asymptotic(at, resonances=["Omega1 ≈ ω[phi1]"]))
    for p in direct:
        on_curve = [
            np.interp(2.543, b.values[order], b.amplitudes["a1"][order])
            for b in beyond
            for order in [np.argsort(b.values)]
        ]
        assert min(abs(p.amplitudes["a1"] - a) for a in on_curve) < 1e-3 * max(1.0, p.amplitudes["a1"])


def test_pitchfork_mirror_images_are_counted_once():
    """The elastic pendulum forced along its spring at 2:1: each pitchfork off the semi-trivial
    branch sends out two mirror images (the swing's phase shifted by π, same amplitudes): the
    point is still a pitchfork, but the curve holds one branch per pair, no two branches alike."""
    m = pendviz.load_model("elastic-pendulum", F=0.2, Omega=5.4249)
    res = asymptotic(m, resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"])
    curve = frequency_response(res, "Omega", np.linspace(4.9, 5.95, 150))
    assert [p.kind for p in curve.points].count("pitchfork") == 2
    shapes = [(len(b.values), round(float(b.amplitudes["a1"].max()), 6)) for b in curve.branches]
    assert len(shapes) == len(set(shapes)), shapes
    assert any(b.amplitudes["a1"].max() > 0.3 and b.stable.any() for b in curve.branches)  # the coupled response
