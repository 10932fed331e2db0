"""The reconstructed motion at a steady state of the Cartesian slow flow, summed once as a
trigonometric sum (``Asymptotic.steady_coordinates``), is the reconstruction evaluated on the
rotating amplitudes A_j(t) = ½ (p_j − i q_j) e^{iλ_j t} at every sample, and it is periodic."""

from __future__ import annotations

import numpy as np
import pytest

import pendviz
from pendviz.asymptotics import asymptotic, phase_rates
from pendviz.periodic import forcing_period
from pendviz.steady import frequency_response

CASES = [
    ("duffing", {"mu": 0.005, "alpha": 0.2, "F": 1.5, "Omega": 3.1}, ["Omega ≈ 3·ω[x]"], "Omega", (2.95, 3.3), 3),
    ("trbp", {"f1": 0, "f2": 0, "f3": 0.001, "mu2": 0.004}, ["P3 ≈ ω[psi3]"], "sigma3", (-0.03, 0.01), 1),
]


@pytest.mark.parametrize(
    ("model_id", "values", "relations", "vary", "span", "multiple"), CASES, ids=["duffing-1/3", "trbp"]
)
def test_the_steady_motion_is_the_reconstruction_on_rotating_amplitudes(
    model_id: str, values: dict, relations: list[str], vary: str, span: tuple[float, float], multiple: int
) -> None:
    res = asymptotic(pendviz.load_model(model_id, **values), resonances=relations)
    curve = frequency_response(res, vary, np.linspace(*span, 30), points=30)
    branch = max(curve.branches, key=lambda b: float(np.max(b.states)))
    X = branch.states[:: max(1, len(branch.states) // 5)]
    k = len(curve.variables) // 2
    modes = [int(v[1:]) - 1 for v in curve.variables[:k]]
    sc = res.scales
    rates = phase_rates(sc) @ np.array([float(np.dot(rel, sc.frequencies)) for rel in sc.relations])
    T = forcing_period(res.model, multiple)
    t = np.linspace(0.0, T, 97)
    q = res.steady_coordinates(t, modes, X)
    for x, qx in zip(X, q):
        A = np.zeros((len(t), sc.r), dtype=complex)
        A[:, modes] = 0.5 * (x[:k] - 1j * x[k:]) * np.exp(1j * np.outer(t, rates[modes]))
        expected = res.states(t, A)[1]
        assert np.max(np.abs(qx - expected)) <= 1e-12 * (1 + np.max(np.abs(expected)))
        assert np.max(np.abs(qx[0] - qx[-1])) <= 1e-9 * (1 + np.max(np.abs(qx)))  # one period of the motion
    assert np.ptp(q[-1][:, 0]) > 0.0


def test_each_modes_response_frequency_is_read_from_the_relations() -> None:
    """ω_j + λ_j over the basis frequencies: Ω at a primary resonance, Ω/3 for the 1/3
    subharmonic, Ω/2 for the swing of the elastic pendulum forced at its spring (2:1), Ω for the
    spring; trbp's third mode at P3, its others in no relation."""
    from fractions import Fraction

    def ratios(model_id: str, values: dict, relations: list[str], frequency: str, order: int = 3) -> dict:
        res = asymptotic(pendviz.load_model(model_id, **values), resonances=relations, order=order)
        return {res.mode_names[j]: k for j, k in res.response_ratios(frequency).items()}

    assert ratios("duffing", {}, ["Omega ≈ ω[x]"], "Omega") == {"x": Fraction(1)}
    assert ratios("duffing", {"Omega": 3.1}, ["Omega ≈ 3·ω[x]"], "Omega") == {"x": Fraction(1, 3)}
    pendulum = {"F": 0.1, "cu": 0.1, "ctheta": 0.02, "Omega": 5.4249}
    assert ratios("elastic-pendulum", pendulum, ["2·ω[theta] ≈ ω[u]", "Omega ≈ ω[u]"], "Omega", 2) == {
        "theta": Fraction(1, 2),
        "u": Fraction(1),
    }
    assert ratios("trbp", {"f1": 0, "f2": 0}, ["P3 ≈ ω[psi3]"], "P3") == {"psi3": Fraction(1)}
