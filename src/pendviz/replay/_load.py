"""Dispatch on a recording's format (.rrd or .mcap); the format modules are imported on first use
(they pull in rerun or mcap)."""

from __future__ import annotations

from pathlib import Path

from ..solve import Trajectory
from ._common import ReplayError

NEIGHBOURS = ("partial", "failed", "interrupted")
"""What a run may have left instead of ``STEM.rrd``: a killed writer's ``STEM.partial.rrd``, a failed
or interrupted run's beside an older recording (``STEM.failed.rrd``, ``STEM.interrupted.rrd``)."""


def _checked(path: str | Path) -> tuple[Path, str]:
    p = Path(path)
    if not p.exists():
        near = [q for q in (p.with_name(f"{p.stem}.{tag}{p.suffix}") for tag in NEIGHBOURS) if q.exists()]
        hint = f"; beside it: {', '.join(str(q) for q in near)}" if near else ""
        raise ReplayError(f"{p}: no such file{hint}")
    if p.is_dir():
        raise ReplayError(f"{p}: is a directory, not a recording")
    suffix = p.suffix.lower()
    if suffix not in (".rrd", ".mcap"):
        raise ReplayError(f"{p}: unknown format {suffix or '(none)'}; allowed: .rrd, .mcap")
    return p, suffix


def load(path: str | Path) -> Trajectory:
    """Read a pendviz recording (.rrd or .mcap).

    Parameters
    ----------
    path : str or Path
        A ``.rrd`` or ``.mcap`` written by pendviz; a truncated one is read up to where it is whole.

    Returns
    -------
    Trajectory
        The recorded samples (t, states), bit for bit those recorded; its ``message`` says where a
        truncated file was recovered.
    """
    p, suffix = _checked(path)
    if suffix == ".rrd":
        from ._rrd import load_rrd

        return load_rrd(p)
    from ._mcap import load_mcap

    return load_mcap(p)


def contents(path: str | Path) -> dict[str, int]:
    """What a recording holds: entity path (.rrd) or topic (.mcap) → number of rows/messages.

    Parameters
    ----------
    path : str or Path
        A ``.rrd`` or ``.mcap`` recording.

    Returns
    -------
    dict of str to int
        Entity path or topic → rows or messages it holds.
    """
    p, suffix = _checked(path)
    if suffix == ".rrd":
        from ._rrd import read_rrd

        return read_rrd(p)[3]
    from ._mcap import mcap_counts

    return mcap_counts(p)
