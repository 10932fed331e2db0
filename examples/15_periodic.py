"""Exact periodic responses against the multiple-scales curves: Duffing's hysteresis and trbp's third-mode resonance.

Writes recordings/duffing_periodic.png and recordings/trbp_periodic.png (the figures of
docs/gallery/), recordings/duffing_periodic.json, and prints the folds of each curve and where the
asymptotic amplitude leaves a 5 % tolerance.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import pendviz
from pendviz.periodic import compare, periodic
from pendviz.plots import periodic_png

CASES = {
    "duffing": ({"mu": 0.01, "alpha": 0.1, "F": 0.03}, "Omega", (0.95, 1.12), ["Omega ≈ ω[x]"], "x"),
    "trbp": ({"f1": 0, "f2": 0, "f3": 0.0005, "mu2": 0.02}, "sigma3", (-0.04, 0.03), ["P3 ≈ ω[psi3]"], "psi3"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="fewer orbits per curve")
    args = parser.parse_args()
    out = Path("recordings")
    out.mkdir(exist_ok=True)
    for model_id, (values, vary, (lo, hi), relations, coordinate) in CASES.items():
        model = pendviz.load_model(model_id, **values)
        curve = periodic(model, vary, np.linspace(lo, hi, 40 if args.smoke else 200), resonances=relations)
        result, asymptotic_curve = curve.reference
        report = compare(curve, asymptotic_curve, result, coordinate=coordinate)
        print(f"{model_id} ({', '.join(f'{k}={v:g}' for k, v in values.items())}):")
        print(report.text())
        units = (model.parameter_info[vary].unit, next(c.unit for c in model.coordinate_info if c.name == coordinate))
        title = f"{model_id}: exact periodic orbits and multiple scales ({', '.join(f'{k}={v:g}' for k, v in values.items())})"
        png = out / f"{model_id.replace('-', '_')}_periodic.png"
        periodic_png(png, curve, coordinate, comparison=report, title=title, units=units)
        if model_id == "duffing":
            doc = {**curve.to_dict(), "comparison": report.to_dict()}
            (out / "duffing_periodic.json").write_text(json.dumps(doc))
        print(f"wrote {png}")


if __name__ == "__main__":
    main()
