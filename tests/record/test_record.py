"""``pendviz record`` on real files: round trips through both readers, the real Rerun and MCAP
tools accept the files, contents under the documented names, determinism, interrupts, faults."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import pendviz
from pendviz.record import record
from tests.components import rerun_cli
from tests.conftest import SHORT


def test_rerun_and_mcap_tools_accept_the_files(recorded: dict[str, Path], model_id: str, tmp_path: Path) -> None:
    """`rerun rrd verify` and `rerun mcap check --full` pass; `rerun mcap convert` reads our MCAP
    (an independent MCAP reader) into an .rrd holding the frame transforms."""
    cli = rerun_cli()
    stem = recorded[model_id]
    env = {**os.environ, "RERUN_ANALYTICS": "0"}
    for args in (
        ["rrd", "verify", str(stem.with_suffix(".rrd"))],
        ["mcap", "check", "--full", str(stem.with_suffix(".mcap"))],
    ):
        out = subprocess.run([cli, *args], capture_output=True, text=True, env=env, timeout=300)
        assert out.returncode == 0, out.stdout + out.stderr
    converted = tmp_path / "converted.rrd"
    out = subprocess.run(
        [
            cli,
            "mcap",
            "convert",
            str(stem.with_suffix(".mcap")),
            "-o",
            str(converted),
            "--application-id",
            "pendviz-check",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    from rerun.chunk import RrdReader

    transforms = 0
    for chunk in RrdReader(str(converted)).stream():
        names = chunk.to_record_batch().schema.names
        if any("translation" in n.lower() for n in names):
            transforms += chunk.num_rows
    assert transforms >= len(pendviz.replay.load(stem.with_suffix(".mcap")))


def test_mcap_reader_decodes_every_message(recorded: dict[str, Path]) -> None:
    """The mcap library's own reader decodes every message of every channel with its schema;
    log_time = publish_time = epoch + model time; chunks are zstd and at most ~256 KiB."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    from pendviz.sinks import EPOCH_NS

    path = recorded["triple-pendulum"].with_suffix(".mcap")
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        topics = {c.topic for c in summary.channels.values()}
        assert {"/tf", "/scene", "/state", "/events", "/trails", "/loads"} <= topics
        assert {s.name for s in summary.schemas.values()} >= {
            "foxglove.FrameTransforms",
            "foxglove.SceneUpdate",
            "foxglove.Log",
            "pendviz.State",
        }
        for idx in summary.chunk_indexes:
            assert idx.compression == "zstd" and idx.uncompressed_size <= 300 * 1024
        count = 0
        for _schema, _channel, message, decoded in reader.iter_decoded_messages():
            assert decoded is not None and message.log_time == message.publish_time >= EPOCH_NS
            count += 1
        assert count == sum(summary.statistics.channel_message_counts.values())
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert meta["pendviz"]["model"] == "triple-pendulum"
    assert json.loads(meta["pendviz"]["parameters"])["m1"] == 10.0


