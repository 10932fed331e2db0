"""The smaller faults a new user met (issue #36): each is one line with its exit code, or the
output a user expects, and none leaves a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def test_version_names_the_package_s_version() -> None:
    """`pendviz --version` prints the version and exits 0."""
    done = subprocess.run([sys.executable, "-m", "pendviz", "--version"], capture_output=True, text=True, timeout=60)
    from pendviz import __version__

    assert done.returncode == 0 and done.stdout.strip() == f"pendviz {__version__}"


def test_an_out_under_a_file_names_the_file(tmp_path: Path) -> None:
    """`--out FILE/x` where FILE is a file: one line saying it is a file (not "does not exist"), exit 2."""
    (tmp_path / "notes.md").write_text("x")
    for verb in (["record", "duffing", "--t-end", "1"], ["simulate", "duffing", "--t-end", "1"]):
        out = "notes.md/x" if verb[0] == "record" else "notes.md/x.csv"
        done = subprocess.run(
            [sys.executable, "-m", "pendviz", *verb, "--out", out], capture_output=True, text=True, timeout=60,
            cwd=tmp_path,
        )  # fmt: skip
        assert done.returncode == 2 and "'notes.md' is a file" in done.stderr, done.stderr
        assert done.stderr.count("\n") == 1


def test_output_starts_with_what_was_written_not_an_empty_line(tmp_path: Path) -> None:
    """Piped, `record` and `simulate` print their result first (no progress bar's empty line)."""
    for verb in (["record", "duffing", "--out", "r"], ["simulate", "duffing", "--out", "r.csv"]):
        done = subprocess.run(
            [sys.executable, "-m", "pendviz", *verb, "--t-end", "1"], capture_output=True, text=True, timeout=60,
            cwd=tmp_path,
        )  # fmt: skip
        assert done.returncode == 0 and done.stdout.startswith("wrote "), repr(done.stdout)


def test_replay_of_a_missing_recording_points_at_what_the_run_left(tmp_path: Path) -> None:
    """`replay STEM.rrd` where a killed writer left STEM.partial.rrd: the line names that file."""
    (tmp_path / "s.partial.rrd").write_bytes(b"")
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "replay", "s.rrd"], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert done.returncode == 2 and "no such file; beside it: s.partial.rrd" in done.stderr, done.stderr


def test_benchmarks_help_lists_them_and_runs_none() -> None:
    """`python -m benchmarks --help` says how to run them and names each, running none."""
    root = Path(__file__).parents[2]
    done = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--help"], capture_output=True, text=True, timeout=60, cwd=root
    )
    assert done.returncode == 0 and "--quick" in done.stdout
    for name in ("startup", "solve", "record", "replay", "stream", "viewer", "steady", "periodic"):
        assert f"  {name} " in done.stdout
    assert "samples" not in done.stdout  # no benchmark output


def test_a_range_over_the_budget_is_refused_by_the_budget() -> None:
    """`--range 1:2:1e9` names the budget (it was "not START:STOP:N"); a fractional N is named as such."""
    base = [sys.executable, "-m", "pendviz", "frequency-response", "duffing", "--vary", "Omega", "-r", "Omega ≈ ω[x]"]
    done = subprocess.run([*base, "--range", "1:2:1e9"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "over the budget of 100,000 values" in done.stderr, done.stderr
    done = subprocess.run([*base, "--range", "1:2:2.5"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "is not a whole number" in done.stderr, done.stderr


CART = """
from pendviz.mechanics import ModelDefinition


def declare(s):
    s.title = "a cart on a hardening spring, forced"
    m = s.parameter("m", 2.0, unit="kg", positive=True, role="inertia")
    k = s.parameter("k", 8.0, unit="N/m", positive=True)
    k3 = s.parameter("k3", 4.0, unit="N/m^3")
    c = s.parameter("c", 0.04, unit="N*s/m", nonnegative=True, role="damping")
    F = s.parameter("F", 0.01, unit="N", role="forcing")
    W = s.parameter("W", 2.0, unit="rad/s", role="frequency")
    x = s.coordinate("x", unit="m", description="cart position")
    s.particle("cart", m, s.vec(x, 0))
    s.potential_energy(k * x**2 / 2 + k3 * x**4 / 4)
    s.damper("dashpot", c, x.diff(s.t))
    s.harmonic("push", "moment", F, W, x)


DEFINITION = ModelDefinition("odd-cart", declare)
"""


def test_a_model_file_s_amplitude_is_in_its_coordinate_s_unit(tmp_path: Path) -> None:
    """The response plot's "a[x] (m)" for a model file's cart: the mode is scaled to a unit
    dominant coordinate, so the amplitude is the cart's excursion in metres — it matches the
    full equations' first-harmonic amplitude off resonance within 5 % (0.0208 against 0.0208 m at
    W = 1.94 when measured for the issue)."""
    import numpy as np

    import pendviz
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import frequency_response, numerical_sweeps

    path = tmp_path / "cart.py"
    path.write_text(CART)
    model = pendviz.load_model(str(path))
    curve = frequency_response(asymptotic(model, resonances=["W ≈ ω[x]"]), "W", (1.9, 1.96), points=40)
    (label,) = curve.modes
    assert label.unit == "m" and label.axis() == "a[x] (m)"
    up, _ = numerical_sweeps(model, "W", [1.9, 1.94], workers=1)
    (branch,) = curve.branches
    asym = np.interp(up.values, branch.values, branch.amplitudes[label.amplitude])
    np.testing.assert_allclose(up.harmonic["x"], asym, rtol=0.05)
