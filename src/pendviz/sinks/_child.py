"""The Rerun writer process (``python -m pendviz.sinks._child``, started by
:class:`pendviz.sinks.ProcessSink`'s parent): imports rerun at once, then applies the pickled sink
calls from its standard input to a :class:`~pendviz.sinks.RerunSink`. At ``sync`` it answers
("synced", first error or None) once its file holds every call so far, at ``close`` ("closed",
first error or None), on the descriptor that was its standard output (rerun's own output goes to
/dev/null). At the end of its input without ``close`` (its parent was killed) it
closes the file it has, so the partial recording is whole up to the last call received. After the
answer it exits at once (``os._exit``): the file is closed, rerun's teardown would take 0.3 s."""

from __future__ import annotations

import os
import pickle
import signal
import sys
from pathlib import Path
from typing import Any, BinaryIO


def _answers() -> BinaryIO:
    """The reply channel (the original stdout), with file descriptor 1 sent to /dev/null."""
    reply = os.fdopen(os.dup(1), "wb")
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.close(null)
    return reply


def serve(calls: BinaryIO, reply: BinaryIO) -> None:
    """Apply sink calls until ``close`` or the end of ``calls``."""
    import rerun  # noqa: F401  (the import this process exists to overlap with its parent's work)

    from ._rerun import RerunSink

    sink: RerunSink | None = None
    begun = False
    failed: str | None = None
    while True:
        try:
            name, *args = pickle.load(calls)
        except (EOFError, pickle.UnpicklingError, ValueError):
            break
        if name == "close":
            if begun and sink is not None:
                failed = _call(sink.close, failed)
            pickle.dump(("closed", failed), reply)
            reply.flush()
            os._exit(0)  # the file is flushed and closed: rerun's teardown would only cost 0.3 s
        if name == "sync":
            if failed is None and begun and sink is not None:
                failed = _call(sink.sync, None)
            pickle.dump(("synced", failed), reply)
            reply.flush()
        elif name == "open":
            sink = RerunSink(Path(args[0]))
        elif failed is None and sink is not None:
            failed = _call(getattr(sink, name), None, *args)
            begun = begun or (name == "begin" and failed is None)
    if begun and sink is not None:  # the parent is gone: close what was written
        _call(sink.close, failed)


def _call(method: Any, failed: str | None, *args: Any) -> str | None:
    """Run one sink call; the first error met (``failed`` if there was one already)."""
    from ._file import WriteFailed

    try:
        method(*args)
    except Exception as e:  # noqa: BLE001 (any failure of the writer is reported to the parent as one line)
        why = e.error if isinstance(e, WriteFailed) else e  # the parent names the file
        return failed or (str(why).splitlines()[0] if str(why) else type(e).__name__)
    return failed


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    serve(sys.stdin.buffer, _answers())
