"""Screenshots of every seed machine and a model file, as a user first sees them: in pendviz's own
viewer (``pendviz serve``) and in Rerun's web viewer opening ``pendviz record``'s .rrd with its
blueprint, both in a real headless Chromium. Writes ``docs/gallery/<viewer>-<model>.png``.

    python examples/gallery.py            # all (about 6 minutes: software WebGL is slow)
    python examples/gallery.py trbp       # one model

Needs Chromium (``apt install chromium``) and the test extra (Playwright, the ``rerun`` CLI)."""

from __future__ import annotations

import argparse
import re
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).parent
OUT = HERE.parent / "docs" / "gallery"
MODELS = [
    "trbp",
    "triple-pendulum",
    "series-springs",
    "spring-pendulum",
    "rotating-spring-pendulum",
    "01_custom_model.py",
]
CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
]
PAGE = {"width": 1400, "height": 900}


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _model(name: str) -> str:
    return str(HERE / name) if name.endswith(".py") else name


def _close_notice(page) -> None:  # type: ignore[no-untyped-def]
    """Close viser's "software WebGL" notice (it covers the top left)."""
    for button in page.locator("button.mantine-Notification-closeButton, button[class*='CloseButton']").all():
        try:
            button.click(timeout=1000)
        except Exception:  # noqa: BLE001  (gone already)
            pass


def viser_shot(browser, model: str, out: Path) -> None:  # type: ignore[no-untyped-def]
    port = _port()
    server = subprocess.Popen(
        [sys.executable, "-m", "pendviz", "serve", _model(model), "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    try:
        assert server.stdout is not None
        for line in server.stdout:
            if "viewer at" in line:
                break
        page = browser.new_page(viewport=PAGE)
        page.goto(re.search(r"(http://\S+)", line).group(1))  # type: ignore[union-attr]
        page.wait_for_selector("canvas", timeout=60000)
        time.sleep(12)
        _close_notice(page)
        time.sleep(1)
        page.screenshot(path=str(out))
        page.close()
    finally:
        server.terminate()
        server.wait(timeout=30)


def rerun_shot(browser, model: str, out: Path) -> None:  # type: ignore[no-untyped-def]
    import pendviz
    from pendviz.record import default_t_end, record

    with tempfile.TemporaryDirectory() as tmp:
        m = pendviz.load_model(_model(model))
        result = record(m, t_end=default_t_end(m), out=Path(tmp) / "run", mcap=False)
        (rrd,) = result.paths
        web, grpc = _port(), _port()
        rerun = Path(sys.executable).with_name("rerun")
        server = subprocess.Popen(
            [str(rerun), "--serve-web", "--web-viewer-port", str(web), "--port", str(grpc), str(rrd)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
        try:
            time.sleep(3)
            page = browser.new_page(viewport=PAGE)
            page.goto(f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy", timeout=60000)
            time.sleep(45)  # the wasm bundle and software rendering
            page.screenshot(path=str(out))
            page.close()
        finally:
            import os
            import signal

            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="*", default=MODELS)
    parser.add_argument("--viewer", choices=("viser", "rerun", "both"), default="both")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    OUT.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        for model in args.models:
            name = Path(model).stem
            if args.viewer in ("viser", "both"):
                viser_shot(browser, model, OUT / f"viser-{name}.png")
                print(f"wrote {OUT / f'viser-{name}.png'}")
            if args.viewer in ("rerun", "both"):
                rerun_shot(browser, model, OUT / f"rerun-{name}.png")
                print(f"wrote {OUT / f'rerun-{name}.png'}")
        browser.close()


if __name__ == "__main__":
    main()
