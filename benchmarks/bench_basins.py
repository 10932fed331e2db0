"""Basins of attraction: a grid of Duffing's hysteresis window against scipy's ``solve_ivp`` per trajectory.

``pendviz.chaos.basins`` on 41 × 41 cells (--quick: 21 × 21) of duffing (mu = 0.01, alpha = 0.1,
F = 0.03, Omega = 1.05), 200 forcing periods each, all cores; the baseline is what a researcher
writes without pendviz: scipy's DOP853 on the model's numpy right-hand side, one cell after another,
timed on a sample of cells in the same run and scaled to the grid. Both at rtol 1e-9, atol 1e-12.
"""

from __future__ import annotations

import time

import numpy as np

WINDOW = {"mu": 0.01, "alpha": 0.1, "F": 0.03, "Omega": 1.05}


def main(quick: bool = False) -> None:
    from scipy.integrate import solve_ivp

    import pendviz
    from pendviz.chaos import basins
    from pendviz.periodic import forcing_period

    n, periods, sample = (21, 200, 4) if quick else (41, 200, 8)
    model = pendviz.load_model("duffing", **WINDOW)
    grid = {"x": np.linspace(-3, 3, n), "x_dot": np.linspace(-3, 3, n)}
    basins(model, {"x": grid["x"][:2], "x_dot": grid["x_dot"][:2]}, periods=periods)  # compiled once, not timed
    t0 = time.perf_counter()
    result = basins(model, grid, periods=periods)
    ours = time.perf_counter() - t0
    T = forcing_period(model)
    strobe = T * np.arange(periods - 8, periods + 1)
    rng = np.random.default_rng(1)
    t0 = time.perf_counter()
    for _ in range(sample):
        y0 = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3)])
        solve_ivp(model.rhs, (0.0, strobe[-1]), y0, t_eval=strobe, method="DOP853", rtol=1e-9, atol=1e-12)
    scipy_each = (time.perf_counter() - t0) / sample
    cells = n * n
    shares = ", ".join(f"{a.kind} {s:.0%}" for a, s in zip(result.attractors, result.fractions()))
    print(f"basins: duffing {WINDOW}, {n} x {n} cells, {periods} forcing periods each ({shares})")
    print(f"  {'':<34} {'s':>9} {'per cell ms':>12} {'ratio':>8}")
    print(f"  {'pendviz.chaos.basins (all cores)':<34} {ours:9.2f} {1e3 * ours / cells:12.3f} {1.0:7.1f}x")
    print(f"  {'scipy solve_ivp per cell (scaled)':<34} {scipy_each * cells:9.1f} {1e3 * scipy_each:12.3f} "
          f"{scipy_each * cells / ours:7.1f}x slower")  # fmt: skip
