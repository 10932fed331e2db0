"""The derived accelerations equal the corrected equations of MODELS.md (typed here, never in the
package) to 1e-10 relative at 50 random states per model; triple-pendulum and series-springs are
also checked against a Newton-Euler derivation written in this file."""

from __future__ import annotations

import numpy as np
import pytest
from numpy import cos, sin

import pendviz

N_STATES = 50
TOL = 1e-10


def _close(a: np.ndarray, ref: np.ndarray) -> None:
    assert np.max(np.abs(a - ref)) <= TOL * max(1.0, np.max(np.abs(ref))), (a, ref)


def _random_angles_and_rates(rng: np.random.Generator, n: int = 3) -> tuple[float, np.ndarray, np.ndarray]:
    return float(rng.uniform(0, 50)), rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)


def test_trbp_matches_the_papers_dimensionless_equations(rng: np.random.Generator) -> None:
    """Eqs (5)-(7) of seed 000 (A ψ'' + B ψ' + C ψ'² + D = F) with N3 = N1·M2·M3/(N2·M1)."""
    base = pendviz.load_model("trbp")
    p = dict(base.parameters)
    p["N3"] = p["N1"] * p["M2"] * p["M3"] / (p["N2"] * p["M1"])
    m = pendviz.load_model("trbp", N3=p["N3"])
    for _ in range(N_STATES):
        t, q, qd = _random_angles_and_rates(rng)
        c = lambda i, j: cos(q[i] - q[j])  # noqa: E731
        s = lambda i, j: sin(q[i] - q[j])  # noqa: E731
        A = np.array(
            [
                [1 + p["B1"], p["N1"] * c(0, 1), p["M1"] * c(0, 2)],
                [p["N2"] * c(1, 0), 1 + p["B2"], p["M2"] * c(1, 2)],
                [p["M3"] * c(0, 2), p["N3"] * c(2, 1), 1 + p["B3"]],
            ]
        )
        B = np.array(
            [[p["C1"] + p["C2"], -p["C2"], 0], [-p["mu1"], p["C3"] + p["mu1"], -p["C3"]], [0, -p["mu2"], p["mu2"]]]
        )
        C = np.array(
            [
                [0, p["N1"] * s(0, 1), p["M1"] * s(0, 2)],
                [p["N2"] * s(1, 0), 0, p["M2"] * s(1, 2)],
                [p["M3"] * s(2, 0), p["N3"] * s(2, 1), 0],
            ]
        )
        D = np.array([(1 + p["S1"]) * sin(q[0]), (p["w"] ** 2 + p["S2"]) * sin(q[1]), p["wt"] ** 2 * sin(q[2])])
        P = [1 + p["sigma1"], p["w"] + p["sigma2"], p["wt"] + p["sigma3"]]
        F = np.array([p[f"f{j + 1}"] * cos(P[j] * t) for j in range(3)])
        ref = np.linalg.solve(A, F - B @ qd - C @ qd**2 - D)
        _close(m.acceleration(t, q, qd), ref)


def test_trbp_printed_N3_is_the_J_symmetric_value_to_print_precision() -> None:
    """The printed groups are J-symmetric to print precision, so the energy-consistent third row
    differs from the printed one by less than 1e-4 relative."""
    p = pendviz.load_model("trbp").parameters
    n3 = p["N1"] * p["M2"] * p["M3"] / (p["N2"] * p["M1"])
    assert abs(n3 - 0.0075) / 0.0075 < 1e-4


