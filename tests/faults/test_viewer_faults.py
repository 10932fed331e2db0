"""The viewer belongs to whoever started it: without the token printed at start nothing is served,
a websocket from a foreign page is refused even with it, one recording is written at a time, and
the server's memory stays bounded whatever a client asks for. Real servers, real websocket
clients (the wire protocol of viser's page)."""

from __future__ import annotations

import re
import struct
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

import pytest

import pendviz
from tests.components import CAMERA, rerun_cli


@pytest.fixture
def viewer(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    from pendviz.viewer import Viewer

    monkeypatch.chdir(tmp_path)
    logs: list[str] = []
    v = Viewer(pendviz.load_model("duffing"), port=0, t_end=20.0, log=logs.append)
    v.logs = logs  # type: ignore[attr-defined]
    yield v
    v.stop()


def _ws(url: str, origin: str | None = None, cookie: str | None = None) -> Any:
    import viser
    from websockets.sync.client import connect

    headers = {"Cookie": cookie} if cookie else None
    return connect(
        url.replace("http://", "ws://"),
        subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
        origin=origin,  # type: ignore[arg-type]
        additional_headers=headers,
        max_size=None,
        open_timeout=10,
    )


def _drained(ws: Any) -> Any:
    """``ws`` with a thread reading (and dropping) what the server sends, as a page does."""

    def drain() -> None:
        try:
            while True:
                ws.recv()
        except Exception:  # closed
            return

    threading.Thread(target=drain, daemon=True).start()
    return ws


def _status(url: str, **kw: Any) -> int:
    from websockets.exceptions import InvalidStatus

    try:
        _ws(url, **kw).close()
        return 101
    except InvalidStatus as e:
        return e.response.status_code


def _base(viewer: Any) -> str:
    return f"http://127.0.0.1:{viewer.port}/"


def test_a_foreign_page_is_refused_even_with_the_token(viewer) -> None:  # type: ignore[no-untyped-def]
    """A page on another origin (here http://evil.example, as a malicious site in the user's browser
    would be) cannot open the viewer's websocket, token or not; the refusal is logged."""
    assert _status(viewer.url, origin="http://evil.example") == 403
    assert _status(viewer.url, origin="null") == 403
    assert _status(viewer.url, origin=f"http://127.0.0.1:{viewer.port}") == 101  # the page it served
    assert any("foreign page" in line and "evil.example" in line for line in viewer.logs)


def test_without_the_token_nothing_is_served(viewer) -> None:  # type: ignore[no-untyped-def]
    """No token, or a wrong one: the page and the websocket are 403 with a line saying what to open."""
    for url in (_base(viewer), _base(viewer) + "?token=wrong"):
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(url, timeout=10)
        assert refused.value.code == 403 and b"token" in refused.value.read()
        assert _status(url) == 403


def test_the_tokened_url_serves_the_page_whose_cookie_opens_the_websocket(viewer) -> None:  # type: ignore[no-untyped-def]
    """The printed URL serves viser's page and sets an HttpOnly, SameSite=Strict cookie with the
    token; the page's websocket (same origin, the cookie, no token in its URL) is accepted."""
    with urllib.request.urlopen(viewer.url, timeout=10) as page:
        assert page.status == 200 and b"<html" in page.read(2000).lower()
        cookie = page.headers["Set-Cookie"]
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie and viewer.token in cookie
    assert _status(_base(viewer), origin=f"http://127.0.0.1:{viewer.port}", cookie=cookie.split(";")[0]) == 101


def _decode(frame: bytes) -> list[dict]:
    """Messages of one server frame: 8-byte LE uncompressed and compressed lengths, then zstd msgpack."""
    import msgspec
    import zstandard

    raw, packed = struct.unpack("<QQ", frame[:16])
    body = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + packed], max_output_size=raw)
    return msgspec.msgpack.decode(body)["messages"]


def _gui_ids(ws: Any, labels: set[str], timeout: float = 20) -> dict[str, str]:
    """uuid of each GUI element with one of ``labels``, read off the messages a new client gets."""
    found: dict[str, str] = {}
    end = time.time() + timeout
    while time.time() < end and not labels <= found.keys():
        frame = ws.recv(timeout=5)
        if isinstance(frame, bytes):
            for m in _decode(frame):
                label = (m.get("props") or {}).get("label")
                if m.get("type", "").startswith("Gui") and label in labels:
                    found[label] = m["uuid"]
    return found


