"""trbp (seed 000): the paper's ordering against the modal one, modulation equations, resonance curve.

The paper expands about the uncoupled frequencies 1, ω, ϖ treating the inertia groups B, N, M as
small; with its printed N₁ = 0.649 the true linear frequencies are 0.414, 0.500, 0.947 (MODELS.md
erratum). This script shows the consequence: at small amplitude the paper-ordered solution misses
the numerical one by tens of percent, the modal one by a fraction of a percent. Writes PNGs and
recordings/trbp-asymptotic.rrd (the run with the multiple-scales overlay and ghost), and the page
docs/papers/seed-000.md: the paper's claims at its printed parameters against pendviz.

    python examples/10_trbp.py [--smoke] [--pages DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from _paper_page import Page, save, subplots  # examples/_paper_page.py (this script's folder is on sys.path)
from _trbp_tables import RESONANT, critical_point_rows
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.record import record
from pendviz.steady import frequency_response


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    parser.add_argument("--pages", type=Path, default=Path("docs/papers"), help="where the paper's page goes")
    args = parser.parse_args()
    paper_page(args.pages, args.smoke)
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
        plots.compare(out / f"trbp_compare_{name}.png", run, approx, window=60.0,
                      title=f"trbp, {name} ordering (every small parameter and the initial state scaled by 0.1): "
                      f"max error {err:.1%}")  # fmt: skip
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
    result = record(model, t_end=t[-1] / 5, out=out / "trbp-asymptotic", mcap=False, overlay=asymptotic(model))
    print("overlay accuracy:", {c: f"max {v['max']:.2e}" for c, v in result.accuracy.items()})
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("trbp*"))))


TABLE_1 = {"psi1": 0.00103442, "psi2": 0.0496125, "psi3": 0.492666}
"""Table 1 (Fig. 9, ω = 0.4062, σ₁ = −0.1, σ₂ = 0.2): each mode's amplitude at the critical fixed
point σ₃ = −0.07, as printed."""
PEAK_A3 = (-0.0689, 1.036)
"""Table 1 (Fig. 9c): the peak of a₃(σ₃), as printed."""


VARPI = (0.3, 0.5, 0.7, 0.9, 0.95, 1.0, 1.2)
"""Values of the unprinted ϖ = ω₃/ω₁ over which the printed set's verdicts are shown."""


def whirl_across_varpi(smoke: bool) -> tuple[list[tuple[float, float]], list[tuple[float, float, float | None]]]:
    """At the printed set, τ = 0..100, for each ϖ of VARPI: (ϖ, when ψ₃ first passes ±π) where it
    whirls, and (ϖ, max |ψ₃| in rad, the approximate solution's worst relative RMS error or None
    where the smoke run skips it) where it stays within ±π."""
    whirls, bounded = [], []
    t = np.linspace(0.0, 100.0, 2001)
    for varpi in VARPI:
        model = pendviz.load_model("trbp", wt=varpi)
        run = pendviz.simulate(model, t_end=100.0, t_eval=t, rtol=1e-11, atol=1e-13)
        psi3 = np.abs(run.q[:, 2])
        if np.any(psi3 > np.pi):
            whirls.append((varpi, float(t[np.argmax(psi3 > np.pi)])))
            continue
        error = None
        if not smoke or not bounded:
            error = max(v["relative_rms"] for v in accuracy(asymptotic(model).approximate(t), run).values())
        bounded.append((varpi, float(psi3.max()), error))
    return whirls, bounded


