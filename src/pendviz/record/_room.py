"""Room left for a recording: a run stops while its files can still be completed, before the disk
or the process's file-size limit (``ulimit -f``) is reached."""

from __future__ import annotations

import os
import resource
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from ..sinks import Sink
from ..solve import Chunk

RESERVE_BYTES = 8 * 2**20
"""Room kept free for the files' last chunks, summaries and footers: 8 MiB, or four times the
files' average growth per piece of the run if that is more."""


class DiskFull(Exception):
    """The files' folder has less room left than the reserve; the run stops with complete files."""


def room(folder: Path, largest: int) -> int:
    """Bytes the files in ``folder`` can still grow by: the file system's free space for this user
    and, under a file-size limit, what the largest file (``largest`` bytes) may still take."""
    st = os.statvfs(folder)
    free = st.f_bavail * st.f_frsize
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    if soft != resource.RLIM_INFINITY:
        free = min(free, soft - largest)
    return free


def guarded(chunks: Iterable[Chunk], paths: list[Path], sinks: Sequence[Sink]) -> Iterator[Chunk]:
    """``chunks``, each passed on only while the files in ``paths`` (written by ``sinks``) have
    room for it and the reserve; else :class:`DiskFull`. A sink's writer may lag behind what it
    was given (rerun's thread; the Rerun writer process, still importing rerun while the first
    pieces arrive), so the sizes on disk may not count all of it: where the room left is not
    clearly more than the reserve and each sink's bound on its lag (``unsynced``), the sinks are
    synced first and the room is judged on what they hold."""
    if not paths:  # nothing on disk (a live stream alone)
        yield from chunks
        return
    pieces = 0
    for chunk in chunks:
        pieces += 1
        left, need = _measure(paths, pieces)
        if pieces > 1 and left < need + sum(s.unsynced() for s in sinks):
            for s in sinks:
                s.sync()
            left, need = _measure(paths, pieces)
        if left < need:
            raise DiskFull(
                f"{paths[0].parent} has {max(left, 0) / 2**20:.1f} MiB left (free space or the file-size limit), "
                f"under the {need / 2**20:.1f} MiB the files need to be completed; make room and record again"
            )
        yield chunk


def _measure(paths: list[Path], pieces: int) -> tuple[int, int]:
    """(bytes the files can still grow by, bytes they need kept free) before piece ``pieces``."""
    sizes = [p.stat().st_size if p.exists() else 0 for p in paths]
    return room(paths[0].parent, max(sizes)), max(RESERVE_BYTES, 4 * sum(sizes) // pieces)
