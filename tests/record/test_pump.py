"""One pump feeds every output: ``record``'s sinks and the viewer's timeline receive the same
pieces, so what the viewer animates is what the files hold."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pendviz
from pendviz.record import Pump, record
from pendviz.scene import build_scene, compute_frames
from pendviz.sinks import McapSink, RerunSink, RunInfo
from pendviz.solve import integrate
from pendviz.viewer._timeline import Timeline, fill

T_END, DT = 4.0, 1 / 30


def _info(model: pendviz.Model) -> RunInfo:
    return RunInfo(
        model.id,
        model.title,
        dict(model.parameters),
        model.state_names,
        model.coordinates,
        tuple(e.name for e in model.excitations),
        tuple(model.default_initial_state()),
        {"method": "DOP853", "dt": DT, "t0": 0.0, "t_end": T_END},
        model.time_unit,
        pendviz.__version__,
    )


def test_the_same_pieces_reach_the_files_and_the_timeline(tmp_path: Path) -> None:
    """Pieces of one pump written to the Rerun and MCAP sinks and to a viewer timeline: the
    timeline holds those pieces' frames, and both files read back to its samples bit for bit."""
    model = pendviz.load_model("triple-pendulum")
    spec = build_scene(model, t_end=T_END)
    timeline = Timeline(model, spec, T_END, generation=1)
    sinks = [RerunSink(tmp_path / "p.rrd"), McapSink(tmp_path / "p.mcap"), timeline]
    for s in sinks:
        s.begin(spec, _info(model))
    pieces = []

    class Keep:
        def write(self, piece):  # noqa: ANN001, ANN202 - a sink that keeps what it gets
            pieces.append(piece)

    status, _ = Pump(model, spec).run(integrate(model, t_end=T_END, dt=DT, chunk_size=37), [*sinks, Keep()])
    for s in sinks:
        s.close()
    assert status == pendviz.solve.SUCCESS and len(pieces) > 3
    assert [id(f) for f in timeline.frames] == [id(p.frames) for p in pieces]
    t, y = np.concatenate(timeline.t), np.concatenate(timeline.y)
    for suffix in (".rrd", ".mcap"):
        back = pendviz.replay.load(tmp_path / f"p{suffix}")
        np.testing.assert_array_equal(back.y, y)
        assert np.max(np.abs(back.t - t)) < 1e-9


def test_record_and_the_viewer_show_the_same_motion(tmp_path: Path) -> None:
    """``record`` and the viewer's worker (``fill``) pump the same run (different chunk sizes):
    the viewer's samples equal the recording's bit for bit and its frames are the scene's frames
    of those samples."""
    model = pendviz.load_model("spring-pendulum")
    result = record(model, t_end=T_END, dt=DT, out=tmp_path / "r", rrd=False)
    assert result.status == pendviz.solve.SUCCESS
    spec = build_scene(model, t_end=T_END)
    timeline = Timeline(model, spec, T_END, generation=7)
    fill(timeline, lambda: 7, dt=DT, y0=model.default_initial_state())
    assert timeline.done
    back = pendviz.replay.load(tmp_path / "r.mcap")
    t, y = np.concatenate(timeline.t), np.concatenate(timeline.y)
    np.testing.assert_array_equal(y, back.y)
    expected = compute_frames(model, spec, t, y)
    np.testing.assert_array_equal(np.concatenate([f.body_pos for f in timeline.frames], axis=1), expected.body_pos)
    np.testing.assert_array_equal(np.concatenate([f.body_quat for f in timeline.frames], axis=1), expected.body_quat)


def test_the_pump_numbers_samples_across_chunks() -> None:
    """Pieces carry global sample numbers and the trail carried across chunks: chunking the same
    run differently gives the same display samples and the same trail frames."""
    model = pendviz.load_model("trbp")
    spec = build_scene(model, t_end=T_END)

    def display(chunk_size: int) -> tuple[list[int], list[int]]:
        pump = Pump(model, spec, display_every=3)
        shown, trails = [], []
        for chunk in integrate(model, t_end=T_END, dt=DT, chunk_size=chunk_size):
            if chunk.t.size:
                piece = pump.piece(chunk.t, chunk.y)
                shown += (piece.step0 + piece.display).tolist()
                trails += [piece.step0 + k for k in sorted(piece.trail)]
        return shown, trails

    assert display(16) == display(1000)
