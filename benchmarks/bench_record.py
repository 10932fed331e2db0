"""Recording throughput and memory.

For trbp and spring-pendulum, 10⁵ frames (--quick: 10⁴) written by `record` to .rrd
and to .mcap, next to the raw floor measured in the same run: the same arrays sent with bare
`send_columns` (Rerun: every call `record` made, captured with its arrays converted, replayed on a
fresh recording), the same prebuilt messages written with the bare MCAP writer (every message of
the recorded MCAP, read back). Two sample rates: dt = 1/30 (every frame also draws springs,
trails and arrows) and dt = 1/300 (drawn at the display rate of 30, as a dense recording for
plots is). Then the peak memory of `pendviz record trbp` at 10⁵ and 10⁶ frames (--quick: 10⁴
and 10⁵), in a subprocess each.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

import pendviz
from pendviz.record import record


def _captured_columns(model: pendviz.Model, t_end: float, dt: float, path: Path) -> list[tuple]:  # type: ignore[type-arg]
    """Every ``send_columns`` call (entity, indexes, columns) that ``record`` makes for this run,
    with its arrays already converted: the input of the raw floor."""
    import rerun as rr

    calls: list[tuple] = []  # type: ignore[type-arg]
    original = rr.RecordingStream.send_columns

    def capture(self, entity_path, indexes, columns, **kw):  # type: ignore[no-untyped-def]
        calls.append((entity_path, indexes, columns))
        return original(self, entity_path, indexes, columns, **kw)

    rr.RecordingStream.send_columns = capture  # type: ignore[method-assign]
    try:
        record(model, t_end=t_end, dt=dt, out=path, mcap=False)
    finally:
        rr.RecordingStream.send_columns = original  # type: ignore[method-assign]
    return calls


def _raw_rrd(path: Path, calls: list[tuple]) -> float:  # type: ignore[type-arg]
    """The same arrays sent with bare ``send_columns`` to a fresh recording saved to ``path``."""
    import rerun as rr

    t0 = time.perf_counter()
    rec = rr.RecordingStream("bench", recording_id=uuid.uuid4(), send_properties=False)
    rec.set_log_time_enabled(False)
    rec.save(str(path))
    for entity, indexes, columns in calls:
        rec.send_columns(entity, indexes=indexes, columns=columns)
    rec.flush()
    rec.disconnect()
    return time.perf_counter() - t0


def _mcap_messages(path: Path) -> list[tuple[str, str, bytes, int, bytes]]:
    """Every message of an MCAP file: (topic, schema name, schema data, log time, data)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return [
            (ch.topic, sc.name, sc.data, m.log_time, m.data)
            for sc, ch, m in make_reader(f).iter_messages(log_time_order=False)
        ]


def _raw_messages(path: Path, messages: list[tuple[str, str, bytes, int, bytes]]) -> float:
    """The same prebuilt messages written with the bare Foxglove SDK writer (zstd, 256 KiB chunks)."""
    import foxglove
    from foxglove.mcap import MCAPCompression, MCAPWriteOptions

    t0 = time.perf_counter()
    ctx = foxglove.Context()
    w = foxglove.open_mcap(
        str(path),
        allow_overwrite=True,
        context=ctx,
        writer_options=MCAPWriteOptions(compression=MCAPCompression.Zstd, chunk_size=256 * 1024),
    )
    channels = {}
    for topic, name, data, log_time, payload in messages:
        ch = channels.get(topic)
        if ch is None:
            ch = channels[topic] = foxglove.Channel(
                topic,
                schema=foxglove.Schema(name=name, encoding="protobuf", data=data),
                message_encoding="protobuf",
                context=ctx,
            )
        ch.log(payload, log_time=log_time)
    w.close()
    return time.perf_counter() - t0