def test_rrd_holds_documented_entities_and_blueprint(recorded: dict[str, Path]) -> None:
    """Read with rerun.chunk.RrdReader directly: series under plots/<name>/numeric, poses under
    world/plane/<body>, static shapes, properties, and a blueprint."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(recorded["series-springs"].with_suffix(".rrd")))
    assert reader.blueprints(), "no blueprint in the file"
    entities = {c.entity_path for c in reader.stream()}
    for name in ("x1", "x2", "phi", "s_dot", "phi_dot", "energy"):
        assert f"/plots/{name}/numeric" in entities
    for path in (
        "/world/plane/pivot",
        "/world/plane/particle",
        "/world/plane/springs/spring1",
        "/world/plane/springs/spring2",
        "/world/plane/paths/pivot",
        "/__properties/pendviz",
        "/phase/x1",
        "/world/plane/trails/particle",
        "/world/plane/dampers/c1",
        "/world/plane/dampers/c2",
    ):
        assert path in entities, path


def _record_cli(args: list[str], cwd: Path, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "pendviz", "record", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "RERUN_ANALYTICS": "0"},
        **kw,
    )


def test_cli_record_defaults_and_determinism(tmp_path: Path) -> None:
    """`pendviz record MODEL` with no flags writes recordings/MODEL.{rrd,mcap}; two runs give
    identical MCAP bytes and identical replayed arrays."""
    outputs = []
    for run in ("a", "b"):
        folder = tmp_path / run
        folder.mkdir()
        p = _record_cli(["duffing"], folder)
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        assert "wrote recordings/duffing.rrd, recordings/duffing.mcap" in out
        outputs.append(folder / "recordings")
    a, b = (o / "duffing.mcap" for o in outputs)
    assert a.read_bytes() == b.read_bytes()
    ra, rb = (pendviz.replay.load(o / "duffing.rrd") for o in outputs)
    np.testing.assert_array_equal(ra.y, rb.y)
    np.testing.assert_array_equal(ra.extra["time_ns"], rb.extra["time_ns"])


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupt_leaves_valid_files(tmp_path: Path, sig: signal.Signals, code: int) -> None:
    """SIGINT/SIGTERM half-way through a long record: exit 130/143 with one line, both files
    valid (rrd verify passes, the MCAP has its footer), holding the frames up to the interrupt,
    exactly the samples the command reports."""
    cli = rerun_cli()
    p = _record_cli(["triple-pendulum", "--t-end", "100000", "--out", "long"], tmp_path)
    mcap_path, rrd_path = tmp_path / "long.mcap", tmp_path / "long.rrd"
    writing = tmp_path / "long.partial.mcap"  # the files carry their final names once closed
    deadline = time.time() + 120
    while time.time() < deadline and (not writing.exists() or writing.stat().st_size < 300_000):
        time.sleep(0.2)
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    assert p.returncode == code, err
    assert sorted(f.name for f in tmp_path.iterdir()) == ["long.layout.json", "long.mcap", "long.rrd"]
    assert len(err.strip().splitlines()) == 1 and "interrupted at t = " in err
    reported = int(out.split(": ")[1].split(" samples")[0])  # "wrote A, B: N samples, t = ..."
    env = {**os.environ, "RERUN_ANALYTICS": "0"}
    assert subprocess.run([cli, "rrd", "verify", str(rrd_path)], capture_output=True, env=env).returncode == 0
    assert (
        subprocess.run([cli, "mcap", "check", "--full", str(mcap_path)], capture_output=True, env=env).returncode == 0
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a complete file: no recovery warning
        m, r = pendviz.replay.load(mcap_path), pendviz.replay.load(rrd_path)
    assert len(m) > 100 and m.t[-1] < 100000
    # the reference runs past the interrupt: a run that ends there shortens its last step
    ref = pendviz.simulate(pendviz.load_model("triple-pendulum"), t_end=float(m.t[-1]) + 10, dt=1 / 30)
    np.testing.assert_array_equal(m.y, ref.y[: len(m)])
    assert len(m) == len(r) == reported  # a signal is held back until a piece is in every file


def test_an_interrupt_before_the_first_sample_keeps_the_older_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C once the files are open but before a sample is in them: nothing was computed, so
    no file is published (an empty one would replace the older recording of that name) and the
    partial files are gone; the result says so."""
    from pendviz.record import _pump

    older = record(pendviz.load_model("duffing"), t_end=2.0, out=tmp_path / "r")
    before = {p: p.read_bytes() for p in older.paths}

    def interrupted(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt

    monkeypatch.setattr(_pump.Pump, "run", interrupted)
    result = record(pendviz.load_model("duffing"), t_end=20000.0, out=tmp_path / "r")
    assert result.status == pendviz.solve.INTERRUPTED and result.samples == 0 and result.paths == ()
    assert "before the first sample" in result.message
    assert {p: p.read_bytes() for p in older.paths} == before
    assert not list(tmp_path.glob("*.partial.*"))


def test_sigkill_leaves_recoverable_files(tmp_path: Path) -> None:
    """A killed `record` leaves its partial files and the older recording of the same name
    untouched: replay recovers the MCAP's flushed frames (with a warning); the .rrd's writer, a
    process of its own, closes its file once its input ends, so it reads whole (no warning)."""
    assert record(pendviz.load_model("duffing"), t_end=5.0, out=tmp_path / "killed").status == 0
    older = {s: (tmp_path / f"killed{s}").read_bytes() for s in (".mcap", ".rrd")}
    p = _record_cli(["triple-pendulum", "--t-end", "100000", "--out", "killed"], tmp_path)
    mcap_path, rrd_path = tmp_path / "killed.partial.mcap", tmp_path / "killed.partial.rrd"
    deadline = time.time() + 120
    # both writers well past their first flushes (under load Rerun's writer thread can lag the MCAP)
    while time.time() < deadline and not all(f.exists() and f.stat().st_size >= 600_000 for f in (mcap_path, rrd_path)):
        time.sleep(0.2)
    p.kill()
    p.communicate(timeout=60)
    for suffix in (".mcap", ".rrd"):
        assert (tmp_path / f"killed{suffix}").read_bytes() == older[suffix]
        if suffix == ".mcap":
            with pytest.warns(UserWarning, match="no footer"):
                run = pendviz.replay.load(tmp_path / ("killed.partial" + suffix))
            assert len(run) > 100 and run.extra["recovered"]
        else:
            run = _closed_by_its_writer(tmp_path / ("killed.partial" + suffix))
            assert len(run) > 100 and not run.extra.get("recovered")
        ref = pendviz.simulate(pendviz.load_model("triple-pendulum"), t_end=float(run.t[-1]) + 10, dt=1 / 30)
        np.testing.assert_array_equal(run.y, ref.y[: len(run)])
    out = subprocess.run([sys.executable, "-m", "pendviz", "replay", str(mcap_path)], capture_output=True, text=True)
    assert out.returncode == 0 and "recovered" in out.stdout


def _closed_by_its_writer(path: Path, timeout: float = 60.0) -> pendviz.Trajectory:
    """The recording at ``path`` once it reads without a warning (its writer closed it)."""
    deadline = time.time() + timeout
    while True:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                return pendviz.replay.load(path)
            except (Warning, pendviz.replay.ReplayError):
                if time.time() > deadline:
                    raise
        time.sleep(0.2)


def test_diverging_record_is_kept_up_to_the_divergence(tmp_path: Path) -> None:
    p = _record_cli(["duffing", "--t-end", "100", "--set", "alpha=-1", "--set", "F=1", "--out", "esc"], tmp_path)
    out, err = p.communicate(timeout=300)
    assert p.returncode == 1 and "diverged" in err and "Traceback" not in err
    run = pendviz.replay.load(tmp_path / "esc.mcap")
    assert 0 < run.t[-1] < 100
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    with open(tmp_path / "esc.mcap", "rb") as f:
        logs = [
            d.message
            for _, _, _, d in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                topics=["/events"]
            )
        ]
    assert any("divergence" in text for text in logs)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--out", "missing/x"], "does not exist"),
        (["--out", "adir"], "is a directory"),
        (["--out", "x.txt"], "unknown format"),
        (["--no-rrd", "--no-mcap"], "nothing to write"),
        (["--fps", "0"], "fps"),
        (["--set", "mu=-1"], "out of range"),
    ],
)
def test_bad_record_input(tmp_path: Path, args: list[str], message: str) -> None:
    (tmp_path / "adir.rrd").mkdir()
    p = _record_cli(["duffing", "--t-end", "1", *args], tmp_path)
    out, err = p.communicate(timeout=300)
    assert p.returncode == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert sorted(x.name for x in tmp_path.iterdir()) == ["adir.rrd"]


