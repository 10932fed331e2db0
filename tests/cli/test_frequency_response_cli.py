"""``pendviz frequency-response``: JSON of the issue's shape, PNG and CSV, one-line errors."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from tests.components import rerun_cli

from .test_cli import run

DUFFING = [
    "frequency-response",
    "duffing",
    "--set",
    "alpha=0.1",
    "--set",
    "mu=0.01",
    "--set",
    "F=0.02",
    "-r",
    "Omega ≈ ω[x]",
    "--vary",
    "Omega",
]


def test_json_png_csv_rrd(tmp_path: Path) -> None:
    j, p, c, r = tmp_path / "d.json", tmp_path / "d.png", tmp_path / "d.csv", tmp_path / "d.rrd"
    out = run(
        *DUFFING,
        "--range",
        "0.95:1.08:120",
        "--numerical",
        "--transient",
        "40",
        "--measure",
        "5",
        "--workers",
        "2",
        "--json",
        str(j),
        "--png",
        str(p),
        "--csv",
        str(c),
        "--rrd",
        str(r),
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("fold at Omega") == 2 and "agree everywhere" in out.stdout
    doc = json.loads(j.read_text())
    assert doc["model"] == "duffing" and doc["vary"] == "Omega"
    branch = doc["asymptotic"]["branches"][0]
    assert set(branch) >= {"values", "amplitudes", "stable"} and len(branch["values"]) == len(branch["stable"])
    assert len(doc["asymptotic"]["folds"]) == 2 and "hopf" in doc["asymptotic"]
    assert set(doc["numerical"]) == {"up", "down"} and len(doc["numerical"]["up"]["amplitudes"]["x"]) == 120
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
    rows = c.read_text().splitlines()
    assert rows[0] == "branch,kind,value,stable,stable_routh_hurwitz,validity,a1,decay_rate" and len(rows) > 100
    verify = subprocess.run(
        [rerun_cli(), "rrd", "verify", str(r)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "RERUN_ANALYTICS": "0"},
    )
    assert verify.returncode == 0, verify.stdout + verify.stderr
    from rerun.chunk import RrdReader

    entities = {ch.entity_path for ch in RrdReader(str(r)).stream()}
    assert {
        "/response/a1/branch0/stable",
        "/response/a1/branch0/unstable",
        "/response/a1/points",
        "/response/a1/numerical/up",
        "/response/a1/numerical/down",
    } <= entities


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--range", "0.9:1.1:1"], "N = 1 is out of range; allowed: N >= 2"),
        (["--range", "1:1:10"], "START = STOP"),
        (["--range", "a:b"], "is not START:STOP:N"),
        (["--range", "0.9:1.1:10", "--numerical", "--scheduler", "tcp://127.0.0.1:1"], "is unreachable"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, extra: list[str], message: str) -> None:
    out = run(*DUFFING, *extra, "--json", str(tmp_path / "x.json"))
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and message in out.stderr, out.stderr
    assert list(tmp_path.iterdir()) == []


def test_unknown_varied_parameter(tmp_path: Path) -> None:
    out = run("frequency-response", "duffing", "-r", "Omega ≈ ω[x]", "--vary", "zeta", "--range", "0.9:1.1:10")
    assert out.returncode == 2 and "vary 'zeta'" in out.stderr and len(out.stderr.strip().splitlines()) == 1
