"""Trajectories to files: CSV (a header ``t`` and the state names, then one row per sample, 17
significant digits) and NPZ (the arrays with the run's description). The CSV is written in blocks
of rows so that Ctrl-C is seen within a block: the file then holds the whole rows written so far."""

from __future__ import annotations

import io
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..files import Elsewhere, write_atomic
from ._trajectory import Trajectory

SAVE_FORMATS = (".csv", ".npz")
"""The suffixes :func:`save_trajectory` writes."""
CSV_BLOCK = 8192
"""Rows formatted and written at a time (about 0.1 s of numpy's formatting for a 3-DOF state)."""


@dataclass(frozen=True)
class Saved:
    """Where a trajectory went and how much of it: ``rows`` of ``total`` (fewer when Ctrl-C
    stopped the CSV writer; the file then holds whole rows and is named ``STEM.interrupted.csv``
    where an older ``STEM.csv`` exists, which is kept).

    Attributes
    ----------
    path : Path
        The file written.
    rows : int
        Samples written.
    total : int
        Samples in the trajectory.
    """

    path: Path
    rows: int
    total: int

    @property
    def complete(self) -> bool:
        return self.rows == self.total


def save_trajectory(run: Trajectory, path: str | Path, *, progress: Callable[[int], None] | None = None) -> Saved:
    """Write ``run`` to ``path`` by its suffix (.csv or .npz), atomically.

    Parameters
    ----------
    run : Trajectory
        The samples: ``t`` (N,), ``y`` (N, state size).
    path : str or Path
        ``*.csv`` or ``*.npz``.
    progress : callable, optional
        Called with the rows written so far (CSV).

    Returns
    -------
    Saved
        Ctrl-C while a CSV is written stops it within a block of :data:`CSV_BLOCK` rows and
        returns what it wrote (``complete`` False) instead of raising.

    Examples
    --------
    >>> import pendviz
    >>> run = pendviz.simulate(pendviz.load_model("duffing"), t_end=10.0, dt=0.5)
    >>> saved = save_trajectory(run, "run.csv")
    >>> saved.rows, saved.complete, open("run.csv").readline().strip()
    (21, True, 't,x,x_dot')
    """
    path = Path(path)
    total = len(run)
    if path.suffix.lower() == ".npz":
        return Saved(write_atomic(path, lambda tmp: _npz(run, tmp)), total, total)
    written = [0]

    def csv(tmp: Path) -> Elsewhere | None:
        with open(tmp, "w", encoding="ascii", newline="") as f:
            whole = 0
            try:
                f.write(",".join(("t", *run.names)) + "\n")
                whole = f.tell()
                for lo in range(0, total, CSV_BLOCK):
                    block = io.StringIO()
                    hi = min(total, lo + CSV_BLOCK)
                    np.savetxt(block, np.column_stack([run.t[lo:hi], run.y[lo:hi]]), delimiter=",", fmt="%.17g")
                    f.write(block.getvalue())
                    whole, written[0] = f.tell(), hi
                    if progress is not None:
                        progress(hi)
            except KeyboardInterrupt:
                f.truncate(whole)  # a block cut short: only whole rows stay
        if written[0] == total or not path.exists():
            return None
        return Elsewhere(path.with_name(f"{path.stem}.interrupted{path.suffix}"))

    return Saved(write_atomic(path, csv), written[0], total)


def _npz(run: Trajectory, tmp: Path) -> None:
    with open(tmp, "wb") as f:
        np.savez(
            f, t=run.t, y=run.y, q=run.q, qd=run.qd, names=np.array(run.names), model=run.model_id,
            parameters=json.dumps(run.parameters), status=run.status, message=run.message,
        )  # fmt: skip
