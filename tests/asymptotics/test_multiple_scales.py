"""The multiple-scales engine against textbook results (Nayfeh & Mook, *Nonlinear Oscillations*)
and against numerical integration of the full equations."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp

import pendviz
from pendviz import InputError
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.mechanics import ModelDefinition


def _polar(result):
    flow = result.polar()
    return {v: e for v, e in flow.equations.items()}


def test_duffing_primary_resonance_slow_flow_is_nayfehs():
    """Forced damped Duffing, Ω ≈ ω₀: a' = −μa + F/(2ω₀) sin γ, aγ' = σa − 3α/(8ω₀) a³ + F/(2ω₀) cos γ
    (Nayfeh & Mook §4.1.1), with ω₀ ≠ 1 so every ω₀ factor is checked."""
    w0, alpha, mu, F, W = 1.3, 0.2, 0.05, 0.1, 1.32
    res = asymptotic(
        pendviz.load_model("duffing", omega0=w0, alpha=alpha, mu=mu, F=F, Omega=W),
        resonances=["Omega ≈ ω[x]"],
        use_cache=False,
    )
    a, g, s, m, f = sp.symbols("a1 gamma1 sigma1 mu F")
    eq = _polar(res)
    expected_a = -m * a + f / (2 * w0) * sp.sin(g)
    expected_g = s - 3 * alpha / (8 * w0) * a**2 + f / (2 * w0) * sp.cos(g) / a
    point = {a: 0.7, g: 0.4, s: 0.02, m: mu, f: F}
    assert float((eq["a1"] - expected_a).subs(point)) == pytest.approx(0, abs=1e-12)
    assert float((eq["gamma1"] - expected_g).subs(point)) == pytest.approx(0, abs=1e-12)
    assert res.polar().parameters["sigma1"] == pytest.approx(W - w0)
    assert res.ordering == {"mu": 2, "F": 3}


def test_duffing_backbone_to_second_order_in_the_amplitude():
    """Free Duffing oscillation: β' = 3αa²/(8ω₀) − 15α²a⁴/(256ω₀³) (fifth-order expansion)."""
    w0, alpha = 1.3, 0.2
    res = asymptotic(
        pendviz.load_model("duffing", omega0=w0, alpha=alpha, mu=0, F=0), resonances="none", order=5, use_cache=False
    )
    a = sp.Symbol("a1")
    rate = sp.Poly(sp.expand(_polar(res)["beta1"]), a)
    assert float(rate.coeff_monomial(a**2)) == pytest.approx(3 * alpha / (8 * w0), rel=1e-12)
    assert float(rate.coeff_monomial(a**4)) == pytest.approx(-15 * alpha**2 / (256 * w0**3), rel=1e-10)


def test_quadratic_and_cubic_oscillator_effective_coefficient():
    """ẍ + ω₀²x + α₂x² + α₃x³ = 0: β' = (9α₃ω₀² − 10α₂²)/(24ω₀³)·a² (Nayfeh & Mook §4.1.3)."""
    w0, a2, a3 = 1.3, 0.3, 0.2
    res = asymptotic(
        pendviz.load_model("duffing", omega0=w0, alpha=a3, alpha2=a2, mu=0, F=0), resonances="none", use_cache=False
    )
    a = sp.Symbol("a1")
    rate = sp.expand(_polar(res)["beta1"])
    assert float(rate.coeff(a, 2)) == pytest.approx((9 * a3 * w0**2 - 10 * a2**2) / (24 * w0**3), rel=1e-12)
    assert _polar(res)["a1"] == 0


def _pendulum(s):
    s.title = "Simple pendulum"
    g = s.parameter("g", 9.81, unit="m/s^2", positive=True, role="gravity")
    ell = s.parameter("ell", 0.5, unit="m", positive=True, role="geometry")
    th = s.coordinate("theta")
    s.particle("bob", 1.0, ell * s.e(th))
    s.gravity(g)


