"""``pendviz asymptotic``: the report, the JSON and LaTeX files, and clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from .test_cli import run


def test_report_json_and_latex(tmp_path: Path) -> None:
    """The report names modes, ordering, resonances and the slow flow; the JSON has the issue's
    keys with sympify-able equations; the LaTeX has one aligned row per variable."""
    j, t = tmp_path / "e.json", tmp_path / "e.tex"
    out = run(
        "asymptotic",
        "elastic-pendulum",
        "--set",
        "F=0.1",
        "-r",
        "2·ω[theta] ≈ ω[u]",
        "-r",
        "Omega ≈ ω[u]",
        "--json",
        str(j),
        "--latex",
        str(t),
    )
    assert out.returncode == 0, out.stderr
    assert "ω = 2.71247  (theta)" in out.stdout and "internal 2:1" in out.stdout and "primary" in out.stdout
    assert "ordering: cu: ε^1, ctheta: ε^1, F: ε^2" in out.stdout
    doc = json.loads(j.read_text())
    assert set(doc) >= {"model", "order", "ordering", "frequencies", "resonances", "slow_flow"}
    assert doc["slow_flow"]["variables"] == ["a1", "a2", "gamma1", "gamma2"]
    for expr in doc["slow_flow"]["equations"].values():
        assert isinstance(sp.sympify(expr), sp.Expr)
    assert [r["used"] for r in doc["resonances"] if r["relation"] == "Omega ≈ ω[u]"] == [True]
    tex = t.read_text()
    assert tex.count(r"\dot{") == 4 + 4  # polar (a1, a2, γ1, γ2) and Cartesian (p1, p2, q1, q2)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["asymptotic", "duffing", "-r", "Omega ≈ ω[y]"], "mode 'y' is unknown; allowed: ω[x]"),
        (["asymptotic", "duffing", "--order", "9"], "order=9 is not supported; allowed: 2, 3, 4, 5"),
        (["asymptotic", "duffing", "--weight", "mu=x"], "--weight mu='x' is not an integer"),
        (["asymptotic", "duffing", "--weight", "zeta=1"], "'zeta' is not a small parameter of duffing"),
        (["asymptotic", "elastic-pendulum", "-r", "none"], "exact resonance ω[u] ≈ 2·ω[theta]"),
        (["asymptotic", "duffing", "-r", "Omega ≈ ω[x]", "--weight", "F=1"], "resonant at first order"),
    ],
)
def test_bad_requests_exit_2_with_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    out = run(*args, "--json", str(tmp_path / "a.json"))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and message in out.stderr, out.stderr
    assert list(tmp_path.iterdir()) == []


DUFFING_WINDOW = ["--set", "mu=0.01", "--set", "alpha=0.1", "--set", "F=0.03"]


@pytest.mark.parametrize(("omega", "amplitudes"), [(1.06, [1.32049, 1.17911, 0.256903]), (1.07, None), (1.10, None)])
def test_auto_declares_the_primary_resonance_and_lists_every_steady_state(
    tmp_path: Path, omega: float, amplitudes: list[float] | None
) -> None:
    """Without -r, Duffing at Ω = 1.06 and 1.07 (inside the hysteresis window, relative detuning
    over 5 %) is analysed as a primary resonance, with its three textbook fixed points; at 1.10,
    past the upper fold (1.0847), one. The amplitudes solve the frequency-response equation
    [μ² + (σ − 3αa²/8)²] a² = F²/4 (Nayfeh & Mook §4.1) and the reason is printed."""
    out = run("asymptotic", "duffing", *DUFFING_WINDOW, "--set", f"Omega={omega}", "--json", str(tmp_path / "a.json"))
    assert out.returncode == 0, out.stderr
    assert "resonances used: Omega ≈ ω[x]" in out.stdout and "declared Omega ≈ ω[x]: the detuning" in out.stdout
    doc = json.loads((tmp_path / "a.json").read_text())
    found = sorted(p["amplitudes"]["a1"] for p in doc["steady_states"])
    sigma = omega - 1.0
    closed = sorted(
        float(np.sqrt(y.real))
        for y in np.roots([(3 * 0.1 / 8) ** 2, -2 * sigma * 3 * 0.1 / 8, sigma**2 + 0.01**2, -(0.03**2) / 4])
        if abs(y.imag) < 1e-12 and y.real > 0
    )
    assert len(found) == (3 if omega < 1.08 else 1) == len(closed)
    assert np.allclose(found, closed, rtol=1e-8)
    if amplitudes:
        assert np.allclose(sorted(amplitudes), found, atol=1e-5)
    stable = [p["stable"] for p in sorted(doc["steady_states"], key=lambda p: p["amplitudes"]["a1"])]
    assert stable == ([True, False, True] if len(found) == 3 else [True])
    assert any(r.get("why") for r in doc["resonances"] if r["used"])
