"""Periodic orbits of the full equations, checked against independent computations: every
reported state closes under scipy's DOP853 on the numpy right-hand side, the Floquet verdicts equal
those of a finite-difference monodromy matrix, the folds bracket a change in the number of periodic
solutions that scipy's fsolve finds, the middle branch is unstable, a period doubling is followed by
orbits of period 2T that a long simulation reaches, and bad input is one clear error."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import ode
from scipy.optimize import fsolve

import pendviz
from pendviz.periodic import compare, forcing_period, periodic

DUFFING = {"mu": 0.01, "alpha": 0.1, "F": 0.03}


def _scipy_map(model: pendviz.Model, y0: np.ndarray, T: float) -> np.ndarray:
    """y(T) by scipy's DOP853 on the model's numpy right-hand side (independent of the shooting):
    Hairer's Fortran code (``scipy.integrate.ode``), whose loop runs compiled: a quarter of the
    time of ``solve_ivp``'s Python DOP853, agreeing with it to 3e-13 on Duffing's orbits."""
    solver = ode(model.rhs).set_integrator("dop853", rtol=1e-12, atol=1e-13, nsteps=10**6)
    solver.set_initial_value(np.asarray(y0, dtype=float), 0.0)
    y = solver.integrate(T)
    assert solver.successful(), f"scipy's dop853 failed from {y0}"
    return y


@pytest.fixture(scope="module")
def duffing_curve():
    model = pendviz.load_model("duffing", **DUFFING)
    curve = periodic(model, "Omega", np.linspace(0.95, 1.12, 160), resonances=["Omega ≈ ω[x]"])
    return model, curve


def test_every_reported_state_closes_under_scipy(duffing_curve) -> None:
    """Integrating the model for one period from any reported state returns to it within 1e-8."""
    model, curve = duffing_curve
    (branch,) = curve.branches
    for p in branch.points[::12]:
        m = model.with_parameters(Omega=p.value)
        assert abs(p.period - 2 * np.pi / p.value) < 1e-12
        assert np.max(np.abs(_scipy_map(m, p.state, p.period) - p.state)) < 1e-8


def test_floquet_stability_equals_a_finite_difference_monodromy(duffing_curve) -> None:
    """The multipliers equal the eigenvalues of a central-difference monodromy matrix of scipy's
    flow, and so do the stability verdicts, on stable and unstable orbits alike."""
    model, curve = duffing_curve
    (branch,) = curve.branches
    checked = {True: 0, False: 0}
    for p in branch.points[::15]:
        m = model.with_parameters(Omega=p.value)
        h = 1e-6
        M = np.column_stack(
            [
                (_scipy_map(m, p.state + h * e, p.period) - _scipy_map(m, p.state - h * e, p.period)) / (2 * h)
                for e in np.eye(2)
            ]
        )
        fd = np.sort_complex(np.linalg.eigvals(M))
        np.testing.assert_allclose(np.sort_complex(p.multipliers), fd, atol=1e-5)
        assert p.stable == bool(np.max(np.abs(fd)) < 1)
        checked[p.stable] += 1
    assert checked[True] and checked[False]


def _count_orbits(model: pendviz.Model, guesses: list[np.ndarray]) -> int:
    """Distinct periodic orbits that scipy's fsolve finds from the guesses (residual < 1e-9)."""
    T = forcing_period(model)
    found: list[np.ndarray] = []
    for g in guesses:
        y, _, ok, _ = fsolve(lambda y: _scipy_map(model, y, T) - y, g, full_output=True, xtol=1e-12)
        if ok == 1 and np.max(np.abs(_scipy_map(model, y, T) - y)) < 1e-9:
            if all(np.max(np.abs(y - f)) > 1e-5 for f in found):
                found.append(y)
    return len(found)


