"""Periodic orbits: a 200-point curve (Duffing's primary resonance, trbp's third-mode resonance)
by ``pendviz.periodic`` against scipy's ``solve_ivp`` (DOP853, rtol 1e-10) + ``fsolve`` shooting
of the same orbits, measured in the same run on a sample of the curve's orbits (the per-orbit
cost): (a) each orbit found from the previous orbit of the branch, as a point-by-point scipy
continuation over the same values would; (b) each from itself perturbed by 1e-3 (scipy's best
case). A second call's time is split between the asymptotic seeds, the tracing (and of it the
compiled corrector's calls, or the Python corrector's compiled integrations) and the amplitudes,
beside the time 50x would allow the curve."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from functools import partial

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import pendviz
from pendviz.periodic import periodic

CASES = {
    "duffing": ({"mu": 0.01, "alpha": 0.1, "F": 0.03}, "Omega", (0.95, 1.12), ["Omega ≈ ω[x]"]),
    "trbp": ({"f1": 0, "f2": 0, "f3": 0.0005, "mu2": 0.02}, "sigma3", (-0.04, 0.03), ["P3 ≈ ω[psi3]"]),
}


def _scipy_orbit(model: pendviz.Model, y0: np.ndarray, T: float) -> float:
    def residual(y: np.ndarray) -> np.ndarray:
        return solve_ivp(model.rhs, (0.0, T), y, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1] - y

    t0 = time.perf_counter()
    fsolve(residual, y0, xtol=1e-10)
    return time.perf_counter() - t0


def _seeding(model: pendviz.Model, vary: str, values: np.ndarray, relations: list[str]) -> float:
    """The part of the curve's time spent on its asymptotic seeds (the multiple-scales response
    curve over the same range, as ``periodic`` computes it)."""
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import analysed_in_range, frequency_response

    t0 = time.perf_counter()
    analysed = analysed_in_range(model, vary, values)  # as periodic: analysed in the range
    frequency_response(asymptotic(analysed, resonances=relations, order=3), vary, values, points=len(values))
    return time.perf_counter() - t0


def _breakdown(run: Callable[[], object]) -> dict[str, float]:
    """Where one call's time goes: the asymptotic seeds (the multiple-scales curve and its
    guesses), the branches' tracing, of it the compiled variational integrations, and the
    amplitudes' integrations (the call's internals wrapped for its duration only)."""
    from pendviz.periodic import _api, _branch, _corrector, _shooting

    spent: dict[str, float] = {}

    def timed(owner: object, name: str, key: str) -> tuple[object, str, object]:
        inner = getattr(owner, name)

        def wrapper(*args: object, **kwargs: object) -> object:
            t0 = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                spent[key] = spent.get(key, 0.0) + time.perf_counter() - t0

        setattr(owner, name, wrapper)
        return owner, name, inner

    stepper = _shooting.variational_stepper

    def counted(*args: object) -> object:
        step = stepper(*args)  # type: ignore[arg-type]
        if step is None:
            return None

        def kernel(*a: object) -> bool:
            t0 = time.perf_counter()
            try:
                return step(*a)  # type: ignore[arg-type]
            finally:
                spent["integrations"] = spent.get("integrations", 0.0) + time.perf_counter() - t0

        return kernel

    saved = [
        timed(_api, "asymptotic_guesses", "seeds"),
        timed(_api, "_amplitudes", "amplitudes"),
        timed(_branch.Tracer, "both_ways", "tracing"),
        timed(_corrector.CompiledCorrector, "correct", "integrations"),
    ]
    _shooting.variational_stepper = counted  # type: ignore[assignment]
    t0 = time.perf_counter()
    try:
        run()
    finally:
        spent["total"] = time.perf_counter() - t0
        _shooting.variational_stepper = stepper
        for owner, name, inner in saved:
            setattr(owner, name, inner)
    return spent


def _steady_kernels() -> str:
    """Build (or wait for) the steady-state search's compiled kernels, as every run after a
    machine's first has them; what the curves below then run on."""
    from pendviz.steady import _native

    return "compiled" if _native.ensure() is not None else "numpy (no C compiler or numba.pycc)"


def main(quick: bool = False) -> None:
    print("\n## periodic orbits: 200-point curves, pendviz against scipy solve_ivp + fsolve shooting")
    print(f"the multiple-scales seeds' homotopy and continuation: {_steady_kernels()}")
    print(f"{'model':10s} {'orbits':>7s} {'pendviz (s)':>12s} {'per orbit':>10s} {'scipy/orbit':>12s} {'ratio':>8s}")
    for model_id, (values, vary, (lo, hi), relations) in CASES.items():
        model = pendviz.load_model(model_id, **values)
        periodic(model, vary, np.linspace(lo, hi, 20), resonances=relations)  # compile and cache
        t0 = time.perf_counter()
        curve = periodic(model, vary, np.linspace(lo, hi, 200), resonances=relations)
        ours = time.perf_counter() - t0
        points = [p for b in curve.branches for p in b.points]
        sample = points[:: max(1, len(points) // (3 if quick else 12))]
        rng = np.random.default_rng(1)
        index = {id(p): k for k, p in enumerate(points)}
        previous = [
            _scipy_orbit(model.with_parameters(**{vary: p.value}), points[max(0, index[id(p)] - 1)].state, p.period)
            for p in sample
        ]
        perturbed = [
            _scipy_orbit(
                model.with_parameters(**{vary: p.value}), p.state + 1e-3 * rng.normal(size=p.state.size), p.period
            )
            for p in sample
        ]
        per_orbit = ours / len(points)
        seeding = _seeding(model, vary, np.linspace(lo, hi, 200), relations)
        print(f"{model_id:10s} of the {ours:.2f} s, the multiple-scales curve that seeds it: {seeding:.2f} s")
        parts = _breakdown(partial(periodic, model, vary, np.linspace(lo, hi, 200), resonances=relations))
        budget = sorted(len(points) * np.mean(cost) / 50 for cost in (previous, perturbed))
        print(
            f"{model_id:10s} another call, {parts['total']:.2f} s: asymptotic seeds {parts.get('seeds', 0):.2f} s, "
            f"tracing {parts.get('tracing', 0):.2f} s (compiled corrector or integrations {parts.get('integrations', 0):.2f} s), "
            f"amplitudes {parts.get('amplitudes', 0):.2f} s; 50x needs the whole curve in {budget[0]:.2f}-{budget[1]:.2f} s"
        )
        for label, cost in (("(a) previous", previous), ("(b) 1e-3", perturbed)):
            print(
                f"{model_id:10s} {len(points):7d} {ours:12.2f} {per_orbit * 1e3:8.2f}ms {np.mean(cost) * 1e3:10.1f}ms "
                f"{np.mean(cost) / per_orbit:7.0f}x  {label}"
            )


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
