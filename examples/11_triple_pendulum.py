"""triple-pendulum (seed 001): a chaotic time history, its Poincaré map and Lyapunov exponent.

pendviz's chaotic parameter set (``pendviz.models.triple_pendulum.CHAOTIC``: pivot circle 0.2 m at
3 rad/s, 2 N·m torque, light damping) — the kind of motion the paper's Figs 23–24 show — and, at
the paper's small pivot amplitude, the multiple-scales solution against the numerical one. Writes
PNGs and recordings/triple-pendulum-chaotic.rrd, and the page docs/papers/seed-001.md: the paper's
claims at its legible parameters against pendviz.

    python examples/11_triple_pendulum.py [--smoke] [--pages DIR]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import pendviz
from _paper_page import Page, save, subplots  # examples/_paper_page.py (this script's folder is on sys.path)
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
    parser.add_argument("--pages", type=Path, default=Path("docs/papers"), help="where the paper's page goes")
    args = parser.parse_args()
    paper_page(args.pages, args.smoke)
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
    plots.compare(out / "triple_pendulum_compare.png", num, approx, window=10.0,
                  title="triple-pendulum at the legible set (a = 0.005 m): multiple scales vs numerical")  # fmt: skip
    plots.modulation(out / "triple_pendulum_modulation.png", approx, "triple-pendulum: modal amplitudes and phases")
    # a resonance curve: the torque at Ω₁ near the first mode, damped joints
    forced = pendviz.load_model("triple-pendulum", a=0.0, F0=0.0, M0=TORQUE, c1=0.05, c2=0.05, c3=0.05)
    w1 = forced.natural_frequencies()[0]
    fres = asymptotic(forced, resonances=["Omega1 ≈ ω[phi1]"])
    curve = frequency_response(fres, "Omega1", (w1 - 0.1, w1 + 0.1), points=100 if args.smoke else 400)
    plots.response_png(
        out / "triple_pendulum_response.png",
        curve,
        fres.mode_names,
        None,
        f"triple-pendulum: torque resonance of the first mode (a = F0 = 0, M0 = {TORQUE:g} N·m, c = 0.05)",
        x_label="Omega1, torque frequency (rad/s)",
    )
    for p in curve.points:
        print(f"{p.kind} at Ω₁ = {p.value:.5f}")
    print("natural frequencies", np.round(res.frequencies, 4), "resonances", [r.relation for r in res.used])
    print("overlay max error (rad):", {c: f"{v:.2e}" for c, v in err.items()})
    record(chaotic, t_end=min(t_end, 30.0), out=out / "triple-pendulum-chaotic", mcap=False)
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("triple*"))))


TORQUE = 0.05
"""M₀ (N·m) of the torque-resonance curves: the upper fold (the peak) inside Ω₁ = ω₁ ± 0.1 rad/s and
within the expansion's validity (at 0.5 N·m the peak leaves the range at ρ = 0.14)."""
CHAOS_ABOVE = 0.03
"""λ₁ (1/s) above which a run counts as chaotic here: well beyond the estimate's convergence."""
VARIED = {"m1": (4.0, 10.0, 15.0), "l1": (0.6, 1.0, 1.5)}
"""Two of the paper's varied parameters (Figs 2-7, 11-13: masses and lengths)."""


def _peak(over: dict, points: int, curves: dict | None = None) -> float:  # type: ignore[type-arg]
    """Ω₁ of the largest first-mode amplitude of the torque resonance (the example's forced set);
    the curve goes into ``curves`` under its label."""
    forced = pendviz.load_model("triple-pendulum", a=0.0, F0=0.0, M0=TORQUE, c1=0.05, c2=0.05, c3=0.05, **over)
    w1 = float(forced.natural_frequencies()[0])
    res = asymptotic(forced, resonances=["Omega1 ≈ ω[phi1]"])
    curve = frequency_response(res, "Omega1", (w1 - 0.1, w1 + 0.1), points=points)
    name = curve.amplitude_names[res.mode_names.index("phi1")]
    if curves is not None:
        curves[", ".join(f"{k} = {v:g}" for k, v in over.items())] = (curve, name)
    best = max(((float(b.amplitudes[name][i]), float(b.values[i])) for b in curve.branches
                for i in range(len(b.values))), default=(0.0, float("nan")))  # fmt: skip
    return best[1]


