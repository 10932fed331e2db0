"""trbp (seed 000): the paper's ordering against the modal one, modulation equations, resonance curve.

The paper expands about the uncoupled frequencies 1, ω, ϖ treating the inertia groups B, N, M as
small; with its printed N₁ = 0.649 the true linear frequencies are 0.414, 0.500, 0.947 (MODELS.md
erratum). This script shows the consequence: at small amplitude the paper-ordered solution misses
the numerical one by tens of percent, the modal one by a fraction of a percent. Writes PNGs and
recordings/trbp-asymptotic.rrd (the run with the multiple-scales overlay and ghost).

    python examples/10_trbp.py [--smoke]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.record import record
from pendviz.steady import frequency_response


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    args = parser.parse_args()
    out = Path("recordings")
    base = pendviz.load_model("trbp")
    modal = asymptotic(base)
    eps = 0.1  # initial state and every small parameter scaled by eps^weight: a small-amplitude run
    model = base.with_parameters(**{k: base.parameters[k] * eps**w for k, w in modal.ordering.items()})
    y0 = eps * base.default_initial_state()
    t = np.linspace(0, (100 if args.smoke else 1500), 1000 if args.smoke else 6000)
    run = pendviz.simulate(model, t_end=t[-1], t_eval=t, y0=y0, rtol=1e-11, atol=1e-14)
    rows = []
    for name, res in (
        ("modal", asymptotic(model, resonances=modal.used)),
        ("paper", asymptotic(model, ordering="paper")),
    ):
        approx = res.approximate(t, y0)
        err = max(v["max"] for v in accuracy(approx, run).values()) / np.abs(run.q).max()
        rows.append((name, res.frequencies, err))
        plots.compare(out / f"trbp_compare_{name}.png", run, approx, f"trbp, {name} ordering: max error {err:.1%}")
        if name == "modal":
            plots.modulation(out / "trbp_modulation.png", approx, "trbp: modal amplitudes and phases (modal ordering)")
    print(f"{'ordering':8s} {'frequencies':28s} {'max error / amplitude':>22s}")
    for name, w, err in rows:
        print(f"{name:8s} {np.array2string(w, precision=4):28s} {err:22.2%}")
    # the paper-style resonance curve a3(σ3) (its ordering, moment on link 3 only)
    curve_model = pendviz.load_model("trbp", f1=0.0, f2=0.0, f3=0.001, mu2=0.004)
    res = asymptotic(curve_model, ordering="paper", resonances=["P3 ≈ ω[psi3]"])
    curve = frequency_response(res, "sigma3", (-0.03, 0.01), points=100 if args.smoke else 400)
    plots.response_png(
        out / "trbp_response.png", curve, res.mode_names, None,
        "trbp: a(σ3), paper ordering (f1 = f2 = 0, f3 = 0.001, mu2 = 0.004)",
        x_label="sigma3, detuning of P3 from the third mode (1/τ)",
    )  # fmt: skip
    for p in curve.points:
        print(f"{p.kind} at σ3 = {p.value:.5f}: " + ", ".join(f"{k} = {v:.4f}" for k, v in p.amplitudes.items()))
    result = record(model, t_end=t[-1] / 5, out=out / "trbp-asymptotic", mcap=False, asymptotic=asymptotic(model))
    print("overlay accuracy:", {c: f"max {v['max']:.2e}" for c, v in result.accuracy.items()})
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("trbp*"))))


if __name__ == "__main__":
    main()
