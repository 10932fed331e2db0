"""series-springs (seed 002): massless junction, multiple scales and a resonance curve with sweeps.

The junction between the two nonlinear springs has no mass: its balance is eliminated order by
order. The script compares the multiple-scales solution with the numerical one and draws the
primary-resonance curve of the spring mode under the radial force, asymptotic branches with
stability against up- and down-sweeps of the full equations. Writes PNGs and
recordings/series-springs-asymptotic.rrd.

    python examples/12_series_springs.py [--smoke]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pendviz
from pendviz import plots
from pendviz.asymptotics import accuracy, asymptotic
from pendviz.record import record
from pendviz.steady import frequency_response, numerical_sweeps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="a short run (seconds)")
    args = parser.parse_args()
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
    record(model, t_end=t[-1] / 2, out=out / "series-springs-asymptotic", mcap=False, asymptotic=res)  # a tenth
    print("wrote", ", ".join(str(p) for p in sorted(out.glob("series*"))))


if __name__ == "__main__":
    main()
