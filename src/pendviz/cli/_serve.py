"""``pendviz serve`` and ``pendviz view``: the web viewer."""

from __future__ import annotations

import math
import signal
import threading
from pathlib import Path
from typing import Any

import typer

from ..models import load_model, model_ids
from ._common import IC_OPTION, MODEL_HELP, SET_OPTION, fail, initial_state, parse_assignments, user_errors


def serve_command(
    model: str = typer.Argument(None, help=MODEL_HELP + " Default: trbp, or the --periodic document's."),
    port: int = typer.Option(8080, "--port", help="TCP port (0 picks a free one). A port in use is an error."),
    host: str = typer.Option(
        "127.0.0.1", "--host", help="Interface to bind; anything but localhost is reachable from the network."
    ),
    set_: list[str] | None = SET_OPTION,
    ic: list[str] | None = IC_OPTION,
    t_end: float | None = typer.Option(
        None, "--t-end", help="Length of the animated run (default: 30 periods of the slowest mode)."
    ),
    replay: Path = typer.Option(None, "--replay", help="Play a .rrd or .mcap recording instead of simulating."),
    orbit: str | None = typer.Option(
        None, "--orbit", help="FILE.json:BRANCH:INDEX of `pendviz periodic --json`: that orbit as the ghost."
    ),
    periodic: Path | None = typer.Option(
        None,
        "--periodic",
        help="A `pendviz periodic --json` document: its curve as a plot in the page, a branch and an orbit to "
        "pick on it, and a button that animates that orbit (its ghost the exact orbit).",
    ),
    asymptotic: bool = typer.Option(
        False,
        "--asymptotic",
        help="Show the multiple-scales approximation as a "
        "translucent ghost (also a checkbox in the page; a replay shows its recorded overlay).",
    ),
) -> None:
    """Animate MODEL in the browser: bodies, springs, pivot path, trails, excitation arrows; play,
    pause, scrub, change parameters and re-run, record; compute a curve of periodic orbits from the
    page (its "Compute periodic orbits" folder) and walk and animate its orbits.

    Examples:
      pendviz serve trbp
      pendviz serve triple-pendulum --set a=0.05 --port 8090
      pendviz serve --replay recordings/trbp.mcap
      pendviz serve elastic-pendulum --asymptotic
      pendviz serve --periodic periodic.json   # walk a periodic curve's orbits
    """
    from ..viewer import Viewer, check_port, warn_public

    with user_errors():
        run, source = None, None
        if t_end is not None and not (math.isfinite(t_end) and t_end > 0):
            fail(f"--t-end {t_end!r} is out of range; allowed: finite and > 0")
        if sum(x is not None for x in (replay, orbit, periodic)) > 1:
            fail("--orbit, --periodic and --replay together; allowed: one of them")
        doc = _periodic_document(periodic) if periodic is not None else None
        if doc is not None and model is None:
            model = str(doc.get("model"))
            set_ = [f"{k}={v!r}" for k, v in (doc.get("parameters") or {}).items()] + list(set_ or [])
        model = model or "trbp"
        if replay is not None:
            run, m = _replayed(replay)
            y0 = None
        elif orbit is not None:
            from ._record import orbit_ghost

            if set_:
                fail("--orbit sets the parameters; allowed without --set")
            m, source = orbit_ghost(model, orbit, None)
            y0 = initial_state(m, parse_assignments(ic, "--ic"))
        else:
            m = load_model(model, **parse_assignments(set_, "--set"))
            y0 = initial_state(m, parse_assignments(ic, "--ic"))
        check_port(host, port)  # the port's and the host's errors before the warning
        warn_public(host)
        ghost = asymptotic or bool(run is not None and run.extra.get("overlay"))
        viewer = Viewer(
            m, host=host, port=port, t_end=t_end, y0=y0, replay=run, asymptotic=ghost, orbit=source, periodic=doc
        )
    typer.echo(f"pendviz viewer at {viewer.url} (Ctrl-C stops)")
    stopped = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stopped.set())
    try:
        while not stopped.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        viewer.stop()


def _periodic_document(path: Path) -> dict[str, Any]:
    """A ``pendviz periodic --json`` document, or one line and exit 2."""
    from ..errors import InputError
    from ..periodic import PeriodicCurve

    try:
        return PeriodicCurve.load(path).to_dict()  # read and validated once, by the library
    except (OSError, ValueError, InputError) as e:
        fail(f"--periodic: cannot read {str(path)!r} as a periodic curve ({e})")


def _replayed(replay: Path) -> tuple[Any, Any]:
    """The recording and its model (a model declared in a file is loaded from the file the
    recording names); a damaged file's recovery is said on stderr."""
    import warnings

    from ..replay import load

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = load(replay)
    if run.extra.get("recovered"):
        typer.echo(
            f"pendviz: warning: {replay} is damaged (no footer: its writer was killed or ran out of room); "
            f"playing the {len(run)} samples recovered",
            err=True,
        )
    source = run.extra.get("model_file")
    overrides: dict[str, Any] = dict(run.parameters)
    return run, load_model(source if source and run.model_id not in model_ids() else run.model_id, **overrides)


def view_command(
    file: Path = typer.Argument(..., help="A .rrd or .mcap written by `pendviz record`."),
    port: int = typer.Option(8080, "--port", help="TCP port (0 picks a free one)."),
    host: str = typer.Option("127.0.0.1", "--host", help="Interface to bind."),
) -> None:
    """Play a recording back in the browser (same as `pendviz serve --replay FILE`).

    Example: pendviz view recordings/trbp.rrd
    """
    serve_command(
        model="trbp", port=port, host=host, set_=None, ic=None, t_end=None, replay=file, orbit=None, periodic=None,
        asymptotic=False,
    )  # fmt: skip
