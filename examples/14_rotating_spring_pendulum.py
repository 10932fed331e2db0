"""rotating-spring-pendulum (seed 004): time histories, phase planes and 3D (t, q, q') curves.

A rigid body on a spring in a vertical plane rotating at ω = 4 rad/s. For the paper's pivot
amplitudes h ∈ {0, 2.5, 4.5} the script draws the time histories, phase planes and (t, q, q')
curves it shows (its other cases, b = 0 and φ₀ = 0.4, violate the equilibrium equations: MODELS.md;
pendviz uses the consistent b = 3 m, φ₀ = 1.3949), and compares the multiple-scales solution about
the relative equilibrium with the numerical one. Writes PNGs and
recordings/rotating-spring-pendulum-asymptotic.rrd, and the page docs/papers/seed-004.md: the
paper's claims against pendviz (runs of 1.7 min, the paper's length).

    python examples/14_rotating_spring_pendulum.py [--smoke] [--pages DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from _paper_page import Page  # examples/_paper_page.py (this script's folder is on sys.path)
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.record import record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    parser.add_argument("--pages", type=Path, default=Path("docs/papers"), help="where the paper's page goes")
    args = parser.parse_args()
    paper_page(args.pages, args.smoke)
    out = Path("recordings")
    t_end = 3.0 if args.smoke else 102.0  # the paper's runs: about 1.7 min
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
        "rotating-spring-pendulum at its defaults: multiple scales vs numerical",
        window=10.0,
    )
    print("overlay max error:", {c: f"{v['max']:.2e}" for c, v in accuracy(approx, num).items()})
    record(model, t_end=t_end, out=out / "rotating-spring-pendulum-asymptotic", mcap=False, overlay=res)
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("rotating*"))))


RTOLS = (1e-6, 1e-8, 1e-10, 1e-12)
"""Relative tolerances across which the extremes of ρ are shown (atol = rtol/100)."""


def extremes(model: pendviz.Model, t_end: float, rtol: float) -> tuple[float, float]:
    """(least, largest) ρ in m over 0..t_end s at relative tolerance ``rtol``."""
    rho = pendviz.simulate(model, t_end=t_end, dt=0.01, rtol=rtol, atol=rtol * 1e-2).q[:, 0]
    return float(rho.min()), float(rho.max())


def trivial_branch(model: pendviz.Model, b: float) -> tuple[float, np.ndarray]:
    """The spring stiffness k (N/m) that makes ρ = b, φ₁ = φ₂ = 0 at rest a relative equilibrium
    (ρ̈ is affine in k: two evaluations), and the real parts (1/s) of the linearization's
    eigenvalues there, from the model's own Jacobian."""
    y = np.array([b, 0.0, 0.0, 0.0, 0.0, 0.0])
    r1, r2 = (model.with_parameters(k=k, h=0.0).rhs(0.0, y)[3] for k in (1.0, 2.0))
    k = 1.0 - r1 / (r2 - r1)
    equilibrium = model.with_parameters(k=k, h=0.0)
    assert np.abs(equilibrium.rhs(0.0, y)).max() < 1e-9, "not an equilibrium"
    return float(k), np.abs(np.linalg.eigvals(equilibrium.jacobian(0.0, y)).real)


