"""Neimark–Sacker and branch-point curves of exact periodic orbits in two parameters: the forced van
der Pol oscillator's torus curves (a model file) against its exact one-parameter curves and scipy's
monodromy, ending at 1:1 resonances on its fold curves; Ueda's oscillator's symmetry-breaking curve
against its one-parameter branch points, on symmetric orbits with a multiplier +1."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pendviz
from pendviz.periodic import exact_curves, periodic
from pendviz.periodic._fold_curves import bialternate
from pendviz.steady import BifurcationSet, SetCurve

VDP = Path(__file__).parents[2] / "examples" / "models" / "van_der_pol.py"
W, F = (0.85, 1.15), (0.08, 0.3)


def _cuts(curves: list[SetCurve], value2: float) -> list[float]:
    """The first parameter where the curves cross ``value2`` of the second (linear between points)."""
    out = []
    for c in curves:
        k = np.flatnonzero((c.values2[:-1] - value2) * (c.values2[1:] - value2) <= 0)
        s = (value2 - c.values2[k]) / (c.values2[k + 1] - c.values2[k])
        out += list(c.values[k] + s * (c.values[k + 1] - c.values[k]))
    return sorted(out)


def _monodromy(model: pendviz.Model, y0: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """(y(T) − y0, M) from scipy's DOP853 at tight tolerances, M by central differences."""
    end = lambda y: solve_ivp(model.rhs, (0, T), y, rtol=1e-12, atol=1e-13, method="DOP853").y[:, -1]  # noqa: E731
    h = 1e-6
    M = np.column_stack([(end(y0 + h * e) - end(y0 - h * e)) / (2 * h) for e in np.eye(y0.size)])
    return end(y0) - y0, M


@pytest.fixture(scope="module")
def van_der_pol() -> tuple[pendviz.Model, BifurcationSet]:
    model = pendviz.load_model(str(VDP))
    result = BifurcationSet(model.id, "W", "F", W, F)
    return model, exact_curves(model, result, np.linspace(*W, 100))


def test_the_torus_curves_pass_through_the_one_parameter_neimark_sacker_points(
    van_der_pol: tuple[pendviz.Model, BifurcationSet],
) -> None:
    """Cut at F = 0.2 and 0.28 the two Neimark–Sacker curves give the points where `periodic`'s
    400-point curves there lose a complex pair of multipliers through the unit circle (to 2e-5 in W,
    those curves' own interpolation; 1.9e-6 measured); at a point of each, scipy's monodromy has a
    complex pair on the unit circle (|μ| = 1 to 1e-7; 3e-10 measured) and the orbit closes (1e-7)."""
    model, result = van_der_pol
    ns = [c for c in result.curves if c.kind == "neimark-sacker"]
    assert len(ns) == 2 and all(c.source == "exact" for c in ns), [(c.kind, c.values.size) for c in result.curves]
    for f in (0.2, 0.28):
        one = sorted(b.value for b in periodic(model.with_parameters(F=f), "W", np.linspace(*W, 400), double=False).bifurcations
                     if b.kind == "neimark-sacker")  # fmt: skip
        cuts = _cuts(ns, f)
        assert len(one) == len(cuts) == 2 and np.max(np.abs(np.subtract(cuts, one))) < 2e-5, (f, cuts, one)
    for c in ns:
        i = len(c.values) // 2
        m = model.with_parameters(W=float(c.values[i]), F=float(c.values2[i]))
        gap, M = _monodromy(m, c.states[i], 2 * np.pi / float(c.values[i]))
        mu = np.linalg.eigvals(M)
        assert np.max(np.abs(gap)) < 1e-7 and np.all(np.abs(mu.imag) > 1e-3), mu
        assert np.max(np.abs(np.abs(mu) - 1)) < 1e-7, mu  # one degree of freedom: the pair is all of M's


def test_each_torus_curve_ends_at_a_1_1_resonance_on_a_fold_curve(
    van_der_pol: tuple[pendviz.Model, BifurcationSet],
) -> None:
    """Where the pair of multipliers on the unit circle meets at +1 the Neimark–Sacker curve stops
    (beyond, the pair is real: a neutral saddle, not a bifurcation) on a fold curve: each 1:1
    resonance is an end of a torus curve and within two steps of a fold curve's points, and its
    angle there goes to zero."""
    _, result = van_der_pol
    r1 = [p for p in result.points if p["kind"] == "resonance-1:1"]
    assert len(r1) == 2 and all(p["source"] == "exact" for p in r1), result.points
    folds = [c for c in result.curves if c.kind == "fold"]
    ns = [c for c in result.curves if c.kind == "neimark-sacker"]
    scale = (W[1] - W[0], F[1] - F[0])

    def near(curves: list[SetCurve], p: dict) -> float:
        return min(
            float(np.min(np.hypot((c.values - p["value"]) / scale[0], (c.values2 - p["value2"]) / scale[1])))
            for c in curves
        )

    for p in r1:
        assert near(folds, p) < 2 / 100 and near(ns, p) < 2 / 100, (p, near(folds, p), near(ns, p))
    for c in ns:
        k = int(np.argmin(c.values2))  # the low-forcing end
        m = pendviz.load_model(str(VDP), W=float(c.values[k]), F=float(c.values2[k]))
        _, M = _monodromy(m, c.states[k], 2 * np.pi / float(c.values[k]))
        assert abs(float(np.angle(np.linalg.eigvals(M)[0]))) < 0.1