def test_folds_bracket_the_change_in_the_number_of_orbits(duffing_curve) -> None:
    """1e-4 inside the hysteresis window scipy finds three orbits, 1e-4 outside one: the folds are
    located to 1e-4 (brute force from a 3 × 3 grid of guesses plus nine around each fold)."""
    model, curve = duffing_curve
    folds = sorted(curve.folds(), key=lambda b: b.value)
    assert len(folds) == 2
    lower, upper = folds
    assert abs(upper.value - 1.0717) < 5e-4  # the exact curve's fold quoted in the issue
    grid = [np.array([a, b]) for a in np.linspace(-1.5, 1.5, 3) for b in np.linspace(-1.5, 1.5, 3)]
    for fold, inside in ((lower, +1), (upper, -1)):
        near = [fold.state + d for d in (np.array([s1, s2]) * 0.05 for s1 in (-1, 0, 1) for s2 in (-1, 0, 1))]
        counts = {}
        for side, delta in (("in", inside * 1e-4), ("out", -inside * 1e-4)):
            counts[side] = _count_orbits(model.with_parameters(Omega=fold.value + delta), grid + near)
        assert counts == {"in": 3, "out": 1}, (fold.value, counts)


def test_the_middle_branch_is_unstable(duffing_curve) -> None:
    """Between the folds, the orbits of amplitude between the fold amplitudes are the unstable ones."""
    model, curve = duffing_curve
    (branch,) = curve.branches
    lower, upper = sorted(curve.folds(), key=lambda b: b.value)
    lo_a, hi_a = sorted(np.max(np.abs(b.state)) for b in (lower, upper))
    values, stable = branch.values, branch.stable
    # along the branch: stable, then unstable between the two fold crossings, then stable again
    changes = np.flatnonzero(stable[1:] != stable[:-1])
    assert len(changes) == 2
    between = values[changes[0] + 1 : changes[1] + 1]
    assert np.all((between >= lower.value - 1e-3) & (between <= upper.value + 1e-3))
    assert not np.any(stable[changes[0] + 1 : changes[1] + 1])
    assert lo_a > 0 and hi_a > lo_a


def test_asymptotic_comparison_names_the_folds_and_the_error(duffing_curve) -> None:
    """The first-order multiple-scales upper fold (1.0847) lies beyond the exact one (1.0717), and
    the report says where the asymptotic amplitude is off by more than the tolerance."""
    model, curve = duffing_curve
    result, asymptotic_curve = curve.reference
    report = compare(curve, asymptotic_curve, result, tolerance=0.05)
    assert abs(max(report.asymptotic_folds) - 1.0847) < 2e-3
    assert abs(max(report.exact_curves) - 1.0717) < 5e-4
    assert report.outside and "beyond the tolerance" in report.text()
    assert report.to_dict()["folds"]["exact"] == report.exact_curves


def test_period_doubling_of_the_ueda_oscillator() -> None:
    """Ueda's x'' + k x' + x³ = B cos t (k = 0.05): the period-1 orbit doubles near B = 4.76; the
    doubled branch is continued, and a long simulation just past the doubling settles on a period-2
    orbit (its stroboscopic points alternate) that lies on that branch."""
    model = pendviz.load_model("duffing", omega0=0.001, alpha=1.0, mu=0.025)
    curve = periodic(model, "F", np.linspace(4.0, 5.0, 60), seeds="simulation")
    doublings = [b for b in curve.bifurcations if b.kind == "period-doubling"]
    assert doublings and all(4.6 < b.value < 4.9 for b in doublings)
    doubled = [b for b in curve.branches if b.multiple == 2]
    assert doubled
    B = doublings[0].value + 0.05
    m = model.with_parameters(F=B)
    run = pendviz.simulate(m, t_end=2 * np.pi * 600, dt=2 * np.pi, y0=doublings[0].state)
    a, b, c = run.y[-3], run.y[-2], run.y[-1]
    assert np.max(np.abs(a - c)) < 1e-6 and np.max(np.abs(a - b)) > 1e-3  # period 2, not 1
    near = [p for br in doubled for p in br.points if abs(p.value - B) < 0.02]
    assert near and min(min(np.max(np.abs(p.state - a)), np.max(np.abs(p.state - b))) for p in near) < 0.05
    # no fold anywhere: the period-1 branches do not turn in [4, 5] (one seeded at B = 5 reported a
    # fold beside its seed, at 4.98, from a tangent reversed there), and the doubled branches' turn
    # at the doubling is the doubling (the doubled orbit and its copy a period later meet there)
    assert not [b for b in curve.bifurcations if b.kind == "fold"], curve.bifurcations