def _raw_mcap(path: Path, messages: list[tuple[str, str, bytes, int, bytes]]) -> float:
    """The same messages with the pure-Python mcap writer, for reference."""
    from mcap.writer import CompressionType, Writer

    t0 = time.perf_counter()
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=256 * 1024, compression=CompressionType.ZSTD)
        w.start()
        channels: dict[str, int] = {}
        for topic, name, data, log_time, payload in messages:
            if topic not in channels:
                channels[topic] = w.register_channel(topic, "protobuf", w.register_schema(name, "protobuf", data))
            w.add_message(channels[topic], log_time=log_time, data=payload, publish_time=log_time)
        w.finish()
    return time.perf_counter() - t0


def throughput(model_id: str, n: int, folder: Path, rate: float = 30.0) -> list[tuple[str, float, float]]:
    """Rows (name, frames/s, ratio to the floor) for n samples every 1/rate; springs, trails and
    arrows at the default display rate of 30 per model time unit."""
    model = pendviz.load_model(model_id)
    t_end = (n - 1) / rate
    # compiled kernels loaded and rerun, foxglove and the schemas imported outside the timings, as
    # they are for the floors (importing rerun alone takes ~0.5 s: startup is bench_startup's)
    pendviz.simulate(model, t_end=1.0, dt=1 / rate)
    record(model, t_end=1.0, dt=1 / rate, out=folder / "warm-up")
    t0 = time.perf_counter()
    pendviz.simulate(model, t_end=t_end, dt=1 / rate)
    sim = time.perf_counter() - t0
    rows = [("simulate only", n / sim, 1.0)]
    t0 = time.perf_counter()
    record(model, t_end=t_end, dt=1 / rate, out=folder / f"{model_id}-r", mcap=False)
    rec_rrd = time.perf_counter() - t0
    calls = _captured_columns(model, t_end, 1 / rate, folder / "capture")
    raw = _raw_rrd(folder / "raw.rrd", calls)
    del calls
    rows.append((".rrd  record (incl. simulate)", n / rec_rrd, (n / rec_rrd) / (n / raw)))
    rows.append((".rrd  record minus simulate", n / (rec_rrd - sim), (n / (rec_rrd - sim)) / (n / raw)))
    rows.append((".rrd  raw send_columns floor", n / raw, 1.0))
    t0 = time.perf_counter()
    record(model, t_end=t_end, dt=1 / rate, out=folder / f"{model_id}-m", rrd=False)
    rec_mcap = time.perf_counter() - t0
    messages = _mcap_messages(folder / f"{model_id}-m.mcap")
    raw = _raw_messages(folder / "raw.mcap", messages)
    rows.append((".mcap record (incl. simulate)", n / rec_mcap, (n / rec_mcap) / (n / raw)))
    rows.append((".mcap record minus simulate", n / (rec_mcap - sim), (n / (rec_mcap - sim)) / (n / raw)))
    rows.append((".mcap raw writer floor (foxglove-sdk)", n / raw, 1.0))
    py = _raw_mcap(folder / "raw-py.mcap", messages)
    rows.append((".mcap pure-Python mcap writer", n / py, (n / py) / (n / raw)))
    return rows


def peak_memory(n: int, folder: Path) -> float:
    code = (
        "import resource, pendviz; from pendviz.record import record; "
        f"record(pendviz.load_model('trbp'), t_end={(n - 1) / 30.0}, out={str(folder / 'mem')!r}); "
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return int(out.stdout.strip().splitlines()[-1]) / 1024.0


def main(quick: bool = False) -> None:
    n = 10_000 if quick else 100_000
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for model_id in ("trbp", "spring-pendulum"):
            for rate in (30.0, 300.0):
                print(f"\n{model_id}: {n} frames (dt = 1/{rate:.0f}; springs, trails, arrows at 30 per time unit)")
                print(f"{'':<38} {'frames/s':>10} {'x floor':>8}")
                for name, fps, ratio in throughput(model_id, n, folder, rate):
                    print(f"{name:<38} {fps:10.0f} {ratio:8.2f}")
        small, big = (10_000, 100_000) if quick else (100_000, 1_000_000)
        m_small, m_big = peak_memory(small, folder), peak_memory(big, folder)
        print(
            f"\npeak RSS of `record trbp`: {small} frames {m_small:.0f} MB, {big} frames {m_big:.0f} MB "
            f"(growth {m_big - m_small:.0f} MB)"
        )


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
