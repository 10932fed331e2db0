"""Figures name each modal amplitude as the papers do: a₃ is ψ₃'s mode, whatever its place in
pendviz's frequency order, in ψ₃'s unit, with ψ₃'s share of the mode's kinetic energy."""

from __future__ import annotations

import numpy as np

import pendviz
from pendviz.asymptotics import asymptotic


def test_trbp_amplitudes_carry_the_papers_indices_not_the_frequency_order() -> None:
    """trbp's modes in frequency order are ψ₂'s, ψ₃'s, ψ₁'s (ω = 0.41 < ϖ = 0.5 < 1): pendviz's a2
    is the paper's a₃."""
    res = asymptotic(pendviz.load_model("trbp"))
    labels = res.mode_labels()
    assert [(m.amplitude, m.coordinate, m.paper, m.unit) for m in labels] == [
        ("a1", "psi2", "a₂", "rad"),
        ("a2", "psi3", "a₃", "rad"),
        ("a3", "psi1", "a₁", "rad"),
    ]
    assert labels[1].caption().startswith("a₃ = a2: ψ₃'s mode (")


def test_the_share_is_the_dominant_coordinates_part_of_the_modes_kinetic_energy() -> None:
    """The shares of one mode's kinetic energy v_i (M v)_i / vᵀMv over all coordinates sum to 1;
    the label gives the dominant coordinate's, recomputed here from the mass matrix."""
    m = pendviz.load_model("triple-pendulum")
    res = asymptotic(m)
    mass = m.mass_matrix(0.0, res.q0)
    for j, label in enumerate(res.mode_labels()):
        v = res.modes[:, j]
        parts = v * (mass @ v) / (v @ mass @ v)
        assert np.isclose(parts.sum(), 1.0)
        assert np.isclose(label.share, parts[list(m.coordinates).index(label.coordinate)])
        assert 0.3 < label.share <= 1.0


def test_coordinates_without_distinct_indices_are_named_by_their_symbols() -> None:
    """The spring pendulum's ξ, φ, γ carry no index: a[ξ], in ξ's unit (dimensionless)."""
    labels = asymptotic(pendviz.load_model("spring-pendulum")).mode_labels()
    by_coordinate = {m.coordinate: m for m in labels}
    assert by_coordinate["xi"].paper == "a[ξ]" and by_coordinate["xi"].axis() == "a[ξ] (dimensionless)"