def paper_page(pages: Path, smoke: bool) -> None:
    """docs/papers/seed-001.md: the legible printed set first, then pendviz's chaotic set."""
    pages.mkdir(parents=True, exist_ok=True)
    from pendviz.asymptotics import resonances

    legible = pendviz.load_model("triple-pendulum")
    page = Page(
        "001",
        "A triple pendulum whose pivot moves on a circle, under a tip force and a moment",
        legible.reference,
        "`triple-pendulum` at the paper's legible set (pendviz's defaults): m = (10, 5, 8) kg, l = (1, 0.5, "
        "0.8) m, M₀ = 0.02 N·m, F₀ = 0.001 N; Ω = 0.2 rad/s and a = 0.005 m read from garbled text; Ω₁ = 3.288, "
        "Ω₂ = 4.289 rad/s assumed (MODELS.md). The chaos rows also use pendviz's own chaotic set (`CHAOTIC`: "
        "a = 0.2 m, Ω = 3 rad/s, M₀ = 2 N·m, damping 0.01), labelled as such.",
        "python examples/11_triple_pendulum.py",
    )
    page.errata(legible.metadata["errata"])
    w = legible.natural_frequencies()
    page.row("the excitations resonate at the rods' frequencies Ω₁ = 3.288, Ω₂ = 4.289 rad/s", "section 5",
             f"eigen-analysis: {w[0]:.3f}, {w[1]:.3f}, {w[2]:.3f} rad/s", "differs",
             "3.288 and 4.289 rad/s are the uncoupled rods' frequencies, no linear frequency of the coupled "
             "pendulum")  # fmt: skip
    found = resonances(legible, within=0.06)
    primary = [r for r in found if r.kind == "primary"]
    internal = [r for r in found if r.kind.startswith("internal")]
    page.row("a primary external and an internal resonance occur together", "section 5; conclusion",
             ("primary: " + ", ".join(r.relation for r in primary) if primary else "no primary resonance within 6 %")
             + "; " + (", ".join(f"{r.kind} {r.relation} ({r.relative:.1%})" for r in internal) or "no internal one"),
             "agrees" if primary and internal else "differs",
             "" if primary and internal else "at the legible frequencies no excitation is near a linear frequency")  # fmt: skip
    page.row("the approximate solution is carried to the third approximation", "conclusion",
             f"multiple scales, order {asymptotic(legible).order}", "agrees")  # fmt: skip
    estimates = {}
    for label, model in (("the legible set", legible), ("pendviz's chaotic set", pendviz.load_model(
            "triple-pendulum", **CHAOTIC))):  # fmt: skip
        L = lyapunov(model, t_end=200.0, t_transient=20.0)
        estimates[label] = L
        chaotic = L.largest > CHAOS_ABOVE
        page.row(f"the motion is chaotic (Figs 23-24), {label}", "Figs 23-24",
                 f"largest Lyapunov exponent {L.largest:+.4f} 1/s over t = 20..220 s (convergence {L.convergence:.2g})",
                 "agrees" if chaotic else "differs",
                 "" if chaotic else "λ₁ is within its convergence of 0: no chaos at these parameters; Fig. 23's own "
                 "set is garbled in the text (MODELS.md)")  # fmt: skip
        if model is legible:
            page.row("the solutions of Figs 2-7's set are periodic over the whole time: stable and free of chaos",
                     "Figs 8-10", f"the same λ₁ = {L.largest:+.4f} 1/s (convergence {L.convergence:.2g})",
                     "agrees" if not chaotic else "differs", "" if not chaotic else "λ₁ is positive beyond its "
                     "convergence")  # fmt: skip
    png = pages / "seed-001-lyapunov.png"
    _lyapunov_png(png, estimates)
    page.figure(png, "The running estimate of the largest Lyapunov exponent λ₁ (1/s) against the time "
                "t (s), after a 20 s transient, at the legible set and at pendviz's chaotic set (a = 0.2 m, "
                "Ω = 3 rad/s, M₀ = 2 N·m, damping 0.01): the legible set's estimate falls toward 0, so Figs 23-24's "
                "chaos is not there; the chaotic set's settles near +0.09 1/s.")  # fmt: skip
    modulation_rows(page, pages)
    points = 40 if smoke else 120
    curves: dict = {}  # type: ignore[type-arg]
    for name, values in VARIED.items():
        peaks = [_peak({name: v}, points, curves) for v in values]
        moves = len({round(p, 3) for p in peaks}) == len(values)
        page.row(f"the resonance curves move with {name} (Figs 11-13)", "Figs 11-13",
                 "first-mode torque resonance peaks at Ω₁ = " + ", ".join(f"{p:.3f}" for p in peaks)
                 + f" rad/s for {name} = " + ", ".join(f"{v:g}" for v in values),
                 "agrees" if moves else "differs", "" if moves else "the peak does not move")  # fmt: skip
    png = pages / "seed-001-resonance.png"
    _resonance_png(png, curves)
    page.figure(png, "As Figs 11-13: the first mode's amplitude a₁ (rad) against the torque frequency Ω₁ (rad/s), "
                "torque alone (a = F₀ = 0, M₀ = 0.05 N·m, joint damping c = 0.05 N·m·s), for m₁ = 4, 10, 15 kg "
                "and l₁ = 0.6, 1, 1.5 m, the others legible; each curve over its own first frequency ± 0.1 rad/s; "
                "stable solid, unstable dashed, faded where ρ ≥ 0.1 (beyond the expansion's validity).")  # fmt: skip
    print("wrote", page.write(pages))


