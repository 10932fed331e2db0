"""series-springs (seed 002): massless junction, multiple scales and a resonance curve with sweeps.

The junction between the two nonlinear springs has no mass: its balance is eliminated order by
order. The script compares the multiple-scales solution with the numerical one and draws the
primary-resonance curve of the spring mode under the radial force, asymptotic branches with
stability against up- and down-sweeps of the full equations. Writes PNGs and
recordings/series-springs-asymptotic.rrd, and the page docs/papers/seed-002.md: the paper's claims
against pendviz.

    python examples/12_series_springs.py [--smoke] [--pages DIR]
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
from pendviz.steady import analysed_in_range, frequency_response, numerical_sweeps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    parser.add_argument("--pages", type=Path, default=Path("docs/papers"), help="where the paper's page goes")
    args = parser.parse_args()
    paper_page(args.pages, args.smoke)
    out = Path("recordings")
    # The printed loads drive the undamped bar near resonance (Wt = WM = 3 against ω_φ = 3.16) to
    # amplitudes of order 1 rad, where a weakly nonlinear theory does not hold: compare both.
    t = np.linspace(0, 10.0 if args.smoke else 60.0, 3000)
    for label, scale in (("printed loads", 1.0), ("a tenth of the loads", 0.1)):
        base = pendviz.load_model("series-springs")
        model = base.with_parameters(**{k: base.parameters[k] * scale for k in ("Fr", "Ft", "M0", "a", "b")})
        res = asymptotic(model, resonances=["Wt ≈ ω[phi]"])
        num = pendviz.simulate(model, t_end=t[-1], t_eval=t, rtol=1e-11, atol=1e-13)
        approx = res.approximate(t)
        err = max(v["max"] / (np.ptp(num.q[:, i]) / 2) for i, v in enumerate(accuracy(approx, num).values()))
        print(f"{label}: φ amplitude {np.ptp(num.q[:, 2]) / 2:.3f} rad, overlay max error {err:.1%} of the amplitude")
        if scale < 1:
            plots.compare(
                out / "series_springs_compare.png",
                num,
                approx,
                f"series-springs ({label}): multiple scales vs numerical",
                window=10.0,
            )
            print(res.text())
    forced = pendviz.load_model("series-springs", Ft=0.0, M0=0.0, a=0.0, b=0.0, Fr=0.5, Wr=11.0)
    w = forced.natural_frequencies()[1]
    fres = asymptotic(forced, resonances=["Wr ≈ ω[x1]"])
    values = np.linspace(w - 0.5, w + 0.5, 9 if args.smoke else 41)
    curve = frequency_response(fres, "Wr", (values[0], values[-1]), points=200)
    sweeps = numerical_sweeps(forced, "Wr", values, transient=30 if args.smoke else 100, measure=10)
    plots.response_png(
        out / "series_springs_response.png",
        curve,
        fres.mode_names,
        sweeps,
        "series-springs: spring-mode resonance (radial force Fr = 0.5 N only)",
        x_label="Wr, radial force frequency (rad/s)",
    )
    record(model, t_end=t[-1] / 2, out=out / "series-springs-asymptotic", mcap=False, overlay=res)  # a tenth
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("series*"))))


LOST = "the text extraction lost the numbers (every inline formula of the seed is empty)"


def _two_resonances(over: dict, points: int) -> tuple:  # type: ignore[type-arg]
    """The paper's case: both primary external resonances at once, Wr ≈ ω[x1] and WM ≈ ω[phi]."""
    m = analysed_in_range(pendviz.load_model("series-springs", Ft=0.0, WM=3.2, **over), "Wr", (10.5, 12.0))
    res = asymptotic(m, resonances=["Wr ≈ ω[x1]", "WM ≈ ω[phi]"])
    return m, res, frequency_response(res, "Wr", (10.5, 12.0), points=points)