def test_triple_pendulum_matches_models_md(rng: np.random.Generator) -> None:
    """MODELS.md's M and F of seed 001 (tip force in all three rows, the erratum fixed)."""
    p = dict(pendviz.load_model("triple-pendulum").parameters)
    p.update(a=0.05, Omega=1.3, c1=0.2, c2=0.1, c3=0.05)
    m = pendviz.load_model("triple-pendulum", **p)
    m1, m2, m3, l1, l2, l3, g, a, W = (p[k] for k in ("m1", "m2", "m3", "l1", "l2", "l3", "g", "a", "Omega"))
    for _ in range(N_STATES):
        t, q, qd = _random_angles_and_rates(rng)
        c = lambda i, j: cos(q[i] - q[j])  # noqa: E731
        s = lambda i, j: sin(q[i] - q[j])  # noqa: E731
        M = np.array(
            [
                [(m1 / 3 + m2 + m3) * l1**2, (m2 / 2 + m3) * l1 * l2 * c(0, 1), m3 / 2 * l1 * l3 * c(0, 2)],
                [0, (m2 / 3 + m3) * l2**2, m3 / 2 * l2 * l3 * c(1, 2)],
                [0, 0, m3 * l3**2 / 3],
            ]
        )
        M = np.triu(M) + np.triu(M, 1).T
        Mt = p["M0"] * cos(p["Omega1"] * t)
        Ft = p["F0"] * cos(p["Omega2"] * t)
        grav = lambda i: g * sin(q[i]) - a * W**2 * sin(W * t - q[i])  # noqa: E731
        damp = np.array(
            [
                -p["c1"] * qd[0] - p["c2"] * (qd[0] - qd[1]),
                p["c2"] * (qd[0] - qd[1]) - p["c3"] * (qd[1] - qd[2]),
                p["c3"] * (qd[1] - qd[2]),
            ]
        )
        F = (
            np.array(
                [
                    -(m2 / 2 + m3) * l1 * l2 * s(0, 1) * qd[1] ** 2
                    - m3 / 2 * l1 * l3 * s(0, 2) * qd[2] ** 2
                    - (m1 / 2 + m2 + m3) * l1 * grav(0)
                    + Mt
                    + Ft * l1 * cos(q[0] - q[2]),
                    (m2 / 2 + m3) * l1 * l2 * s(0, 1) * qd[0] ** 2
                    - m3 / 2 * l2 * l3 * s(1, 2) * qd[2] ** 2
                    - (m2 / 2 + m3) * l2 * grav(1)
                    + Ft * l2 * cos(q[1] - q[2]),
                    m3 / 2 * l1 * l3 * s(0, 2) * qd[0] ** 2
                    + m3 / 2 * l2 * l3 * s(1, 2) * qd[1] ** 2
                    - m3 / 2 * l3 * grav(2)
                    + Ft * l3,
                ]
            )
            + damp
        )
        _close(m.acceleration(t, q, qd), np.linalg.solve(M, F))


