"""The Rerun sink in a process of its own (what `pendviz record` uses): it starts before numpy
is imported, writes what the sink in this process writes, and a writer that dies fails the run
with one line, keeping the older recording."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.cli import _writes_rrd
from pendviz.record import record
from pendviz.scene import build_scene
from pendviz.sinks import ProcessSink, RerunSink, RunInfo, WriteFailed, prestart_rerun, rerun_sink
from pendviz.solve import FAILED
from tests.components import rerun_cli


def test_the_writer_starts_before_numpy_is_imported() -> None:
    """Its imports overlap the command's: starting it loads neither numpy nor rerun here."""
    code = (
        "import sys\nfrom pendviz.sinks import prestart_rerun, rerun_sink\nprestart_rerun()\n"
        "print('numpy' in sys.modules, 'rerun' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize(
    ("argv", "prestarts"),
    [
        (["record", "trbp"], True),
        (["record", "duffing", "--t-end", "5", "--no-mcap"], True),
        (["record", "trbp", "--no-rrd"], False),
        (["record", "--help"], False),
        (["simulate", "trbp"], False),
        ([], False),
    ],
)
def test_only_a_record_that_writes_an_rrd_starts_the_writer(argv: list[str], prestarts: bool) -> None:
    assert _writes_rrd(argv) is prestarts


def test_the_writer_process_writes_what_this_process_writes(tmp_path: Path) -> None:
    """The same run through both sinks: the same samples, energy and properties, each file
    verified by `rerun rrd verify`, read without a warning (closed with its footer)."""
    model = pendviz.load_model("trbp")
    here = record(model, t_end=20.0, out=tmp_path / "here", mcap=False)
    there = record(model, t_end=20.0, out=tmp_path / "there", mcap=False, writer=prestart_rerun())
    assert here.status == there.status == 0 and here.samples == there.samples
    runs = []
    for result in (here, there):
        (path,) = result.paths
        assert subprocess.run([rerun_cli(), "rrd", "verify", str(path)], capture_output=True).returncode == 0
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            runs.append(pendviz.replay.load(path))
    np.testing.assert_array_equal(runs[0].t, runs[1].t)
    np.testing.assert_array_equal(runs[0].y, runs[1].y)
    assert runs[0].parameters == runs[1].parameters


def test_rerun_sink_runs_in_the_writer_it_is_given(tmp_path: Path) -> None:
    """The started writer is handed to the sink explicitly; a sink given none runs here."""
    first = rerun_sink(tmp_path / "a.rrd", prestart_rerun())
    second = rerun_sink(tmp_path / "b.rrd")
    assert isinstance(first, ProcessSink) and isinstance(second, RerunSink)
    first.close()  # never begun: no file
    assert not (tmp_path / "a.rrd").exists()


def test_a_writer_that_dies_fails_the_run_and_keeps_the_older_recording(tmp_path: Path) -> None:
    model = pendviz.load_model("duffing")
    older = record(model, t_end=2.0, out=tmp_path / "r", mcap=False)
    before = older.paths[0].read_bytes()
    writer = prestart_rerun()
    assert writer is not None
    os.kill(writer._proc.pid, 9)
    writer._proc.wait(timeout=60)
    result = record(model, t_end=50.0, out=tmp_path / "r", mcap=False, writer=writer)
    assert result.status == FAILED
    assert "Rerun writer process" in result.message and "\n" not in result.message
    assert result.paths == () and "no file holds the run" in result.message  # the dead writer made none
    assert older.paths[0].read_bytes() == before


def _run_info(model: pendviz.Model) -> RunInfo:
    return RunInfo(
        model.id, model.title, dict(model.parameters), model.state_names, model.coordinates, (),
        tuple(float(v) for v in model.default_initial_state()), {}, model.time_unit, "test",
    )  # fmt: skip


def test_a_writer_that_cannot_create_its_file_says_why(tmp_path: Path) -> None:
    """The operating system's reason, from the writer process, in one line at close."""
    model = pendviz.load_model("duffing")
    sink = rerun_sink(tmp_path / "gone" / "x.rrd", prestart_rerun())
    sink.begin(build_scene(model, t_end=1.0), _run_info(model))
    with pytest.raises(WriteFailed, match="No such file or directory") as failed:
        sink.close()
    assert "\n" not in str(failed.value)


