"""Server-side cost of one animation frame of the viewer, for every model, with a websocket client
connected, against the cost of an empty ``server.atomic()`` block measured in the same run."""

from __future__ import annotations

import asyncio
import statistics
import sys
import threading
import time

import numpy as np

import pendviz
from pendviz.viewer import Viewer


def _client(url: str, stop: threading.Event) -> None:
    import msgspec
    import viser
    import websockets

    async def run() -> None:
        async with websockets.connect(
            url.replace("http", "ws"), subprotocols=[f"viser-v{viser.__version__}"], max_size=None
        ) as ws:
            await ws.send(
                msgspec.msgpack.encode(
                    {
                        "type": "ViewerCameraMessage",
                        "wxyz": [1, 0, 0, 0],
                        "position": [0, -3, 0],
                        "fov": 1.0,
                        "near": 0.01,
                        "far": 100.0,
                        "image_height": 480,
                        "image_width": 640,
                        "look_at": [0, 0, 0],
                        "up_direction": [0, 0, 1],
                    }
                )
            )
            while not stop.is_set():
                try:
                    await asyncio.wait_for(ws.recv(), timeout=0.2)
                except TimeoutError:
                    pass

    try:
        asyncio.run(run())
    except websockets.exceptions.ConnectionClosed:
        pass  # the server stopped at the end of its model's measurement


def main(quick: bool = False) -> None:
    frames = 100 if quick else 400
    print(f"{'viewer frame (server side)':<28} {'median ms':>10} {'p95 ms':>8} {'x empty':>8}")
    for model_id in pendviz.model_ids():
        viewer = Viewer(pendviz.load_model(model_id), port=0, log=lambda _: None)
        stop = threading.Event()
        threading.Thread(target=_client, args=(viewer.url, stop), daemon=True).start()
        time.sleep(1.0)
        viewer.playing = False
        while not viewer.timeline.done and viewer.timeline.t_last < 20:
            time.sleep(0.05)
        t_max = viewer.timeline.t_last
        samples, empty = [], []
        for k in range(frames):
            t0 = time.perf_counter()
            with viewer.server.atomic():
                pass
            empty.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            viewer.render(t_max * k / frames)
            samples.append(time.perf_counter() - t0)
        med, p95 = statistics.median(samples) * 1e3, float(np.percentile(samples, 95)) * 1e3
        print(f"{model_id:<28} {med:10.2f} {p95:8.2f} {med / (statistics.median(empty) * 1e3):8.0f}")
        stop.set()
        viewer.stop()


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