def _newton_euler_triple(p: dict[str, float], t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Newton-Euler for three rods: unknowns q'' and the three joint reactions (9 equations).

    Plane vectors (x right, y down); e(φ) = (sin φ, cos φ), n(φ) = de/dφ = (cos φ, −sin φ); a point
    at distance d along rod j accelerates by d(φ''n − φ'²e) relative to the joint; the moment of a
    force F at relative position r in the sense of increasing angle is F_x r_y − F_y r_x."""
    m = [p["m1"], p["m2"], p["m3"]]
    L = [p["l1"], p["l2"], p["l3"]]
    a, W, g = p["a"], p["Omega"], p["g"]
    e = [np.array([sin(x), cos(x)]) for x in q]
    n = [np.array([cos(x), -sin(x)]) for x in q]
    a_pivot = -a * W**2 * np.array([sin(W * t), cos(W * t)])
    # Unknown vector z = (φ1'', φ2'', φ3'', R1x, R1y, R2x, R2y, R3x, R3y); R_j acts on rod j at its
    # upper joint (rod j−1 feels −R_j there).
    A = np.zeros((9, 9))
    b = np.zeros(9)
    joint_acc_lin = np.zeros((2, 3))  # coefficient of φ'' in the upper joint's acceleration
    joint_acc_const = a_pivot.copy()
    Mt = p["M0"] * cos(p["Omega1"] * t)
    Ft = p["F0"] * cos(p["Omega2"] * t)
    rel = [qd[0], qd[1] - qd[0], qd[2] - qd[1]]
    coeffs = [(p["c1"], None), (p["c2"], 0), (p["c3"], 1)]
    for j in range(3):
        acc_lin = joint_acc_lin.copy()
        acc_lin[:, j] += L[j] / 2 * n[j]
        acc_const = joint_acc_const - L[j] / 2 * qd[j] ** 2 * e[j]
        rows = slice(3 * j, 3 * j + 2)
        A[rows, 0:3] = m[j] * acc_lin
        force_const = np.array([0.0, m[j] * g])
        A[rows, 3 + 2 * j : 5 + 2 * j] -= np.eye(2)
        if j < 2:
            A[rows, 5 + 2 * j : 7 + 2 * j] += np.eye(2)
        tip = None
        if j == 2:
            tip = Ft * n[2]
            force_const = force_const + tip
        b[rows] = force_const - m[j] * acc_const
        # Rotation about the centre: J φ'' = moments of reactions (upper at −L/2 e, lower at +L/2 e).
        r_up, r_low = -L[j] / 2 * e[j], L[j] / 2 * e[j]
        mom = lambda r: np.array([r[1], -r[0]])  # noqa: E731  moment of (Fx, Fy) at r: F·mom(r)
        k = 3 * j + 2
        A[k, j] = m[j] * L[j] ** 2 / 12
        A[k, 3 + 2 * j : 5 + 2 * j] -= mom(r_up)
        if j < 2:
            A[k, 5 + 2 * j : 7 + 2 * j] += mom(r_low)
        torque = Mt if j == 0 else 0.0
        if tip is not None:
            torque += tip @ mom(r_low)
        # Joint dampers: the damper at the upper joint of rod j resists its rate relative to rod j−1.
        torque -= coeffs[j][0] * rel[j]
        if j < 2:
            torque += coeffs[j + 1][0] * rel[j + 1]
        b[k] = torque
        joint_acc_lin = joint_acc_lin.copy()
        joint_acc_lin[:, j] += L[j] * n[j]
        joint_acc_const = joint_acc_const - L[j] * qd[j] ** 2 * e[j]
    return np.linalg.solve(A, b)[:3]


def test_triple_pendulum_matches_newton_euler(rng: np.random.Generator) -> None:
    """An independent Newton-Euler derivation (forces and reactions, no energies)."""
    p = dict(pendviz.load_model("triple-pendulum").parameters)
    p.update(a=0.05, Omega=1.3, c1=0.2, c2=0.1, c3=0.05, F0=0.7, M0=0.3)
    m = pendviz.load_model("triple-pendulum", **p)
    for _ in range(N_STATES):
        t, q, qd = _random_angles_and_rates(rng)
        _close(m.acceleration(t, q, qd), _newton_euler_triple(p, t, q, qd))


def _series_springs_reference(p: dict[str, float], t: float, y: np.ndarray) -> np.ndarray:
    """Newton's law for the particle in polar coordinates about the moving pin, and the massless
    junction's force balance (MODELS.md, seed 002)."""
    x1, x2, phi, sd, phid = y
    F1 = p["k1"] * x1 + p["kn1"] * x1**3
    F2 = p["k2"] * x2 + p["kn2"] * x2**3
    if p["c1"] + p["c2"] > 0:
        x1d = (p["c2"] * sd + F2 - F1) / (p["c1"] + p["c2"])
    else:
        x1d = (p["k2"] + 3 * p["kn2"] * x2**2) * sd / (p["k1"] + 3 * p["kn1"] * x1**2 + p["k2"] + 3 * p["kn2"] * x2**2)
    T = p["c1"] * x1d + F1
    R = p["l1"] + p["l2"] + x1 + x2
    m, g, w, a, b = p["m"], p["g"], p["omega"], p["a"], p["b"]
    Fr = p["Fr"] * cos(p["Wr"] * t)
    Ft = p["Ft"] * cos(p["Wt"] * t)
    Mt = p["M0"] * cos(p["WM"] * t)
    sdd = R * phid**2 + g * cos(phi) + w**2 * (a * cos(w * t) * sin(phi) + b * sin(w * t) * cos(phi)) + (Fr - T) / m
    phidd = (
        -m * g * R * sin(phi)
        + m * w**2 * R * (a * cos(w * t) * cos(phi) - b * sin(w * t) * sin(phi))
        + R * Ft
        + Mt
        - 2 * m * R * sd * phid
    ) / (m * R**2)
    return np.array([x1d, sd - x1d, phid, sdd, phidd])


@pytest.mark.parametrize("damped", [True, False], ids=["first-order junction", "algebraic junction"])
def test_series_springs_matches_newton(rng: np.random.Generator, damped: bool) -> None:
    """The massless junction in both forms against Newton's law for the particle."""
    over = {} if damped else {"c1": 0.0, "c2": 0.0}
    m = pendviz.load_model("series-springs", **over)
    assert m.algebraic_junction is (not damped)
    p = dict(m.parameters)
    for _ in range(N_STATES):
        t = float(rng.uniform(0, 50))
        x2 = float(rng.uniform(-0.05, 0.08))
        phi, sd, phid = rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1), rng.uniform(-2, 2)
        x1 = float(rng.uniform(-0.05, 0.08))
        y = np.array([x1, x2, phi, sd, phid])
        if not damped:  # the state must satisfy the junction equation F1(x1) = F2(x2)
            y = m.project_state(t, y)
            F1 = p["k1"] * y[0] + p["kn1"] * y[0] ** 3
            F2 = p["k2"] * y[1] + p["kn2"] * y[1] ** 3
            assert abs(F1 - F2) < 1e-12 * max(1.0, abs(F2))
            assert abs(y[0] + y[1] - (x1 + x2)) < 1e-14
        _close(m.rhs(t, y), _series_springs_reference(p, t, y))


def test_spring_pendulum_matches_corrected_equations(rng: np.random.Generator) -> None:
    """Seed 003's eqs (1)-(3), corrected as in MODELS.md (s for 'e', 2(1+ξ)ξ'φ', (1+ξ)φ'')."""
    m = pendviz.load_model("spring-pendulum")
    p = m.parameters
    xr = m.derived["xi_r"]
    kappa = p["w3"] ** 2 / p["w2"] ** 2
    s = p["s"]
    for _ in range(N_STATES):
        t = float(rng.uniform(0, 50))
        xi, phi, gam = rng.uniform(-0.3, 0.3), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi)
        xid, phid, gamd = rng.uniform(-2, 2, 3)
        c, sn = cos(phi - gam), sin(phi - gam)
        A = np.array([[1, 0, s * sn], [0, (1 + xi) ** 2, s * (1 + xi) * c], [kappa * sn, kappa * (1 + xi) * c, 1]])
        f = [p[f"f{j}"] * cos(p[f"p{j}"] * t) for j in (1, 2, 3)]
        r1 = f[0] - (
            p["c1"] * xid
            + xi
            + p["alpha"] * (xi**3 + 3 * xr * xi**2 + 3 * xr**2 * xi)
            - p["w2"] ** 2 * (cos(phi) - 1)
            - (1 + xi) * phid**2
            - s * c * gamd**2
        )
        r2 = f[1] - (
            p["w2"] ** 2 * (1 + xi) * sin(phi)
            + p["c2"] * phid
            + 2 * (1 + xi) * xid * phid
            + s * (1 + xi) * sn * gamd**2
        )
        r3 = f[2] - (p["w3"] ** 2 * sin(gam) + p["c3"] * gamd + kappa * (2 * c * xid * phid - (1 + xi) * sn * phid**2))
        ref = np.linalg.solve(A, [r1, r2, r3])
        _close(m.acceleration(t, [xi, phi, gam], [xid, phid, gamd]), ref)


