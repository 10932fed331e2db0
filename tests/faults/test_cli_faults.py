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
