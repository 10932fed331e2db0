"""An object in a process of its own, fed pickled calls: the Rerun writer (``import rerun`` alone
takes 0.5-1 s, so the command line starts it before anything else and it imports rerun while the
run is being computed). Each call reaches it through a pipe (a feeder thread here, at most
:data:`QUEUED` calls waiting: memory does not grow with the run); it answers, with the first
error it met, only when synced (its file then holds every call so far) and when closed.

The process is in a session of its own, so the terminal's Ctrl-C reaches the command only: the
interrupted run is closed by the command as in one process. Killed, the command leaves the
writer its end of the pipe closed, and the writer closes what it has: a partial file is whole
up to there. :class:`WriterProcess` is the command's end, :func:`serve_calls` the writer's."""

from __future__ import annotations

import atexit
import os
import pickle
import queue
import subprocess
import sys
import tempfile
import threading

TYPE_CHECKING = False  # not typing's: the writer starts before the command's own imports
if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any, BinaryIO

QUEUED = 8
"""Calls (each at most one chunk of samples) waiting for the writer before ``send`` blocks."""
CLOSE_TIMEOUT = 600.0
"""Seconds the writer may take to write what is queued and sync or close its file when told to."""

_ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""The writer does no linear algebra: numpy's BLAS starts no worker threads there (they took CPU
from its import of rerun and from the run)."""

_REPLIES = {"sync": "synced", "close": "closed"}
"""The writer's answer to each call that has one."""


class WriterProcess:
    """``python -m CHILD``: an object there applies the calls sent through its standard input
    (the child runs :func:`serve_calls`). Started at once by the constructor; :meth:`send` queues
    a call, :meth:`sync` and :meth:`finish` wait for the writer's answer.

    Parameters
    ----------
    child : str
        The module the writer runs (``pendviz.sinks._child``: a Rerun sink).
    what : str
        How messages name it ("the Rerun writer process").

    Attributes
    ----------
    broken : str or None
        Why the writer cannot be fed any more (it died), or None.
    """

    def __init__(self, child: str, what: str) -> None:
        self.what = what
        self._errors = tempfile.TemporaryFile()  # a file, not a pipe: nobody reads it while the writer runs
        paths = os.pathsep.join(p for p in sys.path if p)  # the modules this process imports, wherever from
        self._proc = subprocess.Popen(
            [sys.executable, "-m", child],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._errors,
            start_new_session=True,
            env={**os.environ, "PYTHONPATH": paths, **_ONE_THREAD},
        )
        self._calls: queue.Queue[bytes | None] = queue.Queue(maxsize=QUEUED)
        self._broken: str | None = None
        self._outcome: str | None = None
        self._feeder = threading.Thread(target=self._feed, name="pendviz-writer-feed", daemon=True)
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
                    self._broken = f"{self.what} stopped ({e.strerror or e})"
        try:
            pipe.close()
        except OSError:
            pass

    def send(self, *call: Any) -> None:
        """Queue one call (``name, *args``) for the writer."""
        if self._finished:
            raise RuntimeError(f"{self.what} was already closed")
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
            return None, f"{self.what} did not {what} its file within {CLOSE_TIMEOUT:g} s"
        self._proc.wait()
        why = self._last_error()
        reason = self._broken or f"{self.what} ended with exit code {self._proc.returncode}"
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


def reply_channel() -> BinaryIO:
    """The writer's reply channel (its original stdout), with file descriptor 1 sent to /dev/null
    (so that what its libraries print does not mix with the replies).

    Returns
    -------
    BinaryIO
        The channel :func:`serve_calls` answers on.
    """
    reply = os.fdopen(os.dup(1), "wb")
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.close(null)
    return reply


def serve_calls(
    calls: BinaryIO, reply: BinaryIO, open_target: Callable[[str], Any], reason: Callable[[Exception], object]
) -> None:
    """The writer's loop: apply the calls read from ``calls`` until ``close`` or their end.

    ``open`` makes the target, ``sync`` and ``close`` are answered on ``reply`` with the first
    error met ("synced"/"closed", error or None), any other name is the target's method. After
    the first error the calls are not applied. At the end of the calls without ``close`` (the
    command was killed) the target is closed, so that its file is whole up to the last call
    received. After ``close`` the process exits at once (:func:`~pendviz.startup.exit_at_once`:
    the file is closed, a library's teardown would only cost time).

    Parameters
    ----------
    calls : BinaryIO
        The pickled calls (the writer's standard input).
    reply : BinaryIO
        Where the answers go (:func:`reply_channel`).
    open_target : callable
        ``open_target(path)``: the object the calls go to (a Rerun sink).
    reason : callable
        An error raised by a call → what the command is told (one line is taken).

    Returns
    -------
    None
    """
    from ._processes import exit_at_once

    target: Any = None
    begun = False
    failed: str | None = None
    while True:
        try:
            name, *args = pickle.load(calls)
        except (EOFError, pickle.UnpicklingError, ValueError):
            break
        if name == "close":
            if begun and target is not None:
                failed = _call(target.close, failed, reason)
            pickle.dump(("closed", failed), reply)
            reply.flush()
            exit_at_once(0)
        if name == "sync":
            if failed is None and begun and target is not None:
                failed = _call(target.sync, None, reason)
            pickle.dump(("synced", failed), reply)
            reply.flush()
        elif name == "open":
            target = open_target(args[0])
        elif failed is None and target is not None:
            failed = _call(getattr(target, name), None, reason, *args)
            begun = begun or (name == "begin" and failed is None)
    if begun and target is not None:  # the command is gone: close what was written
        _call(target.close, failed, reason)


def _call(method: Any, failed: str | None, reason: Callable[[Exception], object], *args: Any) -> str | None:
    """Run one call; the first error met (``failed`` if there was one already)."""
    try:
        method(*args)
    except Exception as e:  # noqa: BLE001 (any failure of the writer is reported to the command as one line)
        why = reason(e)
        return failed or (str(why).splitlines()[0] if str(why) else type(e).__name__)
    return failed
