"""The web viewer, tested for real: a server in a subprocess, headless Chromium through
Playwright (Debian's chromium), raw websocket clients, and an in-process replay check."""

from __future__ import annotations

import io
import os
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import pendviz
from tests.components import CAMERA, require

CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
SCENE = {"x": 330, "y": 160, "width": 500, "height": 560}  # the 3D view, clear of the GUI panel and toasts


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``pendviz serve`` in a subprocess; collects its stdout lines."""

    def __init__(self, *args: str, cwd: Path | None = None) -> None:
        self.port = free_port()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "pendviz", "serve", *args, "--port", str(self.port)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=cwd,
            env={**os.environ, "RERUN_ANALYTICS": "0"},
        )
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()
        deadline = time.time() + 120
        while not any("viewer at" in line for line in self.lines):
            if time.time() > deadline or self.proc.poll() is not None:
                raise RuntimeError("server did not start: " + "".join(self.lines) + self.proc.stderr.read())
            time.sleep(0.1)
        self.url = re.search(r"(http://\S+)", next(line for line in self.lines if "viewer at" in line)).group(1)

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)

    def wait_for(self, pattern: str, timeout: float = 90) -> str:
        deadline = time.time() + timeout
        while time.time() < deadline:
            for line in self.lines:
                if re.search(pattern, line):
                    return line
            time.sleep(0.1)
        raise AssertionError(f"no line matching {pattern!r} in {self.lines}")

    def rss_mb(self) -> float:
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        return 0.0

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()


@pytest.fixture
def browser():
    chromium = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
    require("Debian's chromium", chromium)
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        require("playwright", None)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        yield b
        b.close()


def _image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _shot(page) -> np.ndarray:  # type: ignore[no-untyped-def]
    return _image(page.screenshot(clip=SCENE))


def _open(browser, url: str):  # type: ignore[no-untyped-def]
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    page.goto(url)
    page.wait_for_selector("canvas", timeout=60000)
    # software WebGL draws its first frames slowly, more so on a loaded host: wait (up to 60 s)
    # until the scene shows anything, then as long again as that took for the frames to settle
    start = time.monotonic()
    while time.monotonic() - start < 60 and _shot(page).std() == 0:
        time.sleep(0.5)
    time.sleep(max(5.0, time.monotonic() - start))
    return page


def test_page_renders_moves_pauses_and_reruns(browser) -> None:  # type: ignore[no-untyped-def]
    """The scene renders (not blank) and moves; after Pause it stands still; a parameter changed in
    the GUI re-runs the simulation (seen server-side); an invalid value is refused in the page and
    the animation goes on."""
    server = Server("triple-pendulum", "--ic", "phi1=0.8")
    try:
        page = _open(browser, server.url)
        a = _shot(page)
        time.sleep(1.0)
        b = _shot(page)
        assert a.std() > 3 and b.std() > 3, "blank scene"
        assert np.abs(a - b).sum() > 0, "the scene does not move"
        page.get_by_role("button", name="Pause").click()
        page.get_by_role("button", name="Play").wait_for(timeout=30000)
        time.sleep(3.0)  # let the last frames in flight reach the slow software renderer
        c = _shot(page)
        time.sleep(1.0)
        d = _shot(page)
        assert np.array_equal(c, d), "the scene moves while paused"
        page.get_by_role("button", name="Play").click()
        page.get_by_text("Parameters", exact=True).wait_for()  # open from the start, below the controls
        # the parameter fields are text inputs (any float notation); viser labels them beside, not for
        field = page.locator("xpath=//label[normalize-space()='m1']/following::input[1]")
        field.fill("-3")
        field.press("Enter")
        page.get_by_text("Invalid value").first.wait_for(timeout=60000)
        server.wait_for(r"refused: parameter m1=-3 is out of range")
        page.get_by_role("button", name="Re-run").click()
        server.wait_for(r"refused:.*m1")
        field.fill("4.5")
        field.press("Enter")
        page.get_by_role("button", name="Re-run").click()
        line = server.wait_for(r"run 2: triple-pendulum .*m1=4.5")
        assert "m1=4.5" in line
        e = _shot(page)
        time.sleep(1.0)
        f = _shot(page)
        assert np.abs(e - f).sum() > 0, "the animation stopped after the re-run"
    finally:
        server.close()


def _listening_addresses(port: int) -> list[str]:
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not Path(table).exists():
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            local, state = fields[1], fields[3]
            address, hexport = local.rsplit(":", 1)
            if int(hexport, 16) == port and state == "0A":  # LISTEN
                found.append(address)
    return found


def test_binds_loopback_only_by_default() -> None:
    server = Server("duffing")
    try:
        addresses = _listening_addresses(server.port)
        assert addresses, "no listening socket found"
        assert all(a in ("0100007F", "00000000000000000000000001000000") for a in addresses), addresses
    finally:
        server.close()


def test_port_in_use_is_one_line_and_exit_2() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        out = subprocess.run(
            [sys.executable, "-m", "pendviz", "serve", "duffing", "--port", str(port)],
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert out.returncode == 2 and f"port {port} on 127.0.0.1 is in use" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_unreadable_replay_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"nothing")
    out = subprocess.run(
        [sys.executable, "-m", "pendviz", "view", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 2 and str(bad) in out.stderr and len(out.stderr.strip().splitlines()) == 1


def _ws_client(url: str, rounds: int) -> int:
    """Connect, announce a camera (viser counts a client only then), read frames, leave."""
    import asyncio

    import msgspec
    import viser
    import websockets

    async def one() -> int:
        async with websockets.connect(
            url.replace("http", "ws"), subprotocols=[f"viser-v{viser.__version__}"], max_size=None
        ) as ws:
            await ws.send(msgspec.msgpack.encode(CAMERA))
            received = 0
            end = time.time() + 0.5
            while time.time() < end:
                try:
                    await asyncio.wait_for(ws.recv(), timeout=0.5)
                    received += 1
                except TimeoutError:
                    break
            return received

    async def many() -> int:
        total = 0
        for _ in range(rounds):
            total += sum(await asyncio.gather(*[one() for _ in range(20)]))
        return total

    # Playwright's sync API owns this thread's event loop: run the clients in a thread of their own.
    result: list[int] = []
    worker = threading.Thread(target=lambda: result.append(asyncio.run(many())))
    worker.start()
    worker.join(timeout=300)
    return result[0]


def test_twenty_clients_come_and_go_without_disturbing_a_browser(browser) -> None:  # type: ignore[no-untyped-def]
    """20 websocket clients connect, receive frames and leave, several rounds; a browser keeps
    seeing the animation and the server's memory stays bounded."""
    server = Server("spring-pendulum")
    try:
        page = _open(browser, server.url)
        _ws_client(server.url, 1)
        rss0 = server.rss_mb()
        received = _ws_client(server.url, 5)
        assert received > 100
        rss1 = server.rss_mb()
        assert rss1 - rss0 < 60, (rss0, rss1)
        a = _shot(page)
        time.sleep(1.0)
        assert np.abs(a - _shot(page)).sum() > 0, "the browser stopped seeing the animation"
        assert server.proc.poll() is None
    finally:
        server.close()


def test_replay_shows_the_recorded_poses(tmp_path: Path) -> None:
    """Serving a recording: at any time the bodies sit where the replayed arrays put them."""
    from pendviz.record import record
    from pendviz.scene import build_scene, compute_frames
    from pendviz.viewer import Viewer

    model = pendviz.load_model("triple-pendulum", a=0.05, Omega=2.0)
    record(model, t_end=4.0, out=tmp_path / "tp")
    run = pendviz.replay.load(tmp_path / "tp.mcap")
    viewer = Viewer(pendviz.load_model(run.model_id, **run.parameters), port=0, replay=run, log=lambda _: None)
    try:
        viewer.playing = False
        spec = build_scene(model, t_end=4.0)
        frames = compute_frames(model, spec, run.t, run.y)
        for k in (0, 17, 60, len(run) - 1):
            shown = viewer.render(float(run.t[k]))
            assert shown == run.t[k]
            for j, handle in enumerate(viewer._nodes.bodies):
                np.testing.assert_allclose(handle.position, frames.body_pos[j, k], atol=1e-12)
                w, x, y, z = handle.wxyz
                np.testing.assert_allclose([x, y, z, w], frames.body_quat[j, k], atol=1e-12)
    finally:
        viewer.stop()
