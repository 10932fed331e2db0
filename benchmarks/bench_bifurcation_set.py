"""Bifurcation set: Duffing's fold curves in (Omega, F) continued, against reading folds off one-parameter curves at many F.

``pendviz.steady.bifurcation_set`` (the slow flow's fold curve and cusp, 7 seeding curves and the
regions of 21 rows included) and ``pendviz.periodic.exact_curves`` (the exact fold curve by
minimally augmented shooting) on duffing (mu = 0.01, alpha = 0.1), Omega in [0.95, 1.12], F in
[0.001, 0.05]. The baseline is what a user does without it: a one-parameter curve
(``frequency_response``, ``periodic``) at each of as many values of F as the continued curve has
points below F = 0.05, reading the folds off each, in the same run; the cusp's error is that of the
F grid (half its spacing) against the continued curve's (the closed form, for the slow flow).
"""

from __future__ import annotations

import time

import numpy as np


def main(quick: bool = False) -> None:
    import pendviz
    from pendviz.asymptotics import asymptotic
    from pendviz.periodic import exact_curves, periodic
    from pendviz.steady import bifurcation_set, frequency_response

    mu, alpha = 0.01, 0.1
    model = pendviz.load_model("duffing", mu=mu, alpha=alpha, F=0.02)
    P, Q = np.linspace(0.95, 1.12, 100), np.linspace(0.001, 0.05, 21)
    r = ["Omega ≈ ω[x]"]
    bifurcation_set(model, "Omega", P[:20], "F", Q[:3], resonances=r)  # lambdified and compiled once, not timed
    t0 = time.perf_counter()
    result = bifurcation_set(model, "Omega", P, "F", Q, resonances=r)
    ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    exact_curves(model, result, P)
    ours_exact = time.perf_counter() - t0
    slow = next(c for c in result.curves if c.source == "asymptotic")
    exact = next(c for c in result.curves if c.source == "exact")
    count = 40 if quick else slow.values.size // 2  # one fold pair per F value
    count_exact = 8 if quick else exact.values.size // 2
    F = np.linspace(0.001, 0.05, count)
    t0 = time.perf_counter()
    for f in F:
        frequency_response(
            asymptotic(model.with_parameters(F=float(f)), resonances=r), "Omega", (0.95, 1.12), points=100
        )
    base = (time.perf_counter() - t0) * (slow.values.size // 2) / count
    t0 = time.perf_counter()
    for f in np.linspace(0.001, 0.05, count_exact):
        periodic(model.with_parameters(F=float(f)), "Omega", P, double=False)
    base_exact = (time.perf_counter() - t0) * (exact.values.size // 2) / count_exact
    k = 3 * alpha / 8
    sc = np.sqrt(3) * mu
    Ac = 2 * sc / (3 * k)
    Fc = 2 * np.sqrt(Ac * (mu**2 + (sc - k * Ac) ** 2))
    cusp = next(p for p in result.cusps if p["source"] == "asymptotic")
    spacing = 0.049 / (slow.values.size // 2 - 1)
    print(f"bifurcation set: duffing mu={mu} alpha={alpha}, Omega in [0.95, 1.12], F in [0.001, 0.05]")
    print(f"  {'':<52} {'s':>8} {'ratio':>14}")
    print(
        f"  {'slow flow: bifurcation_set (' + str(slow.values.size) + ' fold points, regions)':<52} {ours:8.2f} {1.0:13.1f}x"
    )
    print(f"  {'slow flow: frequency_response at ' + str(slow.values.size // 2) + ' F (scaled)':<52} {base:8.2f} "
          f"{base / ours:10.1f}x slower")  # fmt: skip
    print(f"  {'exact: exact_curves (' + str(exact.values.size) + ' fold points)':<52} {ours_exact:8.2f} {1.0:13.1f}x")
    print(f"  {'exact: periodic at ' + str(exact.values.size // 2) + ' F (scaled)':<52} {base_exact:8.2f} "
          f"{base_exact / ours_exact:10.1f}x slower")  # fmt: skip
    print(
        f"  cusp F: continued {cusp['value2']:.9f} (closed form {Fc:.9f}, error {abs(cusp['value2'] - Fc):.1e}); "
        f"an F grid of that many values: error up to {spacing / 2:.1e}"
    )
