"""pendviz in Jupyter: models and multiple-scales results show their equations (``_repr_latex_``),
response curves, periodic curves and trajectories show as figures (registered with IPython when
pendviz is imported inside it), and :func:`show` plays a recording in Rerun's notebook viewer
(the ``notebook`` extra: ``pip install pendviz[notebook]``)."""

from __future__ import annotations

import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..periodic import PeriodicCurve
from ..solve import Trajectory
from ..steady import ResponseCurve

__all__ = ["response_png", "periodic_png", "trajectory_png", "register", "show"]


def _png(draw: Callable[[Path], Any]) -> bytes:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "figure.png"
        draw(path)
        return path.read_bytes()


def response_png(curve: ResponseCurve) -> bytes:
    """A response curve as the CLI's ``--png`` draws it (stable solid, unstable dashed, folds).

    Parameters
    ----------
    curve : ResponseCurve
        The curve.

    Returns
    -------
    bytes
        The PNG.
    """
    from ..plots import response_png as draw

    return _png(lambda p: draw(p, curve, list(curve.amplitude_names), None, f"response against {curve.vary}"))


def periodic_png(curve: PeriodicCurve) -> bytes:
    """Periodic orbits against the varied parameter, the coordinate with the largest amplitude.

    Parameters
    ----------
    curve : PeriodicCurve
        The orbits.

    Returns
    -------
    bytes
        The PNG.
    """
    from ..plots import periodic_png as draw

    names = list(curve.branches[0].amplitudes) if curve.branches else []
    if not names:
        return _png(lambda p: draw(p, curve, "", title=f"{curve.model_id}: no periodic orbit found"))
    coordinate = max(names, key=lambda c: max(float(b.amplitudes[c].max()) for b in curve.branches))
    return _png(lambda p: draw(p, curve, coordinate, title=f"{curve.model_id}: periodic orbits"))


def trajectory_png(run: Trajectory) -> bytes:
    """The coordinates against time.

    Parameters
    ----------
    run : Trajectory
        The run.

    Returns
    -------
    bytes
        The PNG.
    """
    from ..plots import time_histories

    return _png(lambda p: time_histories(p, run, f"{run.model_id}: {run.message}"))


def register(shell: Any = None) -> bool:
    """Show curves and trajectories as figures in this IPython shell (done on ``import pendviz``
    inside one); returns whether a shell was found.

    Parameters
    ----------
    shell : IPython shell, optional
        The shell (default the running one).

    Returns
    -------
    bool
        Whether a shell was found.
    """
    if shell is None:
        ipython = sys.modules.get("IPython")
        shell = ipython.get_ipython() if ipython is not None else None
    if shell is None:
        return False
    png = shell.display_formatter.formatters["image/png"]
    png.for_type(ResponseCurve, response_png)
    png.for_type(PeriodicCurve, periodic_png)
    png.for_type(Trajectory, trajectory_png)
    return True


def show(recording: Any, *, width: int | None = None, height: int = 600) -> None:
    """Play a recording (a path to a ``.rrd``, or a :class:`pendviz.record.RecordResult`) in
    Rerun's notebook viewer, with the blueprint it was recorded with. Displays it and returns
    nothing (a returned viewer, the cell's value, was displayed a second time).

    Parameters
    ----------
    recording : str, Path or RecordResult
        What is played.
    width : int, optional
        The viewer's width in pixels (default the cell's).
    height : int
        Its height in pixels.

    Returns
    -------
    None
    """
    try:
        import rerun as rr
        from rerun.notebook import Viewer
    except ImportError:
        raise InputError(
            "showing a recording in a notebook needs rerun-notebook; allowed: pip install pendviz[notebook]"
        ) from None
    paths = [Path(p) for p in getattr(recording, "paths", [recording])]
    rrd = next((p for p in paths if p.suffix == ".rrd"), None)
    if rrd is None or not rrd.exists():
        raise InputError(f"no .rrd recording in {recording!r}; allowed: a path to a .rrd or a record() result")
    stream = rr.RecordingStream("pendviz", make_default=False, make_thread_default=False)
    viewer = Viewer(width=width, height=height, recording=stream)
    stream.log_file_from_path(rrd)
    viewer.display()
