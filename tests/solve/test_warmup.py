"""A run on a cold cache starts on scipy while the compiled integrator is built in the background,
and continues on it from the solver's exact state: the samples are those a compiled-only run
gives (same grid, no sample twice, the same motion to the tolerances), and the next run finds
the integrator in the cache."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.solve import _aot, _compiled, _warmup
from tests.components import require


@pytest.fixture(autouse=True)
def _numba() -> None:
    require("numba", _compiled.available())


class _DueAt(_warmup.Handover):
    """A handover that is due from the first look on (the compiled integrator is in the cache)."""

    def due(self) -> bool:
        return True


def _handover(tmp_path: Path) -> _warmup.Handover:
    return _DueAt(tmp_path / "ready", tmp_path / "lock", None)


@pytest.mark.parametrize("dt", [0.05, None], ids=["dt grid", "solver steps"])
def test_a_run_handed_over_mid_way_equals_a_compiled_run(tmp_path: Path, dt: float | None) -> None:
    """Duffing over 400 time units (≈ 3000 steps): scipy takes the first 200 steps, the compiled
    DOP853 the rest; the grid is the compiled run's and the states agree to 1e-6."""
    m = pendviz.load_model("duffing")
    y0 = m.default_initial_state()
    handover = _handover(tmp_path)
    grid = None if dt is None else 0.0 + dt * np.arange(int(400 / dt) + 1)
    chunks = list(_warmup.warm_start(m, y0, 0.0, 400.0, grid, "DOP853", 1e-10, 1e-12, np.inf, 512, 10**7, handover))
    assert handover.t is not None and 0 < handover.t < 400.0 and handover.steps == 200
    t = np.concatenate([c.t for c in chunks])
    y = np.concatenate([c.y for c in chunks])
    assert chunks[-1].status == pendviz.solve.SUCCESS and t[-1] == 400.0
    assert np.all(np.diff(t) > 0), "no sample twice, none out of order"
    assert chunks[-1].nfev > handover.nfev
    ref = pendviz.simulate(m, t_end=400.0, dt=dt, rtol=1e-10, atol=1e-12, backend="compiled")
    if dt is not None:
        np.testing.assert_array_equal(t, ref.t)
        np.testing.assert_allclose(y, ref.y, atol=1e-6)
    else:  # different steps after the switch: compare at the end
        np.testing.assert_allclose(y[-1], ref.y[-1], atol=1e-6)


