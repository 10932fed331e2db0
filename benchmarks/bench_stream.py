"""Live streams: `pendviz.stream` at speed 0 (as fast as it computes) against `record`'s file rate,
and how far a paced stream lags behind the wall clock.

trbp, 30 samples per model second: (a) 18,000 samples (--quick: 3,000) recorded to .rrd + .mcap,
streamed to a running `rerun --serve-grpc` receiver, streamed to a Foxglove WebSocket server,
and both at once; samples per second and the ratio to `record` in the same run. (b) A stream at
speed 1 for 60 s (--quick: 10 s) to both: the largest and mean lateness of a piece behind its
due time.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _receiver(folder: Path) -> tuple[subprocess.Popen, str]:  # type: ignore[type-arg]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rerun = Path(sys.executable).parent / "rerun"
    proc = subprocess.Popen(
        [str(rerun), "--serve-grpc", "--port", str(port), "--save", str(folder / "received.rrd")],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    deadline = time.time() + 60
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return proc, f"rerun+http://127.0.0.1:{port}/proxy"
        except OSError:
            if time.time() > deadline:
                raise RuntimeError("the rerun receiver did not start") from None
            time.sleep(0.1)


def main(quick: bool = False) -> None:
    from pendviz import load_model, stream
    from pendviz.record import record

    model = load_model("trbp")
    samples = 3_000 if quick else 18_000
    t_end = samples / 30
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        receiver, url = _receiver(folder)
        try:
            record(model, t_end=1.0, out=folder / "warm")  # kernels and imports
            t0 = time.perf_counter()
            record(model, t_end=t_end, out=folder / "rec")
            base = samples / (time.perf_counter() - t0)
            print(f"stream: trbp, {samples:,} samples at speed 0 (samples/s; ratio to record's files)")
            print(f"  {'record to .rrd + .mcap':<36} {base:10,.0f}   1.00x")
            for name, targets in (
                ("stream to a Rerun receiver", {"rerun": url}),
                ("stream to Foxglove (no client)", {"foxglove": 0}),
                ("stream to both", {"rerun": url, "foxglove": 0}),
                ("stream to both, and to files", {"rerun": url, "foxglove": 0, "out": folder / "live"}),
            ):
                t0 = time.perf_counter()
                stream(model, t_end=t_end, speed=0, **targets)  # type: ignore[arg-type]
                rate = samples / (time.perf_counter() - t0)
                print(f"  {name:<36} {rate:10,.0f}  {rate / base:5.2f}x")
            wall = 10.0 if quick else 60.0
            result = stream(model, t_end=wall, speed=1.0, rerun=url, foxglove=0)
            print(
                f"  speed 1 for {wall:g} s to both: lag max {result.lag_max * 1e3:.1f} ms, mean "
                f"{result.lag_mean * 1e3:.1f} ms, wall {result.wall:.2f} s for {result.record.t_last:g} model s"
            )
        finally:
            receiver.send_signal(signal.SIGINT)
            try:
                receiver.wait(timeout=30)
            except subprocess.TimeoutExpired:  # it holds on to a stream it still writes
                receiver.kill()
                receiver.wait()


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