def test_rotating_spring_pendulum_matches_corrected_equations(rng: np.random.Generator) -> None:
    """Seed 004's equations in the rotating frame, physical units, with h ≠ 0 and J1 ≠ J2."""
    m = pendviz.load_model("rotating-spring-pendulum", h=2.5, J1=9.0, J2=7.0, J3=6.0)
    p = m.parameters
    M_, g, a, w, h, k, ell = (p[x] for x in ("m", "g", "a", "omega", "h", "k", "ell"))
    for _ in range(N_STATES):
        t = float(rng.uniform(0, 50))
        rho = rng.uniform(1, 4)
        f1, f2 = rng.uniform(-np.pi, np.pi, 2)
        rd, f1d, f2d = rng.uniform(-2, 2, 3)
        X = 2 * h * sin(w * t) + rho * sin(f1) + a * sin(f2)
        Mm = np.array(
            [
                [M_, 0, M_ * a * sin(f1 - f2)],
                [0, M_ * rho**2, M_ * a * rho * cos(f1 - f2)],
                [M_ * a * sin(f1 - f2), M_ * a * rho * cos(f1 - f2), p["J3"] + M_ * a**2],
            ]
        )
        F = np.array(
            [
                M_ * rho * f1d**2
                + M_ * a * cos(f1 - f2) * f2d**2
                + M_ * w**2 * X * sin(f1)
                + M_ * g * cos(f1)
                - k * (rho - ell),
                rho
                * (-2 * M_ * rd * f1d - M_ * a * sin(f1 - f2) * f2d**2 + M_ * w**2 * X * cos(f1) - M_ * g * sin(f1)),
                M_ * a * rho * sin(f1 - f2) * f1d**2
                - 2 * M_ * a * cos(f1 - f2) * rd * f1d
                + M_ * a * w**2 * X * cos(f2)
                + (p["J1"] - p["J2"]) * w**2 * sin(f2) * cos(f2)
                - M_ * g * a * sin(f2),
            ]
        )
        _close(m.acceleration(t, [rho, f1, f2], [rd, f1d, f2d]), np.linalg.solve(Mm, F))