def paper_page(pages: Path, smoke: bool) -> None:
    """docs/papers/seed-000.md: the printed set first (it whirls), then the example's weak set."""
    pages.mkdir(parents=True, exist_ok=True)
    from pendviz.asymptotics import VALIDITY_LIMIT

    printed = pendviz.load_model("trbp")
    page = Page(
        "000",
        "A triple rigid-body pendulum under three harmonic moments (multiple scales, RK4, Routh-Hurwitz)",
        printed.reference,
        "`trbp` at the paper's printed set (pendviz's defaults): B, N, M groups, ω = 0.4062, "
        "f₁ = 0.02, f₂ = 0.05, f₃ = 1, σ₁ = −0.1, σ₂ = 0.2, σ₃ = 0.3, the printed damping, initial state "
        "ψ = (0.0001, 0.0002, 0.3) at rest. ϖ, S₁ and S₂ are never printed: pendviz assumes ϖ = 0.5, "
        "S₁ = 0.05, S₂ = 0.01 (marked assumed on the model page), and where a verdict depends on ϖ it is "
        "shown across ϖ = 0.3-1.2. The 'weak' set is the example's own: f₁ = f₂ = 0, f₃ = 0.001, "
        "μ₂ = 0.004 (labelled where used).",
        "python examples/10_trbp.py",
    )
    page.errata(printed.metadata["errata"], skip=("linear frequencies",))  # that one is the next row
    w = printed.natural_frequencies()
    page.row("the expansion is about the uncoupled frequencies 1, ω, ϖ", "eqs (8)-(10)",
             f"eigen-analysis at the printed set: {w[0]:.4f}, {w[1]:.4f}, {w[2]:.4f} against ω = 0.4062, ϖ = 0.5, 1",
             "differs", "the printed N₁ = 0.649 is not small: the true frequencies are off by up to 5 % "
             "(MODELS.md); pendviz's modal ordering expands about the true ones")  # fmt: skip
    t_end = 30.0 if smoke else 100.0
    t = np.linspace(0.0, t_end, int(20 * t_end) + 1)
    run = pendviz.simulate(printed, t_end=t_end, t_eval=t, rtol=1e-11, atol=1e-13)
    whirls, bounded = whirl_across_varpi(smoke)
    across = "; ".join(
        ["ψ₃ over the top by τ = 100 for ϖ = " + ", ".join(f"{v:g} (at τ = {tau:.2f})" for v, tau in whirls)] * bool(whirls)
        + ["bounded for ϖ = " + ", ".join(f"{v:g} (max |ψ₃| {a:.2f} rad, approximate vs numerical: relative RMS "
                                           f"{e:.0%})" if e is not None else f"{v:g} (max |ψ₃| {a:.2f} rad)"
                                           for v, a, e in bounded)] * bool(bounded)
    )  # fmt: skip
    agree = not whirls and all(e is not None and e < 0.1 for _, _, e in bounded)
    page.row("the approximate and numerical solutions agree (Figs 5-7) at the printed set", "Figs 5-7", across,
             "agrees" if agree else "differs",
             "" if agree else "at none of the values of the unprinted ϖ: where the printed f₃ = 1 whirls the third "
             "link no small-amplitude expansion can follow it"
             + (f"; where it stays bounded it still reaches {min(a for _, a, _ in bounded):.2f} rad or more, beyond the "
                "expansion's validity" if bounded else ""))  # fmt: skip
    page.row("periodic waves are produced (Fig. 4)", "Fig. 4; section 4",
             f"whirls for {len(whirls)} of the {len(VARPI)} values of ϖ (above)",
             "differs" if whirls else "agrees",
             f"whether the printed set whirls depends on the unprinted ϖ: it does for ϖ = "
             f"{', '.join(f'{v:g}' for v, _ in whirls)}"
             + (f" (pendviz's assumed ϖ = {printed.parameters['wt']:g} among them)"
                if any(v == printed.parameters["wt"] for v, _ in whirls) else "")
             + ", so the motion there is not a periodic wave" if whirls else "")  # fmt: skip
    weak = pendviz.load_model("trbp", f1=0.0, f2=0.0, f3=0.001, mu2=0.004)
    res = asymptotic(weak)
    wt = np.linspace(0.0, 100.0 if smoke else 600.0, 2001)
    num = pendviz.simulate(weak, t_end=wt[-1], t_eval=wt, rtol=1e-11, atol=1e-14)
    acc = accuracy(res.approximate(wt), num)
    worst = max(v["relative_rms"] for v in acc.values())
    page.row("the approximate and numerical solutions agree, weak set (f₃ = 0.001, μ₂ = 0.004)", "Figs 5-7",
             "relative RMS error (modal ordering): " + ", ".join(f"{c} {v['relative_rms']:.1%}" for c, v in acc.items()),
             "agrees" if worst < 0.1 else "differs",
             "" if worst < 0.1 else "even at f₃ = 0.001 the modal solution misses by more than 10 %")  # fmt: skip
    curve_res = asymptotic(printed, ordering="paper", resonances=["P1 ≈ ω[psi1]", "P2 ≈ ω[psi2]", "P3 ≈ ω[psi3]"])
    curve = frequency_response(curve_res, "sigma3", (-0.2, 0.2), points=60 if smoke else 200)
    names = dict(zip(curve_res.mode_names, curve.amplitude_names))
    b = curve.branches[0]
    k = int(np.argmin(np.abs(b.values + 0.07)))
    rho = float(np.max(b.validity))
    for coordinate, printed_value in TABLE_1.items():
        a = float(b.amplitudes[names[coordinate]][k])
        page.row(f"the amplitude of {coordinate}'s mode at the critical point σ₃ = −0.07 is {printed_value:g}",
                 "Table 1 (Fig. 9)", f"{a:.4g} at σ₃ = {b.values[k]:.4f} (paper ordering, three primary resonances; "
                 f"ρ up to {rho:.2f}, believable below {VALIDITY_LIMIT:g})",
                 "agrees" if abs(a - printed_value) < 0.05 * printed_value else "differs",
                 "" if abs(a - printed_value) < 0.05 * printed_value else "at the printed forcing every point of the "
                 "curve lies beyond the expansion's validity; the printed values are not reproduced")  # fmt: skip
    a3 = b.amplitudes[names["psi3"]]
    i = int(np.argmax(a3))
    inside = -0.2 < b.values[i] < 0.2
    page.row(f"a₃(σ₃) peaks at σ₃ = {PEAK_A3[0]:g} with a₃ = {PEAK_A3[1]:g}", "Table 1 (Fig. 9c)",
             f"largest a₃ on the computed range σ₃ ∈ [−0.2, 0.2]: {a3[i]:.4g} at σ₃ = {b.values[i]:.4f}"
             + ("" if inside else " (the range's end: no interior peak)"),
             "agrees" if abs(b.values[i] - PEAK_A3[0]) < 0.005 and abs(a3[i] - PEAK_A3[1]) < 0.05 else "differs",
             "" if abs(b.values[i] - PEAK_A3[0]) < 0.005 and abs(a3[i] - PEAK_A3[1]) < 0.05
             else "no peak there at the printed parameters (beyond validity, above)")  # fmt: skip
    changes = [p for p in curve.points if p.kind in ("fold", "hopf") and abs(p.value + 0.07) < 0.01]
    page.row("the stability changes at σ₃ = −0.07", "Tables 1-5; Figs 9-23",
             (", ".join(f"{p.kind} at σ₃ = {p.value:.4f}" for p in changes) if changes
              else f"no fold or Hopf point within 0.01 of it ({len(curve.points)} special points on the range)"),
             "agrees" if changes else "differs",
             "" if changes else "the curve at the printed parameters changes no stability there")  # fmt: skip
    page.row("the paper's own ordering (about 1, ω, ϖ) gives modulation equations", "eqs (11)-(22)",
             f"asymptotic(trbp, ordering='paper'): {len(curve_res.used)} resonances, order {curve_res.order}",
             "agrees")  # fmt: skip
    tables_2_to_5(page, pages, smoke)
    png = pages / "seed-000-printed.png"
    head = int(np.searchsorted(run.t, min(t_end, 30.0))) + 1
    import dataclasses

    plots.time_histories(png, dataclasses.replace(run, t=run.t[:head], y=run.y[:head], q=run.q[:head], qd=run.qd[:head]),
                         "trbp at the printed set: ψ₃ whirls (f₃ = 1, σ₃ = 0.3)")  # fmt: skip
    page.figure(png, "The printed set, τ = 0..30 (dimensionless time): ψ₁, ψ₂, ψ₃ in rad; the third link goes "
                "over the top, so Figs 5-7's agreement cannot hold at these parameters.")  # fmt: skip
    print("wrote", page.write(pages))


