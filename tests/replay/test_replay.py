"""``pendviz.replay``: recordings read back with the real readers give the run back bit for bit;
a corrupt or foreign file is one line and exit code 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pendviz
from tests.conftest import SHORT


@pytest.mark.parametrize("fmt", ["rrd", "mcap"])
def test_round_trip_is_bit_exact(recorded: dict[str, Path], model_id: str, fmt: str) -> None:
    """replay.load gives back simulate's t (to the ns), y and q' bit for bit, from both formats."""
    m = pendviz.load_model(model_id)
    ref = pendviz.simulate(m, t_end=SHORT[model_id], dt=1 / 30)
    back = pendviz.replay.load(recorded[model_id].with_suffix("." + fmt))
    assert back.model_id == model_id and back.parameters == m.parameters and back.names == m.state_names
    np.testing.assert_array_equal(back.y, ref.y)
    np.testing.assert_array_equal(back.q, ref.q)
    np.testing.assert_array_equal(back.qd, ref.qd)
    np.testing.assert_array_equal(back.extra["time_ns"], np.rint(ref.t * 1e9).astype(np.int64))
    assert np.max(np.abs(back.t - ref.t)) < 1e-9
    pivot = np.array(
        [
            m.point_positions(t, q)["pivot" if "pivot" in m.metadata["points"] else "origin"]
            for t, q in zip(ref.t, ref.q)
        ]
    )
    np.testing.assert_allclose(back.extra["pivot"][:, 0], pivot[:, 0], atol=1e-15)
    np.testing.assert_allclose(back.extra["pivot"][:, 2], -pivot[:, 1], atol=1e-15)


@pytest.mark.parametrize("content", [b"", b"garbage that is not a recording", b"\x89MCAP0\r\n\x01\x02"])
@pytest.mark.parametrize("suffix", [".rrd", ".mcap"])
def test_replay_of_a_corrupt_or_foreign_file(tmp_path: Path, content: bytes, suffix: str) -> None:
    bad = tmp_path / ("bad" + suffix)
    bad.write_bytes(content)
    out = subprocess.run([sys.executable, "-m", "pendviz", "replay", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert str(bad) in out.stderr


def test_contents_counts_what_each_format_holds(recorded: dict[str, Path]) -> None:
    """replay.contents names the entities (.rrd) and topics (.mcap) of a recording with their row
    counts: the state series of every sample in the .rrd, a /state message per sample in the .mcap."""
    run = pendviz.replay.load(recorded["duffing"].with_suffix(".mcap"))
    mcap = pendviz.replay.contents(recorded["duffing"].with_suffix(".mcap"))
    rrd = pendviz.replay.contents(recorded["duffing"].with_suffix(".rrd"))
    assert mcap["/state"] == len(run) and mcap["/tf"] == len(run)
    assert any(k.startswith("/plots/x") or k.startswith("plots/x") for k in rrd)


def test_contents_refuses_what_is_no_recording(tmp_path: Path) -> None:
    """A missing file, a folder and an unknown suffix are ReplayErrors naming the path."""
    for bad in (tmp_path / "missing.mcap", tmp_path, tmp_path / "x.txt"):
        if bad.suffix == ".txt":
            bad.write_text("x")
        with pytest.raises(pendviz.replay.ReplayError, match=str(bad.name) or str(bad)):
            pendviz.replay.contents(bad)


def test_an_rrd_cut_inside_a_message_is_recovered_up_to_it(tmp_path: Path) -> None:
    """A writer killed while writing a message leaves its last message cut short, which Rerun's
    reader refuses whole: replay recovers every complete message before it, says so, and the
    states are the simulation's, bit for bit."""
    from rerun.chunk import RrdReader

    from pendviz.record import record

    model = pendviz.load_model("triple-pendulum")
    record(model, t_end=60.0, out=tmp_path / "full", fps=30.0, mcap=False)
    data = (tmp_path / "full.rrd").read_bytes()
    cut = tmp_path / "cut.rrd"
    for end in range(len(data) * 2 // 3, len(data), 997):  # a cut inside a message's payload
        cut.write_bytes(data[:end])
        try:
            list(RrdReader(str(cut)).stream())
        except Exception as e:
            if "exceeds file size" in str(e):
                break
    else:
        pytest.fail("no cut inside a message found")
    with pytest.warns(UserWarning, match="recovered"):
        run = pendviz.replay.load(cut)
    ref = pendviz.simulate(model, t_end=60.0, dt=1 / 30)
    assert run.extra["recovered"] and 100 < len(run) <= len(ref)
    np.testing.assert_array_equal(run.y, ref.y[: len(run)])
    out = subprocess.run([sys.executable, "-m", "pendviz", "replay", str(cut)], capture_output=True, text=True)
    assert out.returncode == 0 and "recovered" in out.stdout, out.stderr


def test_the_column_reader_matches_the_mcap_library_s_decoding(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The .mcap reader that splits chunks itself and reads /state as columns gives the arrays the
    mcap library's message-by-message protobuf decoding gives (the recovery path), bit for bit:
    states, rates, times, the moving pivot and an asymptotic overlay; contents() counts the same."""
    import pendviz.replay._mcap as reader
    from pendviz.record import record

    model = pendviz.load_model("elastic-pendulum")
    record(model, t_end=20.0, out=tmp_path / "e", rrd=False, overlay=True)
    record(pendviz.load_model("triple-pendulum"), t_end=5.0, out=tmp_path / "p", rrd=False)
    for stem in ("e", "p"):
        path = tmp_path / f"{stem}.mcap"
        fast, counts = pendviz.replay.load(path), pendviz.replay.contents(path)
        with monkeypatch.context() as m:
            m.setattr(reader, "summary", lambda p: None)  # as for a file without a summary
            slow, slow_counts = pendviz.replay.load(path), reader.read_mcap(path)[3]
        assert counts == slow_counts
        for name in ("t", "y", "qd"):
            np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name))
        for key in ("time_ns", "pivot"):
            np.testing.assert_array_equal(fast.extra[key], slow.extra[key])
        assert np.ptp(fast.extra["pivot"][:, 0]) > 0 or stem == "e"  # the pivot on a circle moves
        if stem == "e":
            np.testing.assert_array_equal(fast.extra["overlay"]["q"], slow.extra["overlay"]["q"])
            np.testing.assert_array_equal(fast.extra["overlay"]["amplitudes"], slow.extra["overlay"]["amplitudes"])