FIGS_2_7 = {"m1": (4.0, 10.0, 15.0), "m2": (5.0, 9.0, 12.0), "m3": (3.0, 8.0, 12.0),
            "l1": (0.6, 1.0, 1.5), "l2": (0.5, 0.9, 1.5), "l3": (0.4, 0.8, 1.2)}  # fmt: skip
"""Figs 2-7: each mass and length varied over its printed values (kg, m), the others legible; the
lengths are those of the printed ωⱼ = √(g/lⱼ): (4.04, 3.13, 2.55), (4.42, 3.29, 2.55), (4.94, 3.5,
2.85) 1/s."""
WAVE = 1e-3
"""Relative height (max − min)/mean of a modulated amplitude over the run below which it has no waves."""


def _modulations() -> dict[str, dict[float, tuple[np.ndarray, dict[str, np.ndarray]]]]:
    """a₁, a₂, a₃ (t) of the slow flow from the legible initial state, t = 0..200 s, for each varied
    value."""
    t = np.linspace(0.0, 200.0, 4001)
    out: dict[str, dict[float, tuple[np.ndarray, dict[str, np.ndarray]]]] = {}
    for name, values in FIGS_2_7.items():
        out[name] = {}
        for v in values:
            res = asymptotic(pendviz.load_model("triple-pendulum", **{name: v}))
            A = res.modulation(t)
            out[name][v] = (t, {label.paper: 2 * np.abs(A[:, j]) for j, label in enumerate(res.mode_labels())})
    return out


def _height(x: np.ndarray) -> float:
    """A modulated amplitude's relative height (max − min)/mean over the run."""
    return float((x.max() - x.min()) / x.mean())


def _waves(runs: dict, names: tuple[str, ...]) -> tuple[float, str]:  # type: ignore[type-arg]
    """The largest relative height of any aⱼ(t) over the runs varying ``names``, and where."""
    heights = {f"{a} at {n} = {v:g}": _height(x) for n in names
               for v, (_, amps) in runs[n].items() for a, x in amps.items()}  # fmt: skip
    where = max(heights, key=heights.__getitem__)
    return heights[where], where


def modulation_rows(page: Page, pages: Path) -> None:
    """Figs 2-7: the slow flow's amplitudes in time as the masses and lengths vary."""
    runs = _modulations()
    for claim, source, names, amplitudes in (
        ("h₁ is a periodic wave whose height falls as m₁, m₂, m₃ grow, its number of oscillations unchanged",
         "Fig. 2a-c", ("m1", "m2", "m3"), ("a₁",)),
        ("h₂ and h₃ oscillate more and lower as the masses and lengths grow", "Figs 3-4",
         ("m1", "m2", "m3", "l1", "l2", "l3"), ("a₂", "a₃")),
    ):  # fmt: skip
        height, where = _waves(runs, names)
        waved = [f"{n} = {v:g}" for n in names for v, (_, amps) in runs[n].items()
                 if any(_height(amps[a]) > WAVE for a in amplitudes)]  # fmt: skip
        falls = all(list(h) == sorted(h, reverse=True) for n in names
                    for h in [[max(_height(amps[a]) for a in amplitudes) for _, amps in runs[n].values()]])  # fmt: skip
        trend = len(waved) == sum(len(runs[n]) for n in names) and falls
        page.row(claim, source,
                 f"slow flow over t = 0..200 s at every printed value of {', '.join(names)}: the largest relative "
                 f"height (max − min)/mean of any aⱼ(t) is {height:.1e} ({where}); "
                 + ", ".join(amplitudes) + f" waves higher than {WAVE:g} of the mean at: " + (", ".join(waved) or "none"),
                 "agrees" if trend else "differs",
                 "" if trend else "at the legible loads (M₀ = 0.02 N·m, F₀ = 0.001 N, a = 0.005 m) no excitation is "
                 "near a linear frequency (above): the slow flow keeps the amplitudes all but constant, with waves "
                 "only where a varied value brings a combination resonance close, not as a trend")  # fmt: skip
    means = {v: float(amps["a₁"].mean()) for v, (_, amps) in runs["m1"].items()}
    grows = list(means.values()) == sorted(means.values())
    page.row("the amplitude of h₁ falls as m₁ grows (Fig. 2a)", "Fig. 2a",
             "mean a₁ over the run: " + ", ".join(f"{a:.4f} rad (m₁ = {v:g} kg)" for v, a in means.items()),
             "differs" if grows else "agrees",
             "with the legible initial state, a heavier first rod carries more of it in its own mode" if grows else "")  # fmt: skip
    png = pages / "seed-001-modulation.png"
    _modulation_png(png, runs)
    shown = {n: _waves(runs, (n,)) for n in FIGURE_COLUMNS}
    page.figure(png, "The slow flow's amplitudes a₁, a₂, a₃ (rad; aⱼ is φⱼ's mode) against t (s) at the legible set, "
                "as in Figs 2-4, for " + "; ".join(f"{n} = {', '.join(f'{v:g}' for v in FIGS_2_7[n])} {u}"
                                                   for n, u in FIGURE_COLUMNS.items())
                + " (the others as legible); largest relative height (max − min)/mean: "
                + "; ".join(f"{h:.1e} ({w})" for h, w in shown.values()) + ".")  # fmt: skip