def test_a_cold_cache_is_filled_in_the_background_and_used_by_the_next_run(tmp_path: Path) -> None:
    """First run on an empty PENDVIZ_CACHE_DIR: it succeeds without waiting for numba, leaves a
    background compilation that writes the ready marker and removes its lock; the next run in a
    new process needs no handover."""
    env = {k: v for k, v in os.environ.items() if k != "PENDVIZ_NO_BACKGROUND"} | {"PENDVIZ_CACHE_DIR": str(tmp_path)}
    code = (
        "import pendviz; from pendviz.solve import _compiled, _warmup; m = pendviz.load_model('duffing'); "
        "r = pendviz.simulate(m, t_end=50.0, dt=0.5); print(r.success, len(r)); "
        "print(_compiled.ready_marker(m, 'DOP853'))"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    success, samples, marker_text = out.stdout.split()
    assert (success, samples) == ("True", "101")
    marker = Path(marker_text)
    lock = marker.with_suffix(".warming")
    deadline = time.monotonic() + 240
    while not marker.exists() and time.monotonic() < deadline:
        time.sleep(0.5)
    assert marker.exists(), "the background compilation wrote no ready marker"
    while lock.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not lock.exists()
    again = (
        "import pendviz; from pendviz.solve import _warmup; m = pendviz.load_model('duffing'); "
        "print(_warmup.start(m, 'DOP853') is None, pendviz.simulate(m, t_end=50.0, dt=0.5).success)"
    )
    out = subprocess.run([sys.executable, "-c", again], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True"]
    _the_next_run_loads_the_ahead_of_time_module(env)


def _the_next_run_loads_the_ahead_of_time_module(env: dict[str, str]) -> None:
    """The background process also built the extension module: a new process runs the DOP853 run,
    both variational integrators (periodic orbits, Lyapunov exponents) and the Jacobian (from a
    strided state) on it without importing numba, and they equal numba's JIT kernels' bit for bit."""
    require("numba.pycc and a C compiler", _aot.buildable())
    run = (
        "import sys, numpy as np, pendviz; from pendviz.solve import variational_stepper, jacobian\n"
        "m = pendviz.load_model('duffing', F=0.3)\n"
        "r = pendviz.simulate(m, t_end=300.0, dt=0.25, rtol=1e-10, atol=1e-12)\n"
        "out = [r.y]\n"
        "for method in ('dop853', 'rk4'):\n"
        "    y, Q = np.array([0.3, -0.1]), np.eye(2)\n"
        "    ok = variational_stepper(m, method)(0.0, y, Q, 0.05, 200)\n"
        "    out += [y, Q, np.array([ok])]\n"
        "out.append(jacobian(m, 0.7, np.array([[0.3, 0.2], [-0.1, 0.4]])[:, 0]))\n"
        "np.savez(sys.argv[1], *out); print('numba' in sys.modules, r.success)"
    )
    aot, jit = Path(env["PENDVIZ_CACHE_DIR"]) / "aot.npz", Path(env["PENDVIZ_CACHE_DIR"]) / "jit.npz"
    out = subprocess.run([sys.executable, "-c", run, str(aot)], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"], out.stdout + out.stderr
    env_jit = env | {"PENDVIZ_NO_BACKGROUND": "aot"}
    out = subprocess.run([sys.executable, "-c", run, str(jit)], env=env_jit, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True"], out.stdout + out.stderr
    fast, slow = np.load(aot), np.load(jit)
    assert len(fast.files) == len(slow.files) == 8
    for name in fast.files:  # the run, both variational integrators (state, monodromy, verdict), the Jacobian
        np.testing.assert_array_equal(fast[name], slow[name])


def test_a_model_no_new_process_can_load_compiles_in_its_own(monkeypatch: pytest.MonkeyPatch) -> None:
    """A definition made in the program (no id, file or package to find it by) takes no handover."""
    import dataclasses

    from pendviz.models import build_model, definition

    monkeypatch.delenv("PENDVIZ_NO_BACKGROUND")
    defn = dataclasses.replace(definition("duffing"), id="duffing-made-here")
    m = build_model(defn)
    assert _warmup._spec(m) is None
    assert _warmup.start(m, "DOP853") is None
    assert _warmup._spec(pendviz.load_model("duffing")) == "duffing"


def test_the_handover_can_be_turned_off(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """PENDVIZ_NO_BACKGROUND=handover: a cold run compiles first, as before; without it the same cold
    model gets a handover and a background compilation."""
    monkeypatch.setenv("PENDVIZ_CACHE_DIR", str(tmp_path))
    source = tmp_path / "cold.py"  # a model file: a new process finds it again
    source.write_text(
        "import dataclasses\nfrom pendviz.models import definition\n"
        "DEFINITION = dataclasses.replace(definition('duffing'), id='duffing-cold')\n"
    )
    m = pendviz.load_model(str(source))  # derived into the empty cache: its integrator is cold
    monkeypatch.setenv("PENDVIZ_NO_BACKGROUND", "handover")
    assert _warmup.start(m, "DOP853") is None
    monkeypatch.delenv("PENDVIZ_NO_BACKGROUND")
    handover = _warmup.start(m, "DOP853")
    assert handover is not None and handover.process is not None
    handover.process.wait(timeout=240)
    assert handover.marker.exists() and not handover.lock.exists()
