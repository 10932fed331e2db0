"""Integrations always end: Ctrl-C reaches the compiled loops within a second however small their
steps, a run has a step budget and (sampled at its own steps) a sample budget, and each ends as a
failed or interrupted run that keeps what it computed."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.solve import FAILED, INTERRUPTED


def _interrupt_after(args: list[str], seconds: float, cwd: Path) -> tuple[subprocess.CompletedProcess, float]:
    """Start ``args``, send SIGINT after ``seconds`` and return the result and how long it took to end."""
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd)
    time.sleep(seconds)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(args, proc.returncode, out, err), time.monotonic() - sent


def test_ctrl_c_stops_a_compiled_run_between_two_far_samples(tmp_path: Path) -> None:
    """Samples 1e5 apart, each thousands of compiled steps away (one call held the whole run and
    ignored Ctrl-C for 13 s): SIGINT ends it within a second, exit 130, the samples so far written."""
    args = [sys.executable, "-m", "pendviz", "simulate", "duffing", "--t-end", "1e7", "--dt", "1e5", "--out", "r.csv"]
    pendviz.simulate(pendviz.load_model("duffing"), t_end=1.0, backend="compiled")  # compiled before the clock starts
    done, took = _interrupt_after(args, 6.0, tmp_path)
    assert done.returncode == 130 and "interrupted at t = " in done.stderr and "Traceback" not in done.stderr
    assert took < 1.5, took
    rows = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(rows) > 2 and rows[-1, 0] < 1e7
    assert f"interrupted at t = {rows[-1, 0]:.9g}" in done.stderr  # the message names the last sample kept


def test_a_run_past_its_step_budget_fails_with_what_it_computed(tmp_path: Path) -> None:
    """--max-steps 1000 on a run that needs many more: exit 1, one line naming the budget and how
    to raise it, the 1000 steps' samples written."""
    args = ["simulate", "duffing", "--t-end", "1e6", "--max-steps", "1000", "--out", "s.csv"]
    done = subprocess.run([sys.executable, "-m", "pendviz", *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1
    assert "took 1,000 steps" in done.stderr and "--max-steps" in done.stderr
    assert len(np.loadtxt(tmp_path / "s.csv", delimiter=",", skiprows=1)) == 1001


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_step_budget_in_the_api(backend: str) -> None:
    """The same budget through ``simulate`` (compiled and scipy): FAILED, the steps' samples kept."""
    run = pendviz.simulate(pendviz.load_model("duffing"), t_end=1e5, max_steps=500, backend=backend)
    assert run.status == FAILED and "500 steps" in run.message and len(run) == 501


def test_a_run_sampled_at_its_steps_stops_at_its_sample_budget() -> None:
    """Without dt the number of samples is not known before: at max_samples the run ends as failed,
    saying so, with exactly that many samples (t_end = 1e9 used to fill the memory)."""
    run = pendviz.simulate(pendviz.load_model("duffing"), t_end=1e9, max_samples=5000)
    assert run.status == FAILED and "5,000 samples" in run.message and "--max-samples" in run.message
    assert len(run) == 5000


def test_a_section_has_a_step_budget() -> None:
    """Poincaré sections (one compiled call per run before) end at the step budget with the
    crossings found so far."""
    from pendviz.solve import section

    run = section(pendviz.load_model("duffing"), t_end=1e6, variable="x_dot", max_steps=20_000)
    assert run.status == FAILED and "step budget" in run.message and len(run) > 10


BATCH = """
import signal, threading, time, numpy as np, pendviz
m = pendviz.load_model("duffing")
pendviz.simulate_batch(m, t_end=1.0, dt=0.5, y0=[m.default_initial_state()] * 2)  # compiled first
threading.Timer(3.0, lambda: signal.raise_signal(signal.SIGINT)).start()
start = time.monotonic()
b = pendviz.simulate_batch(m, t_end=2e6, dt=1e5, y0=[m.default_initial_state() * (1 + 0.01 * k) for k in range(8)])
print(time.monotonic() - start, sorted(set(b.status.tolist())))
"""


def test_ctrl_c_stops_a_parallel_batch() -> None:
    """A batch running on all cores in compiled code: Ctrl-C sets its stop flag, every row ends
    within a second as interrupted, and the batch returns what it computed."""
    done = subprocess.run([sys.executable, "-c", BATCH], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    took, statuses = done.stdout.split(maxsplit=1)
    assert float(took) < 4.5 and str(INTERRUPTED) in statuses, done.stdout
