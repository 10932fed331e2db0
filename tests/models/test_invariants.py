"""Physical invariants of every model: energy conservation when undamped and unforced (the Jacobi
integral in the rotating plane), dissipation with damping, linear natural frequencies against a
generalized eigen-analysis and MODELS.md, and the equilibria the papers state."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh

import pendviz

LARGE_STATES = {
    "trbp": [0.3, -0.2, 0.5, 0.0, 0.1, 0.0],
    "triple-pendulum": [0.3, -0.2, 0.4, 0.0, 0.5, 0.0],
    "spring-pendulum": [0.05, 0.3, -0.2, 0.0, 0.0, 0.1],
    "duffing": [1.0, 0.0],
}

MODELS_MD_FREQUENCIES = {
    "trbp": [0.4139, 0.4995, 0.9466],
    "triple-pendulum": [2.493, 6.109, 12.788],
    "series-springs": [3.162, 11.115],
    "spring-pendulum": [0.23755, 0.32606, 1.0039],
    "rotating-spring-pendulum": [2.799, 4.037, 14.389],
    "duffing": [1.0],
    "elastic-pendulum": [2.7125, 5.4249],  # √(g/(L + mg/k)), √(k/m): not in MODELS.md (pendviz's own)
}


def _conservative(model_id: str) -> pendviz.Model:
    m = pendviz.load_model(model_id)
    return m.undamped().unforced()


def _start(m: pendviz.Model) -> np.ndarray:
    if m.id in LARGE_STATES:
        return np.array(LARGE_STATES[m.id])
    y = m.default_initial_state()
    if m.id == "series-springs":
        y[2], y[3] = 0.3, 0.2  # bar at 0.3 rad, springs stretching at 0.2 m/s
    return m.project_state(0.0, y)


def _energy_above_equilibrium(m: pendviz.Model, y: np.ndarray) -> float:
    q0 = m.equilibrium()
    y_eq = np.concatenate([q0, np.zeros(m.state_size - m.n)])
    return m.energy(0.0, y) - m.energy(0.0, m.project_state(0.0, y_eq))


def test_energy_is_conserved_over_1000_periods(model_id: str) -> None:
    """Undamped, unforced, fixed pivot: |E(t) − E(0)| < 1e-8 of the energy above equilibrium over
    1000 periods of the slowest mode, at rtol 1e-11 (rotating plane: the Jacobi integral)."""
    m = _conservative(model_id)
    y0 = _start(m)
    period = 2 * np.pi / m.natural_frequencies().min()
    run = pendviz.simulate(m, t_end=1000 * period, y0=y0, dt=period / 2, rtol=1e-11, atol=1e-13)
    assert run.success, run.message
    energy = np.array([m.energy(t, y) for t, y in zip(run.t, run.y)])
    scale = _energy_above_equilibrium(m, y0)
    assert scale > 0
    assert np.max(np.abs(energy - energy[0])) < 1e-8 * scale


def test_energy_never_increases_with_damping(model_id: str) -> None:
    """Damped and unforced, the energy is non-increasing along the motion."""
    base = pendviz.load_model(model_id)
    if model_id == "triple-pendulum":
        base = base.with_parameters(c1=0.05, c2=0.05, c3=0.05)
    if model_id == "rotating-spring-pendulum":
        base = base.with_parameters(c=20.0)
    if model_id == "trbp":  # physical dampers; the printed groups are checked below
        from pendviz.models.trbp import consistent_damping

        base = base.with_parameters(**consistent_damping(base.parameters))
    m = base.unforced()
    y0 = _start(m)
    period = 2 * np.pi / m.natural_frequencies().min()
    run = pendviz.simulate(m, t_end=20 * period, y0=y0, dt=period / 50, rtol=1e-11, atol=1e-13)
    energy = np.array([m.energy(t, y) for t, y in zip(run.t, run.y)])
    scale = _energy_above_equilibrium(m, y0)
    assert np.all(np.diff(energy) <= 1e-10 * scale)
    assert energy[-1] < energy[0] - 1e-6 * scale  # it does dissipate


def _finite_difference_stiffness(m: pendviz.Model, q0: np.ndarray, h: float = 1e-6) -> np.ndarray:
    K = np.zeros((m.n, m.n))
    zero = np.zeros(m.n)
    for j in range(m.n):
        dq = np.zeros(m.n)
        dq[j] = h
        K[:, j] = -(m.forcing(0.0, q0 + dq, zero) - m.forcing(0.0, q0 - dq, zero)) / (2 * h)
    return K


def test_natural_frequencies_equal_eigen_analysis_and_models_md(model_id: str) -> None:
    """ω² are the eigenvalues of K0 v = ω² M0 v (K0 by finite differences here) and match the
    values MODELS.md prints."""
    m = _conservative(model_id)
    lin = m.linearization()
    q0 = lin.q0
    M0 = m.mass_matrix(0.0, q0)
    K0 = _finite_difference_stiffness(m, q0)
    P = lin.basis
    if m.massless_junction:  # eliminate the junction: q − q0 = P r with n·K0 (q − q0) = 0
        n = np.array([1.0, -1.0, 0.0])
        assert np.allclose(n @ K0 @ P, 0.0, atol=1e-6 * np.abs(K0).max())
    w2 = eigh((P.T @ K0 @ P + (P.T @ K0 @ P).T) / 2, P.T @ M0 @ P, eigvals_only=True)
    np.testing.assert_allclose(lin.frequencies, np.sqrt(w2), rtol=1e-6)
    np.testing.assert_allclose(lin.frequencies, MODELS_MD_FREQUENCIES[model_id], rtol=6e-4)


def test_spring_pendulum_static_elongation_solves_eq_4() -> None:
    """α ξr³ + ξr = w2² (eq (4) of seed 003), ξr = 0.102134 for the Fig. 2 values."""
    m = pendviz.load_model("spring-pendulum")
    xr, p = m.derived["xi_r"], m.parameters
    assert abs(p["alpha"] * xr**3 + xr - p["w2"] ** 2) < 1e-15
    assert abs(xr - 0.102134) < 5e-7
    np.testing.assert_allclose(m.equilibrium(), 0.0, atol=1e-14)


def test_rotating_relative_equilibrium_is_an_equilibrium() -> None:
    """With h = 0, ρ = b = 3 m, φ1 = φ2 = arccos(g/(ω²(a+b))) = 1.3949 rad is at rest in the
    rotating plane: every acceleration vanishes there."""
    m = pendviz.load_model("rotating-spring-pendulum")
    b = 3.0
    phi0 = np.arccos(m.parameters["g"] / (m.parameters["omega"] ** 2 * (m.parameters["a"] + b)))
    assert abs(phi0 - 1.3949) < 1e-4
    acc = m.acceleration(1.234, [b, phi0, phi0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(acc, 0.0, atol=1e-12)
    np.testing.assert_allclose(m.equilibrium(), [b, phi0, phi0], atol=1e-12)


def test_series_springs_equilibrium_balances_the_weight() -> None:
    """Hanging at rest, both springs carry the particle's weight."""
    m = pendviz.load_model("series-springs")
    x1, x2, phi = m.equilibrium()
    p = m.parameters
    weight = p["m"] * p["g"]
    assert abs(p["k1"] * x1 + p["kn1"] * x1**3 - weight) < 1e-12
    assert abs(p["k2"] * x2 + p["kn2"] * x2**3 - weight) < 1e-12
    assert phi == 0.0


