"""``pendviz stream``: a run sent live to a running Rerun viewer and/or to Foxglove."""

from __future__ import annotations

import math
import os
import sys

import typer

from ..solve import FAILED, INTERRUPTED
from ._common import (
    ATOL_OPTION,
    EXIT_RUN_FAILED,
    IC_OPTION,
    MAX_STEPS_OPTION,
    METHOD_OPTION,
    MODEL_HELP,
    ORBIT_OPTION,
    ORDER_OPTION,
    RESONANCE_OPTION,
    RTOL_OPTION,
    SET_OPTION,
    TRUNCATE_OPTION,
    fail,
    initial_state,
    parse_assignments,
    user_errors,
)
from ._record import model_and_ghost, run_overlay

TYPE_CHECKING = False
if TYPE_CHECKING:
    from ..record import StreamResult


def stream_command(
    model: str = typer.Argument(..., help=MODEL_HELP),
    rerun: str = typer.Option(
        None,
        "--rerun",
        help="Stream to a running Rerun viewer or proxy at this gRPC URL, e.g. rerun+http://127.0.0.1:9876/proxy "
        "(start one with `rerun`, or `rerun --serve-grpc` for a proxy).",
    ),
    spawn: bool = typer.Option(
        False, "--spawn", help="Start Rerun's native viewer and stream to it (needs a display)."
    ),
    foxglove: int = typer.Option(
        None,
        "--foxglove",
        help="Serve Foxglove's WebSocket protocol on this port (0: a free one) with the .mcap's topics; in Foxglove: "
        "Open connection > Foxglove WebSocket > ws://127.0.0.1:PORT.",
    ),
    host: str = typer.Option(
        "127.0.0.1", "--host", help="Address the Foxglove server binds (default: this machine only)."
    ),
    speed: float = typer.Option(
        1.0, "--speed", help="Model time per wall second: 1 is real time, 0.1 slow motion, 0 as fast as it computes."
    ),
    fps: float = typer.Option(
        30.0, "--fps", help="Display rate for springs, trails and arrows (frames per model second)."
    ),
    t_end: float = typer.Option(None, "--t-end", help="Final time (s, or τ). Default: none, until Ctrl-C."),
    dt: float = typer.Option(None, "--dt", help="Sample interval (default 1/fps)."),
    out: str = typer.Option(
        None, "--out", help="Also record the stream to STEM.rrd and STEM.mcap (a folder: DIR/MODEL.*), as `record`."
    ),
    set_: list[str] = SET_OPTION,
    truncate: int = TRUNCATE_OPTION,
    ic: list[str] = IC_OPTION,
    method: str = METHOD_OPTION,
    rtol: float = RTOL_OPTION,
    atol: float = ATOL_OPTION,
    max_steps: int = MAX_STEPS_OPTION,
    asymptotic: bool = typer.Option(False, "--asymptotic", help="Stream the multiple-scales overlay and ghost too."),
    resonance: list[str] = RESONANCE_OPTION,
    order: int = ORDER_OPTION,
    orbit: str = ORBIT_OPTION,
) -> None:
    """Stream MODEL live as it is computed: to a running Rerun viewer (--rerun URL, or --spawn) and/or
    to Foxglove (--foxglove PORT), paced to the wall clock (--speed), with the same entities, topics,
    schemas and layout as the files `record` writes.

    Without --t-end the run goes on until Ctrl-C (memory does not grow: it is integrated in segments
    and sent as it goes); Ctrl-C ends it within a second, exit code 0, and --out files stay valid.
    A viewer that cannot be reached, or a port in use, is one line and exit code 2 before anything
    runs; a Rerun viewer that goes away during the stream ends it (exit code 1, files kept).

    Rerun: start a viewer with `rerun` (it listens on rerun+http://127.0.0.1:9876/proxy), then
    stream to it. Foxglove: stream with --foxglove 8765, then in Foxglove open a connection to
    ws://127.0.0.1:8765, and import the layout that `pendviz record` writes beside the .mcap.
    Foxglove's Parameters panel lists the model's parameters: a value set there re-runs the machine
    from its current state with it (within half a second; an event in the stream and the files says
    when), and a value out of range is refused with a status message.

    Examples:
      pendviz stream trbp --rerun rerun+http://127.0.0.1:9876/proxy
      pendviz stream triple-pendulum --foxglove 8765 --speed 0.5
      pendviz stream duffing --spawn --t-end 60 --out recordings/duffing-live
    """
    with user_errors():
        if not math.isfinite(speed) or speed < 0:
            fail(f"--speed {speed!r} is out of range; allowed: 0 (as fast as it computes) or a finite speed > 0")
        if not math.isfinite(fps) or fps <= 0:
            fail(f"--fps {fps!r} is out of range; allowed: finite and > 0")
        if t_end is not None and (not math.isfinite(t_end) or t_end <= 0):
            fail(f"--t-end {t_end!r} is out of range; allowed: finite and > 0, or none (until Ctrl-C)")
        if rerun is None and not spawn and foxglove is None:
            fail("nothing to stream to; allowed: --rerun URL, --spawn and/or --foxglove PORT")
        if rerun is not None and spawn:
            fail("--rerun and --spawn together; allowed: one Rerun viewer per stream (the URL, or a spawned one)")
        if spawn and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            fail("--spawn needs a display (DISPLAY is not set); allowed: --rerun URL of a viewer running elsewhere")
        if foxglove is not None and host not in ("127.0.0.1", "localhost", "::1"):
            typer.echo(
                f"pendviz: warning: serving Foxglove on {host}: the stream is reachable from the network", err=True
            )
        m, ghost = model_and_ghost(model, orbit, set_, asymptotic, truncate)
        y0 = initial_state(m, parse_assignments(ic, "--ic"))
        overlay = run_overlay(m, ghost, asymptotic, resonance, order)
        from ..record import stream

        def ready(targets: tuple[str, ...]) -> None:
            until = f"until t = {t_end:g}" if t_end is not None else "until Ctrl-C"
            pace = "as fast as it computes" if speed == 0 else f"at {speed:g}x real time"
            typer.echo(f"streaming {m.id} to {', '.join(targets)} {pace}, {until}", err=True)

        result = stream(
            m, rerun=rerun, spawn=spawn, foxglove=foxglove, host=host, out=out, speed=speed, fps=fps, t_end=t_end,
            dt=dt, y0=y0, method=method, rtol=rtol, atol=atol, overlay=overlay, max_steps=max_steps, ready=ready,
        )  # fmt: skip
    _report(result, speed)


def _report(result: StreamResult, speed: float) -> None:
    """What was streamed and written; exit 1 where the stream failed (a viewer gone), 143 on SIGTERM."""
    rec = result.record
    files = f"; wrote {', '.join(str(p) for p in rec.paths)}" if rec.paths else ""
    lag = (
        f"; lag behind the clock max {result.lag_max * 1e3:.0f} ms, mean {result.lag_mean * 1e3:.0f} ms"
        if speed
        else ""
    )
    typer.echo(
        f"streamed {rec.samples} samples, t = 0 .. {rec.t_last:g} in {result.wall:.1f} s ({rec.message}){lag}{files}"
    )
    if rec.status == FAILED:
        fail(rec.message, EXIT_RUN_FAILED)
    if rec.status == INTERRUPTED and "SIGTERM" in rec.message:
        sys.exit(143)
