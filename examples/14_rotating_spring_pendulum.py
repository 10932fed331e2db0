"""rotating-spring-pendulum (seed 004): time histories, phase planes and 3D (t, q, q') curves.

A rigid body on a spring in a vertical plane rotating at ω = 4 rad/s. For the paper's pivot
amplitudes h ∈ {0, 2.5, 4.5} the script draws the time histories, phase planes and (t, q, q')
curves it shows (its other cases, b = 0 and φ₀ = 0.4, violate the equilibrium equations: MODELS.md;
pendviz uses the consistent b = 3 m, φ₀ = 1.3949), and compares the multiple-scales solution about
the relative equilibrium with the numerical one. Writes PNGs and
recordings/rotating-spring-pendulum-asymptotic.rrd.

    python examples/14_rotating_spring_pendulum.py [--smoke]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.record import record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    args = parser.parse_args()
    out = Path("recordings")
    t_end = 3.0 if args.smoke else 30.0
    for h in (0.0, 2.5, 4.5):
        model = pendviz.load_model("rotating-spring-pendulum", h=h)
        run = pendviz.simulate(model, t_end=t_end, dt=0.005)
        tag = f"rotating_spring_pendulum_h{h:g}"
        plots.time_histories(out / f"{tag}_time.png", run, f"h = {h:g} m: time histories ({run.message})")
        plots.phase_planes(out / f"{tag}_phase.png", run, f"h = {h:g} m: phase planes")
        plots.curves_3d(out / f"{tag}_3d.png", run, f"h = {h:g} m: (t, q, q')")
        print(
            f"h = {h:g}: {len(run)} samples, max |ρ − ρ0| {np.abs(run.q[:, 0] - model.equilibrium()[0]).max():.4f} m, "
            f"{run.message}"
        )
    print(
        "relative equilibrium",
        np.round(model.equilibrium(), 4),
        "frequencies",
        np.round(model.natural_frequencies(), 4),
    )
    model = pendviz.load_model("rotating-spring-pendulum")
    res = asymptotic(model)
    t = np.linspace(0, t_end, 3000)
    num = pendviz.simulate(model, t_end=t_end, t_eval=t, rtol=1e-11, atol=1e-13)
    approx = res.approximate(t)
    plots.compare(
        out / "rotating_spring_pendulum_compare.png",
        num,
        approx,
        "rotating-spring-pendulum: multiple scales vs numerical",
    )
    print("overlay max error:", {c: f"{v['max']:.2e}" for c, v in accuracy(approx, num).items()})
    record(model, t_end=t_end, out=out / "rotating-spring-pendulum-asymptotic", mcap=False, asymptotic=res)
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("rotating*"))))


if __name__ == "__main__":
    main()
