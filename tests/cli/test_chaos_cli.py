"""``pendviz lyapunov``, ``poincare`` and ``bifurcation``: outputs and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .test_cli import run

UEDA = ["--set", "omega0=0.001", "--set", "alpha=1", "--set", "mu=0.025", "--set", "F=7.5"]


def test_lyapunov_reports_chaos_for_ueda(tmp_path: Path) -> None:
    j = tmp_path / "l.json"
    out = run("lyapunov", "duffing", *UEDA, "--t-end", "400", "--transient", "100", "--count", "2", "--json", str(j))
    assert out.returncode == 0, out.stderr
    assert "chaotic (λ1 > 0)" in out.stdout
    doc = json.loads(j.read_text())
    assert doc["exponents"][0] > 0.05 and len(doc["history"]["t"]) > 10


def test_poincare_of_a_periodic_response_and_bifurcation_png(tmp_path: Path) -> None:
    c = tmp_path / "p.csv"
    out = run(
        "poincare", "duffing", "--set", "mu=0.1", "--set", "F=0.05", "--periods", "20", "--skip", "200", "--csv", str(c)
    )
    assert out.returncode == 0, out.stderr
    rows = c.read_text().splitlines()
    assert rows[0] == "x,x_dot" and len(rows) == 22
    png = tmp_path / "b.png"
    out = run(
        "bifurcation",
        "duffing",
        *UEDA[:6],
        "--vary",
        "F",
        "--range",
        "4:9:8",
        "--periods",
        "30",
        "--skip",
        "60",
        "--workers",
        "2",
        "--png",
        str(png),
    )
    assert out.returncode == 0, out.stderr
    assert png.exists(), (out.stdout, out.stderr)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_bad_chaos_requests(tmp_path: Path) -> None:
    for args, message in (
        (["lyapunov", "duffing", "--chaotic"], "--chaotic is the shipped chaotic set of triple-pendulum"),
        (["lyapunov", "duffing", "--count", "9"], "count=9 is out of range; allowed: 1 to 2"),
        (["poincare", "duffing", "--set", "F=0"], "no active excitation"),
        (["bifurcation", "duffing", "--vary", "F", "--range", "1:1:5"], "START = STOP"),
    ):
        out = run(*args)
        assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
        assert len(out.stderr.strip().splitlines()) == 1 and message in out.stderr, out.stderr


def test_poincare_with_incommensurate_excitations_is_a_state_space_section(tmp_path: Path) -> None:
    """triple-pendulum --chaotic: pivot at 3 rad/s and torque at 3.288 rad/s share no period, so
    strobing at either is no Poincaré section. The default is the section φ₂' = 0 (downwards; φ₁
    is the plotted coordinate),
    said in the output; asking to strobe at the pivot's period is refused, naming the torque."""
    c = tmp_path / "p.csv"
    out = run("poincare", "triple-pendulum", "--chaotic", "--periods", "40", "--skip", "10", "--csv", str(c))
    assert out.returncode == 0, out.stderr
    assert "section phi2_dot = 0 downwards" in out.stdout and "no common period" in out.stdout
    rows = np.loadtxt(c, delimiter=",", skiprows=1)
    header = c.read_text().splitlines()[0].split(",")
    assert len(rows) == 41 and np.abs(rows[:, header.index("phi2_dot")]).max() < 1e-6
    refused = run("poincare", "triple-pendulum", "--chaotic", "--frequency", "Omega")
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    assert "Omega1 = 3.288" in refused.stderr and "no Poincaré section" in refused.stderr