def test_mcap_springs_are_the_scene_coils(recorded: dict[str, Path]) -> None:
    """Each /springs coil, posed by its line's pose, is the scene's helix of that frame to float32
    precision (the coil is sent in the spring's own frame)."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory
    from scipy.spatial.transform import Rotation

    from pendviz.scene import build_scene, compute_frames, spring_strips_many

    stem = recorded["series-springs"]
    model = pendviz.load_model("series-springs")
    back = pendviz.replay.load(stem.with_suffix(".mcap"))
    spec = build_scene(model, t_end=SHORT["series-springs"])
    frames = compute_frames(model, spec, back.t, back.y)
    expected = spring_strips_many(spec, frames, np.arange(len(back)))
    checked = 0
    with open(stem.with_suffix(".mcap"), "rb") as f:
        for _, _channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
            topics=["/springs"]
        ):
            k = int(np.argmin(np.abs(back.extra["time_ns"] + pendviz.sinks.EPOCH_NS - message.log_time)))
            for j, spring in enumerate(spec.springs):
                entity = next(e for e in decoded.entities if e.id == spring.path)
                line = entity.lines[0]
                p, o = line.pose.position, line.pose.orientation
                local = np.array([[q.x, q.y, q.z] for q in line.points])
                posed = np.array([p.x, p.y, p.z]) + Rotation.from_quat([o.x, o.y, o.z, o.w]).apply(local)
                np.testing.assert_allclose(posed, expected[j][k], atol=1e-6 * spec.length)
                checked += 1
    assert checked == 2 * len(back)
