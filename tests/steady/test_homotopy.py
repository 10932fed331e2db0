"""The total-degree homotopy finds every isolated root of a polynomial system, and only roots."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz.errors import InputError
from pendviz.steady._homotopy import MAX_PATHS, PolynomialSystem, real_roots, solve_all, solve_many


def _from_roots(r1: list[float], r2: list[float]) -> PolynomialSystem:
    """(x − r1_0)(x − r1_1)(x − r1_2) = 0 and (y − r2_0)(y − r2_1) = 0: the 6 roots are the grid."""
    c1 = np.poly(r1)  # x³ + … highest first
    c2 = np.poly(r2)
    exps = [[3 - k, 0] for k in range(4)] + [[0, 2 - k] for k in range(3)]
    coef = np.zeros((2, 7), dtype=complex)
    coef[0, :4] = c1
    coef[1, 4:] = c2
    return PolynomialSystem(np.array(exps), coef)


def test_a_grid_of_known_roots_is_found_whole():
    """Six known roots (a product of a cubic and a quadratic), each found once, nothing else."""
    r1, r2 = [-1.5, 0.25, 2.0], [0.5, -3.0]
    found = solve_all(_from_roots(r1, r2))
    expected = {(a, b) for a in r1 for b in r2}
    got = {(round(x.real, 9), round(y.real, 9)) for x, y in found.roots}
    assert got == expected and len(found.roots) == 6 and found.failed == 0


def test_random_dense_systems_have_their_bezout_number_of_roots():
    """A generic dense system of degrees (3, 3, 3) has exactly 27 isolated roots (Bézout), all of
    them satisfying the equations; a deficient one (the Duffing slow flow, 9 paths) has 3."""
    rng = np.random.default_rng(7)
    exps = np.array([e for e in np.ndindex(4, 4, 4) if sum(e) <= 3])
    coef = rng.normal(size=(3, len(exps))) + 1j * rng.normal(size=(3, len(exps)))
    system = PolynomialSystem(exps, coef)
    found = solve_all(system)
    assert len(found.roots) == 27
    assert np.abs(system.evaluate(found.roots)[0]).max() < 1e-9
    # Duffing's Cartesian slow flow at σ = 0.06: p' = −μp − (σ − 3α(p²+q²)/8)q, q' = −μq + (σ − …)p − F/2
    mu, sigma, alpha, F = 0.01, 0.06, 0.1, 0.03
    k = 3 * alpha / 8
    exps = np.array([[1, 0], [0, 1], [2, 1], [0, 3], [3, 0], [1, 2], [0, 0]])
    coef = np.array([[-mu, -sigma, k, k, 0, 0, 0], [sigma, -mu, 0, 0, -k, -k, -F / 2]], dtype=complex)
    duffing = solve_all(PolynomialSystem(exps, coef))
    amplitudes = sorted(np.hypot(*x) for x in real_roots(duffing.roots))
    assert np.allclose(amplitudes, [0.256903, 1.17911, 1.32049], atol=2e-5)


def test_batches_give_the_same_roots_as_one_at_a_time():
    """Tracking several parameter values together is only bookkeeping."""
    systems = [_from_roots([-1.0, s, 2.0], [0.5, -3.0]) for s in (0.1, 0.7)]
    together = solve_many(systems)
    for system, roots in zip(systems, together):
        alone = solve_all(system)
        assert sorted(np.round(roots.roots.real, 9).tolist()) == sorted(np.round(alone.roots.real, 9).tolist())


def test_a_system_over_the_path_budget_is_refused_in_one_line():
    n = 10
    exps = np.vstack([np.eye(n, dtype=int) * 3, np.zeros((1, n), dtype=int)])
    coef = np.hstack([np.eye(n), -np.ones((n, 1))]).astype(complex)
    with pytest.raises(InputError, match=f"over the budget of {MAX_PATHS:,}"):
        solve_all(PolynomialSystem(exps, coef))


def test_a_path_that_fails_is_tracked_again_on_another_gamma() -> None:
    """series-springs with both primary resonances (Wr ≈ ω[x1], WM ≈ ω[phi]; 81 paths at each of
    9 values): 28 paths stalled near a singular point and the curve warned that a steady state
    may be missing; each is tracked again from its start root with a fresh γ, and every path ends."""
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import analysed_in_range, frequency_response

    model = analysed_in_range(pendviz.load_model("series-springs", Ft=0.0, WM=3.2), "Wr", (10.5, 12.0))
    res = asymptotic(model, resonances=["Wr ≈ ω[x1]", "WM ≈ ω[phi]"])
    curve = frequency_response(res, "Wr", (10.5, 12.0), points=60)
    assert not [w for w in curve.warnings if "homotopy paths failed" in w], curve.warnings
    assert sorted(round(p.value, 3) for p in curve.folds) == [11.393, 11.395]