def _lyapunov_png(png: Path, estimates: dict) -> None:  # type: ignore[type-arg]
    fig, ax = subplots(figsize=(8, 3.6))
    for k, (label, L) in enumerate(estimates.items()):
        t, running = L.history
        ax.plot(t, running[:, 0], color=f"C{k}", lw=1.3, label=f"{label}: λ₁ = {L.largest:+.4f} 1/s")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("t (s), averaged from t = 20 s")
    ax.set_ylabel("running λ₁ (1/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, png, "triple-pendulum: largest Lyapunov exponent, legible set against pendviz's chaotic set")


def _resonance_png(png: Path, curves: dict) -> None:  # type: ignore[type-arg]
    from pendviz.asymptotics import VALIDITY_LIMIT

    fig, axes = subplots(1, len(VARIED), figsize=(11, 3.8), squeeze=False)
    for col, varied in enumerate(VARIED):
        ax = axes[0, col]
        for k, (label, (curve, name)) in enumerate(c for c in curves.items() if c[0].startswith(varied + " ")):
            for b in curve.branches:
                for stable, style in ((True, "-"), (False, "--")):
                    for trusted in (True, False):
                        show = (b.stable == stable) & ((b.validity < VALIDITY_LIMIT) == trusted)
                        ax.plot(b.values, np.where(show, b.amplitudes[name], np.nan), style, color=f"C{k}", lw=1.3,
                                alpha=1.0 if trusted else 0.3,
                                label=label if stable and trusted and b is curve.branches[0] else None)  # fmt: skip
        ax.set_xlabel("Ω₁, torque frequency (rad/s)")
        ax.set_ylabel("a₁ (rad), φ₁'s mode")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, png, "triple-pendulum: the first mode's torque resonance as m₁ and l₁ vary (as Figs 11-13)")


FIGURE_COLUMNS = {"m1": "kg", "l1": "m", "l2": "m"}
"""The varied parameters drawn (one column each) and their units."""


def _modulation_png(png: Path, runs: dict) -> None:  # type: ignore[type-arg]
    fig, axes = subplots(3, len(FIGURE_COLUMNS), figsize=(13, 7), sharex=True, squeeze=False)
    for col, (name, unit) in enumerate(FIGURE_COLUMNS.items()):
        for k, (v, (t, amps)) in enumerate(runs[name].items()):
            for row, a in enumerate(("a₁", "a₂", "a₃")):
                axes[row, col].plot(t, amps[a], color=f"C{k}", lw=1.2, label=f"{name} = {v:g} {unit}")
        for row, a in enumerate(("a₁", "a₂", "a₃")):
            axes[row, col].set_ylabel(f"{a} (rad), φ{a[-1]}'s mode")
            axes[row, col].grid(alpha=0.3)
        axes[0, col].legend(fontsize=7)
        axes[-1, col].set_xlabel("t (s)")
    save(fig, png, "triple-pendulum at the legible set: slow-flow amplitudes as m₁, l₁, l₂ vary (Figs 2-4)")


if __name__ == "__main__":
    main()
