"""A recording as a user sees it in Rerun's own web viewer (``rerun --serve-web``, a real headless
Chromium with SwiftShader through Playwright): the 3D view shows the whole machine (not cut by
the view's edges, not a speck), the series and phase planes are drawn, and the file holds the
entity tree and layout the viewer shows."""

from __future__ import annotations

import io
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from tests.components import require, rerun_cli

VIEWPORT = {"width": 1400, "height": 900}
# Where the blueprint's columns fall in that viewport (rerun 0.41: side panels, then 3 : 2 : 2)
VIEW_3D = (slice(75, 845), slice(12, 588))  # the blueprint's panels collapsed: 3 : 2 : 2 of 1400 px
SERIES = (slice(75, 845), slice(612, 988))
PHASES = (slice(75, 845), slice(1012, 1388))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _wait_listening(port: int, deadline: float) -> None:
    while time.monotonic() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise AssertionError(f"rerun --serve-web did not listen on {port}")


def _stop_group(process: subprocess.Popen[bytes]) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            return
        try:
            process.wait(timeout=10)
            time.sleep(0.5)  # the group's other members get the signal too
        except subprocess.TimeoutExpired:
            continue


def _drawn(region: np.ndarray) -> np.ndarray:
    """Pixels that differ from the region's background (its most common colour)."""
    colours, counts = np.unique(region.reshape(-1, 3), axis=0, return_counts=True)
    background = colours[np.argmax(counts)]
    return np.abs(region - background).sum(axis=2) > 90


def _coloured(region: np.ndarray) -> int:
    """Pixels of a saturated colour (the series' lines), not greys."""
    return int(((region.max(axis=2) - region.min(axis=2)) > 60).sum())


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("web") / "trbp"
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "record", "trbp", "--t-end", "30", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return out.with_suffix(".rrd")


def test_the_file_holds_the_entity_tree_and_layout_the_viewer_shows(recording: Path) -> None:
    """trbp's links, pivot and loads under /world, one series per coordinate under
    /plots, a phase plane each; one layout, written as the file closes, its 3D eye the framing of
    the whole run (recomputed here from the replayed trajectory), not of the machine at rest."""
    from rerun.chunk import RrdReader

    import pendviz
    from pendviz.scene import build_scene, compute_frames, frames_extent, framing, initial_extent

    reader = RrdReader(recording)
    entities = {chunk.entity_path for chunk in reader.stream(store=reader.recordings()[0])}
    for name in ("/world/plane/link1", "/world/plane/link2", "/world/plane/link3", "/world/plane/pivot/marker"):
        assert any(e.startswith(name) for e in entities), (name, sorted(entities))
    for c in ("psi1", "psi2", "psi3"):
        assert f"/plots/{c}/numeric" in entities and any(e.startswith(f"/phase/{c}") for e in entities)
    eyes = []
    for bp in reader.blueprints():
        for chunk in reader.stream(store=bp):
            batch = chunk.to_record_batch()
            if "EyeControls3D:position" in batch.schema.names:
                eyes.append(batch.column("EyeControls3D:position").to_pylist()[0][0])
    run = pendviz.replay.load(recording)
    model = pendviz.load_model("trbp")
    spec = build_scene(model, t_end=float(run.t[-1]))
    whole = framing(frames_extent(spec, compute_frames(model, spec, run.t, run.y))).position
    assert len(eyes) == 1, eyes
    assert np.allclose(eyes[0], whole, rtol=0, atol=1e-6 * spec.length), (eyes, whole)
    assert not np.allclose(eyes[0], framing(initial_extent(spec)).position, atol=1e-3 * spec.length)


def _served_shot(page, recording: Path, drawn: Callable[[np.ndarray], bool]) -> np.ndarray:  # type: ignore[no-untyped-def]
    """A screenshot of ``recording`` in Rerun's web viewer (``rerun --serve-web``) on ``page``, once
    ``drawn(shot)`` holds (or its deadline passed)."""
    web, grpc = _free_port(), _free_port()
    server = subprocess.Popen(
        [rerun_cli(), "--serve-web", "--web-viewer-port", str(web), "--port", str(grpc), str(recording)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,  # bin/rerun starts the viewer binary as a child: stop the whole group
    )  # fmt: skip
    try:
        _wait_listening(web, time.monotonic() + 60)
        page.goto(f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy", timeout=60000)
        deadline = time.monotonic() + 150  # software WebGL: the wasm bundle takes ~10-40 s
        shot = _image(page.screenshot(timeout=120000))
        while time.monotonic() < deadline:
            if drawn(shot):
                time.sleep(3.0)  # let the last layout settle
                return _image(page.screenshot(timeout=120000))
            time.sleep(2.0)
            shot = _image(page.screenshot(timeout=120000))  # software WebGL on a loaded host is slow
        return shot
    finally:
        _stop_group(server)


# The periodic atlas's layout in that viewport: the 3D walk on the left half, the curve top right
ATLAS_3D = (slice(75, 660), slice(12, 690))
ATLAS_CURVE = (slice(75, 500), slice(720, 1390))


def test_rerun_web_viewer_shows_the_machine_whole_the_series_and_a_legible_atlas(
    recording: Path, tmp_path: Path
) -> None:
    """The recording: the whole machine in the 3D view (not cut, not a speck), the series and phase
    planes drawn. A periodic atlas (`pendviz periodic --rrd`): the walk's machine drawn in 3D and
    the resonance curve filling its plot (over half its width and height: drawn as raw data in a
    view of one unit for both axes it was a sliver of 60 px)."""
    chromium = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
    require("Debian's chromium", chromium)
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        require("playwright", None)
    atlas = tmp_path / "atlas.rrd"
    done = subprocess.run(
        [sys.executable, "-m", "pendviz", "periodic", "duffing", "--set", "alpha=0.1", "--set", "mu=0.01",
         "--set", "F=0.03", "--vary", "Omega", "--range", "0.9:1.15:40", "--rrd", str(atlas)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=chromium,
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
        )
        page = browser.new_page(viewport=VIEWPORT)
        shot = _served_shot(page, recording, lambda s: _drawn(s[VIEW_3D]).sum() > 500 and _coloured(s[SERIES]) > 300)
        walk = _served_shot(page, atlas, lambda s: _coloured(s[ATLAS_CURVE]) > 300 and _drawn(s[ATLAS_3D]).sum() > 200)
        browser.close()
    machine = _drawn(shot[VIEW_3D])
    assert machine.sum() > 500, "the 3D view is blank"
    ys, xs = np.nonzero(machine)
    height, width = machine.shape
    assert ys.min() > 8 and xs.min() > 8 and ys.max() < height - 8 and xs.max() < width - 8, (
        "the machine is cut by the 3D view's edges",
        (ys.min(), ys.max(), xs.min(), xs.max()),
    )
    assert ys.max() - ys.min() > 0.15 * height, "the machine is a speck in the 3D view"
    assert _coloured(shot[SERIES]) > 300, "no series drawn"
    assert _coloured(shot[PHASES]) > 300, "no phase plane drawn"
    assert _drawn(walk[ATLAS_3D]).sum() > 200, "the atlas's 3D view is blank"
    curve = walk[ATLAS_CURVE]
    lines = (curve.max(axis=2) - curve.min(axis=2)) > 60
    assert lines.sum() > 300, "no curve drawn"
    cy, cx = np.nonzero(lines)
    assert cx.max() - cx.min() > 0.5 * lines.shape[1] and cy.max() - cy.min() > 0.5 * lines.shape[0], (
        "the curve does not fill its plot",
        (cx.min(), cx.max(), cy.min(), cy.max(), lines.shape),
    )