def _send(ws: Any, message: dict) -> None:
    import msgspec

    ws.send(msgspec.msgpack.encode(message))


def _press(ws: Any, uuid: str, value: Any = True) -> None:
    _send(ws, {"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})


def test_twenty_clients_pressing_record_at_once_make_one_recording(viewer, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """20 clients press Record in the same instant: one recording is written (both files complete and
    accepted by `rerun rrd verify`), the 19 other presses are refused while it is written."""
    button = viewer.record_button._impl.uuid
    clients = [_ws(viewer.url) for _ in range(20)]
    for ws in clients:
        _send(ws, CAMERA)
        _drained(ws)
    time.sleep(1.0)
    barrier = threading.Barrier(len(clients))

    def press(ws: Any) -> None:
        barrier.wait()
        _press(ws, button)

    threads = [threading.Thread(target=press, args=(ws,)) for ws in clients]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    deadline = time.time() + 120
    while not any(line.startswith("recorded") for line in viewer.logs) and time.time() < deadline:
        time.sleep(0.2)
    for ws in clients:
        ws.close()
    names = sorted(p.name for p in (tmp_path / "recordings").iterdir())
    assert len(names) == 3 and names[0].endswith(".layout.json"), names  # one recording: its Foxglove layout too
    files = names[1:]
    assert files[0].endswith(".mcap") and files[1].endswith(".rrd"), files
    assert sum("a recording is being written" in line for line in viewer.logs) == 19
    for name in files:
        run = pendviz.replay.load(tmp_path / "recordings" / name)
        assert abs(run.t[-1] - 20.0) < 1e-9 and not run.extra.get("recovered")
    rrd = tmp_path / "recordings" / files[1]
    assert subprocess.run([rerun_cli(), "rrd", "verify", str(rrd)], capture_output=True).returncode == 0


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def test_server_memory_stays_bounded_under_an_enormous_run_and_three_records(tmp_path: Path) -> None:
    """Through the page's controls a client sets omega0 = 1e-4 (ten slowest periods: 1.9e6 s),
    re-runs and presses Record three times: the run is shortened to the viewer's budget (said in
    the log), one recording at a time is written, and the server stays under 600 MB throughout.
    The CLI prints the URL with its token and no other (viser's own banner names none)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pendviz", "serve", "duffing", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=tmp_path,
    )
    lines: list[str] = []
    threading.Thread(target=lambda: lines.extend(iter(proc.stdout.readline, "")), daemon=True).start()  # type: ignore[union-attr]
    peak = 0.0
    try:
        deadline = time.time() + 120
        while not any("viewer at" in line for line in lines):
            assert time.time() < deadline and proc.poll() is None, lines
            time.sleep(0.1)
        urls = re.findall(r"https?://\S+", "".join(lines))
        assert len(urls) == 1 and re.search(r"/\?token=[\w-]{32}$", urls[0]), lines
        ws = _ws(urls[0])
        _send(ws, CAMERA)
        ids = _gui_ids(ws, {"omega0", "Re-run", "Record to recordings/"})
        _drained(ws)
        _press(ws, ids["omega0"], 1e-4)
        time.sleep(0.5)
        _press(ws, ids["Re-run"])

        def wait(pattern: str, seconds: float) -> None:
            nonlocal peak
            end = time.time() + seconds
            while not any(re.search(pattern, line) for line in lines):
                assert time.time() < end, (pattern, lines)
                peak = max(peak, _rss_mb(proc.pid))
                time.sleep(0.25)

        wait(r"run shortened from t_end = 1\.885e\+06", 60)
        for _ in range(3):
            _press(ws, ids["Record to recordings/"])
            time.sleep(0.5)
        wait(r"^recorded", 180)
        for _ in range(8):
            peak = max(peak, _rss_mb(proc.pid))
            time.sleep(0.25)
        ws.close()
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    assert peak < 600, peak
    assert sum("a recording is being written" in line for line in lines) == 2, lines
    recordings = sorted(p for p in (tmp_path / "recordings").iterdir() if p.suffix in (".mcap", ".rrd"))
    assert len(recordings) == 2
    assert abs(pendviz.replay.load(recordings[0]).t[-1] - 100_000 / 30) < 1e-6
