"""triple-pendulum (seed 001): a chaotic time history, its Poincaré map and Lyapunov exponent.

pendviz's chaotic parameter set (``pendviz.models.triple_pendulum.CHAOTIC``: pivot circle 0.2 m at
3 rad/s, 2 N·m torque, light damping) — the kind of motion the paper's Figs 23–24 show — and, at
the paper's small pivot amplitude, the multiple-scales solution against the numerical one. Writes
PNGs and recordings/triple-pendulum-chaotic.rrd.

    python examples/11_triple_pendulum.py [--smoke]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import pendviz
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.chaos import lyapunov
from pendviz.models.triple_pendulum import CHAOTIC
from pendviz.record import record
from pendviz.solve import section
from pendviz.steady import frequency_response


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    args = parser.parse_args()
    out = Path("recordings")
    chaotic = pendviz.load_model("triple-pendulum", **CHAOTIC)
    t_end = 20.0 if args.smoke else 200.0
    run = pendviz.simulate(chaotic, t_end=t_end, dt=0.01)
    plots.time_histories(out / "triple_pendulum_chaotic.png", run, "triple-pendulum, chaotic set: time history")
    # pivot (Omega) and torque (Omega1) share no period: strobing at either is no Poincaré section,
    # so the section is the state-space one where phi2' crosses 0 downwards (phi1's plane plotted)
    slow = 2 * math.pi / CHAOTIC["Omega"]
    points = 60 if args.smoke else 1500
    strobe = section(chaotic, t_end=(points + 20) * slow, variable="phi2_dot", direction=-1, t_transient=20 * slow)
    plots.poincare(
        out / "triple_pendulum_poincare.png",
        strobe.y,
        0,
        3,
        ("phi1 (rad)", "phi1' (rad/s)"),
        "triple-pendulum (chaotic): section φ₂' = 0",
    )
    L = lyapunov(chaotic, t_end=20.0 if args.smoke else 200.0, t_transient=5.0 if args.smoke else 20.0)
    print(f"largest Lyapunov exponent {L.largest:+.4f} 1/s (convergence {L.convergence:.3g})")
    small = pendviz.load_model("triple-pendulum")  # the paper's pivot amplitude a = 0.005 m
    res = asymptotic(small)
    t = np.linspace(0, 10.0 if args.smoke else 100.0, 2000)
    num = pendviz.simulate(small, t_end=t[-1], t_eval=t, rtol=1e-11, atol=1e-13)
    approx = res.approximate(t)
    err = {c: v["max"] for c, v in accuracy(approx, num).items()}
    plots.compare(out / "triple_pendulum_compare.png", num, approx, "triple-pendulum: multiple scales vs numerical")
    plots.modulation(out / "triple_pendulum_modulation.png", approx, "triple-pendulum: modal amplitudes and phases")
    # a resonance curve: the torque at Ω₁ near the first mode, damped joints
    forced = pendviz.load_model("triple-pendulum", a=0.0, F0=0.0, M0=0.5, c1=0.05, c2=0.05, c3=0.05)
    w1 = forced.natural_frequencies()[0]
    fres = asymptotic(forced, resonances=["Omega1 ≈ ω[phi1]"])
    curve = frequency_response(fres, "Omega1", (w1 - 0.1, w1 + 0.1), points=100 if args.smoke else 400)
    plots.response_png(
        out / "triple_pendulum_response.png",
        curve,
        fres.mode_names,
        None,
        "triple-pendulum: torque resonance of the first mode (a = F0 = 0, M0 = 0.5 N·m, c = 0.05)",
        x_label="Omega1, torque frequency (rad/s)",
    )
    for p in curve.points:
        print(f"{p.kind} at Ω₁ = {p.value:.5f}")
    print("natural frequencies", np.round(res.frequencies, 4), "resonances", [r.relation for r in res.used])
    print("overlay max error (rad):", {c: f"{v:.2e}" for c, v in err.items()})
    record(chaotic, t_end=min(t_end, 30.0), out=out / "triple-pendulum-chaotic", mcap=False)
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("triple*"))))


if __name__ == "__main__":
    main()
