"""Ctrl-C stops a sweep within a second, whether it reaches the whole process group (a terminal) or
only the command (kill -INT PID; the command passes it on to its workers), on worker processes or
in the command itself: what was computed is written, the output says it was interrupted, exit 130."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

FREQUENCY_RESPONSE = [
    "frequency-response", "duffing", "--set", "alpha=0.1", "--set", "mu=0.01", "--set", "F=0.02",
    "-r", "Omega ≈ ω[x]", "--vary", "Omega", "--range", "0.95:1.08:4000", "--numerical", "--transient", "300",
]  # fmt: skip
BIFURCATION = [
    "bifurcation", "duffing", "--set", "omega0=0.001", "--set", "alpha=1", "--set", "mu=0.025",
    "--vary", "F", "--range", "4:9:4000",
]  # fmt: skip


def _interrupted(
    args: list[str], cwd: Path, whole_group: bool, started: str
) -> tuple[subprocess.CompletedProcess, float]:
    """Run the command, wait until its progress bar `started` is drawn (compiled and seeded, however
    slow the host) and then a few seconds more (the workers sweeping), and interrupt it."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendviz", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a shell job
        env={**os.environ, "TTY_INTERACTIVE": "1", "TTY_COMPATIBLE": "1"},  # rich draws its bars to the pipes
    )
    assert proc.stdout is not None and proc.stderr is not None
    out: list[str] = []
    err: list[str] = []
    drawn = threading.Event()

    def read(stream, into: list[str], watch: bool) -> None:  # type: ignore[no-untyped-def]
        for line in iter(lambda: stream.read(256), ""):
            into.append(line)
            if watch and started in "".join(into[-2:]):
                drawn.set()

    readers = [
        threading.Thread(target=read, args=(proc.stdout, out, False), daemon=True),
        threading.Thread(target=read, args=(proc.stderr, err, True), daemon=True),  # the bars are on stderr
    ]
    for reader in readers:
        reader.start()
    assert drawn.wait(timeout=120), f"no {started!r} progress within 120 s"
    time.sleep(6.0)  # workers started and sweeping
    sent = time.monotonic()
    if whole_group:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)  # not communicate(): it would read the pipes too, and close them under the readers
    took = time.monotonic() - sent
    for reader in readers:
        reader.join(timeout=10)
    return subprocess.CompletedProcess(args, proc.returncode, "".join(out), "".join(err)), took


@pytest.mark.parametrize("whole_group", [True, False], ids=["terminal", "kill-pid"])
def test_an_interrupted_numerical_sweep_writes_what_it_swept(tmp_path: Path, whole_group: bool) -> None:
    """Up- and down-sweeps on two worker processes: each hands back the values it swept, the JSON
    holds them, the warnings say how many, exit 130 within a second."""
    done, took = _interrupted([*FREQUENCY_RESPONSE, "--json", "f.json"], tmp_path, whole_group, "sweeps")
    assert done.returncode == 130 and "Traceback" not in done.stderr, done.stderr
    assert took < 1.5, took
    assert done.stderr.strip().endswith("pendviz: error: interrupted (Ctrl-C); wrote what was computed")
    doc = json.loads((tmp_path / "f.json").read_text())
    for sweep in doc["numerical"].values():
        swept = len(sweep["values"])
        assert 0 < swept < 4000 and any(f"after {swept} of 4000 values" in w for w in sweep["warnings"])


@pytest.mark.parametrize(("whole_group", "workers"), [(True, "2"), (False, "2"), (True, "1")])
def test_an_interrupted_bifurcation_writes_the_values_computed(tmp_path: Path, whole_group: bool, workers: str) -> None:
    """Values on worker processes or one by one in the command: the JSON holds the values computed
    (the others empty) and one warning says how many."""
    args = [*BIFURCATION, "--workers", workers, "--json", "b.json"]
    done, took = _interrupted(args, tmp_path, whole_group, "bifurcation")
    assert done.returncode == 130 and "Traceback" not in done.stderr, done.stderr
    assert took < 1.5, took
    doc = json.loads((tmp_path / "b.json").read_text())
    computed = sum(bool(p) for p in doc["points"])
    assert 0 < computed < 4000
    assert any(w.startswith("interrupted (Ctrl-C):") and "of 4000 values computed" in w for w in doc["warnings"])
