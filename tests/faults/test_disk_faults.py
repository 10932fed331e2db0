"""A recording that runs out of room: one line and exit 1, never a flood of the writer libraries'
errors or a panic at exit, and files that stay readable — complete when the room is seen to run
out, recovered up to the failure when a write fails anyway."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import pendviz
from tests.components import require, rerun_cli


def _limited(limit: int):  # type: ignore[no-untyped-def]
    def apply() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


def _record(out: Path, cwd: Path, limit: int | None = None) -> subprocess.CompletedProcess:
    args = [sys.executable, "-m", "pendviz", "record", "trbp", "--t-end", "600", "--out", str(out)]
    return subprocess.run(
        args, capture_output=True, text=True, cwd=cwd, timeout=300, preexec_fn=_limited(limit) if limit else None
    )


def _complete(stem: Path) -> float:
    """Both files load without recovery and `rerun rrd verify` passes; returns the last time."""
    ends = []
    for suffix in (".rrd", ".mcap"):
        run = pendviz.replay.load(stem.with_suffix(suffix))
        assert not run.extra.get("recovered")
        ends.append(run.t[-1])
    assert subprocess.run([rerun_cli(), "rrd", "verify", str(stem.with_suffix(".rrd"))]).returncode == 0
    assert ends[0] == pytest.approx(ends[1], abs=1e-9)
    return ends[0]


def test_a_file_size_limit_stops_record_with_complete_files(tmp_path: Path) -> None:
    """Under `ulimit -f` of 12 MB (a 600 τ trbp run writes a 10 MB .rrd): the run stops while the
    files can still be completed, says so in one line naming the folder and the room, exit 1."""
    done = _record(tmp_path / "r", tmp_path, limit=12_000_000)
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "MiB left" in done.stderr and "stopped at t = " in done.stderr
    assert 10 < _complete(tmp_path / "r") < 600


@pytest.mark.parametrize("megabytes", [12, 16])
def test_a_full_tmpfs_stops_record_with_complete_files(megabytes: int, tmp_path: Path) -> None:
    """The same on a real file system that fills up: a tmpfs under the 15 MB the run needs. The
    Rerun writer process is still importing rerun while the first pieces are computed, so the
    .rrd's size on disk lags: the check must count that lag (before, 16 MB ran to the end by
    luck, and on 12 MB the .rrd's last write failed)."""
    mount = tmp_path / "small"
    mount.mkdir()
    mounted = (
        os.geteuid() == 0
        and subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={megabytes}m", "tmpfs", str(mount)]).returncode == 0
    )
    require("root to mount a 16 MB tmpfs", mounted)
    try:
        done = _record(mount / "r", tmp_path)
        assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert "MiB left" in done.stderr
        assert 10 < _complete(mount / "r") < 600
    finally:
        subprocess.run(["umount", str(mount)])


WRITE_FAILS = """
import pendviz, pendviz.record._record as r
r.guarded = lambda chunks, paths, settle: chunks  # as if the room ran out between two checks
res = r.record(pendviz.load_model("trbp"), t_end=600.0, out="{out}", rrd=False)
print(res.status, res.samples)
print(res.message)
"""


def test_a_write_that_fails_anyway_is_one_error_and_the_file_recovers(tmp_path: Path) -> None:
    """If a write fails all the same (another process filled the disk between two checks), the MCAP
    writer's error is reported once — not once per message (10 240 lines before) — the damaged
    file keeps its partial name beside any older recording, and replay recovers its chunks."""
    (tmp_path / "r.mcap").write_bytes(b"older")
    script = WRITE_FAILS.format(out=tmp_path / "r")
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, preexec_fn=_limited(3_000_000)
    )
    assert done.returncode == 0 and done.stderr.strip() == "", done.stderr
    status, samples = done.stdout.split("\n")[0].split()
    assert int(status) == pendviz.solve.FAILED and "cannot write" in done.stdout and "File too large" in done.stdout
    assert (tmp_path / "r.mcap").read_bytes() == b"older"
    with pytest.warns(UserWarning, match="recovered"):
        run = pendviz.replay.load(tmp_path / "r.partial.mcap")
    assert run.extra["recovered"] and 0 < len(run) <= int(samples)


RRD_WRITE_FAILS = """
import pendviz, pendviz.record._record as r
from pendviz.sinks import prestart_rerun
writer = prestart_rerun() if {process} else None
r.guarded = lambda chunks, paths, sinks: chunks  # as if the room ran out between two checks
res = r.record(pendviz.load_model("trbp"), t_end=600.0, out="{out}", mcap=False, writer=writer)
print(res.status, res.samples)
print(res.message)
"""


@pytest.mark.parametrize("process", [True, False], ids=["writer-process", "in-process"])
def test_an_rrd_write_that_fails_anyway_is_one_error_not_a_hang(process: bool, tmp_path: Path) -> None:
    """Rerun's file thread dies when a write fails, and a flush queued as it dies can wait for
    ever (seen: a writer process stuck in flush for minutes after its disk filled). Under a 3 MB
    file-size limit with the room check off, the run fails with one line naming the .rrd, in the
    writer process (the `pendviz record` path) and in this one, and keeps the older recording."""
    (tmp_path / "r.rrd").write_bytes(b"older")
    script = RRD_WRITE_FAILS.format(out=tmp_path / "r", process=process)
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, preexec_fn=_limited(3_000_000)
    )
    assert done.returncode == 0, done.stderr
    status, _ = done.stdout.split("\n")[0].split()
    message = done.stdout.split("\n")[1]
    assert int(status) == pendviz.solve.FAILED and f"cannot write {tmp_path / 'r.partial.rrd'}" in message
    assert "Traceback" not in done.stderr
    if process:  # rerun's own log lines stay in the writer's stderr (this process's has rerun's)
        assert done.stderr.strip() == ""
    assert (tmp_path / "r.rrd").read_bytes() == b"older"
    with pytest.warns(UserWarning, match="recovered"):
        run = pendviz.replay.load(tmp_path / "r.partial.rrd")
    assert 0 < len(run) < 18001
