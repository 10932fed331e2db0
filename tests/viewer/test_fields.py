"""The viewer's parameter and initial-state fields take any float notation a user types."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

import pendviz
from pendviz.errors import InputError
from pendviz.viewer._panel import number


@pytest.mark.parametrize(
    ("text", "value"), [("1e-9", 1e-9), ("0.000000001", 1e-9), (" -2.5E3 ", -2500.0), ("\u22120.5", -0.5), ("7", 7.0)]
)
def test_any_float_notation_is_the_number_typed(text: str, value: float) -> None:
    """A number field turned 1e-9 into -19 and 0.000000001 into 0; the text fields keep them."""
    assert number("F", text) == value


@pytest.mark.parametrize("text", ["abc", "", "nan", "inf", "1e400"])
def test_anything_else_is_refused_naming_the_field(text: str) -> None:
    with pytest.raises(InputError, match="F="):
        number("F", text)


def test_a_rerun_uses_the_values_as_typed() -> None:
    """Typed into a running viewer: the re-run has F = 1e-9 and x(0) = 1e-9; a bad entry is refused
    in the page and the run stays as it was."""
    from pendviz.viewer import Viewer

    logs: list[str] = []
    v = Viewer(pendviz.load_model("duffing"), port=0, t_end=5.0, log=logs.append)
    try:
        v.param_inputs["F"].value = "1e-9"
        v.state_inputs["x"].value = "0.000000001"
        v._on_rerun(SimpleNamespace(client=None))
        assert v.model.parameters["F"] == 1e-9 and v.timeline is not None and v.timeline.y0[0] == 1e-9
        runs = v.runs
        v.param_inputs["F"].value = "zero"
        v._on_rerun(SimpleNamespace(client=None))
        assert v.runs == runs and any("F='zero' is not a finite number" in line for line in logs)
    finally:
        v.stop()


def test_a_rerun_or_another_model_while_paused_starts_at_once() -> None:
    """Paused, a re-run and a model picked in the list start their runs (building the scene renders
    it while paused: it re-entered the render lock and the viewer hung, the page's list showing a
    model never run)."""
    import threading

    from pendviz.viewer import Viewer

    v = Viewer(pendviz.load_model("duffing"), port=0, t_end=2.0, log=lambda text: None)
    try:
        v.playing = False
        for start in (
            lambda: v._on_rerun(SimpleNamespace(client=None)),
            lambda: v._start(pendviz.load_model("trbp"), None),
        ):
            worker = threading.Thread(target=start, daemon=True)
            worker.start()
            worker.join(timeout=30)
            assert not worker.is_alive(), "the run did not start: the viewer hangs"
        assert v.runs == 3 and v.model.id == "trbp"
    finally:
        v.stop()


def test_the_viewer_embeds_in_a_notebook_cell() -> None:
    """A Viewer as a cell's result is its page in an iframe, with the token (a page without it is
    refused)."""
    from pendviz.viewer import Viewer

    v = Viewer(pendviz.load_model("duffing"), port=0, t_end=2.0, log=lambda text: None)
    try:
        frame = v._repr_html_()
        assert frame.startswith("<iframe") and f"?token={v.token}" in frame and str(v.port) in frame
    finally:
        v.stop()


def test_each_page_starts_framing_the_whole_run_and_a_moved_camera_stays() -> None:
    """Two pages connect (real websocket clients): once the run is complete, a page's camera is the
    framing of the run's whole extent; a page whose user moved the camera keeps it."""
    import asyncio
    import threading
    import time

    import msgspec
    import numpy as np
    import viser
    import websockets

    from pendviz.scene import framing
    from pendviz.viewer import Viewer
    from tests.components import CAMERA

    v = Viewer(pendviz.load_model("trbp"), port=0, t_end=60.0, log=lambda text: None)
    moved = [0.5, -9.0, 1.5]
    url = v.url.replace("http", "ws")

    async def page(move: bool) -> None:
        async with websockets.connect(url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None) as ws:
            await ws.send(msgspec.msgpack.encode(CAMERA))
            if move:
                await asyncio.sleep(0.3)
                await ws.send(msgspec.msgpack.encode({**CAMERA, "position": moved}))
            end = time.time() + 4.0
            while time.time() < end:
                try:
                    await asyncio.wait_for(ws.recv(), timeout=0.2)
                except TimeoutError:
                    pass

    async def both() -> None:
        await asyncio.gather(page(False), page(True))

    worker = threading.Thread(target=lambda: asyncio.run(both()))
    try:
        worker.start()
        deadline = time.time() + 60
        while (len(v.server.get_clients()) < 2 or v.timeline is None or not v.timeline.done) and time.time() < deadline:
            time.sleep(0.05)
        time.sleep(1.5)
        tl = v.timeline
        assert tl is not None and tl.done and tl.run_extent is not None
        lens = next(iter(v.server.get_clients().values())).camera  # both send the same CAMERA message
        want = framing(tl.extent, "front", fov=float(np.degrees(lens.fov)), aspect=float(lens.aspect))
        positions = sorted((tuple(c.camera.position) for c in v.server.get_clients().values()), key=lambda p: p[0])
        assert len(positions) == 2
        np.testing.assert_allclose(positions[0], want.position, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(positions[1], moved, rtol=1e-6)
    finally:
        worker.join(timeout=30)
        v.stop()
