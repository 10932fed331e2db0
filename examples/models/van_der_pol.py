"""A model file: the forced van der Pol oscillator x'' − ε(1 − x²)x' + x = F cos(W t), whose
periodic orbits lose stability to a torus (Neimark–Sacker) on either side of the 1:1 lock.
Its limit cycle's amplitude (2) is not small, so the multiple-scales slow flow (small amplitudes)
has no x²x' saturation and no stable state: read the exact curves (``--exact``), not the shading.

    pendviz bifurcation-set examples/models/van_der_pol.py -r 'W ≈ ω[x]' --vary W --range 0.85:1.15:100 \\
        --vary2 F --range2 0.08:0.3 --exact --png vdp-set.png
"""

from pendviz.mechanics import ModelDefinition


def declare(s):  # s: pendviz.mechanics.PlanarSystem
    s.title = "Forced van der Pol oscillator"
    s.description = "x'' - eps (1 - x^2) x' + x = F cos(W t): negative damping at small amplitude."
    eps = s.parameter("eps", 0.1, unit="1/s", role="damping")
    F = s.parameter("F", 0.1, unit="N", role="forcing")
    W = s.parameter("W", 1.0, unit="rad/s", role="frequency")
    x = s.coordinate("x", unit="m", description="displacement")
    s.kinetic_energy(x.diff(s.t) ** 2 / 2)  # unit mass and stiffness
    s.potential_energy(x**2 / 2)
    s.generalized_force("negative damping", eps * (1 - x**2) * x.diff(s.t), x)
    s.harmonic("drive", "generalized", F, W, x)


DEFINITION = ModelDefinition("van-der-pol", declare, initial_state=lambda m: [0.1, 0.0])
