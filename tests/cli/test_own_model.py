"""A researcher's own machine on the command line: every verb that takes a model id takes
``PATH.py`` or ``PATH.py:NAME`` (a file defining a ModelDefinition), with the same outputs and
the same one-line errors; packages add models through the entry-point group ``pendviz.models``."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import pendviz

MODEL = """
from pendviz.mechanics import ModelDefinition


def declare(s):
    s.title = "Rod driven by a harmonic torque"
    s.description = "A uniform rod, length l [m], on a fixed pivot; torque M0 cos(W t) there, viscous damping."
    s.reference = "written for pendviz's tests"
    m = s.parameter("m", 1.0, unit="kg", positive=True, role="inertia")
    l = s.parameter("l", 1.0, unit="m", positive=True, role="geometry")
    g = s.parameter("g", 9.81, unit="m/s^2", nonnegative=True, role="gravity")
    c = s.parameter("c", 0.05, unit="N*m*s", nonnegative=True, role="damping")
    M0 = s.parameter("M0", 0.05, unit="N*m", role="forcing")
    W = s.parameter("W", 3.8, unit="rad/s", nonnegative=True, role="frequency")
    th = s.coordinate("theta", description="angle [rad] of the rod from the downward vertical")
    s.rigid_body("rod", m, l / 2 * s.e(th), th, m * l**2 / 12, shape={"type": "rod", "width": 0.04, "from": "origin", "to": "tip"})
    s.point("tip", l * s.e(th))
    s.gravity(g)
    s.damper("pivot", c, th.diff(s.t))
    s.harmonic("torque", "moment", M0, W, th)


ROD = ModelDefinition("torqued-rod", declare, initial_state=lambda m: [0.05, 0.0])
"""


@pytest.fixture(scope="module")
def model_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("own") / "rod.py"
    path.write_text(MODEL)
    return path


def _run(args: list[str], cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pendviz", *args], capture_output=True, text=True, cwd=cwd, timeout=600, env=env
    )


VERBS = [
    (["show"], "torqued-rod — Rod driven by a harmonic torque"),
    (["simulate", "--t-end", "5", "--out", "s.csv"], "wrote s.csv"),
    (["record", "--t-end", "5"], "wrote recordings/torqued-rod.rrd, recordings/torqued-rod.mcap"),
    (["resonances"], "W ≈ ω[theta]"),
    (["asymptotic", "-r", "W ≈ ω[theta]"], "steady states"),
    (
        ["frequency-response", "-r", "W ≈ ω[theta]", "--vary", "W", "--range", "3.6:4.0:40"],
        "branch(es) of steady states",
    ),
    (["periodic", "-r", "W ≈ ω[theta]", "--vary", "W", "--range", "3.6:4.0:20"], "branch(es) of periodic orbits"),
    (["poincare", "--periods", "20"], "Poincaré points"),
    (["lyapunov", "--t-end", "20"], "Lyapunov exponents"),
    (
        ["bifurcation", "--vary", "W", "--range", "3.6:4.0:4", "--periods", "6", "--skip", "2", "--workers", "2"],
        "4 values of W",
    ),
    (["backbone", "--range", "0:0.5:10"], "theta (exact): "),
    (
        [
            "bifurcation-set",
            "-r",
            "W ≈ ω[theta]",
            "--vary",
            "W",
            "--range",
            "3.6:4.0:40",
            "--vary2",
            "M0",
            "--range2",
            "0.01:0.3:5",
        ],
        "bifurcation set in W = [3.6, 4] × M0 = [0.01, 0.3]",
    ),
    (["basins", "--grid", "theta=-1:1:5", "--grid", "theta_dot=-1:1:5", "--periods", "40"], "25 cells over theta"),
]


def test_show_prints_the_models_texts_as_written(model_file: Path, tmp_path: Path) -> None:
    """A model's texts are not Rich markup: `show` printed "length l [m]" as "length l " (and
    "angle [rad]" as "angle "), read as styles."""
    done = _run(["show", f"{model_file}:ROD", "--no-equations"], tmp_path, {**os.environ, "COLUMNS": "200"})
    assert done.returncode == 0, done.stderr
    assert "A uniform rod, length l [m], on a fixed pivot" in done.stdout
    assert "angle [rad] of the rod" in done.stdout


@pytest.mark.parametrize(("args", "expected"), VERBS, ids=[v[0][0] for v in VERBS])
def test_every_verb_takes_a_model_file(model_file: Path, tmp_path: Path, args: list[str], expected: str) -> None:
    """Each verb runs on PATH.py:NAME as on a built-in id (workers of a sweep included)."""
    done = _run([args[0], f"{model_file}:ROD", *args[1:]], tmp_path)
    assert done.returncode == 0, done.stderr
    assert expected in done.stdout, done.stdout


def test_a_recording_of_a_file_model_replays_and_views(model_file: Path, tmp_path: Path) -> None:
    """The recording names its model's file, so `view` finds the model again by it."""
    assert _run(["record", f"{model_file}:ROD", "--t-end", "3", "--out", "r"], tmp_path).returncode == 0
    assert pendviz.replay.load(tmp_path / "r.mcap").extra["model_file"] == f"{model_file}:ROD"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendviz", "view", "r.mcap", "--port", "0"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        deadline, line = time.time() + 120, ""
        while time.time() < deadline and "viewer at" not in line:
            line = proc.stdout.readline()  # type: ignore[union-attr]
        assert "viewer at" in line
    finally:
        proc.terminate()
        proc.wait(timeout=30)


@pytest.mark.parametrize(
    ("content", "suffix", "message"),
    [
        (None, "", "does not exist"),
        ("def broken(:\n", "", "importing it failed: SyntaxError"),
        ("import nosuchmodule_pendviz\n", "", "importing it failed: ModuleNotFoundError"),
        ("X = 1\n", "", "defines no ModelDefinition named 'DEFINITION'"),
        (MODEL, ":NOPE", "defines no ModelDefinition named 'NOPE'; it defines: ROD"),
    ],
    ids=["missing", "syntax", "import", "no-definition", "wrong-name"],
)
def test_a_bad_model_file_is_one_line_and_exit_2(
    tmp_path: Path, content: str | None, suffix: str, message: str
) -> None:
    path = tmp_path / "model.py"
    if content is not None:
        path.write_text(content)
    done = _run(["simulate", f"{path}{suffix}", "--t-end", "1", "--out", "x.csv"], tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert not (tmp_path / "x.csv").exists()


def test_a_package_adds_models_through_entry_points(model_file: Path, tmp_path: Path) -> None:
    """An installed package declaring ``[pendviz.models] torqued-rod = rod:ROD`` adds a model that
    `pendviz models` lists and every verb takes by id."""
    dist = tmp_path / "site" / "pendviz_rod-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: pendviz-rod\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[pendviz.models]\ntorqued-rod = rod:ROD\n")
    (tmp_path / "site" / "rod.py").write_text(MODEL)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "site"), os.environ.get("PYTHONPATH", "")])}
    listed = _run(["models"], tmp_path, env)
    assert listed.returncode == 0 and re.search(r"torqued-rod", listed.stdout), listed.stdout
    shown = _run(["show", "torqued-rod"], tmp_path, env)
    assert shown.returncode == 0 and "Rod driven by a harmonic torque" in shown.stdout
