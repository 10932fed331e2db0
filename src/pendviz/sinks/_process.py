"""The Rerun sink in a process of its own: ``import rerun`` alone takes 0.5–1 s, so the command
line starts this writer (:func:`prestart_rerun`) before it imports anything else, hands it to the
recording (:func:`rerun_sink`), and the writer imports rerun while the run is being computed. Each sink call reaches it pickled through a pipe
(a writer thread here, at most :data:`QUEUED` calls waiting: memory does not grow with the run);
it answers, with the first error it met, only when synced (its file then holds every call so
far: the room check asks where the disk is nearly full) and when closed.

The writer is in a session of its own, so the terminal's Ctrl-C reaches this process only: the
interrupted run is closed here as in one process. Killed, this process leaves the writer its end
of the pipe closed, and the writer closes the file it has: the partial .rrd is whole up to there.
"""

from __future__ import annotations

import atexit
import os
import pickle
import queue
import subprocess
import sys
import tempfile
import threading

TYPE_CHECKING = False  # not typing's, nor pathlib, logging (._file) here: the writer starts first
if TYPE_CHECKING:  # the writer starts before numpy and the scene are imported
    from collections.abc import Callable
    from pathlib import Path
    from typing import Any

    from ..scene import SceneSpec
    from ._file import WriteFailed
    from ._protocol import Piece, RunInfo, Sink

QUEUED = 8
"""Sink calls (each at most one chunk of samples) waiting for the writer before ``write`` blocks."""
CLOSE_TIMEOUT = 600.0
"""Seconds the writer may take to write what is queued and sync or close its file when told to."""

_ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""The writer does no linear algebra: numpy's BLAS starts no worker threads there (they took CPU
from its import of rerun and from the run)."""

_REPLIES = {"sync": "synced", "close": "closed"}
"""The writer's answer to each call that has one."""


class WriterProcess:
    """``python -m pendviz.sinks._child``: a Rerun sink fed through its standard input. Started
    at once by the constructor (no parameters); :meth:`send` queues a call, :meth:`sync` and
    :meth:`finish` wait for the writer's answer.

    Attributes
    ----------
    broken : str or None
        Why the writer cannot be fed any more (it died), or None.
    """

    def __init__(self) -> None:
        self._errors = tempfile.TemporaryFile()  # a file, not a pipe: nobody reads it while the writer runs
        paths = os.pathsep.join(p for p in sys.path if p)  # the modules this process imports, wherever from
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "pendviz.sinks._child"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._errors,
            start_new_session=True,
            env={**os.environ, "PYTHONPATH": paths, **_ONE_THREAD},
        )
        self._calls: queue.Queue[bytes | None] = queue.Queue(maxsize=QUEUED)
        self._broken: str | None = None
        self._outcome: str | None = None
        self._feeder = threading.Thread(target=self._feed, name="pendviz-rrd-feed", daemon=True)
        self._feeder.start()
        self._finished = False
        atexit.register(self.discard)

    def _feed(self) -> None:
        pipe = self._proc.stdin
        assert pipe is not None
        while (data := self._calls.get()) is not None:
            if self._broken is None:
                try:
                    pipe.write(data)
                    pipe.flush()
                except OSError as e:
                    self._broken = f"the Rerun writer process stopped ({e.strerror or e})"
        try:
            pipe.close()
        except OSError:
            pass

    def send(self, *call: Any) -> None:
        """Queue one sink call (``name, *args``) for the writer."""
        if self._finished:
            raise RuntimeError("the Rerun writer process was already closed")
        self._calls.put(pickle.dumps(call, protocol=pickle.HIGHEST_PROTOCOL))

    @property
    def broken(self) -> str | None:
        """Why the writer cannot be fed any more (it died), or None."""
        return self._broken

    def sync(self) -> str | None:
        """Wait until the writer's file holds every call sent so far; returns the first error it
        met (or that it died or hung: it is then killed) or None."""
        if self._finished:
            return self._outcome
        reply, why = self._answer("sync", lambda: self.send("sync"))
        if reply is None:  # the writer is gone: finish() reports why
            self._broken = self._broken or why
            return why
        return reply[1]

    def finish(self) -> str | None:
        """Let the writer write what is queued and close; returns the first error it met (or that
        it died) or None."""
        if self._finished:
            return self._outcome
        self._finished = True

        def close() -> None:
            self._calls.put(pickle.dumps(("close",)))
            self._calls.put(None)
            self._feeder.join()

        reply, why = self._answer("close", close)
        self._proc.wait()
        assert self._proc.stdout is not None
        self._proc.stdout.close()
        self._outcome = reply[1] if reply is not None else why
        self._errors.close()
        return self._outcome

    def _answer(self, what: str, ask: Callable[[], None]) -> tuple[tuple[str, str | None] | None, str]:
        """``ask`` the writer, then its reply (None if it died, or hung for :data:`CLOSE_TIMEOUT`
        seconds: it is killed) and, without one, why. An earlier reply not waited for (a sync
        that Ctrl-C interrupted) is passed over."""
        timed_out = threading.Event()
        hung = threading.Timer(CLOSE_TIMEOUT, lambda: (timed_out.set(), self._proc.kill()))  # never hangs us
        hung.start()
        try:
            ask()
            out = self._proc.stdout
            assert out is not None
            reply: tuple[str, str | None] | None = None
            try:
                while reply is None or reply[0] != _REPLIES[what]:
                    reply = pickle.load(out)
            except (EOFError, pickle.UnpicklingError, OSError):
                reply = None
        finally:
            hung.cancel()
        if reply is not None:
            return reply, ""
        if timed_out.is_set():
            return None, f"the Rerun writer process did not {what} its file within {CLOSE_TIMEOUT:g} s"
        self._proc.wait()
        why = self._last_error()
        reason = self._broken or f"the Rerun writer process ended with exit code {self._proc.returncode}"
        return None, f"{reason}: {why}" if why else reason

    def _last_error(self) -> str:
        """The last line the writer wrote to its standard error (a traceback's message), or ""."""
        self._errors.seek(0)
        lines = self._errors.read()[-4096:].decode(errors="replace").strip().splitlines()
        return lines[-1] if lines else ""

    def discard(self) -> None:
        """Never used: end the writer without waiting (it exits at the end of its input)."""
        if not self._finished:
            self._finished = True
            self._calls.put(None)


def prestart_rerun() -> WriterProcess | None:
    """Start a Rerun writer process now, so that its imports overlap this process's work.

    Returns
    -------
    WriterProcess or None
        The writer, for one :func:`rerun_sink` (``record(..., writer=)``); None where no process
        can be started or ``PENDVIZ_NO_BACKGROUND=writer`` (the sink then runs in this process). A writer
        never used ends with this process.
    """
    from ..startup import background_allowed

    if not background_allowed("writer"):
        return None
    try:
        return WriterProcess()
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