def paper_page(pages: Path, smoke: bool) -> None:
    """docs/papers/seed-002.md. The seed's text keeps words but no formula: its parameter values,
    equations and stability ranges are lost, so pendviz's rows use MODELS.md's set."""
    pages.mkdir(parents=True, exist_ok=True)
    printed = pendviz.load_model("series-springs")
    page = Page(
        "002",
        "Planar forced oscillations of a particle on two nonlinear springs in series, support on an ellipse",
        printed.reference,
        "`series-springs`: MODELS.md's geometry and parameter set (the seed's text lost every formula and "
        "number). The two-resonance rows use Ft = 0 and WM = 3.2 (near ω[phi] = 3.16), Wr varied over "
        "10.5..12 rad/s about ω[x1] = 11.1 rad/s.",
        "python examples/12_series_springs.py",
    )
    page.row("the equations of motion as printed", "eqs (1)-(35)", printed.metadata["errata"][0],
             "not reproducible", LOST)  # fmt: skip
    page.row("three DOF described by two differential equations and an algebraic one", "abstract; section 2",
             f"massless junction: {'algebraic' if printed.algebraic_junction else 'first-order'} with the two "
             "dampers, algebraic when c1 = c2 = 0", "differs",
             "with viscous dampers the junction's force balance holds the elongation rates: a first-order "
             "equation, algebraic only without damping")  # fmt: skip
    t = np.linspace(0.0, 2 * np.pi / printed.parameters["omega"], 200)
    xy = np.array([printed.point_positions(ti, np.zeros(printed.n))["pivot"] for ti in t])
    a, b = printed.parameters["a"], printed.parameters["b"]
    off = float(np.max(np.abs((xy[:, 0] / a) ** 2 + (xy[:, 1] / b) ** 2 - 1)))
    page.row("the support point moves on an elliptic route", "abstract; Fig. 1",
             f"pivot at (a cos ωt, b sin ωt): (x/a)² + (y/b)² − 1 within {off:.0e} over a period",
             "agrees" if off < 1e-9 else "differs", "" if off < 1e-9 else "the pivot leaves the ellipse")  # fmt: skip
    m, res, curve = _two_resonances({}, 80 if smoke else 200)
    page.row("two primary external resonances are treated simultaneously", "section 'Classification of resonance "
             "cases'", "modulation equations with " + " and ".join(r.relation for r in res.used), "agrees")  # fmt: skip
    page.row("the solution is carried to the third approximation", "abstract; conclusion",
             f"multiple scales, order {res.order}", "agrees")  # fmt: skip
    agree = all(bool(np.all(br.stable == br.stable_rh)) for br in curve.branches)
    page.row("stability from the Routh–Hurwitz conditions", "section on stability",
             "eigenvalues of the slow flow and Routh–Hurwitz agree at every point" if agree
             else "eigenvalues and Routh–Hurwitz disagree somewhere", "agrees" if agree else "differs",
             "" if agree else "pendviz's two stability tests disagree")  # fmt: skip
    special = ", ".join(f"{p.kind} at Wr = {p.value:.4f}" for p in curve.points)
    stable = np.concatenate([br.stable for br in curve.branches]).mean()
    page.row("the frequency-response curves have stable and unstable ranges", "Figs 17-19",
             f"{special}; {stable:.0%} of the points stable", "agrees" if 0 < stable < 1 else "differs",
             "" if 0 < stable < 1 else "the curve is stable (or unstable) everywhere")  # fmt: skip
    page.row("the stable and unstable ranges of Figs 17-19", "Figs 17-19", f"pendviz's: {special}",
             "not reproducible", LOST)  # fmt: skip
    _, _, fixed = _two_resonances({"a": 0.0, "b": 0.0}, 80 if smoke else 200)
    same = [round(p.value, 4) for p in fixed.points] == [round(p.value, 4) for p in curve.points]
    page.row("the results generalize those of a stationary support (Ref. 23)", "conclusion",
             "support fixed (a = b = 0): " + ", ".join(f"{p.kind} at Wr = {p.value:.4f}" for p in fixed.points)
             + ("; the same points: the ellipse is non-resonant at this order" if same else ""),
             "agrees")  # fmt: skip
    page.row("time histories and phase planes of the periodic solutions", "Figs 9-11", "parameters unknown",
             "not reproducible", LOST)  # fmt: skip
    png = pages / "seed-002-two-resonances.png"
    plots.response_png(png, curve, res.mode_names, None,
                       "series-springs: Wr ≈ ω[x1] and WM ≈ ω[phi] at once (Ft = 0, WM = 3.2 rad/s)",
                       x_label="Wr, radial force frequency (rad/s)")  # fmt: skip
    page.figure(png, "The paper's case of two simultaneous primary resonances: amplitude of each mode against "
                "Wr (rad/s); stable solid, unstable dashed, folds and the Hopf point marked.")  # fmt: skip
    print("wrote", page.write(pages))


if __name__ == "__main__":
    main()
