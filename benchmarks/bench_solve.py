"""Integration speed, every model, against baselines built in the same run:

(a) scipy ``solve_ivp(DOP853)`` with a straightforward numpy right-hand side of the same
    equations (M and f as numpy arrays, ``np.linalg.solve``), what a user writes;
(b) the same with a sympy-lambdified right-hand side (``lambdify(..., cse=True)``);
(c) MuJoCo's RK4 step of an equivalent triple pendulum, per step (optional: ``pip install mujoco``).

Reports time per right-hand-side evaluation, the end-state error against a tight reference,
fixed-step RK4 cost, batch throughput on 1 and 2 cores, and first-call compile time.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import pendviz

CASES = {"trbp": ({"f3": 0.05}, 1000.0)}
REPEATS = 5


def _horizon(model: pendviz.Model) -> float:
    return 50 * 2 * np.pi / model.natural_frequencies().min()


def _numpy_rhs(model: pendviz.Model):  # type: ignore[no-untyped-def]
    n = model.n

    def rhs(t, y):  # type: ignore[no-untyped-def]
        if model.massless_junction:
            return model.rhs(t, y)
        q, qd = y[:n], y[n:]
        return np.concatenate([qd, np.linalg.solve(model.mass_matrix(t, q), model.forcing(t, q, qd))])

    return rhs


def _lambdified_rhs(model: pendviz.Model):  # type: ignore[no-untyped-def]
    import sympy as sp

    meta = model.metadata
    M = eval(meta["srepr"]["mass"], sp.__dict__)  # noqa: S307  (srepr text written by pendviz itself)
    f = eval(meta["srepr"]["forcing"], sp.__dict__)  # noqa: S307
    q = [sp.Symbol(c, real=True) for c in model.coordinates]
    qd = [sp.Symbol(c + "_d", real=True) for c in model.coordinates]
    params = [sp.Symbol(p, real=True) for p in model.parameter_info] + [
        sp.Symbol(d, real=True) for d in meta["derived"]
    ]
    t = sp.Symbol("t")
    fM = sp.lambdify((t, q, params), M, "numpy", cse=True)
    ff = sp.lambdify((t, q, qd, params), f, "numpy", cse=True)
    p = list(model._p)
    n = model.n

    def rhs(tt, y):  # type: ignore[no-untyped-def]
        qq, vv = y[:n], y[n:]
        return np.concatenate(
            [
                vv,
                np.linalg.solve(
                    np.asarray(fM(tt, qq, p), dtype=float), np.asarray(ff(tt, qq, vv, p), dtype=float).ravel()
                ),
            ]
        )

    return rhs


def _scipy(rhs, y0, t_end, rtol, atol):  # type: ignore[no-untyped-def]
    from scipy.integrate import solve_ivp

    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol, atol=atol, t_eval=[t_end])
    return time.perf_counter() - t0, sol.nfev, sol.y[:, -1]


def single(model_id: str) -> list[str]:
    over, t_end = CASES.get(model_id, ({}, None))
    m = pendviz.load_model(model_id, **over)
    t_end = t_end or _horizon(m)
    y0 = m.default_initial_state()
    rtol, atol = 1e-9, 1e-12
    ref = pendviz.simulate(m, t_end=t_end, t_eval=[t_end], rtol=1e-13, atol=1e-15).y[-1]
    pendviz.simulate(m, t_end=1e-3, dt=1e-3)  # compile outside the timing
    tc = np.inf
    for _ in range(REPEATS):  # best of several: this machine's speed drifts by tens of percent
        t0 = time.perf_counter()
        run = pendviz.simulate(m, t_end=t_end, t_eval=[t_end], rtol=rtol, atol=atol, backend="compiled")
        tc = min(tc, time.perf_counter() - t0)
    ta, na, ya = _scipy(_numpy_rhs(m), y0, t_end, rtol, atol)
    # series-springs' massless junction: (a) is pendviz's Python junction solve, (b) does not apply
    tb, nb, yb = _scipy(_lambdified_rhs(m), y0, t_end, rtol, atol) if not m.massless_junction else (np.nan, 1, ya)
    err = lambda y: float(np.max(np.abs(y - ref)))  # noqa: E731
    return [
        f"{model_id:<26} {t_end:8.1f} {ta * 1e6 / na:9.2f} {tb * 1e6 / nb:9.2f} {tc * 1e6 / run.nfev:9.3f} "
        f"{ta / tc:8.0f}x {tb / tc:8.0f}x {err(ya):9.1e} {err(run.y[-1]):9.1e}"
    ]


def rk4_cost(model_id: str, steps: int) -> tuple[float, float]:
    """ns per right-hand-side evaluation of fixed-step RK4 (dt = 1e-4, a sample every step):
    the compiled integrator alone (its kernel writing into preallocated output), and through
    ``simulate`` (chunks joined into a Trajectory, q and q' split off)."""
    from pendviz.solve import _compiled

    m = pendviz.load_model(model_id)
    pendviz.simulate(m, t_end=0.01, dt=0.001, method="rk4")
    k, p = _compiled.kernels(m), _compiled.parameters(m)
    out_t, out_y = np.empty(steps), np.empty((steps, m.state_size))
    alone = through = np.inf
    for _ in range(REPEATS):
        y, st = np.array(m.default_initial_state(), dtype=float), np.zeros(3)
        t0 = time.perf_counter()
        k.rk4_run(st, y, 1e-4, steps, 0.0, out_t, out_y, 1e12, p)
        alone = min(alone, time.perf_counter() - t0)
        t0 = time.perf_counter()
        pendviz.simulate(m, t_end=steps * 1e-4, dt=1e-4, method="rk4")
        through = min(through, time.perf_counter() - t0)
    return alone / (4 * steps) * 1e9, through / (4 * steps) * 1e9


def libm_sine(calls: int = 2_000_000) -> float:
    """This machine's cost of one compiled libm sine (ns) over arguments in [0, 2π), measured in
    this run: the 12 sines/cosines of the issue's trbp floor cost 12 times this."""
    import math

    from numba import njit

    @njit(cache=False)
    def sine(n):  # type: ignore[no-untyped-def]
        acc = 0.0
        step = 2 * math.pi / n
        for i in range(n):
            acc += math.sin(step * i)
        return acc

    sine(10)
    best = np.inf
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        sine(calls)
        best = min(best, time.perf_counter() - t0)
    return best / calls * 1e9


def mujoco_step(steps: int) -> float | None:
    try:
        import mujoco
    except ImportError:
        return None
    xml = """<mujoco><option timestep="0.0001" integrator="RK4" gravity="0 0 -9.81"/><worldbody>
      <body name="r1"><joint type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0 0 -1" size="0.02" mass="10"/>
      <body name="r2" pos="0 0 -1"><joint type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.02" mass="5"/>
      <body name="r3" pos="0 0 -0.5"><joint type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0 0 -0.8" size="0.02" mass="8"/>
      </body></body></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[:] = [0.05, 0.03, 0.02]
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - t0) / steps * 1e6


def batch(count: int, threads: int) -> tuple[float, float]:
    m = pendviz.load_model("trbp", f3=0.05)
    sets = [{"sigma3": s} for s in np.linspace(-0.3, 0.3, count)]
    pendviz.simulate_batch(m, t_end=1.0, dt=0.5, parameters=sets[:2], threads=threads)
    t0 = time.perf_counter()
    b = pendviz.simulate_batch(m, t_end=500.0, dt=1.0, parameters=sets, threads=threads)
    dt = time.perf_counter() - t0
    return dt, float(b.nfev.sum() / 12 / dt)


def compile_time(model_id: str) -> tuple[float, float]:
    code = (
        f"import time, pendviz; m = pendviz.load_model({model_id!r}); t0 = time.perf_counter(); "
        "pendviz.simulate(m, t_end=0.01, dt=0.001); print(time.perf_counter() - t0)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": tmp}
        first = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout.split()[-1]
        )
        again = float(
            subprocess.run(
                [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
            ).stdout.split()[-1]
        )
    return first, again


def main(quick: bool = False) -> None:
    sine = libm_sine()
    print(
        f"this machine: one libm sine {sine:.1f} ns, so trbp's 12 sines/cosines alone cost {12 * sine:.0f} ns per "
        "evaluation (the issue's floor, 12 sin/cos + 107 flops in 55 ns, implies ≤ 4 ns per sine)\n"
    )
    print(
        "single trajectory, DOP853 rtol 1e-9 atol 1e-12 (µs per right-hand-side evaluation; compiled: best of "
        f"{REPEATS})"
    )
    print(
        f"{'model':<26} {'t_end':>8} {'(a) np':>9} {'(b) lamb':>9} {'compiled':>9} {'vs (a)':>9} {'vs (b)':>9} "
        f"{'err (a)':>9} {'err comp':>9}"
    )
    for model_id in pendviz.model_ids():
        for line in single(model_id):
            print(line)
    steps = 20_000 if quick else 200_000
    print(f"\nfixed-step RK4, ns per right-hand-side evaluation ({steps} steps; best of {REPEATS})")
    print(f"{'model':<26} {'kernel':>8} {'simulate':>9}")
    for model_id in ("trbp", "triple-pendulum", "spring-pendulum"):
        alone, through = rk4_cost(model_id, steps)
        print(f"{model_id:<26} {alone:8.1f} {through:9.1f}")
    mj = mujoco_step(steps)
    tp = rk4_cost("triple-pendulum", steps)[1] * 4 / 1e3
    print(
        "MuJoCo RK4 step, triple pendulum: "
        + (
            f"{mj:.2f} µs; pendviz RK4 step {tp:.3f} µs ({mj / tp:.0f}x cheaper)"
            if mj
            else "mujoco not installed (pip install mujoco)"
        )
    )
    count = 100 if quick else 1000
    runs = [(batch(count, 1), batch(count, 2)) for _ in range(3)]  # interleaved: the machine's speed drifts
    (one, rate1), (two, rate2) = min(r[0] for r in runs), min(r[1] for r in runs)
    print(
        f"\nbatch of {count} trbp trajectories, τ in [0, 500] (best of 3): 1 core {one:.2f} s ({rate1:.3g} steps/s), "
        f"2 cores {two:.2f} s ({rate2:.3g} steps/s), speed-up {one / two:.2f}x"
    )
    print("\nfirst-call compile (fresh numba cache) and from cache, s")
    for model_id in ("trbp",) if quick else ("trbp", "triple-pendulum", "series-springs"):
        first, again = compile_time(model_id)
        print(f"{model_id:<26} {first:8.2f} {again:8.2f}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
