"""Stability margins: every steady state and periodic orbit carries its slowest decay rate (−max
Re λ of the slow flow; −max ln|μ|/T of the Floquet multipliers; 1/model time unit) beside its
verdict. Checked against each other (the slow flow's rate and the full equations' multipliers on
the same stable branch of Duffing agree), against the linear limit (far from resonance the rate
is the damping's), a neutral undamped case (not called stable), and the files and the text."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

import pendviz
from pendviz.asymptotics import asymptotic
from pendviz.periodic import periodic
from pendviz.steady import frequency_response

PARAMETERS = {"alpha": 0.1, "mu": 0.01, "F": 0.03}


def _curve(**overrides: float):  # type: ignore[no-untyped-def]
    model = pendviz.load_model("duffing", **{**PARAMETERS, **overrides})
    res = asymptotic(model, resonances=["Omega ≈ ω[x]"])
    return model, frequency_response(res, "Omega", (0.9, 1.15), points=200)


def test_the_slow_flow_s_rate_is_the_exact_orbits_rate_on_a_stable_branch() -> None:
    """At Ω where the low-amplitude branch is the only steady state (0.9 to 0.95), the exact
    orbits' −ln|μ|/T and the slow flow's −max Re λ agree within 10 %, and both approach the
    damping's rate μ = 0.01 (per unit time) far from resonance."""
    model, curve = _curve()
    exact = periodic(model, "Omega", np.linspace(0.9, 1.15, 80))
    orbits = [p for b in exact.branches for p in b.points if 0.9 <= p.value <= 0.95]
    branch = curve.branches[0]
    for p in orbits[:: max(1, len(orbits) // 6)]:
        k = int(np.argmin(np.abs(branch.values - p.value)))
        slow = float(branch.decay_rate[k])
        assert p.stable and branch.stable[k] and slow > 0 and p.decay_rate > 0
        assert abs(p.decay_rate - slow) < 0.1 * slow, (p.value, p.decay_rate, slow)
    assert abs(float(branch.decay_rate[0]) - PARAMETERS["mu"]) < 0.2 * PARAMETERS["mu"]


def test_an_undamped_steady_state_is_neutral_not_stable() -> None:
    """μ = 0: the slow flow's eigenvalues are ±iω, so every point is neutral and none is stable."""
    _, curve = _curve(mu=0.0)
    for b in curve.branches:
        centres = b.neutral & (b.decay_rate > -1e-9)
        assert not np.any(b.stable & b.neutral)
        assert centres.any()


def test_the_files_carry_the_rates(tmp_path: Path) -> None:
    _, curve = _curve()
    doc = json.loads(curve.save(tmp_path / "c.json").read_text())
    for b, saved in zip(curve.branches, doc["asymptotic"]["branches"]):
        assert np.allclose(saved["decay_rate"], b.decay_rate) and saved["neutral"] == b.neutral.tolist()
    rows = list(csv.DictReader(io.StringIO(curve.save(tmp_path / "c.csv").read_text())))
    assert len(rows) == sum(len(b.values) for b in curve.branches) and float(rows[0]["decay_rate"]) > 0


def test_a_slowly_settling_state_is_said_in_the_summary() -> None:
    """μ = 1e-4: the e-folding time 1/μ = 10⁴ is about 1,600 forcing periods; the summary says so."""
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "frequency-response", "duffing", "--set", "mu=1e-4", "--set", "alpha=0.1",
         "--set", "F=0.002", "-r", "Omega ≈ ω[x]", "--vary", "Omega", "--range", "0.9:1.1:100"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    line = next(x for x in done.stdout.splitlines() if "slowest stable state" in x)
    assert "forcing periods" in line and "e-folding time" in line