def test_pendulum_frequency_falls_as_one_minus_a_squared_over_16():
    """The simple pendulum: ω = ω₀(1 − a²/16) — from its kinematics, not a hand-typed equation."""
    model = pendviz.build_model(ModelDefinition("test-pendulum", _pendulum))
    res = asymptotic(model, resonances="none", use_cache=False)
    w0 = math.sqrt(9.81 / 0.5)
    a = sp.Symbol("a1")
    assert float(sp.expand(_polar(res)["beta1"]).coeff(a, 2)) == pytest.approx(-w0 / 16, rel=1e-12)


def test_json_document_parses_and_matches_the_polar_flow(tmp_path):
    """The --json document's slow flow is plain sympy text in physical time."""
    model = pendviz.load_model("duffing", Omega=1.05)
    res = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    doc = json.loads(res.to_json())
    assert doc["model"] == "duffing" and doc["order"] == 3
    assert doc["frequencies"] == [1.0]
    assert {"kind": "primary", "relation": "Omega ≈ ω[x]", "used": True}.items() <= doc["resonances"][0].items()
    flow = doc["slow_flow"]
    assert flow["variables"] == ["a1", "gamma1"]
    assert flow["parameters"]["sigma1"] == pytest.approx(0.05)
    point = {sp.Symbol(k): v for k, v in flow["parameters"].items()} | {sp.Symbol("a1"): 0.3, sp.Symbol("gamma1"): 1.0}
    for v in flow["variables"]:
        parsed = sp.sympify(flow["equations"][v])
        assert float(parsed.subs(point)) == pytest.approx(float(_polar(res)[v].subs(point)), rel=1e-12)
    assert set(doc["cartesian"]["variables"]) == {"p1", "q1"}
    assert "\\dot{a_{1}}" in res.latex()


def test_elastic_pendulum_2_to_1_autoparametric_coupling_and_energy_split():
    """2:1 internal resonance: the first-order solvability conditions couple A_u Ā_θ into the
    swing and A_θ² into the stretch (Nayfeh & Mook §6.5), and undamped the slow flow conserves
    the modal energy ½ m_θ ω_θ² a_θ² + ½ m_u ω_u² a_u²."""
    model = pendviz.load_model("elastic-pendulum", cu=0, ctheta=0)
    res = asymptotic(model)
    assert [r.kind for r in res.used] == ["internal 2:1"]
    first = {j: e for m, j, e in res.solvability() if m == 1}
    A1, A2, B1 = sp.symbols("A1 A2 Abar1")
    swing, stretch = (res.mode_names.index("theta"), res.mode_names.index("u"))
    assert abs(complex(sp.expand(first[swing]).coeff(A2 * B1).subs(sp.Symbol("t"), 0))) > 1.0
    assert abs(complex(sp.expand(first[stretch]).coeff(A1**2).subs(sp.Symbol("t"), 0))) > 1.0
    flow = res.polar()
    values = {sp.Symbol(k): v for k, v in flow.parameters.items()}
    f = sp.lambdify([sp.symbols("a1 a2 gamma1")], [flow.equations[v].subs(values) for v in ("a1", "a2", "gamma1")])
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda t, z: f(z), (0, 200), [0.002, 0.02, 0.3], rtol=1e-11, atol=1e-14)
    M0 = model.mass_matrix(0.0, res.q0)
    masses = np.diag(res.modes.T @ M0 @ res.modes)
    energy = (
        0.5 * masses[0] * res.frequencies[0] ** 2 * sol.y[0] ** 2
        + 0.5 * masses[1] * res.frequencies[1] ** 2 * sol.y[1] ** 2
    )
    swing_share = 0.5 * masses[0] * res.frequencies[0] ** 2 * sol.y[0] ** 2 / energy
    assert swing_share.max() - swing_share.min() > 0.3  # the energy does move between the modes
    assert np.ptp(energy) / energy[0] < 1e-8


