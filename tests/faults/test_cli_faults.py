"""Bad input and odd sizes from the command line end in one line and the documented exit code,
never a traceback, within seconds; what is written is readable."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import pendviz


def _run(args: list[str], cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pendviz", *args], capture_output=True, text=True, timeout=timeout, cwd=cwd
    )


@pytest.mark.parametrize(
    "args, message",
    [
        (["simulate", "duffing", "--t-end", "1", "--out", "/proc/x.csv"], "cannot write '/proc/x.csv'"),
        (["serve", "duffing", "--port", "70000"], "port=70000 is out of range"),
        (["serve", "duffing", "--port", "-1"], "port=-1 is out of range"),
        (["serve", "duffing", "--host", "nosuchhost.invalid", "--port", "0"], "does not resolve"),
        (["serve", "duffing", "--t-end", "-5", "--port", "0"], "--t-end -5.0 is out of range"),
        (
            ["frequency-response", "duffing", "-r", "Omega ≈ ω[x]", "--vary", "Omega", "--range", "-1:2:10"],
            "Omega=-1 is out of range",
        ),
        (["bifurcation", "duffing", "--vary", "mu", "--range", "-5:-1:5"], "mu=-5 is out of range"),
        (["periodic", "duffing", "--vary", "mu", "--range", "-5:-1:5"], "mu=-5 is out of range"),
        (["simulate", "trbp", "--t-end", "1", "--method", "rk4", "--out", "x.csv"], "--method rk4 needs a step"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args: list[str], message: str, tmp_path: Path) -> None:
    """Each: exit code 2, one line on stderr naming the bad value, no traceback, nothing written."""
    done = _run(args, tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in done.stderr, done.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("t_end", ["0.05", "1e-300"])
def test_a_record_shorter_than_a_display_frame_is_written(t_end: str, tmp_path: Path) -> None:
    """A run too short for a spring or trail frame still writes two readable files (exit 0)."""
    done = _run(["record", "duffing", "--t-end", t_end, "--out", str(tmp_path / "r")], tmp_path)
    assert done.returncode == 0, done.stderr
    for suffix in (".rrd", ".mcap"):
        assert len(pendviz.replay.load(tmp_path / f"r{suffix}")) >= 1


def test_a_run_that_fails_at_once_is_recorded_up_to_there(tmp_path: Path) -> None:
    """trbp with f1 = 1e308 fails at its first step: one line, exit 1, readable files."""
    done = _run(["record", "trbp", "--set", "f1=1e308", "--t-end", "5", "--out", str(tmp_path / "r")], tmp_path)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    for suffix in (".rrd", ".mcap"):
        assert len(pendviz.replay.load(tmp_path / f"r{suffix}")) >= 1


def test_a_free_port_in_time_wait_is_not_in_use() -> None:
    """The port probe binds with SO_REUSEADDR, as the server does: a port whose server just closed
    (a connection left in TIME-WAIT) is free at once."""
    import socket

    from pendviz.viewer import check_port

    server = socket.socket()
    server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    server.bind(("127.0.0.1", 0))
    server.listen()
    port = server.getsockname()[1]
    client = socket.create_connection(("127.0.0.1", port))
    conn, _ = server.accept()
    conn.close()  # the server side closes first: its end of the connection goes to TIME-WAIT
    client.close()
    server.close()
    check_port("127.0.0.1", port)


@pytest.mark.parametrize(
    "args, message",
    [
        (["simulate", "duffing", "--dt", "1e-9", "--t-end", "1", "--out", "y.csv"], "over the budget of 20,000,000"),
        (["record", "duffing", "--fps", "1e9", "--t-end", "10"], "over the budget of 20,000,000"),
        (["frequency-response", "duffing", "--vary", "Omega", "--range", "0.9:1.1:1000000000"], "over the budget"),
        (["bifurcation", "duffing", "--vary", "F", "--range", "1:2:1000000000"], "over the budget"),
    ],
)
def test_sizes_over_their_budget_are_refused_before_allocating(args: list[str], message: str, tmp_path: Path) -> None:
    """Sample counts and sweep sizes are checked against a stated budget before any memory is
    taken: one line naming the budget and how to raise it, exit 2, within seconds."""
    done = _run(args, tmp_path, timeout=30)
    assert done.returncode == 2 and message in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_a_curve_cut_at_its_point_budget_says_so() -> None:
    """A branch that reaches its continuation budget is cut with a warning in the curve (and so in
    the JSON and the CLI's output), not silently: here a budget of 50 steps on a 400-point range."""
    from pendviz.asymptotics import asymptotic
    from pendviz.steady import _continuation, frequency_response

    res = asymptotic(pendviz.load_model("duffing", alpha=0.1, mu=0.01, F=0.02), resonances=["Omega ≈ ω[x]"])
    original = _continuation.continue_branch

    def short(*args, **kw):  # type: ignore[no-untyped-def]
        kw["max_points"] = 50
        return original(*args, **kw)

    import pendviz.steady._response as response

    response.continue_branch = short
    try:
        curve = frequency_response(res, "Omega", (0.95, 1.08), points=400)
    finally:
        response.continue_branch = original
    assert curve.warnings and "cut there" in curve.warnings[0]
    assert curve.to_dict()["warnings"] == curve.warnings


def test_a_failed_record_destroys_no_older_recording(tmp_path: Path) -> None:
    """Recordings are written as STEM.partial.* and renamed when closed: bad input leaves the older
    files of the same name byte for byte, and a new complete run replaces them."""
    from pendviz.record import record

    stem = tmp_path / "rec"
    assert record(pendviz.load_model("duffing"), t_end=3.0, out=stem).status == 0
    older = {s: (tmp_path / f"rec{s}").read_bytes() for s in (".rrd", ".mcap", ".layout.json")}
    done = _run(["record", "duffing", "--t-end", "3", "--set", "mu=-1", "--out", str(stem)], tmp_path)
    assert done.returncode == 2
    assert {s: (tmp_path / f"rec{s}").read_bytes() for s in (".rrd", ".mcap", ".layout.json")} == older
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rec.layout.json", "rec.mcap", "rec.rrd"]
    done = _run(["record", "duffing", "--t-end", "4", "--out", str(stem)], tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert done.returncode == 0 and names == ["rec.layout.json", "rec.mcap", "rec.rrd"]
    assert abs(pendviz.replay.load(tmp_path / "rec.mcap").t[-1] - 4.0) < 1e-9  # the new run replaced the old


@pytest.mark.parametrize("method", ["Radau", "LSODA"])
def test_an_implicit_solver_that_cannot_start_is_a_failed_run(method: str, tmp_path: Path) -> None:
    """An implicit solver on a state whose Jacobian overflows (Radau refuses to start, LSODA
    diverges at once): a failed run (exit 1, one line), what was computed written, no traceback."""
    args = ["simulate", "duffing", "--ic", "x=1e200", "--t-end", "1", "--method", method, "--out", "r.csv"]
    done = _run(args, tmp_path, timeout=60)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    line = done.stderr.strip()
    assert len(line.splitlines()) == 1 and ("solver failed at t = 0" in line or "diverged" in line)
    assert (tmp_path / "r.csv").exists()


@pytest.mark.parametrize("ic", ["x=1e200", "x=1e10"])
def test_a_state_that_overflows_ends_at_once(ic: str, tmp_path: Path) -> None:
    """An initial state beyond the divergence bound, or one whose derivatives overflow (a NaN step
    size in the compiled DOP853 used to loop for ever): a diverged run, exit 1, one line, at once."""
    import time

    start = time.monotonic()
    done = _run(["simulate", "duffing", "--ic", ic, "--t-end", "1", "--out", "h.csv"], tmp_path, timeout=60)
    assert done.returncode == 1 and "diverged" in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert time.monotonic() - start < 30  # compile included
    assert (tmp_path / "h.csv").exists()


def test_a_run_that_fails_writes_beside_an_older_recording_and_keeps_it(tmp_path: Path) -> None:
    """A typo must not destroy the previous run: with a complete STEM.* there, a run out of steps
    (exit 1) writes STEM.failed.* beside it, one line names both, the older files stay byte for
    byte; an initial state out of bounds (diverged at t = 0) writes nothing at all, in one line
    without a traceback (the layout's camera once overflowed to a JSON error)."""
    from pendviz.record import record

    stem = tmp_path / "S"
    assert record(pendviz.load_model("trbp"), t_end=2.0, out=stem).status == 0
    names = ("S.rrd", "S.mcap", "S.layout.json")
    older = {n: (tmp_path / n).read_bytes() for n in names}
    done = _run(["record", "trbp", "--max-steps", "20", "--out", str(stem)], tmp_path)
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "S.failed.rrd" in done.stderr and "beside the older" in done.stderr, done.stderr
    assert {n: (tmp_path / n).read_bytes() for n in names} == older
    assert pendviz.replay.load(tmp_path / "S.failed.mcap").t[-1] > 0
    for ic in ("psi1=1e20", "psi1=1e200"):
        done = _run(["record", "trbp", "--ic", ic, "--out", str(stem)], tmp_path)
        assert done.returncode == 1 and done.stderr.count("\n") == 1, done.stderr
        assert "diverged" in done.stderr and "at t = 0" in done.stderr and "Traceback" not in done.stderr
        assert {n: (tmp_path / n).read_bytes() for n in names} == older
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [*names, "S.failed.rrd", "S.failed.mcap", "S.failed.layout.json"]
    )
    done = _run(["record", "trbp", "--t-end", "1", "--out", str(stem)], tmp_path)  # complete: replaces
    assert done.returncode == 0 and (tmp_path / "S.rrd").read_bytes() != older["S.rrd"]
