"""spring-pendulum (seed 003): the resonance cases the paper lists, multiple scales, resonance curve.

With the printed coupling s = 0.03 the true linear frequencies differ from the uncoupled 1, w₂,
w₃ the paper reasons with (MODELS.md); the script prints both, classifies the paper's cases on
weakly coupled parameters, compares the multiple-scales solution with the numerical one and draws
the primary-resonance curve of the spring mode. Writes PNGs and recordings/spring-pendulum-asymptotic.rrd,
and the page docs/papers/seed-003.md: the paper's claims at its printed parameters against pendviz.

    python examples/13_spring_pendulum.py [--smoke] [--pages DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from _paper_page import Page  # examples/_paper_page.py (this script's folder is on sys.path)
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
    parser.add_argument("--pages", type=Path, default=Path("docs/papers"), help="where the paper's page goes")
    args = parser.parse_args()
    paper_page(args.pages, args.smoke)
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
    plots.compare(out / "spring_pendulum_compare.png", num, approx, window=60.0,
                  title="spring-pendulum at its defaults (the printed set): multiple scales vs numerical")  # fmt: skip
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
        "spring-pendulum: primary resonance of the spring mode (f₂ = f₃ = 0)",
        x_label="p1, excitation frequency of the spring force (1/τ)",
    )
    record(model, t_end=t[-1] / 4, out=out / "spring-pendulum-asymptotic", mcap=False, overlay=res)
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("spring*"))))


# Each condition the paper lists (section "Mathematical model"), parameters that meet it exactly
# with weak coupling, and the combination of frequencies it is (coefficients of p and ω).
PAPER_RESONANCES = [
    ("p1 = 1", {"p1": 1.0, "w2": 0.37, "w3": 0.23}, {"p1": 1, "xi": -1}),
    ("p2 = w2", {"p2": 0.37, "w2": 0.37, "w3": 0.23}, {"p2": 1, "phi": -1}),
    ("p3 = w3", {"p3": 0.23, "w2": 0.37, "w3": 0.23}, {"p3": 1, "gamma": -1}),
    ("w2 = 1/2", {"w2": 0.5, "w3": 0.23}, {"phi": 2, "xi": -1}),
    ("w2 = w3", {"w2": 0.37, "w3": 0.37}, {"phi": 1, "gamma": -1}),
    ("w3 = 1/2", {"w2": 0.37, "w3": 0.5}, {"gamma": 2, "xi": -1}),
    ("p2 = w3", {"p2": 0.23, "w2": 0.37, "w3": 0.23}, {"p2": 1, "gamma": -1}),
    ("w3 = 1", {"w2": 0.37, "w3": 1.0}, {"gamma": 1, "xi": -1}),
    ("w2 = 3 w3", {"w2": 0.69, "w3": 0.23}, {"phi": 1, "gamma": -3}),
    ("w3 = 3 w2", {"w2": 0.23, "w3": 0.69}, {"gamma": 1, "phi": -3}),
    ("w2 + w3 = 1", {"w2": 0.63, "w3": 0.37}, {"phi": 1, "gamma": 1, "xi": -1}),
    ("w2 − w3 = 1", {"w2": 1.37, "w3": 0.37}, {"phi": 1, "gamma": -1, "xi": -1}),
    ("w2 + w3 = 2", {"w2": 1.37, "w3": 0.63}, {"phi": 1, "gamma": 1, "xi": -2}),
    ("w2 − w3 = 2", {"w2": 2.37, "w3": 0.37}, {"phi": 1, "gamma": -1, "xi": -2}),
]
AGREES_BELOW = 0.10
"""Relative RMS error of every coordinate under which "asymptotic ≈ numerical" agrees."""


def _combination(d: dict) -> tuple:  # type: ignore[type-arg]
    items = sorted((k, v) for k, v in d.items() if v)
    sign = 1 if items[0][1] > 0 else -1
    return tuple((k, sign * v) for k, v in items)


def _fig2(model: pendviz.Model, t_end: float) -> tuple[dict, float, pendviz.Trajectory, pendviz.Trajectory]:  # type: ignore[type-arg]
    from pendviz.asymptotics import VALIDITY_LIMIT  # noqa: F401  (named in the page)

    res = asymptotic(model)
    t = np.linspace(0.0, t_end, int(5 * t_end) + 1)
    num = pendviz.simulate(model, t_end=t_end, t_eval=t, rtol=1e-11, atol=1e-13)
    approx = res.approximate(t)
    rho = float(np.max(approx.extra["validity"])) if len(approx.extra["validity"]) else float("nan")
    return accuracy(approx, num), rho, num, approx


def paper_page(pages: Path, smoke: bool) -> None:
    """docs/papers/seed-003.md: printed parameters first, then the weakly forced set."""
    pages.mkdir(parents=True, exist_ok=True)
    from pendviz.asymptotics import VALIDITY_LIMIT

    printed = pendviz.load_model("spring-pendulum")
    page = Page(
        "003",
        "External and internal resonances in a mass-spring-damper system with 3-dof",
        printed.reference,
        "The spring physical pendulum (`spring-pendulum`): a rigid body on a cubic spring, three harmonic "
        "excitations. The paper prints one parameter set (Fig. 2): α = 0.25, f₁ = 1, f₂ = 0.05, f₃ = 0.01, "
        "c₁ = 0.1, c₂ = 0.01, c₃ = 0.001, w₂ = 0.32, w₃ = 0.24, p₁ = 3.13, p₂ = 1.58, p₃ = 1.78, s (printed e) = 0.03, "
        "initial state ξ = φ = 0.04, γ = 0.004 at rest; these are pendviz's defaults. Rows are at the printed "
        "set unless they say otherwise; the 'weakly forced' set divides f₁, f₂, f₃ by 100.",
        "python examples/13_spring_pendulum.py",
    )
    page.errata(printed.metadata["errata"])
    xi_r, w2, alpha = printed.derived["xi_r"], printed.parameters["w2"], printed.parameters["alpha"]
    residual = alpha * xi_r**3 + xi_r - w2**2
    page.row("the static elongation solves α ξ_r³ + ξ_r = w₂²", "eq (4)",
             f"ξ_r = {xi_r:.6g}, residual {residual:.1e}", "agrees" if abs(residual) < 1e-12 else "differs",
             "" if abs(residual) < 1e-12 else "the static equilibrium pendviz finds does not solve eq (4)")  # fmt: skip
    w = printed.natural_frequencies()
    page.row("the linear frequencies are 1, w₂, w₃ (the resonance conditions are written in them)",
             "resonance list", f"eigen-analysis at the printed set: {w[2]:.5f}, {w[1]:.5f}, {w[0]:.5f} "
             f"against 1, {printed.parameters['w2']:g}, {printed.parameters['w3']:g}",
             "differs", f"the printed coupling s = 0.03 and the static stretch shift them by up to "
             f"{max(abs(w[2] - 1), abs(w[1] - 0.32) / 0.32, abs(w[0] - 0.24) / 0.24):.1%}; the conditions hold "
             "for the uncoupled system")  # fmt: skip
    for name, values, combination in PAPER_RESONANCES:
        m = pendviz.load_model("spring-pendulum", s=0.002, alpha=0.01, **values)
        paper_w = [1.0, m.parameters["w2"], m.parameters["w3"]]
        found = [r for r in resonances(m, within=0.005, frequencies=paper_w, modes=["xi", "phi", "gamma"])
                 if _combination({**r.modes, **r.excitations}) == _combination(combination)]  # fmt: skip
        coupled = [r for r in resonances(m, within=0.05)
                   if _combination({**r.modes, **r.excitations}) == _combination(combination)]  # fmt: skip
        at = ", ".join(f"{k} = {v:g}" for k, v in values.items())
        text = (f"{found[0].kind}: {found[0].relation} at {at}" if found else f"not found at {at}") + (
            f"; at the coupled linear frequencies (s = 0.002) detuned by {coupled[0].relative:.1%}" if coupled
            else "; at the coupled linear frequencies (s = 0.002) detuned by more than 5 %")  # fmt: skip
        page.row(f"a resonance when {name}", "list of resonances", text, "agrees" if found else "differs",
                 "" if found else "pendviz's resonance search does not find it")  # fmt: skip
    t_end = 60.0 if smoke else 600.0
    for label, model in (("printed", printed), ("weakly forced", pendviz.load_model(
            "spring-pendulum", f1=0.01, f2=0.0005, f3=0.0001))):  # fmt: skip
        acc, rho, num, approx = _fig2(model, t_end)
        errors = ", ".join(f"{c} {v['relative_rms']:.1%}" for c, v in acc.items())
        worst = max(v["relative_rms"] for v in acc.values())
        page.row(f"the multiple-scales solution follows the numerical one (high accuracy), {label} set",
                 "Fig. 2; conclusions", f"relative RMS error over τ = 0..{t_end:g}: {errors}; validity ρ up to "
                 f"{rho:.2g} (believable below {VALIDITY_LIMIT:g})",
                 "agrees" if worst < AGREES_BELOW else "differs",
                 "" if worst < AGREES_BELOW else "the printed forcing (f₁ = 1) is not weak: φ and γ, whose own "
                 "motions start at 0.04 and 0.004 rad, are driven through couplings the order-3 expansion "
                 "truncates; pendviz's validity figure ρ stays under its limit here and does not flag it")  # fmt: skip
        if label == "printed":
            png = pages / "seed-003-fig2.png"
            plots.compare(png, num, approx, window=min(t_end, 100.0) - 1e-9,
                          title="spring-pendulum, printed set (Fig. 2): multiple scales vs numerical")  # fmt: skip
            page.figure(png, "Fig. 2 at the printed parameters and initial state: numerical (solid), multiple "
                        "scales order 3 (dashed) and their difference over τ = 0..100 (dimensionless time), and "
                        f"beside them the envelope (range per bin) of both over the whole run, τ = 0..{t_end:g}; "
                        "ξ dimensionless, φ and γ in rad.")  # fmt: skip
    page.row("the asymptotic solution is carried to the third order", "conclusions",
             f"pendviz's multiple scales, order {asymptotic(printed).order} by default (2 to 5 available)",
             "agrees")  # fmt: skip
    print("wrote", page.write(pages))


if __name__ == "__main__":
    main()