def test_a_writer_that_crashes_reports_its_last_error_line(tmp_path: Path) -> None:
    """A writer that dies of an exception: its exit code and the exception's line, not silence."""
    writer = prestart_rerun()
    assert writer is not None
    sink = rerun_sink(tmp_path / "x.rrd", writer)
    writer.send("no_such_call")
    with pytest.raises(WriteFailed, match="exit code 1: AttributeError: .*no_such_call"):
        sink.close()


def test_sync_returns_once_the_file_holds_every_sample_sent(tmp_path: Path) -> None:
    """What the room check before each piece relies on: the writer process lags (it is still
    importing rerun when the first pieces arrive), and after `sync` the .rrd on disk holds every
    sample sent so far — read back, before the file is closed, as a recovered file."""
    from pendviz.record._pump import Pump

    model = pendviz.load_model("duffing")
    spec = build_scene(model, t_end=10.0)
    sink = rerun_sink(tmp_path / "x.rrd", prestart_rerun())
    assert isinstance(sink, ProcessSink)
    sink.begin(spec, _run_info(model))
    t = np.linspace(0.0, 10.0, 301)
    y = np.column_stack([np.cos(t), -np.sin(t)])
    Pump(model, spec).arrays(t, y, [sink], size=100)
    sink.sync()
    with pytest.warns(UserWarning, match="recovered"):
        run = pendviz.replay.load(tmp_path / "x.rrd")
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-9)  # stored as whole nanoseconds
    sink.close()
    assert len(pendviz.replay.load(tmp_path / "x.rrd")) == len(t)


@pytest.mark.parametrize("model_id", ["series-springs", "duffing"])
def test_a_rerun_files_growth_stays_under_its_sinks_lag_bound(model_id: str, tmp_path: Path) -> None:
    """The room check skips syncing while the room left exceeds the reserve and the sinks' bound
    on what they have not written yet: that bound must hold. Coils (series-springs: two springs)
    and scalars with their two time columns each (duffing, the largest ratio measured) are the
    extremes; the file's growth over the pieces stays under the bound."""
    from pendviz.record._pump import Pump

    model = pendviz.load_model(model_id)
    spec = build_scene(model, t_end=30.0)
    sink = RerunSink(tmp_path / "x.rrd")
    sink.begin(spec, _run_info(model))
    sink.sync()
    start = (tmp_path / "x.rrd").stat().st_size
    t = np.linspace(0.0, 30.0, 901)
    y = np.tile(model.default_initial_state(), (t.size, 1)) + 0.1 * np.sin(t)[:, None]
    Pump(model, spec).arrays(t, y, [sink], size=300)
    bound = sink.unsynced()
    sink.sync()
    grown = (tmp_path / "x.rrd").stat().st_size - start
    assert 0 < grown < bound and sink.unsynced() == 0
    sink.close()


def test_a_flush_that_never_ends_fails_once_the_file_stops_growing(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """rerun's flush can wait for ever after its file thread died (a full disk): the sink gives
    up when a timed flush ends with the file no larger than after the one before, and says so.
    (The hang itself is a race in rerun that cannot be staged; its timeout is, as rerun raises it.)"""
    from pendviz.sinks import _rerun

    model = pendviz.load_model("duffing")
    sink = RerunSink(tmp_path / "x.rrd")
    sink.begin(build_scene(model, t_end=1.0), _run_info(model))
    monkeypatch.setattr(_rerun, "FLUSH_STALL", 0.05)
    calls = []

    def never(timeout_sec: float) -> None:
        calls.append(timeout_sec)
        raise RuntimeError("Flush timed out - not all log messages were sent")

    monkeypatch.setattr(sink._rec, "flush", never)
    with pytest.raises(WriteFailed, match="wrote nothing for 0.05 s"):
        sink.sync()
    assert calls == [0.05, 0.05]


def test_ctrl_c_during_a_sync_leaves_close_its_own_answer(tmp_path: Path) -> None:
    """Ctrl-C while the room check waits for the writer (still importing rerun): the sync's late
    answer is passed over, and close gets the answer to close — the file verifies."""
    import signal
    import threading

    model = pendviz.load_model("duffing")
    sink = rerun_sink(tmp_path / "x.rrd", prestart_rerun())
    sink.begin(build_scene(model, t_end=1.0), _run_info(model))
    with pytest.raises(KeyboardInterrupt):
        threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        sink.sync()
        time.sleep(5)  # the sync answered first on a fast machine: the signal lands here
    sink.close()
    assert subprocess.run([rerun_cli(), "rrd", "verify", str(tmp_path / "x.rrd")], capture_output=True).returncode == 0