DAMPING = {"C1": (0.005, 0.01, 0.1), "C2": (0.002, 0.004, 0.006), "C3": (0.004, 0.006, 0.008)}
"""Tables 2-4 (Figs 12-20): the damping groups varied, one at a time, as printed."""
TABLES_3_4 = {
    0.3829: ("Table 3 (Figs 15-17)", {"psi1": 0.000691537, "psi2": 0.0292873, "psi3": 0.454438}, (-0.02203, 1.026)),
    0.4690: ("Table 4 (Figs 18-20)", {"psi1": 0.00648686, "psi2": 0.0328121, "psi3": 0.454438}, (-0.02138, 1.026)),
}
"""ω → the table, its critical fixed points a_j at σ₃ = −0.07 and its a₃ peak (σ₃, a₃), as printed."""
DETUNING_PEAKS = (
    ("Fig. 10b", 0.4062, "sigma2", "psi2", ((0.1287, 0.0253),)),
    ("Fig. 11a", 0.4062, "sigma1", "psi1", ((0.1004, 0.3401),)),
    ("Fig. 22b", 0.4690, "sigma2", "psi2", ((0.2329, -0.06461), (0.3093, 0.01063))),
    ("Fig. 23a", 0.4690, "sigma1", "psi1", ((-0.06815, 0.3073),)),
)
"""Tables 1 and 5: the peaks (σ, a) printed for the curves against σ₂ and σ₁ (Figs 10-11, 22-23)."""


