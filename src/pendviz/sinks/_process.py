"""The Rerun sink in a process of its own: ``import rerun`` alone takes 0.5–1 s, so the command
line starts this writer (:func:`prestart_rerun`, a :class:`pendviz.startup.WriterProcess`)
before it imports anything else, hands it to the recording (:func:`rerun_sink`), and the writer
imports rerun while the run is being computed. :class:`ProcessSink` is the sink's face here;
``python -m pendviz.sinks._child`` applies its calls to a :class:`~pendviz.sinks.RerunSink` there.
"""

from __future__ import annotations

TYPE_CHECKING = False  # not typing's, nor pathlib, logging (._file) here: the writer starts first
if TYPE_CHECKING:  # the writer starts before numpy and the scene are imported
    from pathlib import Path
    from typing import Any

    from ..scene import SceneSpec
    from ..startup import WriterProcess
    from ._file import WriteFailed
    from ._protocol import Piece, RunInfo, Sink

CHILD = "pendviz.sinks._child"
"""The module the writer process runs."""
WHAT = "the Rerun writer process"
"""How messages name it."""


def prestart_rerun() -> WriterProcess | None:
    """Start a Rerun writer process now, so that its imports overlap this process's work.

    Returns
    -------
    WriterProcess or None
        The writer, for one :func:`rerun_sink` (``record(..., writer=)``); None where no process
        can be started or ``PENDVIZ_NO_BACKGROUND=writer`` (the sink then runs in this process). A writer
        never used ends with this process.
    """
    from ..startup import WriterProcess, background_allowed

    if not background_allowed("writer"):
        return None
    try:
        return WriterProcess(CHILD, WHAT)
    except OSError:  # no process to be had: the sink runs in this one
        return None


def rerun_sink(path: Path, writer: WriterProcess | None = None) -> Sink:
    """The Rerun sink writing ``path``.

    Parameters
    ----------
    path : Path
        The .rrd to write.
    writer : WriterProcess, optional
        A writer from :func:`prestart_rerun`, used by this sink only; without one, a
        :class:`~pendviz.sinks.RerunSink` in this process.

    Returns
    -------
    Sink
        The sink (``begin``, ``write``, ``event``, ``close``).
    """
    if writer is None:
        from ._rerun import RerunSink

        return RerunSink(path)
    return ProcessSink(path, writer)


class ProcessSink:
    """A :class:`~pendviz.sinks.RerunSink` in the writer process: calls are queued there, a write
    failure there is raised here (as :class:`WriteFailed`) at the next call or at ``close``.

    Parameters
    ----------
    path : Path
        The .rrd the writer writes.
    writer : WriterProcess
        The writer (from :func:`prestart_rerun`), used by this sink only.
    """

    def __init__(self, path: Path, writer: WriterProcess) -> None:
        from pathlib import Path

        self.path = Path(path)
        self._writer = writer
        self._unsynced = 0
        self._drawn = 0
        writer.send("open", str(self.path.absolute()))

    def _failed(self, error: str) -> WriteFailed:
        from ._file import WriteFailed

        return WriteFailed(self.path, OSError(error))

    def _check(self) -> None:
        if self._writer.broken is not None:
            raise self._failed(self._writer.broken)

    def begin(self, spec: SceneSpec, info: RunInfo) -> None:
        from ..scene import drawn_points

        self._check()
        self._drawn = drawn_points(spec)
        self._writer.send("begin", spec, info)

    def write(self, piece: Piece) -> None:
        from ._protocol import LAG_FACTOR, drawn_bytes

        self._check()
        self._unsynced += LAG_FACTOR * drawn_bytes(piece, self._drawn)
        self._writer.send("write", piece)

    def event(self, t: float, level: str, text: str) -> None:
        self._check()
        self._writer.send("event", t, level, text)

    def annotate(self, name: str, data: dict[str, Any]) -> None:
        self._check()
        self._writer.send("annotate", name, data)

    def unsynced(self) -> int:
        """What the writer may not have written yet: every piece sent since the last sync (it
        may still be importing rerun), each bounded as the sink in this process bounds it."""
        return self._unsynced

    def sync(self) -> None:
        self._check()
        error = self._writer.sync()
        if error is not None:
            raise self._failed(error)
        self._unsynced = 0

    def close(self) -> None:
        error = self._writer.finish()
        if error is not None:
            raise self._failed(error)
