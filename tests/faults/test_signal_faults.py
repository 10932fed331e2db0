"""Signals at random moments: whatever instant SIGINT, SIGTERM or SIGKILL reaches `record` or
`simulate`, what is on disk is readable and what the command reports is what its files hold."""

from __future__ import annotations

import json
import os
import random
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import pendviz

SEED = 20261217
DELAYS = random.Random(SEED).sample([x / 10 for x in range(5, 60)], 3)
"""Three moments (seconds after start, the start-up included) drawn once from a fixed seed, so a
failure can be replayed."""


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "RERUN_ANALYTICS": "0"}
    return subprocess.Popen(
        [sys.executable, "-m", "pendviz", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


@pytest.mark.parametrize("delay", DELAYS)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_record_signalled_at_a_random_moment(tmp_path: Path, sig: signal.Signals, delay: float) -> None:
    """SIGINT/SIGTERM: exit 130/143 with one line (or 0 had the run ended), both files complete and
    holding exactly the samples reported. SIGKILL: only partial files, each recovered (or none
    yet, if it came before the first piece)."""
    p = _start(["record", "duffing", "--t-end", "20000", "--out", "r"], tmp_path)
    time.sleep(delay)
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    names = sorted(f.name for f in tmp_path.iterdir())
    if sig == signal.SIGKILL:
        assert set(names) <= {"r.partial.rrd", "r.partial.mcap"}, names
        for name in names:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    pendviz.replay.load(tmp_path / name)
                except pendviz.replay.ReplayError as e:  # killed before its first flush: says so, one line
                    assert str(tmp_path / name) in str(e)
        return
    if not names:  # the signal came before the first sample (the interpreter starting, the files opening)
        assert p.returncode in (-sig, 128 + sig, 130) and "Traceback" not in err, err
        return
    assert p.returncode in (0, 128 + sig) or (sig == signal.SIGINT and p.returncode == 130), (p.returncode, err)
    # both files, or (stopped while the sinks opened) the one that was opened; never a partial one;
    # the MCAP's Foxglove layout beside it once it has a sample
    assert set(names) <= {"r.mcap", "r.rrd", "r.layout.json"}, names
    if "r.layout.json" in names:
        assert "r.mcap" in names and json.loads((tmp_path / "r.layout.json").read_text())["version"] == 1
    names = [n for n in names if n != "r.layout.json"]
    if p.returncode:
        assert len(err.strip().splitlines()) == 1 and "interrupted" in err and "Traceback" not in err, err
    found = re.search(r"(\d+) samples, t = ", out)
    reported = int(found.group(1)) if found else -1
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # complete files
        runs = [pendviz.replay.load(tmp_path / n) for n in names]
    assert all(len(r) == reported for r in runs), (reported, [len(r) for r in runs], out)


def _interpreter_start() -> float:
    """Seconds the interpreter takes to start before any program code (site and the .pth files),
    the longest of three starts just now: a loaded machine stretches it past 0.15 s."""
    starts = []
    for _ in range(3):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        starts.append(time.perf_counter() - t0)
    return max(starts)


@pytest.mark.parametrize("delay", [0.15, 0.3, 0.6])
def test_ctrl_c_while_the_command_line_starts_is_one_line(tmp_path: Path, delay: float) -> None:
    """Ctrl-C during the imports or while typer builds the command: exit 130 (or the signal itself,
    before Python's handler exists) and one line, no traceback, no file. pendviz's first lines
    import nothing but sys and types, so its handler is in place a few ms after the interpreter's
    own start (site), which no program can guard: the signal comes ``delay`` after that start as
    measured just before (at 0.15 s flat, a clean-clone CI run on a loaded machine interrupted site
    itself: "Fatal Python error: init_import_site"). On a quick machine the run may have begun by
    0.6 s: then the line says where it stopped, and either the recordings hold what it computed or
    (stopped as it began) none was written."""
    start = _interpreter_start()
    p = _start(["record", "duffing", "--t-end", "20000", "--out", "r"], tmp_path)
    time.sleep(start + delay)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode in (130, -signal.SIGINT), (p.returncode, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 1, err
    written = [f for f in tmp_path.iterdir() if f.name.startswith("r.")]
    if "the files hold everything computed so far" in err:  # the run had begun and written
        assert all(len(pendviz.replay.load(tmp_path / f"r{suffix}")) >= 1 for suffix in (".rrd", ".mcap")), err
    else:  # before the run, or as it began ("interrupted at t = 0 …; no file written, older ones kept")
        assert not written, (err, written)


def test_simulate_terminated_writes_what_it_computed(tmp_path: Path) -> None:
    """SIGTERM (a job scheduler's stop) ends `simulate` like Ctrl-C: exit 143, one line, the
    samples so far in the output file, up to where it says it stopped (it used to die writing
    nothing). The model is derived first, so that the signal comes during the run (on an empty
    cache it could come while it derives; while numba compiles, the run may still be at t = 0)."""
    pendviz.load_model("duffing")
    p = _start(["simulate", "duffing", "--t-end", "1e7", "--dt", "1e5", "--out", "r.csv"], tmp_path)
    time.sleep(6.0)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 143 and len(err.strip().splitlines()) == 1 and "interrupted at t = " in err, err
    stopped = float(re.search(r"interrupted at t = (\S+?);", err).group(1))  # type: ignore[union-attr]
    rows = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(rows) >= 1 and rows[0, 0] == 0.0 and rows[-1, 0] <= stopped * (1 + 1e-12)


def test_simulate_terminated_while_its_model_loads_is_one_line(tmp_path: Path) -> None:
    """SIGTERM while the model is still loading (here a model file whose import takes 20 s; on an
    empty cache, the derivation): exit 143 and one line saying nothing was written; it was
    "interrupted (Ctrl-C)" and exit 130, or the default SIGTERM death while the model loaded."""
    (tmp_path / "slow.py").write_text("import time\ntime.sleep(20)\nfrom pendviz.models.duffing import DEFINITION\n")
    p = _start(["simulate", "slow.py", "--t-end", "10", "--out", "r.csv"], tmp_path)
    time.sleep(4.0)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 143 and len(err.strip().splitlines()) == 1, (p.returncode, err)
    assert "interrupted before the first sample; nothing written" in err and "Traceback" not in err
    assert not (tmp_path / "r.csv").exists()


def test_a_parameter_that_overflows_the_first_step_ends_at_once(tmp_path: Path) -> None:
    """trbp with B1 = 1e308 (over 10 minutes at 100 % CPU before): a failed run at t = 0, exit 1,
    one line, the initial state written."""
    start = time.monotonic()
    args = [sys.executable, "-m", "pendviz", "simulate", "trbp", "--set", "B1=1e308", "--t-end", "1", "--out", "a.csv"]
    done = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1 and "t = 0" in done.stderr
    assert time.monotonic() - start < 30 and (tmp_path / "a.csv").exists()


def test_view_says_when_it_plays_a_recovered_file(tmp_path: Path) -> None:
    """`view` of a damaged recording (cut mid-file) says it is damaged and how much it recovered
    before serving it."""
    from pendviz.record import record

    record(pendviz.load_model("duffing"), t_end=60.0, out=tmp_path / "whole")
    data = (tmp_path / "whole.mcap").read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    p = _start(["view", str(tmp_path / "cut.mcap"), "--port", "0"], tmp_path)
    try:
        deadline = time.time() + 120
        lines: list[str] = []
        while time.time() < deadline and not any("viewer at" in line for line in lines):
            lines.append(p.stdout.readline())  # type: ignore[union-attr]
    finally:
        p.terminate()
        _, err = p.communicate(timeout=30)
    assert "is damaged" in err and "samples recovered" in err, err


def test_an_enormous_rerun_in_the_viewer_is_shortened_not_allocated(tmp_path: Path) -> None:
    """omega0 = 1e-12 (the default run would be 1.9e14 time units: 40 PiB of samples) is shortened
    to the viewer's budget at once, and the page says so."""
    from pendviz.viewer import Viewer
    from pendviz.viewer._app import FPS, MAX_RUN_SAMPLES

    logs: list[str] = []
    v = Viewer(pendviz.load_model("duffing"), port=0, log=logs.append)
    try:
        v.rerun({"omega0": 1e-12})
        assert v.timeline is not None and v.timeline.t_end == pytest.approx(MAX_RUN_SAMPLES / FPS)
        assert any("run shortened from t_end = 1.885e+14" in line for line in logs)
    finally:
        v.stop()


def test_an_interrupt_while_the_files_open_keeps_the_older_files(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Ctrl-C after the .rrd opened and before the .mcap did (a traceback and exit 1 once: the
    missing partial file could not be renamed): the run is interrupted with no sample computed, so
    nothing is published (an empty .rrd, which no reader can load, once replaced an older one),
    no partial file is left and an older .mcap of the name is kept."""
    from pendviz.record import record
    from pendviz.sinks import McapSink

    (tmp_path / "r.mcap").write_bytes(b"older")

    def interrupted(self, spec, info):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt

    monkeypatch.setattr(McapSink, "begin", interrupted)
    result = record(pendviz.load_model("duffing"), t_end=5.0, out=tmp_path / "r")
    assert result.status == pendviz.solve.INTERRUPTED and result.paths == () and result.samples == 0
    assert (tmp_path / "r.mcap").read_bytes() == b"older"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.mcap"]


def test_ctrl_c_while_a_large_csv_is_written_stops_within_a_second(tmp_path: Path) -> None:
    """`simulate --t-end 1e5 --dt 0.01` (10⁷ rows): Ctrl-C once the file is being written stops the
    writer within 1 s, exit 130; the line says how many rows the file holds, and it holds exactly
    those, whole (the header, then rows of three numbers each)."""
    import glob

    out = tmp_path / "big.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendviz", "simulate", "duffing", "--t-end", "1e5", "--dt", "0.01", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 240
    while not glob.glob(str(tmp_path / ".big.csv.*")):
        assert time.monotonic() < deadline and proc.poll() is None, "the writer never started"
        time.sleep(0.05)
    time.sleep(0.5)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - sent < 1.0
    assert proc.returncode == 130 and len(err.strip().splitlines()) == 1, err
    rows = int(re.search(r"holds the first ([\d,]+) of 10,000,001 rows", err).group(1).replace(",", ""))  # type: ignore[union-attr]
    lines = out.read_text().splitlines()
    assert lines[0] == "t,x,x_dot" and len(lines) == rows + 1 and 0 < rows < 10_000_001
    assert all(len(line.split(",")) == 3 for line in lines[-5:])


def test_ctrl_c_inside_importlibs_lock_callback_is_not_lost() -> None:
    """A KeyboardInterrupt raised in importlib's module-lock callback (a weakref callback) would be
    "Exception ignored" and the Ctrl-C lost (a clean-clone CI run exited 0 after one 0.15 s into
    start-up). The command line's handler defers it there: the interrupt still arrives, after the
    callback has returned. The callback is stood in for by a function of that name and file."""
    script = (
        "import _signal, time\n"
        "from pendviz.cli import _interrupt\n"
        "_signal.signal(_signal.SIGINT, _interrupt)\n"
        "namespace = {'raise_signal': _signal.raise_signal}\n"
        "exec(compile('def cb():\\n    raise_signal(2)\\n    return 1\\n', '<frozen importlib._bootstrap>', 'exec'), namespace)\n"
        "assert namespace['cb']() == 1\n"  # the callback ran to its end: nothing raised inside it
        "try:\n"
        "    time.sleep(1.0)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after the callback')\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0 and done.stdout.strip() == "interrupted after the callback", done


def test_ctrl_c_wrapped_in_another_error_while_the_command_line_starts_is_one_line() -> None:
    """Python turns a KeyboardInterrupt raised in a class's ``__set_name__`` (a cached_property
    while ``ipaddress`` imports) into a RuntimeError caused by it: a clean-clone CI run ended in that
    traceback with exit 1 after a Ctrl-C 0.15 s into start-up. Such an error is the interrupt: exit
    130 and the one line. The import is stood in for by a class whose ``__set_name__`` is interrupted."""
    script = (
        "import sys, types\n"
        "module = types.ModuleType('pendviz.cli._app')\n"
        "def app(obj=None):\n"
        "    class Hook:\n"
        "        def __set_name__(self, owner, name):\n"
        "            raise KeyboardInterrupt\n"
        "    class Owner:\n"
        "        hook = Hook()\n"
        "module.app = app\n"
        "sys.modules['pendviz.cli._app'] = module\n"
        "sys.argv = ['pendviz', 'show', 'duffing']\n"
        "from pendviz.cli import main\n"
        "main()\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == 130, done
    assert done.stderr.count("\n") == 1 and "interrupted (Ctrl-C) before the command started" in done.stderr, (
        done.stderr
    )