def _at(curve, res, sigma: float = -0.07) -> dict[str, float]:
    """Each link's mode's amplitude at the curve point nearest ``sigma`` (first branch)."""
    b = curve.branches[0]
    k = int(np.argmin(np.abs(b.values - sigma)))
    names = dict(zip(res.mode_names, curve.amplitude_names))
    return {c: float(b.amplitudes[names[c]][k]) for c in ("psi1", "psi2", "psi3")}


def _curve(smoke: bool, **overrides: float):
    res = asymptotic(pendviz.load_model("trbp", **overrides), ordering="paper", resonances=list(RESONANT))
    return res, frequency_response(res, "sigma3", (-0.2, 0.2), points=60 if smoke else 200)


def tables_2_to_5(page: Page, pages: Path, smoke: bool) -> None:
    """Tables 2-5 and Figs 10-23 at the printed set: a_j(σ₃) as the damping groups and ω vary, and
    the peaks of the curves against σ₁ and σ₂."""
    from pendviz.asymptotics import VALIDITY_LIMIT

    spreads = []
    curves = {}
    for name, values in DAMPING.items():
        at = []
        for v in values:
            res, curve = _curve(smoke, **{name: v})
            curves[f"{name} = {v:g}"] = (res, curve)
            at.append(_at(curve, res))
        for c in ("psi1", "psi2", "psi3"):
            a = np.array([x[c] for x in at])
            spreads.append((name, c, float((a.max() - a.min()) / a.max())))
    moved = [s for s in spreads if s[2] > 1e-3]
    page.row("the critical fixed points at σ₃ = −0.07 are the same for every damping group in the printed ranges "
             "(C₁ = 0.005-0.1, C₂ = 0.002-0.006, C₃ = 0.004-0.008; printed equal to 5-6 digits)",
             "Tables 2-4 (Figs 12-20)",
             "relative change over each range: " + "; ".join(f"{n}: a{c[-1]} {s:.2%}" for n, c, s in moved)
             + f"; the {len(spreads) - len(moved)} others below 0.1 %",
             "agrees" if not moved else "differs",
             "" if not moved else "damping a link's relative rate lowers its own mode's forced amplitude, as it must; "
             "the printed forcing puts every point beyond validity (above)")  # fmt: skip
    curves["ω = 0.4062 (printed)"] = _curve(smoke)
    for w, (table, values, peak) in TABLES_3_4.items():
        res, curve = _curve(smoke, w=w)
        curves[f"ω = {w:g}"] = (res, curve)
        got = _at(curve, res)
        near = all(abs(got[c] - v) < 0.05 * v for c, v in values.items())
        page.row(f"at ω = {w:g} the critical fixed points at σ₃ = −0.07 are a₁, a₂, a₃ = "
                 + ", ".join(f"{v:g}" for v in values.values()), table,
                 ", ".join(f"a{c[-1]} = {got[c]:.4g}" for c in values) + " (ρ up to "
                 f"{float(np.max(curve.branches[0].validity)):.2f})",
                 "agrees" if near else "differs",
                 "" if near else "the printed forcing puts every point beyond validity; the printed values are not "
                 "reproduced")  # fmt: skip
        b = curve.branches[0]
        a3 = b.amplitudes[dict(zip(res.mode_names, curve.amplitude_names))["psi3"]]
        i = int(np.argmax(a3))
        interior = 0 < i < len(a3) - 1
        page.row(f"at ω = {w:g}, a₃(σ₃) peaks at σ₃ = {peak[0]:g} with a₃ = {peak[1]:g}", table,
                 f"largest a₃ on σ₃ ∈ [−0.2, 0.2]: {a3[i]:.4g} at σ₃ = {b.values[i]:.4f}"
                 + ("" if interior else " (the range's end: no interior peak)"),
                 "agrees" if interior and abs(b.values[i] - peak[0]) < 0.005 else "differs",
                 "" if interior and abs(b.values[i] - peak[0]) < 0.005 else "no peak there at the printed parameters")  # fmt: skip
    page.row("the tables are self-consistent", "Tables 1, 4 and 5",
             "Table 4 prints a₂ = 0.328121 (Fig. 18b) and 0.0328121 (Figs 19b, 20b) for the same critical point; "
             "Table 1 prints a₁ = −0.00547301 (Figs 9a, 10a) and Table 5 a peak at a = −0.06461 (Fig. 22b): "
             "amplitudes are not negative",
             "differs", "printing or text-extraction errors in the tables; pendviz's amplitudes are ≥ 0 by construction")  # fmt: skip
    for figure, w, vary, coordinate, peaks in DETUNING_PEAKS:
        res = asymptotic(pendviz.load_model("trbp", w=w), ordering="paper", resonances=list(RESONANT))
        curve = frequency_response(res, vary, (-0.4, 0.4), points=60 if smoke else 200)
        name = dict(zip(res.mode_names, curve.amplitude_names))[coordinate]
        b = curve.branches[0]
        i = int(np.argmax(b.amplitudes[name]))
        interior = 0 < i < len(b.values) - 1
        sym = {"sigma1": "σ₁", "sigma2": "σ₂"}[vary]
        a = f"a{'₁₂₃'[int(coordinate[-1]) - 1]}"
        near = interior and any(abs(b.values[i] - s) < 0.005 and abs(b.amplitudes[name][i] - p) < 0.05 * abs(p)
                                for s, p in peaks)  # fmt: skip
        page.row(f"at ω = {w:g}, {a}({sym}) peaks at " + ", ".join(f"({s:g}, {p:g})" for s, p in peaks),
                 f"Table {1 if w == 0.4062 else 5} ({figure})",
                 f"largest {a} on {sym} ∈ [−0.4, 0.4]: {b.amplitudes[name][i]:.4g} at {sym} = {b.values[i]:.4f}"
                 + ("" if interior else " (the range's end: no interior peak)")
                 + (f"; {len(curve.folds)} fold(s), at " + ", ".join(f"{p.value:.4f}" for p in curve.folds)
                    if curve.folds else "; no fold")
                 + f"; {int(np.sum(b.validity >= VALIDITY_LIMIT))} of {len(b.values)} points beyond validity",
                 "agrees" if near else "differs",
                 "" if near else "no such peak at the printed parameters")  # fmt: skip
    critical_point_rows(page, smoke)
    png = pages / "seed-000-curves.png"
    _curves_png(png, curves)
    page.figure(png, "a₁, a₂, a₃ (rad) against σ₃ at the printed set (f₁ = 0.02, f₂ = 0.05, f₃ = 1, σ₁ = −0.1, "
                "σ₂ = 0.2), the paper's ordering, the three primary resonances: each damping group over its printed "
                "range (Figs 12-14, 18-20) and ω = 0.3829, 0.4062, 0.4690 (Figs 9, 15, 18); faded where ρ ≥ 0.1 "
                "(beyond the expansion's validity: here everywhere); ◆ the printed critical points at σ₃ = −0.07 "
                "and a₃ peaks.")  # fmt: skip