@pytest.mark.parametrize("model_id", ["trbp", "spring-pendulum"])
def test_physical_entry_point_gives_the_same_motion(model_id: str) -> None:
    """The dimensionless groups computed from physical values reproduce the physical equations:
    here, the linear frequencies scale by ω₁ as they must."""
    if model_id == "trbp":
        from pendviz.models.trbp import from_physical

        groups = from_physical(m=(2.0, 1.0, 0.5), J=(0.05, 0.02, 0.01), e=(0.2, 0.15, 0.1), l=(0.4, 0.3))
        m = pendviz.load_model("trbp", **groups)
        # Physical mass and stiffness matrices at rest.
        m1, m2, m3, J1, J2, J3, e1, e2, e3, l1, l2, g = 2.0, 1.0, 0.5, 0.05, 0.02, 0.01, 0.2, 0.15, 0.1, 0.4, 0.3, 9.81
        M = np.array(
            [
                [J1 + m1 * e1**2 + (m2 + m3) * l1**2, (m2 * e2 + m3 * l2) * l1, m3 * e3 * l1],
                [(m2 * e2 + m3 * l2) * l1, J2 + m2 * e2**2 + m3 * l2**2, m3 * e3 * l2],
                [m3 * e3 * l1, m3 * e3 * l2, J3 + m3 * e3**2],
            ]
        )
        K = np.diag([(m1 * e1 + (m2 + m3) * l1) * g, (m2 * e2 + m3 * l2) * g, m3 * e3 * g])
        w1 = np.sqrt(m1 * g * e1 / J1)
    else:
        from pendviz.models.spring_pendulum import from_physical

        groups = from_physical(m=2.0, k1=400.0, k2=1000.0, L0=0.5, S=0.1, R_A=0.2)
        m = pendviz.load_model("spring-pendulum", **groups)
        mass, k1, k2, L0, S, RA, g = 2.0, 400.0, 1000.0, 0.5, 0.1, 0.2, 9.81
        Xr = m.derived["xi_r"] * (L0 / (1 - m.derived["xi_r"]))  # ξr = Xr / (L0 + Xr)
        L = L0 + Xr
        M = np.array([[mass, 0, 0], [0, mass * L**2, mass * S * L], [0, mass * S * L, mass * RA**2]])
        K = np.diag([k1 + 3 * k2 * Xr**2, mass * g * L, mass * g * S])
        w1 = np.sqrt(k1 / mass)
    physical = np.sqrt(eigh(K, M, eigvals_only=True))
    np.testing.assert_allclose(m.natural_frequencies() * w1, physical, rtol=1e-9)


def test_trbp_printed_damping_groups_can_feed_energy() -> None:
    """Erratum (MODELS.md): with the printed C2/mu1 the dissipation matrix is indefinite, so some
    motions gain energy while damped and unforced; pendviz says so in its notes."""
    from pendviz.models.trbp import dissipation_matrix

    m = pendviz.load_model("trbp")
    D = dissipation_matrix(m.parameters, m.derived)
    values, vectors = np.linalg.eigh((D + D.T) / 2)
    assert values[0] < 0
    y = np.concatenate([np.zeros(3), vectors[:, 0]])
    dE = (m.energy(0.0, y + 1e-7 * m.unforced().rhs(0.0, y)) - m.energy(0.0, y)) / 1e-7
    assert dE > 0
    assert any("energy can grow" in note for note in m.notes())
