"""Reading recordings back: ``load(path)`` gives the same :class:`~pendviz.Trajectory` as
``simulate``, from .rrd or .mcap, recovering what a truncated file holds (with a warning)."""

from __future__ import annotations

from pathlib import Path

from ..solve import Trajectory
from ._common import ReplayError as ReplayError


def load(path: str | Path) -> Trajectory:
    """Read a pendviz recording (.rrd or .mcap)."""
    p = Path(path)
    if not p.exists():
        raise ReplayError(f"{p}: no such file")
    if p.is_dir():
        raise ReplayError(f"{p}: is a directory, not a recording")
    suffix = p.suffix.lower()
    if suffix == ".rrd":
        from ._rrd import load_rrd

        return load_rrd(p)
    if suffix == ".mcap":
        from ._mcap import load_mcap

        return load_mcap(p)
    raise ReplayError(f"{p}: unknown format {suffix or '(none)'}; allowed: .rrd, .mcap")
