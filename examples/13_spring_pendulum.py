"""spring-pendulum (seed 003): the resonance cases the paper lists, multiple scales, resonance curve.

With the printed coupling s = 0.03 the true linear frequencies differ from the uncoupled 1, w₂,
w₃ the paper reasons with (MODELS.md); the script prints both, classifies the paper's cases on
weakly coupled parameters, compares the multiple-scales solution with the numerical one and draws
the primary-resonance curve of the spring mode. Writes PNGs and recordings/spring-pendulum-asymptotic.rrd.

    python examples/13_spring_pendulum.py [--smoke]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic, resonances
from pendviz.record import record
from pendviz.steady import frequency_response

CASES = {
    "internal 2:1 (ξ, φ)": {"w2": 0.5},
    "internal 1:1 (φ, γ)": {"w2": 0.3, "w3": 0.3},
    "internal 3:1 (φ, γ)": {"w2": 0.6, "w3": 0.2},
    "combination ξ ≈ φ + γ": {"w2": 0.6, "w3": 0.4},
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    args = parser.parse_args()
    out = Path("recordings")
    model = pendviz.load_model("spring-pendulum")
    print(
        "uncoupled 1, w2, w3:",
        1.0,
        model.parameters["w2"],
        model.parameters["w3"],
        "| true linear frequencies:",
        np.round(model.natural_frequencies(), 5),
    )
    for name, values in CASES.items():
        found = resonances(pendviz.load_model("spring-pendulum", s=0.002, alpha=0.01, **values), within=0.02)
        print(f"{name:26s} → " + "; ".join(f"{r.kind}: {r.relation}" for r in found[:2]))
    res = asymptotic(model)
    t = np.linspace(0, 60.0 if args.smoke else 600.0, 1500)
    num = pendviz.simulate(model, t_end=t[-1], t_eval=t, rtol=1e-11, atol=1e-13)
    approx = res.approximate(t)
    plots.compare(out / "spring_pendulum_compare.png", num, approx, "spring-pendulum: multiple scales vs numerical")
    plots.modulation(out / "spring_pendulum_modulation.png", approx, "spring-pendulum: modal amplitudes and phases")
    print("overlay max error:", {c: f"{v['max']:.2e}" for c, v in accuracy(approx, num).items()})
    forced = pendviz.load_model("spring-pendulum", f2=0.0, f3=0.0)
    w = forced.natural_frequencies()[2]
    fres = asymptotic(forced, resonances=["p1 ≈ ω[xi]"])
    curve = frequency_response(fres, "p1", (w - 0.05, w + 0.05), points=60 if args.smoke else 400)
    plots.response_png(
        out / "spring_pendulum_response.png",
        curve,
        fres.mode_names,
        None,
        "spring-pendulum: primary resonance of the spring mode",
    )
    record(model, t_end=t[-1] / 4, out=out / "spring-pendulum-asymptotic", mcap=False, asymptotic=res)
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("spring*"))))


if __name__ == "__main__":
    main()
