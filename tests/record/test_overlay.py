"""The asymptotic overlay in recordings: the approximate solution, amplitudes and ghost bodies are
written next to the numerical run, read back by the real readers equal to the API's values, and
the accuracy report is in the files and the result."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.asymptotics import asymptotic
from pendviz.record import record
from pendviz.replay import load
from pendviz.replay._mcap import read_mcap
from pendviz.replay._rrd import read_rrd
from tests.components import rerun_cli


@pytest.fixture(scope="module")
def overlay_run(tmp_path_factory: pytest.TempPathFactory):
    model = pendviz.load_model("elastic-pendulum")
    analysis = asymptotic(model)
    out = tmp_path_factory.mktemp("overlay") / "ep"
    result = record(model, out=out, t_end=40.0, overlay=analysis, chunk_size=300)
    return model, analysis, result


@pytest.mark.parametrize("fmt", [".rrd", ".mcap"])
def test_overlay_reads_back_equal_to_the_api(overlay_run, fmt: str) -> None:
    """Chunked streaming of the slow flow gives the same overlay as one call of approximate()."""
    model, analysis, result = overlay_run
    run = load(next(p for p in result.paths if p.suffix == fmt))
    ov = run.extra["overlay"]
    direct = analysis.approximate(run.t, model.default_initial_state())
    assert ov["q"].shape == (len(run), model.n)
    np.testing.assert_allclose(ov["q"], direct.q, atol=1e-9, rtol=0)
    np.testing.assert_allclose(ov["amplitudes"], direct.extra["amplitudes"], atol=1e-9, rtol=0)
    assert ov["info"]["resonances"] == ["2·ω[theta] ≈ ω[u]"] and ov["info"]["order"] == 3
    assert set(ov["accuracy"]) == {"window", "u", "theta"}
    for c, v in result.accuracy.items():
        assert ov["accuracy"][c] == pytest.approx(v)
        i = model.coordinates.index(c)
        err = ov["q"][:, i] - run.q[:, i]
        assert v["max"] == pytest.approx(np.abs(err).max(), rel=1e-9)
        assert v["rms"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-9)


def test_overlay_is_accurate_at_small_amplitude(overlay_run) -> None:
    """The default elastic-pendulum state (2 cm stretch, 0.01 rad swing): the overlay follows the
    run to under 1 % of the amplitude over 40 s."""
    _, _, result = overlay_run
    assert result.accuracy["u"]["max"] < 0.01 * 0.02
    assert result.accuracy["theta"]["max"] < 0.01 * 0.01


def test_ghost_bodies_and_series_are_in_both_files(overlay_run) -> None:
    _, _, result = overlay_run
    rrd = next(p for p in result.paths if p.suffix == ".rrd")
    props, series, _, rows = read_rrd(rrd)
    for entity in (
        "/world/plane/ghost/bob",
        "/world/plane/ghost/bob/centre",
        "/plots/theta/asymptotic",
        "/plots/theta/error",
        "/plots/amplitudes/theta",
        "/plots/phases/u",
    ):
        assert rows.get(entity, 0) > 0, entity
    mcap = next(p for p in result.paths if p.suffix == ".mcap")
    meta, messages, _, _ = read_mcap(mcap, topics=["/tf", "/scene", "/state"])
    frames = {tr.child_frame_id for topic, _, m in messages if topic == "/tf" for tr in m.transforms}
    assert "world/plane/ghost/bob" in frames
    scene = [e for topic, _, m in messages if topic == "/scene" for e in m.entities]
    ghost = [e for e in scene if e.id == "world/plane/ghost/bob"]
    assert ghost and all(s.color.a < 0.5 for s in ghost[0].spheres)
    state = next(m for topic, _, m in messages if topic == "/state")
    channel_names = json.loads(meta["extra"])["asymptotic"]["modes"]
    assert len(state.overlay) == 2 * 2 + 2 * len(channel_names)


def test_files_with_an_overlay_pass_the_rerun_checks(overlay_run) -> None:
    cli = rerun_cli()
    _, _, result = overlay_run
    for p in result.paths:
        verb = ["rrd", "verify"] if p.suffix == ".rrd" else ["mcap", "check", "--full"]
        out = subprocess.run(
            [cli, *verb, str(p)],
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "RERUN_ANALYTICS": "0"},
        )
        assert out.returncode == 0, out.stdout + out.stderr


def test_overlay_of_other_parameters_is_refused(tmp_path: Path) -> None:
    model = pendviz.load_model("duffing")
    with pytest.raises(pendviz.InputError, match="other parameter values"):
        record(model.with_parameters(F=0.2), out=tmp_path / "d", t_end=1.0, overlay=asymptotic(model))
    assert list(tmp_path.iterdir()) == []
