"""The declaration API builds a new system: the double pendulum on a Lissajous pivot of
examples/01_custom_model.py has the accelerations of its equations written out here."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
from numpy import cos, sin

import pendviz

EXAMPLE = Path(__file__).parents[2] / "examples" / "01_custom_model.py"


def _example_module():
    spec = importlib.util.spec_from_file_location("custom_model_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_example_declaration_is_short() -> None:
    """The whole example file, declaration and main, stays under 60 lines."""
    assert len(EXAMPLE.read_text().splitlines()) < 60


def test_double_pendulum_on_lissajous_pivot(rng: np.random.Generator) -> None:
    """Two uniform rods on a pivot x = ax sin(wx t), y = ay sin(wy t); joint dampers; a moment on
    rod 1: the accelerations equal the hand-derived equations to 1e-10."""
    model = pendviz.build_model(_example_module().DEFINITION, c=0.05, M0=0.3)
    p = model.parameters
    m1, m2, l1, l2, g, c = p["m1"], p["m2"], p["l1"], p["l2"], p["g"], p["c"]
    for _ in range(50):
        t = rng.uniform(0, 20)
        th = rng.uniform(-np.pi, np.pi, 2)
        om = rng.uniform(-3, 3, 2)
        xdd = -p["ax"] * p["wx"] ** 2 * sin(p["wx"] * t)
        ydd = -p["ay"] * p["wy"] ** 2 * sin(p["wy"] * t)
        c12, s12 = cos(th[0] - th[1]), sin(th[0] - th[1])
        M = np.array([[(m1 / 3 + m2) * l1**2, m2 / 2 * l1 * l2 * c12], [m2 / 2 * l1 * l2 * c12, m2 * l2**2 / 3]])
        F = np.array(
            [
                -m2 / 2 * l1 * l2 * s12 * om[1] ** 2
                - (m1 / 2 + m2) * l1 * (g * sin(th[0]) + xdd * cos(th[0]) - ydd * sin(th[0]))
                - c * om[0]
                + c * (om[1] - om[0])
                + p["M0"] * cos(p["W"] * t),
                m2 / 2 * l1 * l2 * s12 * om[0] ** 2
                - m2 / 2 * l2 * (g * sin(th[1]) + xdd * cos(th[1]) - ydd * sin(th[1]))
                - c * (om[1] - om[0]),
            ]
        )
        ref = np.linalg.solve(M, F)
        acc = model.acceleration(t, th, om)
        assert np.max(np.abs(acc - ref)) <= 1e-10 * max(1.0, np.max(np.abs(ref)))


def test_custom_model_validates_parameters_like_builtins() -> None:
    definition = _example_module().DEFINITION
    try:
        pendviz.build_model(definition, m1=-1)
    except pendviz.InputError as e:
        assert "m1=-1 is out of range" in str(e)
    else:
        raise AssertionError("negative mass accepted")
