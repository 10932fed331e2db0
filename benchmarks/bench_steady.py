"""Asymptotic analysis and steady-state sweeps.

* expansion + multiple scales of each 3-DOF seed model, first time (no cache) and from the cache;
* 400-point asymptotic frequency-response curves with and without all-solutions seeding (goal < 1 s);
* a 200-point numerical frequency-response sweep of trbp (up and down) on 1 and 2 local workers
  and on a dask.distributed LocalCluster of 2 processes; ratio = 1 worker / this.
"""

from __future__ import annotations

import time

import numpy as np


def _timed(fn):  # type: ignore[no-untyped-def]
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def main(quick: bool = False) -> None:
    import pendviz
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import frequency_response, numerical_sweeps

    print("\n## asymptotic expansion (order 3)")
    print(f"{'model':28s} {'first (s)':>10s} {'cached (s)':>11s} {'ratio':>7s}")
    for mid in ("trbp", "triple-pendulum", "series-springs", "spring-pendulum", "rotating-spring-pendulum"):
        model = pendviz.load_model(mid)
        first, res = _timed(lambda model=model: asymptotic(model, use_cache=False))
        asymptotic(model)  # store in the cache
        cached, _ = _timed(lambda model=model: asymptotic(model))
        print(f"{mid:28s} {first:10.3f} {cached:11.3f} {first / cached:7.1f}")

    print("\n## asymptotic frequency-response curves, 400 points: all-solutions seeding against none (goal < 1 s)")
    from benchmarks.bench_periodic import _steady_kernels

    print(f"homotopy and continuation: {_steady_kernels()}")
    print(f"{'curve':34s} {'seeded (s)':>11s} {'unseeded (s)':>13s} {'ratio':>7s} {'branches':>9s}")
    cases = [
        ("Duffing primary", "duffing", {"alpha": 0.1, "mu": 0.01, "F": 0.02}, ["Omega ≈ ω[x]"], "Omega", (0.95, 1.08)),
        (
            "Duffing 1/3 subharmonic",
            "duffing",
            {"mu": 0.01, "F": 2.0, "Omega": 3.2},
            ["Omega ≈ 3·ω[x]"],
            "Omega",
            (2.9, 3.5),
        ),
        (
            "triple-pendulum torque",
            "triple-pendulum",
            {"a": 0.0, "F0": 0.0, "M0": 0.5, "c1": 0.05, "c2": 0.05, "c3": 0.05},
            ["Omega1 ≈ ω[phi1]"],
            "Omega1",
            (2.3932, 2.5932),
        ),
    ]
    for label, mid, values, relations, vary, span in cases:
        res = asymptotic(pendviz.load_model(mid, **values), resonances=relations)
        frequency_response(res, vary, span, points=50)  # warm (and re-derive, where it must, once)
        seeded, curve = _timed(lambda res=res, vary=vary, span=span: frequency_response(res, vary, span, points=400))
        bare, _ = _timed(
            lambda res=res, vary=vary, span=span: frequency_response(res, vary, span, points=400, all_solutions=False)
        )
        print(f"{label:34s} {seeded:11.3f} {bare:13.3f} {bare / seeded:7.2f} {len(curve.branches):9d}")

    n = 40 if quick else 200
    print(f"\n## numerical sweep of trbp, {n} values up and down (transient 50, measure 10 periods)")
    trbp = pendviz.load_model("trbp", f1=0.0, f2=0.0, f3=0.001, mu2=0.004)
    values = np.linspace(-0.03, 0.01, n)
    kw = dict(transient=50, measure=10)
    base, ref = _timed(lambda: numerical_sweeps(trbp, "sigma3", values, workers=1, **kw))
    print(f"{'executor':24s} {'time (s)':>9s} {'ratio':>7s} {'identical':>10s}")
    print(f"{'1 worker (baseline)':24s} {base:9.2f} {1.0:7.2f} {'-':>10s}")
    t2, two = _timed(lambda: numerical_sweeps(trbp, "sigma3", values, workers=2, **kw))
    same = all(np.array_equal(a.harmonic[c], b.harmonic[c]) for a, b in zip(ref, two) for c in a.harmonic)
    print(f"{'2 local workers':24s} {t2:9.2f} {base / t2:7.2f} {str(same):>10s}")
    try:
        from distributed import LocalCluster
    except ImportError:
        print("dask.distributed not installed: no cluster run")
        return
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        td, dk = _timed(lambda: numerical_sweeps(trbp, "sigma3", values, scheduler=cluster.scheduler_address, **kw))
    same = all(np.array_equal(a.harmonic[c], b.harmonic[c]) for a, b in zip(ref, dk) for c in a.harmonic)
    print(f"{'Dask LocalCluster (2)':24s} {td:9.2f} {base / td:7.2f} {str(same):>10s}")


if __name__ == "__main__":
    main()