def _curves_png(png: Path, curves: dict) -> None:
    from pendviz.asymptotics import VALIDITY_LIMIT

    fig, axes = subplots(3, 1, figsize=(8, 8.4), sharex=True)
    for n, (label, (res, curve)) in enumerate(curves.items()):
        names = dict(zip(res.mode_names, curve.amplitude_names))
        for b in curve.branches:
            faded = b.validity >= VALIDITY_LIMIT
            for ax, c in zip(axes, ("psi1", "psi2", "psi3")):
                a = b.amplitudes[names[c]]
                ax.plot(b.values, np.where(faded, np.nan, a), color=f"C{n % 10}", lw=1.2)
                ax.plot(b.values, np.where(faded, a, np.nan), color=f"C{n % 10}", lw=1.2, alpha=0.35,
                        label=label if b is curve.branches[0] else None)  # fmt: skip
    printed = [TABLE_1, *(v[1] for v in TABLES_3_4.values())]
    for ax, c in zip(axes, ("psi1", "psi2", "psi3")):
        ax.plot([-0.07] * len(printed), [p[c] for p in printed], "D", color="k", ms=5, mfc="none",
                label="printed (Tables 1-4)")  # fmt: skip
        ax.set_ylabel(f"a{'₁₂₃'[int(c[-1]) - 1]} (rad), ψ{'₁₂₃'[int(c[-1]) - 1]}'s mode")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[2].plot([PEAK_A3[0], *(v[2][0] for v in TABLES_3_4.values())],
                 [PEAK_A3[1], *(v[2][1] for v in TABLES_3_4.values())], "D", color="k", ms=5)  # fmt: skip
    axes[0].legend(fontsize=6, ncol=3, loc="center right")
    axes[2].set_xlabel("σ₃, detuning P₃ = ϖ + σ₃ (dimensionless)")
    save(fig, png, "trbp at the printed set: a(σ₃) as C₁, C₂, C₃ and ω vary (paper ordering; faded: ρ ≥ 0.1)")


if __name__ == "__main__":
    main()