def test_the_bialternate_product_has_the_pairs_products_as_eigenvalues() -> None:
    """M⊙M's eigenvalues are μᵢμⱼ, i < j: singular M⊙M − I is a pair with product one."""
    M = np.random.default_rng(7).normal(size=(5, 5))
    mu = np.linalg.eigvals(M)
    i, j = np.triu_indices(5, 1)
    assert np.allclose(np.sort_complex(mu[i] * mu[j]), np.sort_complex(np.linalg.eigvals(bialternate(M))), atol=1e-12)


def test_uedas_symmetry_breaking_curve_is_a_branch_point_curve_of_symmetric_orbits() -> None:
    """Ueda's oscillator x'' + 2μx' + x³ = F cos t, x → −x half a period later: its symmetric orbit
    loses its symmetry at a pitchfork. The branch-point curve in (F, μ) passes through the branch
    points of `periodic`'s 400-point curves at μ = 0.05 and 0.09 (to 1e-5 of F; 7e-7 measured), and at
    a point of it scipy's monodromy has a multiplier +1 (to 1e-6) on an orbit that is symmetric
    (x(T/2) = −x(0) to 1e-9)."""
    model = pendviz.load_model("duffing", omega0=0.001, alpha=1.0, mu=0.025, F=6.0)
    result = BifurcationSet(model.id, "F", "mu", (1.5, 3.5), (0.02, 0.1))
    exact_curves(model, result, np.linspace(1.5, 3.5, 100), kinds=("branch-point",))
    bp = [c for c in result.curves if c.kind == "branch-point"]
    assert bp and {c.kind for c in result.curves} == {"branch-point"}, [c.kind for c in result.curves]
    for mu in (0.05, 0.09):
        one = [b.value for b in periodic(model.with_parameters(mu=mu), "F", np.linspace(1.5, 3.5, 400), double=False).bifurcations
               if b.kind == "branch-point"]  # fmt: skip
        cuts = _cuts(bp, mu)
        assert len(cuts) == 1 and min(abs(cuts[0] - v) for v in one) < 1e-5, (mu, cuts, one)
    c = max(bp, key=lambda c: c.values.size)
    i = len(c.values) // 2
    m = model.with_parameters(F=float(c.values[i]), mu=float(c.values2[i]))
    gap, M = _monodromy(m, c.states[i], 2 * np.pi)
    half = solve_ivp(m.rhs, (0, np.pi), c.states[i], rtol=1e-12, atol=1e-13, method="DOP853").y[:, -1]
    assert np.max(np.abs(gap)) < 1e-7 and np.max(np.abs(half + c.states[i])) < 1e-9
    assert np.min(np.abs(np.linalg.eigvals(M) - 1)) < 1e-6


def test_a_torus_curve_names_its_strong_resonances_where_the_pairs_angle_passes_them() -> None:
    """Along a Neimark–Sacker curve whose pair e^{±iθ} turns from θ = 0.3 to 2.5 rad and on to a real
    pair at −1: "resonance-1:4" at θ = π/2, "resonance-1:3" at 2π/3 (at the interpolated λ) and
    "resonance-1:2" where the pair turns real; the neutral saddle beyond is cut from the curve."""
    from pendviz.periodic._fold_curves import FoldPoint, _labelled

    theta = np.linspace(0.3, 2.5, 12)
    points = [FoldPoint(np.array([0.0, 0.0, float(k), 1.0]), np.zeros(4), np.zeros(4), np.array([np.exp(1j * t), np.exp(-1j * t)]))
              for k, t in enumerate(theta)]  # fmt: skip
    points += [FoldPoint(np.array([0.0, 0.0, 12.0 + k, 1.0]), np.zeros(4), np.zeros(4), np.array([-1.2 - k, -1 / (1.2 + k)]))
               for k in range(3)]  # fmt: skip
    runs, special = _labelled(points, "neimark-sacker")
    assert [(label, len(run)) for label, run in runs] == [("neimark-sacker", 12)]
    named = {kind: lam for kind, lam, _ in special}
    assert set(named) == {"resonance-1:2", "resonance-1:3", "resonance-1:4"}
    step = theta[1] - theta[0]
    assert named["resonance-1:4"] == pytest.approx((np.pi / 2 - 0.3) / step, abs=1e-9)
    assert named["resonance-1:3"] == pytest.approx((2 * np.pi / 3 - 0.3) / step, abs=1e-9)
    assert 11.0 < named["resonance-1:2"] < 12.0
