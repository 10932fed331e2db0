"""Odd model files are refused when declared, in one line naming what is wrong: a negative or
missing inertia, a non-finite default, a declaration that raises; a run that meets a singular mass
matrix says so."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import pendviz
from pendviz.errors import InputError

HEADER = "from pendviz.mechanics import ModelDefinition\n\n\ndef declare(s):\n    s.title = 'odd'\n"
PENDULUM = (
    "    m = s.parameter('m', {m}, unit='kg', role='inertia')\n"
    "    l = s.parameter('l', 1.0, unit='m')\n"
    "    g = s.parameter('g', 9.81, unit='m/s^2')\n"
    "    th = s.coordinate('theta')\n"
    "{extra}"
    "    s.particle('bob', m, l * s.e(th))\n"
    "    s.gravity(g)\n"
)
CASES = {
    "negative-mass": (PENDULUM.format(m="-1.0", extra=""), ["coordinate theta has a negative inertia", "m=-1"]),
    "no-inertia": (PENDULUM.format(m="1.0", extra="    s.coordinate('phi')\n"), ["coordinate phi has no inertia"]),
    "nan-default": (PENDULUM.format(m="float('nan')", extra=""), ["m=nan is not finite"]),
    "raises": (
        "    raise ValueError('my declaration is broken')\n",
        ["odd.py:6", "ValueError: my declaration is broken"],
    ),
}


def _file(tmp_path: Path, body: str, name: str) -> Path:
    path = tmp_path / "odd.py"
    path.write_text(HEADER + body + f"\n\nDEFINITION = ModelDefinition({name!r}, declare)\n")
    return path


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("verb", ["show", "record", "resonances", "asymptotic"])
def test_an_odd_model_file_is_one_line_and_exit_2(case: str, verb: str, tmp_path: Path) -> None:
    """Each verb that loads the model refuses it in one line (no traceback), exit code 2, nothing written."""
    body, expected = CASES[case]
    path = _file(tmp_path, body, f"odd-{case}")
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", verb, str(path)], capture_output=True, text=True, timeout=120, cwd=tmp_path,
        env={**__import__("os").environ, "PENDVIZ_CACHE_DIR": str(tmp_path / "cache")},
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    for text in expected:
        assert text in lines[0], lines[0]
    assert not (tmp_path / "recordings").exists()


def test_pendviz_debug_shows_the_declaration_s_traceback(tmp_path: Path) -> None:
    """PENDVIZ_DEBUG=1: the declaration's own exception, with its traceback."""
    path = _file(tmp_path, CASES["raises"][0], "odd-debug")
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "show", str(path)], capture_output=True, text=True, timeout=120,
        env={**__import__("os").environ, "PENDVIZ_DEBUG": "1", "PENDVIZ_CACHE_DIR": str(tmp_path / "cache")},
    )  # fmt: skip
    assert done.returncode != 0 and "Traceback" in done.stderr and "my declaration is broken" in done.stderr


def test_a_run_from_a_singular_mass_matrix_says_so(tmp_path: Path) -> None:
    """A particle in polar coordinates started at r = 0 (its angle has no inertia there): simulate
    stops at once, saying the mass matrix is singular, instead of a solver's step-size message (or
    stepping for ever)."""
    body = (
        "    m = s.parameter('m', 1.0, unit='kg', role='inertia')\n"
        "    r = s.coordinate('r')\n"
        "    th = s.coordinate('theta')\n"
        "    s.particle('bob', m, r * s.e(th))\n"
    )
    path = tmp_path / "polar.py"
    path.write_text(
        HEADER + body + "\n\nDEFINITION = ModelDefinition('odd-polar', declare, "
        "initial_state=lambda model: [1.0, 0.5, 0.0, 0.0])\n"
    )
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "simulate", str(path), "--t-end", "1", "--ic", "r=0", "--out", "p.csv"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
        env={**__import__("os").environ, "PENDVIZ_CACHE_DIR": str(tmp_path / "cache")},
    )  # fmt: skip
    assert done.returncode == 1 and "the mass matrix is singular" in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1


def test_an_alias_and_the_parameter_it_sets_given_apart_are_an_error() -> None:
    """trbp's P1 = 1 + σ₁: P1=1.2 with sigma1=0.5 contradict each other, an InputError naming
    both (P1 used to win silently); with sigma1=0.2 they agree and the model binds."""
    with pytest.raises(InputError, match=r"P1=1.2 and sigma1=0.5 of trbp contradict each other"):
        pendviz.load_model("trbp", P1=1.2, sigma1=0.5)
    assert abs(pendviz.load_model("trbp", P1=1.2, sigma1=0.2).parameters["sigma1"] - 0.2) < 1e-12


def test_a_model_file_s_parameters_are_declared_not_printed() -> None:
    """A parameter a model file declares without a provenance is "declared" (no paper printed it);
    the shipped seed models' stay "printed"."""
    own = pendviz.load_model(str(Path(__file__).parents[2] / "examples" / "01_custom_model.py"))
    assert {p.provenance for p in own.parameter_info.values()} == {"declared"}
    assert pendviz.load_model("trbp").parameter_info["B1"].provenance == "printed"