@pytest.mark.parametrize(
    "kwargs, overrides, message",
    [
        ({"vary": "Omega"}, {"F": 0.0}, "no excitation"),
        ({"vary": "Omega"}, {}, ""),
        ({"vary": "nope"}, {}, "is not a parameter"),
    ],
)
def test_bad_input_is_one_clear_error(kwargs: dict, overrides: dict, message: str) -> None:
    """An unforced model, an unknown parameter, a range outside the parameter's bounds: InputError."""
    model = pendviz.load_model("duffing", **{**DUFFING, **overrides})
    values = np.linspace(0.95, 1.1, 20) if message else np.linspace(-1.0, 1.1, 20)
    with pytest.raises(pendviz.InputError, match=message or "out of range"):
        periodic(model, values=values, **kwargs)


def test_incommensurate_excitations_are_refused() -> None:
    """triple-pendulum's pivot at 0.2 rad/s and torque at 3.288 rad/s share no period."""
    model = pendviz.load_model("triple-pendulum")
    with pytest.raises(pendviz.InputError, match="no common period"):
        periodic(model, "Omega1", np.linspace(3.2, 3.4, 20))


def test_cli_writes_orbits_that_close(tmp_path: Path) -> None:
    """`pendviz periodic --json` holds every branch with values, periods, states, amplitudes,
    multipliers and stability, and the bifurcations; a state integrated for its period returns."""
    out = tmp_path / "p.json"
    args = ["periodic", "duffing", "--set", "mu=0.01", "--set", "alpha=0.1", "--set", "F=0.03"]
    args += ["-r", "Omega ≈ ω[x]", "--vary", "Omega", "--range", "1.0:1.1:40", "--json", str(out)]
    done = subprocess.run([sys.executable, "-m", "pendviz", *args], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    doc = json.loads(out.read_text())
    assert {"model", "vary", "branches", "bifurcations"} <= set(doc)
    branch = doc["branches"][0]
    assert {"values", "period", "state", "amplitudes", "multipliers", "stable"} <= set(branch)
    assert {b["kind"] for b in doc["bifurcations"]} == {"fold"}
    model = pendviz.load_model("duffing", **DUFFING)
    k = len(branch["values"]) // 2
    m = model.with_parameters(Omega=branch["values"][k])
    y0 = np.array(branch["state"][k])
    assert np.max(np.abs(_scipy_map(m, y0, branch["period"][k]) - y0)) < 1e-8


def test_cli_refuses_n_below_two() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "periodic", "duffing", "--vary", "Omega", "--range", "1:1.1:1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1 and "N >= 2" in done.stderr


def test_trbp_agreement_improves_as_the_forcing_shrinks_in_its_ordering() -> None:
    """trbp near its third mode's resonance (P3 ≈ ω[psi3]): with forcing ~ ε³, damping ~ ε² and
    detuning ~ ε² (the ordering of the expansion), halving ε halves the amplitude and at least
    nearly halves the largest error of the multiple-scales ψ₃ amplitude against the exact orbits
    (measured: 4.6 % → 2.1 %); at ε = 1 the exact orbits are within 5 % everywhere."""
    base = pendviz.load_model("trbp", f1=0, f2=0, f3=0.0005, mu2=0.02)
    damping = {k: base.parameters[k] for k in ("C1", "C2", "C3", "mu1", "mu2")}
    worst = []
    for eps in (1.0, 0.5):
        values = {"f1": 0, "f2": 0, "f3": 0.0005 * eps**3, **{k: v * eps**2 for k, v in damping.items()}}
        m = pendviz.load_model("trbp", **values)
        curve = periodic(m, "sigma3", np.linspace(-0.04 * eps**2, 0.03 * eps**2, 60), resonances=["P3 ≈ ω[psi3]"])
        result, asymptotic_curve = curve.reference
        report = compare(curve, asymptotic_curve, result, coordinate="psi3")
        errors = np.concatenate(report.errors)
        assert np.isfinite(errors).sum() > 40
        worst.append(float(np.nanmax(errors)))
    assert worst[0] < 0.05 and worst[1] < 0.6 * worst[0], worst


def test_multiple_shooting_finds_the_same_orbits(duffing_curve) -> None:
    """Four shooting segments per period: the same folds (1e-6), states that close under scipy
    (1e-8) and multipliers equal to single shooting's at the same orbits."""
    model, single = duffing_curve
    multi = periodic(model, "Omega", np.linspace(0.95, 1.12, 160), resonances=["Omega ≈ ω[x]"], segments=4)
    assert multi.segments == 4 and single.segments == 1
    a = sorted(b.value for b in single.folds())
    b = sorted(b.value for b in multi.folds())
    assert len(a) == len(b) == 2 and max(abs(x - y) for x, y in zip(a, b)) < 1e-6
    (branch,) = multi.branches
    for p in branch.points[::20]:
        m = model.with_parameters(Omega=p.value)
        assert np.max(np.abs(_scipy_map(m, p.state, p.period) - p.state)) < 1e-8
        assert p.nodes is not None and p.nodes.size == 4 * p.state.size


def test_a_massless_junction_shoots_with_a_difference_monodromy() -> None:
    """series-springs has no kernel Jacobian (its junction is solved in the right-hand side): the
    monodromy comes from differences of the adaptive integrator, and the orbits close under scipy."""
    model = pendviz.load_model("series-springs", Fr=0, M0=0, a=0, b=0)
    curve = periodic(model, "Wt", np.linspace(10.0, 12.5, 20), seeds="simulation")
    (branch,) = curve.branches
    for p in branch.points[::6]:
        m = model.with_parameters(Wt=p.value)
        assert np.max(np.abs(_scipy_map(m, p.state, p.period) - p.state)) < 1e-7


def test_varying_one_of_several_excitation_frequencies_is_refused() -> None:
    """series-springs' defaults drive it at Wr, Wt, WM and the pivot's omega: varying Wt alone
    leaves no common period along the range."""
    with pytest.raises(pendviz.InputError, match="no common\\s+period along the range"):
        periodic(pendviz.load_model("series-springs"), "Wt", np.linspace(10.0, 12.0, 20))


def test_elastic_pendulum_2to1_coupled_orbits_approach_the_asymptotic_ones_as_forcing_shrinks() -> None:
    """The elastic pendulum forced along its spring at Ω ≈ ω_u = 2ω_θ: besides the semi-trivial
    orbits (θ ≡ 0), the exact coupled orbits of period 2T (the swing at half the forcing
    frequency) are found from the multiple-scales coupled branch, and their θ amplitude
    approaches the asymptotic one as ε shrinks (forcing ~ ε², damping and detuning ~ ε; the
    ordering of the 2:1 analysis): measured 2.3 % → 1.2 % at the worst orbit."""
    wu = 5.4249424
    worst = []
    for eps in (1.0, 0.5):
        m = pendviz.load_model("elastic-pendulum", F=0.2 * eps**2, cu=0.02 * eps, ctheta=0.005 * eps, Omega=wu)
        curve = periodic(
            m,
            "Omega",
            np.linspace(wu - 0.2249 * eps, wu + 0.1751 * eps, 60),
            multiple=2,
            resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"],
            seeds="asymptotic",
        )
        result, asymptotic_curve = curve.reference
        report = compare(curve, asymptotic_curve, result, coordinate="theta")
        coupled = [(b, e) for b, e in zip(curve.branches, report.errors) if float(np.max(b.amplitudes["theta"])) > 0.01]
        assert coupled, [(b.kind, float(np.max(b.amplitudes["theta"]))) for b in curve.branches]
        errors = np.concatenate([e for _, e in coupled])
        assert np.isfinite(errors).sum() > 20
        worst.append(float(np.nanmax(errors)))
    assert worst[0] < 0.05 and worst[1] < 0.6 * worst[0], worst


def test_a_branch_beside_another_in_the_states_overall_scale_is_still_found() -> None:
    """At 30 values the 2:1 pendulum's swinging orbits (θ up to 0.23 rad) lie within two steps of
    the θ ≡ 0 orbits in the state's one scale (set by the spring rate, up to 10 at resonance): they
    are a branch of their own (they were taken for the θ ≡ 0 branch, and missing), and close."""
    wu = 5.4249424
    m = pendviz.load_model("elastic-pendulum", F=0.2, cu=0.02, ctheta=0.005, Omega=wu)
    curve = periodic(
        m,
        "Omega",
        np.linspace(wu - 0.2249, wu + 0.1751, 30),
        multiple=2,
        resonances=["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"],
        seeds="asymptotic",
    )
    swinging = [b for b in curve.branches if float(np.max(b.amplitudes["theta"])) > 0.1]
    assert len(swinging) == 1, [(b.kind, float(np.max(b.amplitudes["theta"]))) for b in curve.branches]
    for p in swinging[0].points[:: max(1, len(swinging[0].points) // 3)]:
        mp = m.with_parameters(Omega=p.value)
        assert np.max(np.abs(_scipy_map(mp, p.state, p.period) - p.state)) < 1e-8


def test_asymptotic_seeds_start_from_the_reconstructed_motion() -> None:
    """Each asymptotic seed's first guess is the multiple-scales motion's state at the
    excitation's phase 0 (the modes' phases from the steady state, not a common guessed one): at
    both ends of Duffing's curve, away from the resonance, its phase in the (x, −ẋ/Ω) plane is
    the exact orbit's within 0.02 rad (a guess at phase 0 was 0.18 rad off at Ω = 0.95) and its
    size within 10 % (the multiple-scales amplitude error there)."""
    from pendviz.periodic._api import asymptotic_guesses
    from pendviz.periodic._shooting import Flow, newton

    model = pendviz.load_model("duffing", **DUFFING)
    guesses = asymptotic_guesses(model, "Omega", np.linspace(0.95, 1.12, 40), ["Omega ≈ ω[x]"], 3, [])[0]
    first = {}
    for y0, value, _, group in guesses:
        first.setdefault(group, (y0, value))
    ends = sorted(first.values(), key=lambda g: g[1])
    for y0, value in (ends[0], ends[-1]):
        exact = newton(Flow.at(model.with_parameters(Omega=value), 1, 256), y0)
        assert exact is not None
        guess, orbit = complex(y0[0], -y0[1] / value), complex(exact[0][0], -exact[0][1] / value)
        assert abs(np.angle(guess / orbit)) < 0.02, (value, y0, exact[0])
        assert abs(abs(guess) / abs(orbit) - 1) < 0.1, (value, y0, exact[0])


def test_the_folds_do_not_depend_on_where_a_branch_is_seeded(monkeypatch) -> None:
    """Seeded inside its range (here only from asymptotic orbits with 1 < Ω < 1.1), Duffing's
    branch has the same two folds as seeded at its end, and none where the seed was (the half
    traced backwards from the seed had its tangents reversed: a fold was reported at 1.0431)."""
    from pendviz.periodic import _api

    guesses = _api.asymptotic_guesses
    monkeypatch.setattr(
        _api, "asymptotic_guesses", lambda *a: (lambda g, r: ([x for x in g if 1.0 < x[1] < 1.1], r))(*guesses(*a))
    )
    model = pendviz.load_model("duffing", **DUFFING)
    curve = periodic(model, "Omega", np.linspace(0.95, 1.12, 160), resonances=["Omega ≈ ω[x]"], seeds="asymptotic")
    assert len(curve.branches) == 1 and curve.branches[0].values.min() == 0.95
    assert sorted(round(f.value, 4) for f in curve.folds()) == [1.0356, 1.0717]


def test_a_branch_seeded_off_resonance_keeps_about_the_asked_number_of_orbits() -> None:
    """N values ask for steps of about 1/N of the range: seeded only by simulation at the range's
    ends, where Duffing's orbits are 5 times smaller than at its resonance, the branch has 2.6 N
    orbits (1.6 N seeded on the resonance; steps scaled by the small seeds took 7.6 N), with the
    same folds, its orbits closing under scipy."""
    model = pendviz.load_model("duffing", **DUFFING)
    values = np.linspace(0.95, 1.12, 100)
    curve = periodic(model, "Omega", values, seeds="simulation")
    orbits = sum(len(b.points) for b in curve.branches)
    assert orbits <= 3 * len(values), orbits
    assert sorted(round(f.value, 4) for f in curve.folds()) == [1.0356, 1.0717]
    branch = curve.branches[0]
    for p in branch.points[:: len(branch.points) // 6]:
        end = _scipy_map(model.with_parameters(Omega=p.value), p.state, p.period)
        assert np.max(np.abs(end - p.state)) < 1e-8


def test_the_comparison_does_not_depend_on_the_asymptotic_curves_resolution() -> None:
    """The asymptotic amplitude at each exact orbit is the slow flow's steady state at that value,
    not a chord of the drawn curve: with 15 values the report equals that against a 3000-point
    asymptotic curve (errors to 1e-8, the same intervals beyond the tolerance). It read chords,
    and at 15 values put Duffing's asymptotic curve beyond 5 % from Ω = 1.0736 instead of 1.1181;
    the series-springs curve at 30 values had two such intervals that do not exist."""
    from pendviz.steady import frequency_response

    model = pendviz.load_model("duffing", **DUFFING)
    values = np.linspace(0.95, 1.12, 15)
    curve = periodic(model, "Omega", values, resonances=["Omega ≈ ω[x]"])
    result, coarse = curve.reference
    fine = frequency_response(result, "Omega", values, points=3000)
    a, b = compare(curve, coarse, result), compare(curve, fine, result)
    assert np.allclose(np.concatenate(a.errors), np.concatenate(b.errors), rtol=0, atol=1e-8, equal_nan=True)
    assert np.allclose(a.outside, b.outside, rtol=0, atol=1e-12)


def test_a_subharmonics_comparison_holds_its_forced_response() -> None:
    """Duffing's 1/3 subharmonic (Ω ≈ 3ω, μ = 0.005, α = 0.2, F = 1.5): the motion is the
    subharmonic plus the forced response Λ cos Ωt (Λ ≈ 0.17), and the exact orbits' excursion is
    compared with the reconstructed asymptotic motion's, not with the subharmonic's modal
    amplitude alone (which missed by over 100 % everywhere: 0 on the trivial branch). The slow flow
    is re-derived along the range (Λ depends on Ω), and so is the motion: the subharmonic orbits
    agree within 5 % (2.3 %), the trivial branch within 1e-3 (2e-5; with the one analysis at the
    range's middle, Λ frozen there, it missed by 13 %). The model's own Ω = 1 lies outside the range:
    the analysis is made at the range's middle (at Ω = 1 the primary resonance was exact and it
    refused)."""
    model = pendviz.load_model("duffing", mu=0.005, alpha=0.2, F=1.5)
    curve = periodic(model, "Omega", np.linspace(2.95, 3.3, 30), resonances=["Omega ≈ 3·ω[x]"], multiple=3)
    assert not [w for w in curve.warnings if "no asymptotic seeds" in w], curve.warnings
    result, asymptotic_curve = curve.reference
    assert result.model.parameters["Omega"] == pytest.approx(3.125)
    report = compare(curve, asymptotic_curve, result)
    amplitude = np.concatenate([b.amplitudes["x"] for b in curve.branches])
    error = np.concatenate(report.errors)
    assert np.all(np.isfinite(error))
    assert np.max(error[amplitude > 0.4]) < 0.05 and np.sum(amplitude > 0.4) > 20
    assert np.max(error[amplitude < 0.3]) < 1e-3 and np.sum(amplitude < 0.3) > 10


def test_orbits_too_short_for_the_asymptotic_motion_are_said_and_tiny_amplitudes_compare_absolutely() -> None:
    """The 2:1 pendulum's swing runs at Ω/2: orbits of one forcing period cannot hold it, and the
    curve says so, naming multiple=2 (it listed the θ ≡ 0 orbits alone and a 378041 % error). With
    multiple=2, an orbit that does not swing (θ ≈ 1e-10) is compared with the asymptotic θ = 0 on
    the curve's own scale (1e-3 of its largest amplitude), not relatively (it read 1.5e8 %)."""
    model = pendviz.load_model("elastic-pendulum", F=0.1, cu=0.1, ctheta=0.02, Omega=5.4249)
    relations = ["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"]
    values = np.linspace(5.2, 5.65, 40)
    short = periodic(model, "Omega", values, resonances=relations, order=2)
    assert any("repeats only after 2 forcing periods" in w and "multiple=2" in w for w in short.warnings)
    curve = periodic(model, "Omega", values, resonances=relations, order=2, multiple=2)
    assert not any("repeats only after" in w for w in curve.warnings)
    result, asymptotic_curve = curve.reference
    report = compare(curve, asymptotic_curve, result, coordinate="theta")
    still = [e for b, e in zip(curve.branches, report.errors) if float(np.max(b.amplitudes["theta"])) < 1e-6]
    assert still and np.nanmax(np.concatenate(still)) < 1e-6
    assert np.nanmax(np.concatenate(report.errors)) <= 1.0


def test_steps_refined_on_small_seeds_are_checked_on_the_largest_orbits() -> None:
    """A hard Duffing oscillator seeded by simulation off resonance: the small seeds integrate to
    1e-11 in 16 steps per period, the resonant orbits need 256. The branches are traced again with
    the steps the largest orbit needs (before, 16 steps gave a branch that never left the range),
    and every reported orbit closes under scipy."""
    from pendviz.periodic._shooting import Flow

    model = pendviz.load_model("duffing", mu=0.02, alpha=5.0, F=2.0)
    curve = periodic(model, "Omega", np.linspace(0.5, 6.0, 40), seeds="simulation", max_points=2000)
    assert curve.steps >= 128
    assert not [w for w in curve.warnings if "max_points" in w]
    for branch in curve.branches:
        p = max(branch.points, key=lambda q: float(np.max(np.abs(q.state))))
        m = model.with_parameters(Omega=p.value)
        coarse = Flow.at(m, 1, curve.steps).map(p.state, monodromy=False)[0]
        fine = Flow.at(m, 1, 2 * curve.steps).map(p.state, monodromy=False)[0]
        assert np.max(np.abs(coarse - fine)) <= 1e-11 * (1 + np.max(np.abs(fine)))
        for q in branch.points[:: max(1, len(branch.points) // 8)]:
            mq = model.with_parameters(Omega=q.value)
            assert np.max(np.abs(_scipy_map(mq, q.state, q.period) - q.state)) < 1e-8