def paper_page(pages: Path, smoke: bool) -> None:
    """docs/papers/seed-004.md: the printed (b, φ₀) cases checked against the equilibrium equations,
    then pendviz's consistent set (b = 3 m, φ₀ = 1.3949 rad) at the paper's h values."""
    pages.mkdir(parents=True, exist_ok=True)
    base = pendviz.load_model("rotating-spring-pendulum")
    p = base.parameters
    page = Page(
        "004",
        "A rigid body on an elastic spring in a vertical plane rotating uniformly",
        base.reference,
        "`rotating-spring-pendulum`: m = 50 kg, a = 0.5 m, ℓ = 0.7 m, ω = 4 rad/s, g = 9.8 m/s² as printed; k "
        "and J₃ are not printed (MODELS.md): pendviz takes k = 1217.4 N/m, which holds the relative equilibrium "
        "at b = 3 m with φ₀ = 1.3949 rad, and J₃ = 8 kg·m². The paper's runs last about 1.7 min; pendviz's "
        "too (102 s; 10 s in the smoke run).",
        "python examples/14_rotating_spring_pendulum.py",
    )
    page.errata(base.metadata["errata"], skip=("k and J₃",))
    need = p["g"] / (p["omega"] ** 2 * (p["a"] + 3.0))
    k_trivial, rates = trivial_branch(base, 3.0)
    page.row("b = 3 m, φ₀ = 0 rad is a relative equilibrium to move about", "Figs 2-5 (a-c)",
             f"φ₀ = 0 is the trivial branch that eq. (9) divides away (sin φ₀ = 0): with k = mg/(b − ℓ) = "
             f"{k_trivial:.1f} N/m (not pendviz's {p['k']:.1f}) it is a relative equilibrium, a saddle: real "
             f"eigenvalues ±{rates.max():.3f} 1/s", "differs",
             "it is an equilibrium only with another spring, and an unstable one: motion near it leaves it "
             f"(e-folding time {1 / rates.max():.2f} s) instead of oscillating about it")  # fmt: skip
    page.row("b = 3 m, φ₀ = 0.4 rad is a relative equilibrium to move about", "Figs 2-5 (d-f)",
             f"cos φ₀ = {np.cos(0.4):.4f} where the equilibrium needs g/(ω²(a+b)) = {need:.4f} "
             f"(φ₀ = {np.arccos(need):.4f} rad); sin φ₀ ≠ 0, so no k helps", "not reproducible",
             "the printed pair violates the equilibrium equations (MODELS.md): no motion 'about' it exists "
             "to compare")  # fmt: skip
    k0 = p["m"] * p["omega"] ** 2 * p["a"] / (0.0 - p["ell"])
    page.row("b = 0, h = 4.5, φ₀ = 0.4 rad (Figs 6-8)", "Figs 6-8",
             f"the spring that holds b = 0 would need k = mω²a/(b − ℓ) = {k0:.1f} N/m < 0", "not reproducible",
             "no spring stiffness gives a relative equilibrium at b = 0")  # fmt: skip
    page.row("the motion is more stable at b = 3 m than at b = 0", "discussion of Figs 2-8",
             "b = 0 has no equilibrium (above)", "not reproducible", "one of the two cases does not exist")  # fmt: skip
    t_end = 10.0 if smoke else 102.0
    for h, fig in ((0.0, "model, h = 0"), (2.5, "Fig. 9"), (4.5, "Figs 2-5")):
        m = pendviz.load_model("rotating-spring-pendulum", h=h)
        run = pendviz.simulate(m, t_end=t_end, dt=0.01)
        rho = run.q[:, 0]
        jump = float(np.abs(np.diff(run.q[:, 1])).max())
        through = rho.min() < 0.1 * m.equilibrium()[0] and jump > 1.0
        lows, highs = zip(*(extremes(m, t_end, rtol) for rtol in RTOLS))
        spread = (max(highs) - min(highs)) > 0.01 * max(highs) or (max(lows) - min(lows)) > 0.01 * max(lows)
        text = (f"over {t_end:g} s ρ runs from {rho.min():.3g} to {rho.max():.3g} m"
                + (f" (tolerance-sensitive after the near-anchor passes: across rtol = {RTOLS[0]:g}…{RTOLS[-1]:g} the "
                   f"least ρ is {min(lows):.3g}–{max(lows):.3g} m, the largest {min(highs):.3g}–{max(highs):.3g} m)"
                   if spread else "")
                + (f" and φ₁ jumps by {jump:.2f} rad in one step: the body passes the spring's anchor" if through
                   else f" (relative equilibrium ρ₀ = {m.equilibrium()[0]:g} m)"))  # fmt: skip
        page.row(f"h = {h:g} m: the oscillation stays bounded about the equilibrium (phase planes close)", fig,
                 text, "differs" if through else "agrees",
                 "at this pivot amplitude the spring collapses and the body swings through its anchor" if through
                 else "")  # fmt: skip
        if h == 4.5:
            png = pages / "seed-004-h4.5.png"
            plots.time_histories(png, run, f"rotating-spring-pendulum, h = 4.5 m, b = 3 m, φ₀ = 1.3949 rad, "
                                 f"t = 0..{t_end:g} s")  # fmt: skip
            page.figure(png, "h = 4.5 m over the paper's 1.7 min (t in s; ρ in m, φ₁, φ₂ in rad): ρ falls to "
                        "almost 0 and φ₁ jumps by π as the body passes the anchor.")  # fmt: skip
    print("wrote", page.write(pages))


if __name__ == "__main__":
    main()