def test_duffing_matches_its_equation(rng: np.random.Generator) -> None:
    """x'' = F cos Ωt − 2μx' − ω₀²x − α₂x² − αx³."""
    m = pendviz.load_model("duffing", alpha=-0.3, alpha2=0.7)
    p = m.parameters
    for _ in range(N_STATES):
        t, x, v = rng.uniform(0, 50), rng.uniform(-2, 2), rng.uniform(-2, 2)
        ref = (
            p["F"] * cos(p["Omega"] * t)
            - 2 * p["mu"] * v
            - p["omega0"] ** 2 * x
            - p["alpha2"] * x**2
            - p["alpha"] * x**3
        )
        _close(m.acceleration(t, [x], [v]), np.array([ref]))


def test_elastic_pendulum_matches_newtons_law_in_polar_coordinates(rng: np.random.Generator) -> None:
    """m(ü − (L+u)θ'²) = m g cos θ − k u − c_u u' + F cos Ωt and
    m((L+u)θ'' + 2u'θ') = −m g sin θ − c_θ θ'/(L+u) (the swing damper is a moment c_θ θ')."""
    m = pendviz.load_model("elastic-pendulum", F=0.3, Omega=4.0, cu=0.2, ctheta=0.1)
    p = m.parameters
    for _ in range(N_STATES):
        t, u, th = rng.uniform(0, 50), rng.uniform(-0.3, 0.5), rng.uniform(-2, 2)
        ud, thd = rng.uniform(-2, 2), rng.uniform(-2, 2)
        r = p["L"] + u
        uacc = r * thd**2 + p["g"] * cos(th) + (-p["k"] * u - p["cu"] * ud + p["F"] * cos(p["Omega"] * t)) / p["m"]
        thacc = (-p["m"] * p["g"] * sin(th) - p["ctheta"] * thd / r - 2 * p["m"] * ud * thd) / (p["m"] * r)
        _close(m.acceleration(t, [u, th], [ud, thd]), np.array([uacc, thacc]))
