"""Replay: reading a recording back (``pendviz.replay.load``), .mcap against .rrd.

A trbp run of 90,001 samples (--quick: 9,001) recorded to both formats; each file loaded in a
fresh process (the CLI's `pendviz replay` path, imports included), wall time and peak memory,
best of three; and the mcap library's own message-by-message decoding of the same file (the
recovery path, and what `replay` did before) as the baseline of the .mcap reader.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

LOAD = """
import sys, time, resource
import pendviz.replay._mcap as reader
if sys.argv[2] == "library":
    reader.summary = lambda path: None
from pendviz.replay import load
t = time.perf_counter()
run = load(sys.argv[1])
print(time.perf_counter() - t, len(run), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def _load(path: Path, how: str) -> tuple[float, float]:
    """(seconds, peak MB) of the best of three loads in fresh processes."""
    best = (float("inf"), 0.0)
    for _ in range(3):
        out = subprocess.run([sys.executable, "-c", LOAD, str(path), how], capture_output=True, text=True, check=True)
        seconds, _, peak = out.stdout.split()
        best = min(best, (float(seconds), float(peak)))
    return best


def main(quick: bool = False) -> None:
    from pendviz import load_model
    from pendviz.record import record

    samples = 9_000 if quick else 90_000
    with tempfile.TemporaryDirectory() as folder:
        stem = Path(folder) / "big"
        t0 = time.perf_counter()
        record(load_model("trbp"), t_end=samples / 30, out=stem)
        print(f"replay: trbp, {samples + 1:,} samples recorded in {time.perf_counter() - t0:.1f} s")
        rrd = _load(stem.with_suffix(".rrd"), "fast")
        mcap = _load(stem.with_suffix(".mcap"), "fast")
        library = _load(stem.with_suffix(".mcap"), "library")
        sizes = {s: stem.with_suffix(s).stat().st_size / 2**20 for s in (".rrd", ".mcap")}
        print(f"  {'file':<34} {'load s':>8} {'peak MB':>8} {'vs .rrd':>8}")
        for name, (seconds, peak) in (
            (f".rrd ({sizes['.rrd']:.0f} MB)", rrd),
            (f".mcap ({sizes['.mcap']:.0f} MB), column reader", mcap),
            (".mcap, mcap library decoding", library),
        ):
            print(f"  {name:<34} {seconds:8.2f} {peak:8.0f} {seconds / rrd[0]:7.2f}x")
        print(f"  column reader against the library: {library[0] / mcap[0]:.1f}x faster")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