def test_elastic_pendulum_forced_at_the_spring_frequency_saturates():
    """Forced near ω_u above threshold, the stretch amplitude saturates and the energy goes to the
    swing: forcing ×4 moves the stretch amplitude far less than ×4 (first-order theory: not at
    all; ×2 is allowed for the third-order corrections) and the swing about ×2 — in the full
    equations and in the multiple-scales solution alike."""
    amps = {}
    for F in (0.05, 0.2):
        model = pendviz.load_model("elastic-pendulum", F=F, cu=0.1, ctheta=0.02, Omega=5.44)
        y0 = [model.equilibrium()[0], 0.05, 0.0, 0.0]
        t = np.linspace(0, 1500, 30001)
        run = pendviz.simulate(model, t_end=1500, t_eval=t, y0=y0, rtol=1e-10, atol=1e-12)
        tail = run.q[t >= 1300]
        sim = (np.ptp(tail[:, 0]) / 2, np.ptp(tail[:, 1]) / 2)
        res = asymptotic(model, resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"])
        approx = res.approximate(t[::10], y0)
        a = approx.extra["amplitudes"][-1]
        msm = (a[res.mode_names.index("u")], a[res.mode_names.index("theta")])
        assert msm == pytest.approx(sim, rel=0.03)
        amps[F] = sim
        first = asymptotic(model, resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"], order=2)
        amps[F, "first"] = first.approximate(t[::10], y0).extra["amplitudes"][-1][first.mode_names.index("u")]
    assert amps[0.2][0] / amps[0.05][0] < 2.0
    assert amps[0.2][1] / amps[0.05][1] == pytest.approx(2.0, rel=0.1)
    assert amps[0.2, "first"] == pytest.approx(amps[0.05, "first"], rel=1e-3)


ACCURACY_CASES = {
    "trbp": (0.1, {}),
    "spring-pendulum": (0.5, {}),
    "triple-pendulum": (1.0, {}),
    "series-springs": (0.5, {}),  # massless junction, first-order through its dampers
    "series-springs-algebraic": (0.5, {"c1": 0.0, "c2": 0.0}),  # algebraic junction
}


@pytest.mark.parametrize("model_id", sorted(ACCURACY_CASES))
def test_overlay_error_falls_at_least_linearly_with_the_amplitude(model_id):
    """Order of accuracy: with the initial deviation scaled by ε and every small parameter by
    ε^weight (the ordering), the overlay's max error over 10/ε slowest periods, relative to the
    amplitude, falls at least linearly as ε is halved twice."""
    start, overrides = ACCURACY_CASES[model_id]
    base = pendviz.load_model(model_id.replace("-algebraic", ""), **overrides)
    ref = asymptotic(base)
    lin = base.linearization()
    y_base = base.default_initial_state()
    n = base.n
    period = 2 * np.pi / lin.frequencies[0]
    errors = []
    for eps in (start, start / 2, start / 4):
        model = base.with_parameters(**{k: base.parameters[k] * eps**w for k, w in ref.ordering.items()})
        res = asymptotic(model, resonances=ref.used)
        y0 = model.project_state(0.0, np.concatenate([lin.q0 + eps * (y_base[:n] - lin.q0), eps * y_base[n:]]))
        t = np.linspace(0, 10 * period * start / eps, 3000)
        run = pendviz.simulate(model, t_end=t[-1], t_eval=t, y0=y0, rtol=1e-11, atol=1e-14)
        acc = accuracy(res.approximate(t, y0), run)
        amplitude = np.abs(run.q - lin.q0).max()
        errors.append(max(v["max"] for v in acc.values()) / amplitude)
    assert errors[0] / errors[1] >= 1.8 and errors[1] / errors[2] >= 1.8, errors


def test_undeclared_small_denominator_is_a_warning_naming_it():
    """Declaring no resonance near 2:1 leaves a small denominator, reported once by relation."""
    res = asymptotic(pendviz.load_model("elastic-pendulum", k=30.0), resonances="none", use_cache=False)
    assert [w for w in res.warnings if "ω[theta]" in w and "ω[u]" in w], res.warnings
    springs = asymptotic(pendviz.load_model("series-springs", Wt=3.1), resonances="none", use_cache=False)
    assert [w.split(" (")[0] for w in springs.warnings] == ["undeclared near-resonance ω[phi] ≈ Wt"]


def test_bad_requests_are_clear_errors():
    model = pendviz.load_model("duffing")
    with pytest.raises(InputError, match="order=7"):
        asymptotic(model, order=7)
    with pytest.raises(InputError, match="mode 'y' is unknown"):
        asymptotic(model, resonances=["Omega ≈ ω[y]"])
    with pytest.raises(InputError, match="'Omega2' is neither"):
        asymptotic(model, resonances=["Omega2 ≈ ω[x]"])
    with pytest.raises(InputError, match=r"exact resonance ω\[u\] ≈ 2·ω\[theta\] met at order 2"):
        asymptotic(pendviz.load_model("elastic-pendulum"), resonances="none", use_cache=False)
    with pytest.raises(InputError, match="not a small parameter"):
        asymptotic(model, ordering={"zeta": 1})


def test_cached_solution_is_reused(monkeypatch):
    """The second analysis of the same model and options loads the solution from the cache
    (expansion not run again)."""
    model = pendviz.load_model("trbp")
    first = asymptotic(model)
    import pendviz.asymptotics._expand as expand_module

    def fail(*a, **k):
        raise AssertionError("expanded again")

    monkeypatch.setattr(expand_module, "expand", fail)
    again = asymptotic(model)
    assert again.scales.slow_flow() == first.scales.slow_flow()


def test_the_cartesian_slow_flow_is_cached_beside_the_solution(monkeypatch):
    """The Cartesian and polar slow flows of an analysis already made load from the cache (not
    derived again) and equal the derived ones; an analysis that is not cached derives them."""
    model = pendviz.load_model("duffing", mu=0.01, alpha=0.1, F=0.03)
    first = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    derived = (first.cartesian().equations, first.polar().equations)
    import pendviz.asymptotics._slowflow as slowflow_module

    def fail(*a, **k):
        raise AssertionError("derived again")

    monkeypatch.setattr(slowflow_module, "cartesian", fail)
    monkeypatch.setattr(slowflow_module, "polar", fail)
    again = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    assert (again.cartesian().equations, again.polar().equations) == derived
    with pytest.raises(AssertionError, match="derived again"):
        asymptotic(model, resonances=["Omega ≈ ω[x]"], use_cache=False).cartesian()


def test_paper_ordering_of_seed_000_and_how_it_compares():
    """trbp with seed 000's ordering (B, N, M, S, damping of order ε about the uncoupled 1, ω, ϖ;
    the three primary resonances): the modes are the uncoupled ones, the report names the
    ordering, and against the full equations it is far less accurate than the modal ordering
    (N₁ = 0.649 is not small): measured 19–31 % of the amplitude against 0.01–0.4 %."""
    base = pendviz.load_model("trbp")
    paper = asymptotic(base, ordering="paper")
    assert paper.frequencies == pytest.approx([0.4062, 0.5, 1.0])
    assert paper.ordering["N1"] == 1 and paper.ordering["f3"] == 3
    assert [r.relation for r in paper.used] == ["P1 ≈ ω[psi1]", "P2 ≈ ω[psi2]", "P3 ≈ ω[psi3]"]
    assert json.loads(paper.to_json())["ordering"]["name"].startswith("paper: seed 000")
    modal = asymptotic(base)
    eps = 0.1
    model = base.with_parameters(**{k: base.parameters[k] * eps**w for k, w in modal.ordering.items()})
    y0 = eps * base.default_initial_state()
    t = np.linspace(0, 2 * np.pi / base.natural_frequencies()[0] * 10, 2000)
    run = pendviz.simulate(model, t_end=t[-1], t_eval=t, y0=y0, rtol=1e-11, atol=1e-14)
    amplitude = np.abs(run.q).max()

    def worst(res):
        return max(v["max"] for v in accuracy(res.approximate(t, y0), run).values()) / amplitude

    e_modal = worst(asymptotic(model, resonances=modal.used))
    e_paper = worst(asymptotic(model, ordering="paper"))
    assert e_modal < 0.01 < 0.1 < e_paper


@pytest.mark.parametrize("order", [2, 3])
def test_junction_model_slow_flow_damping_is_the_linear_decay_rate(order):
    """series-springs (massless junction, first-order through its dampers), primary resonance of
    the spring mode: the slow flow runs at orders 2 and 3 and its linear damping −μ a equals the
    real part of the damped linear system's eigenvalue for that mode (independent: eigenvalues
    of the model's state-space Jacobian)."""
    model = pendviz.load_model("series-springs", Ft=0.0, M0=0.0, a=0.0, b=0.0, Fr=0.5, Wr=11.0)
    res = asymptotic(model, resonances=["Wr ≈ ω[x1]"], order=order, use_cache=False)
    j = res.mode_names.index("x1")
    a = sp.Symbol(f"a{j + 1}")
    values = {sp.Symbol(k): v for k, v in res.polar().parameters.items()}
    rate = sp.expand(res.polar().equations[f"a{j + 1}"].subs(values)).coeff(a, 1)
    rate = float(rate.subs({s: 0 for s in rate.free_symbols}))
    y = model.project_state(0.0, np.concatenate([model.equilibrium(), np.zeros(model.state_size - model.n)]))
    eig = np.linalg.eigvals(model.unforced().jacobian(0.0, y))
    target = eig[np.argmin(np.abs(np.abs(eig.imag) - res.frequencies[j]))].real
    assert rate == pytest.approx(target, rel=0.05)


def test_phase_eliminated_frequency_response_equation_is_nayfehs():
    """Duffing primary resonance: eliminating γ from a′ = 0, γ′ = 0 gives (up to a constant factor)
    [μ² + (σ − 3αa²/8ω₀)²] a² − F²/(4ω₀²) = 0; it is in the JSON document too."""
    w0, alpha, mu, F = 1.3, 0.2, 0.05, 0.1
    res = asymptotic(
        pendviz.load_model("duffing", omega0=w0, alpha=alpha, mu=mu, F=F, Omega=1.32), resonances=["Omega ≈ ω[x]"]
    )
    G = res.phase_eliminated()
    a, s, m, f = sp.symbols("a1 sigma1 mu F")
    closed = (m**2 + (s - 3 * alpha * a**2 / (8 * w0)) ** 2) * a**2 - f**2 / (4 * w0**2)
    ratios = {
        float((G / closed).subs({a: av, s: sv, m: mu, f: F})) for av, sv in ((0.3, 0.01), (0.8, -0.05), (1.4, 0.2))
    }
    assert max(ratios) == pytest.approx(min(ratios), rel=1e-10)
    assert json.loads(res.to_json())["slow_flow"]["phase_eliminated"].endswith(" = 0")
    assert asymptotic(pendviz.load_model("elastic-pendulum")).phase_eliminated() is None  # two amplitudes


def test_a_damaged_cached_slow_flow_is_derived_again():
    """A truncated cache file of the Cartesian slow flow (a disk filled while it was written, say)
    is derived again, not an error."""
    from pendviz.asymptotics._cache import _cache_path

    model = pendviz.load_model("duffing", mu=0.02, alpha=0.1, F=0.03)
    first = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    derived = first.cartesian().equations
    path = _cache_path(first.cache_key).with_suffix(".cartesian.pkl")
    path.write_bytes(path.read_bytes()[:20])
    assert asymptotic(model, resonances=["Omega ≈ ω[x]"]).cartesian().equations == derived
