"""``pendviz asymptotic``: the report, the JSON and LaTeX files, and clear errors."""

from __future__ import annotations

import json
from pathlib import Path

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
